//! Calibration: the scenario values, within bounds, that make a run reproduce a measured
//! trace best in the least-squares sense, with their standard errors.
//!
//! The trace is CSV with a column `t` (s, increasing) and any of `x1` (m), `v1` (m/s), `a1`
//! (m/s²), `x2` (m); a column `w_<name>` weights column `<name>` (as `1/σ²`, default 1). The
//! model runs from rest to the last `t`; its uniform samples (`output.sample_hz`) are
//! interpolated linearly at the trace's times (exact where the times are samples, as in a
//! trace that vibrobot wrote). The residuals are `r = sqrt(w) (model − data)` over every
//! value given; [`lm`] minimises `Σ r²` from several starts (the scenario's own values, then
//! points drawn uniformly in the bounds from a seed), and keeps the lowest. At the optimum,
//! with `m` values, `n` parameters and `s² = Σ r² / (m − n)`:
//!
//! ```text
//! cov = s² (JᵀJ)⁻¹,   standard error_j = sqrt(cov_jj),   correlation_jk = cov_jk / (se_j se_k)
//! ```

pub mod lm;

use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde_json::{json, Value as Json};
use thiserror::Error;
use vibrobot_core::spec::Value;
use vibrobot_core::Trajectory;
use vibrobot_scenario::keys;
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::grid::value_for;
use crate::optimize::Bound;
use crate::sweep::PointError;

/// The columns a trace may hold besides `t`.
pub const COLUMNS: [&str; 4] = ["x1", "v1", "a1", "x2"];

/// A trace that cannot be fitted, or a fit that cannot start.
#[derive(Debug, Error, PartialEq)]
pub enum FitError {
    #[error("{origin}: {message}")]
    Csv { origin: String, message: String },
    #[error("{origin}: no column `t`")]
    NoTime { origin: String },
    #[error("{origin}: none of the fitted columns {} (columns: {found})", COLUMNS.join(", "))]
    NoColumns { origin: String, found: String },
    #[error("{origin}: row {row}, column {column}: `{value}` is not a finite number")]
    NotFinite { origin: String, row: usize, column: String, value: String },
    #[error("{origin}: row {row}: t = {t} s does not increase (the row before has {previous} s)")]
    Unsorted { origin: String, row: usize, t: f64, previous: f64 },
    #[error(
        "{origin}: {values} values for {parameters} parameters; a fit needs more values than parameters"
    )]
    TooShort { origin: String, values: usize, parameters: usize },
    #[error("{origin}: column {column}: the {kind} robot has no such state")]
    NotInModel { origin: String, column: String, kind: &'static str },
    #[error("the model failed at every start: {0}")]
    Failed(PointError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// A fitted column: its name, values and weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: &'static str,
    pub values: Vec<f64>,
    pub weights: Vec<f64>,
}

/// A measured trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub t: Vec<f64>,
    pub columns: Vec<Column>,
}

impl Trace {
    /// Reads CSV text (`origin` names it in messages).
    pub fn parse(text: &str, origin: &str) -> Result<Trace, FitError> {
        let csv_err = |e: csv::Error| FitError::Csv { origin: origin.into(), message: e.to_string() };
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
        let header: Vec<String> = reader.headers().map_err(csv_err)?.iter().map(str::to_string).collect();
        let index = |name: &str| header.iter().position(|h| h == name);
        let ti = index("t").ok_or_else(|| FitError::NoTime { origin: origin.into() })?;
        let fitted: Vec<(&'static str, usize, Option<usize>)> =
            COLUMNS.iter().filter_map(|c| index(c).map(|i| (*c, i, index(&format!("w_{c}"))))).collect();
        if fitted.is_empty() {
            return Err(FitError::NoColumns { origin: origin.into(), found: header.join(", ") });
        }
        let mut trace = Trace {
            t: Vec::new(),
            columns: fitted
                .iter()
                .map(|(n, ..)| Column { name: n, values: vec![], weights: vec![] })
                .collect(),
        };
        for (k, record) in reader.records().enumerate() {
            let record = record.map_err(csv_err)?;
            let row = k + 1;
            let num = |i: usize| -> Result<f64, FitError> {
                let s = record.get(i).unwrap_or("");
                s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| FitError::NotFinite {
                    origin: origin.into(),
                    row,
                    column: header[i].clone(),
                    value: s.into(),
                })
            };
            let t = num(ti)?;
            if let Some(&previous) = trace.t.last() {
                if t <= previous {
                    return Err(FitError::Unsorted { origin: origin.into(), row, t, previous });
                }
            }
            trace.t.push(t);
            for (col, (_, i, w)) in trace.columns.iter_mut().zip(&fitted) {
                col.values.push(num(*i)?);
                col.weights.push(w.map(num).transpose()?.unwrap_or(1.0));
            }
        }
        Ok(trace)
    }

    /// Number of fitted values.
    pub fn len(&self) -> usize {
        self.t.len() * self.columns.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Linear interpolation of `(ts, ys)` at `t` (clamped to the ends).
fn interpolate(ts: &[f64], ys: &[f64], t: f64) -> f64 {
    let k = ts.partition_point(|s| *s < t);
    if k == 0 {
        return ys[0];
    }
    if k >= ts.len() {
        return ys[ts.len() - 1];
    }
    if ts[k] == t {
        return ys[k];
    }
    let w = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
    ys[k - 1] + w * (ys[k] - ys[k - 1])
}

/// A calibration problem: the base scenario, the fitted keys and their bounds, the trace.
#[derive(Debug, Clone)]
pub struct FitProblem {
    pub base: Scenario,
    pub bounds: Vec<Bound>,
    pub trace: Trace,
    /// Name of the trace in messages.
    pub origin: String,
}

impl FitProblem {
    /// Checks that the trace is long enough and that the model has its columns.
    pub fn new(
        base: Scenario,
        bounds: Vec<Bound>,
        trace: Trace,
        origin: &str,
    ) -> Result<FitProblem, FitError> {
        let (values, parameters) = (trace.len(), bounds.len());
        if values <= parameters || trace.t.len() < 2 {
            return Err(FitError::TooShort { origin: origin.into(), values, parameters });
        }
        let (model, _) = Model::from_scenario(&base)?;
        for c in &trace.columns {
            if c.name != "a1" && !model.state_names().contains(&c.name) {
                return Err(FitError::NotInModel {
                    origin: origin.into(),
                    column: c.name.into(),
                    kind: model.kind(),
                });
            }
        }
        let mut base = base;
        base.set(keys::T_END.path, Value::Real(trace.t[trace.t.len() - 1]))?;
        Ok(FitProblem { base, bounds, trace, origin: origin.into() })
    }

    /// The scenario at the key values `x`.
    pub fn scenario(&self, x: &[f64]) -> Result<Scenario, ScenarioError> {
        let mut s = self.base.clone();
        for (b, v) in self.bounds.iter().zip(x) {
            s.set(b.key.path, value_for(b.key, *v))?;
        }
        Ok(s)
    }

    /// The model's values at the trace's times, column by column.
    pub fn predict(&self, x: &[f64]) -> Result<Vec<Vec<f64>>, PointError> {
        let s = self.scenario(x)?;
        let (model, _) = Model::from_scenario(&s)?;
        let run = model.run(&s)?;
        let tr: &Trajectory = &run.trajectory;
        Ok(self
            .trace
            .columns
            .iter()
            .map(|c| {
                let ys = if c.name == "a1" { &tr.a1[..] } else { tr.column(c.name).expect("checked in new") };
                self.trace.t.iter().map(|t| interpolate(&tr.t, ys, *t)).collect()
            })
            .collect())
    }

    /// The weighted residuals `sqrt(w) (model − data)` at `x`.
    pub fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, PointError> {
        let p = self.predict(x)?;
        Ok(self
            .trace
            .columns
            .iter()
            .zip(&p)
            .flat_map(|(c, m)| c.values.iter().zip(&c.weights).zip(m).map(|((d, w), m)| w.sqrt() * (m - d)))
            .collect())
    }
}

/// A finished fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    pub x: Vec<f64>,
    pub standard_errors: Vec<f64>,
    pub correlation: Vec<Vec<f64>>,
    /// `sqrt(Σ r²)`.
    pub residual_norm: f64,
    /// Degrees of freedom, `m − n`.
    pub dof: usize,
    /// Starts tried, and LM iterations of the best.
    pub starts: usize,
    pub iterations: usize,
}

/// Fits from `starts` starts (the first the scenario's own values, clamped into the bounds),
/// in parallel; the others are drawn from `seed`.
pub fn fit(p: &FitProblem, starts: usize, seed: u64) -> Result<Fit, FitError> {
    let (lo, hi): (Vec<f64>, Vec<f64>) = p.bounds.iter().map(|b| (b.lo, b.hi)).unzip();
    let own: Vec<f64> = p
        .bounds
        .iter()
        .map(|b| p.base.values.given(b.key).and_then(real).unwrap_or(0.5 * (b.lo + b.hi)).clamp(b.lo, b.hi))
        .collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut points = vec![own];
    for _ in 1..starts.max(1) {
        points.push(p.bounds.iter().map(|b| b.lo + rng.random::<f64>() * (b.hi - b.lo)).collect());
    }
    let f = |x: &[f64]| p.residuals(x).ok();
    let runs: Vec<Option<lm::Solution>> =
        points.par_iter().map(|x0| lm::minimise(&f, x0, &lo, &hi)).collect();
    let best = runs.into_iter().flatten().min_by(|a, b| a.cost.total_cmp(&b.cost));
    let Some(best) = best else {
        return Err(FitError::Failed(p.residuals(&points[0]).expect_err("every start failed")));
    };
    let (m, n) = (best.residuals.len(), p.bounds.len());
    let dof = m - n;
    let s2 = best.cost / dof as f64;
    let a: DMatrix<f64> = best.jacobian.transpose() * &best.jacobian;
    let cov = a.try_inverse().map(|inv| inv * s2).unwrap_or_else(|| DMatrix::from_element(n, n, f64::NAN));
    let standard_errors: Vec<f64> = (0..n).map(|j| cov[(j, j)].sqrt()).collect();
    let correlation = (0..n)
        .map(|j| (0..n).map(|k| cov[(j, k)] / (standard_errors[j] * standard_errors[k])).collect())
        .collect();
    Ok(Fit {
        x: best.x,
        standard_errors,
        correlation,
        residual_norm: best.cost.sqrt(),
        dof,
        starts: points.len(),
        iterations: best.iterations,
    })
}

fn real(v: &Value) -> Option<f64> {
    match v {
        Value::Real(x) => Some(*x),
        Value::Count(n) => Some(*n as f64),
        _ => None,
    }
}

/// `fit.json`: parameters with standard errors and bounds, the correlation matrix, the
/// residual norm, the degrees of freedom and the fitted columns.
pub fn fit_json(p: &FitProblem, f: &Fit) -> Json {
    let params: Vec<Json> = p
        .bounds
        .iter()
        .zip(&f.x)
        .zip(&f.standard_errors)
        .map(|((b, x), se)| json!({"key": b.key.path, "value": x, "standard_error": se, "bounds": [b.lo, b.hi]}))
        .collect();
    json!({
        "trace": p.origin,
        "columns": p.trace.columns.iter().map(|c| c.name).collect::<Vec<_>>(),
        "parameters": params,
        "correlation": f.correlation,
        "residual_norm": f.residual_norm,
        "values": p.trace.len(),
        "dof": f.dof,
        "starts": f.starts,
        "iterations": f.iterations,
        "method": "Levenberg-Marquardt, central-difference Jacobian, multi-start",
    })
}

//! Calibration: the scenario values, within bounds, that make a run reproduce a measured
//! trace, or a paper's reported points, best in the least-squares sense, with their standard
//! errors.
//!
//! The trace is CSV with a column `t` (s, increasing) and any of `x1` (m), `v1` (m/s), `a1`
//! (m/s²), `x2` (m); a column `w_<name>` weights column `<name>` (as `1/σ²`, default 1). The
//! model runs from rest to the last `t`; its uniform samples (`output.sample_hz`) are
//! interpolated linearly at the trace's times (exact where the times are samples, as in a
//! trace that vibrobot wrote). The residuals are `r = sqrt(w) (model − data)` over every
//! value given. Reported points ([`points`]: a state at a time, a minimum or maximum over a
//! window, the steady mean speed, each at a frequency) give `r = (model − value) /
//! tolerance`. [`lm`] minimises `Σ r²` from several starts (the scenario's own values, then
//! points drawn uniformly in the bounds from a seed), and keeps the lowest. The Jacobian of a
//! trace's residuals comes from the variational equations ([`FitProblem::sensitivity_columns`]:
//! one run of the state with `dy/dp` of every real key, without the state transition matrix,
//! sampled where the run is, interpolated as the run is, and `da1/dp = J dy/dp + df/dp`); a
//! key without one (a count, or one that moves a breakpoint of the forcing, such as the
//! frequency of a square wave) and reported points take central differences. At the optimum,
//! with `m` values, `n` parameters and `s² = Σ r² / (m − n)`:
//!
//! ```text
//! cov = s² (JᵀJ)⁻¹,   standard error_j = sqrt(cov_jj),   correlation_jk = cov_jk / (se_j se_k)
//! ```
//!
//! [`reach`] tells, of each point the fit leaves outside its tolerance, whether any value in
//! the bounds reproduces it alone.

pub mod figure;
pub mod lm;
pub mod points;

use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde_json::{json, Value as Json};
use thiserror::Error;
use vibrobot_core::spec::{self, Value};
use vibrobot_core::{Budget, Options, Trajectory};
use vibrobot_scenario::keys;
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::grid::value_for;
use crate::optimize::Bound;
use crate::sweep::{steady_point, PointError};
use crate::StudyOptions;
pub use points::{Measure, Point};

/// The columns a trace may hold besides `t`.
pub const COLUMNS: [&str; 4] = ["x1", "v1", "a1", "x2"];

/// A trace that cannot be fitted, or a fit that cannot start.
///
/// In every variant, `origin` names the trace or points file (or the data) as the messages
/// give it; `place` names a point within a points file (`[[point]] 2`, `row 3`, `top level`).
#[derive(Debug, Error, PartialEq)]
pub enum FitError {
    /// The CSV reader refused the text (a trace or a CSV points file).
    #[error("{origin}: {message}")]
    Csv {
        /// The trace or file.
        origin: String,
        /// The reader's message.
        message: String,
    },
    /// The trace has no column `t`.
    #[error("{origin}: no column `t`")]
    NoTime {
        /// The trace.
        origin: String,
    },
    /// The trace has none of the columns of [`COLUMNS`].
    #[error("{origin}: none of the fitted columns {} (columns: {found})", COLUMNS.join(", "))]
    NoColumns {
        /// The trace.
        origin: String,
        /// The header it has, comma-separated.
        found: String,
    },
    /// A cell of the trace is not a finite number.
    #[error("{origin}: row {row}, column {column}: `{value}` is not a finite number")]
    NotFinite {
        /// The trace.
        origin: String,
        /// Data row, from 1 (the header not counted).
        row: usize,
        /// Column name.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// The times of the trace do not strictly increase.
    #[error("{origin}: row {row}: t = {t} s does not increase (the row before has {previous} s)")]
    Unsorted {
        /// The trace.
        origin: String,
        /// Data row, from 1.
        row: usize,
        /// Its time, s.
        t: f64,
        /// The time of the row before, s (`>= t`).
        previous: f64,
    },
    /// No more values than fitted parameters (or a trace of fewer than two times).
    #[error(
        "{origin}: {values} values for {parameters} parameters; a fit needs more values than parameters"
    )]
    TooShort {
        /// The trace or points file.
        origin: String,
        /// Fitted values: times × columns of a trace, or points.
        values: usize,
        /// Fitted keys.
        parameters: usize,
    },
    /// A fitted column is not a state of the scenario's model (`a1` always is).
    #[error("{origin}: column {column}: the {kind} robot has no such state")]
    NotInModel {
        /// The trace or points file.
        origin: String,
        /// The column, e.g. `x2`.
        column: String,
        /// The model's kind, e.g. `centrifugal`.
        kind: &'static str,
    },
    /// A points file whose name ends in neither `.toml` nor `.csv`.
    #[error("{origin}: the format follows the extension, .toml or .csv")]
    PointsFormat {
        /// The points file.
        origin: String,
    },
    /// A TOML points file that does not parse, or a `[[point]]` that is not a table.
    #[error("{origin}: {message}")]
    Toml {
        /// The points file.
        origin: String,
        /// The parser's message, or what is wrong.
        message: String,
    },
    /// A points file without a point.
    #[error("{origin}: no points")]
    NoPoints {
        /// The points file.
        origin: String,
    },
    /// A CSV points file without one of the required columns (`quantity`, `value`,
    /// `tolerance`).
    #[error("{origin}: no column `{column}`")]
    MissingColumn {
        /// The points file.
        origin: String,
        /// The missing column.
        column: String,
    },
    /// A key a point (or the file's top level) may not have.
    #[error("{origin}: {place}: unknown key `{key}`")]
    UnknownKey {
        /// The points file.
        origin: String,
        /// The point, or `top level`.
        place: String,
        /// The key as written.
        key: String,
    },
    /// A point without `quantity`.
    #[error("{origin}: {place}: no `quantity`")]
    NoQuantity {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
    },
    /// A point without a key that its quantity needs (`t_s`, `from_s`, `to_s`, or a required
    /// one).
    #[error("{origin}: {place}: quantity `{quantity}` needs `{key}`")]
    MissingKey {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// The missing key.
        key: String,
        /// The point's quantity as written.
        quantity: String,
    },
    /// A time key (`t_s`, `from_s`, `to_s`) that the point's quantity does not use.
    #[error("{origin}: {place}: quantity `{quantity}` takes no `{key}`")]
    UnusedKey {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// The unused key.
        key: String,
        /// The point's quantity.
        quantity: String,
    },
    /// A quantity that is none of [`points::quantities`].
    #[error("{origin}: {place}: unknown quantity `{value}` (known: {known})")]
    UnknownQuantity {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// The quantity as written.
        value: String,
        /// The known quantities, comma-separated.
        known: String,
    },
    /// A numeric key of a point that is not a finite number.
    #[error("{origin}: {place}, {key}: `{value}` is not a finite number")]
    PointNotFinite {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// The key.
        key: String,
        /// Its text.
        value: String,
    },
    /// A numeric key of a point out of its range (`t_s >= 0`, `frequency_hz > 0`,
    /// `tolerance > 0`).
    #[error("{origin}: {place}, {key} = {value}: must be {expected}")]
    PointOutOfRange {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// The key.
        key: &'static str,
        /// Its value, in the key's unit.
        value: f64,
        /// The range, e.g. `> 0`.
        expected: &'static str,
    },
    /// A minimum's or maximum's window that is not `0 <= from_s < to_s`.
    #[error("{origin}: {place}: window from_s = {from} s to to_s = {to} s; needs 0 <= from_s < to_s")]
    Window {
        /// The points file.
        origin: String,
        /// The point.
        place: String,
        /// Window start, s.
        from: f64,
        /// Window end, s.
        to: f64,
    },
    /// The model failed at every start; the error is that of the first start.
    #[error("the model failed at every start: {0}")]
    Failed(PointError),
    /// The base scenario refused a fitted value, or its model cannot be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// A fitted column: its name, values and weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// One of [`COLUMNS`].
    pub name: &'static str,
    /// Measured values, one per time of the trace, SI units (m, m/s, m/s²).
    pub values: Vec<f64>,
    /// Weight of each value, `1/σ²` in the inverse square of the column's unit (the
    /// trace's `w_<name>` column; 1 without one).
    pub weights: Vec<f64>,
}

/// A measured trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Times, s, strictly increasing.
    pub t: Vec<f64>,
    /// The fitted columns, in the order of [`COLUMNS`], each as long as `t`.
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

    /// Whether the trace has no time.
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

/// What a fit is fitted to.
#[derive(Debug, Clone)]
pub enum Data {
    /// A measured trace.
    Trace(Trace),
    /// Reported points ([`points`]).
    Points(Vec<Point>),
}

/// A calibration problem: the base scenario, the fitted keys and their bounds, the data.
#[derive(Debug, Clone)]
pub struct FitProblem {
    /// The scenario the fitted keys are set in; the other keys keep its values (a trace's
    /// problem sets `simulation.t_end_s` to the trace's last time).
    pub base: Scenario,
    /// The fitted keys and their bounds, in the order of the parameter vector `x`.
    pub bounds: Vec<Bound>,
    /// The trace or the points.
    pub data: Data,
    /// Name of the data in messages.
    pub origin: String,
    /// Every run's budget (a cancel flag, a deadline; none by default, [`FitProblem::within`]):
    /// once it is spent each run fails at its next step, and so does the fit.
    pub budget: Budget,
}

impl FitProblem {
    /// Checks that the trace is long enough and that the model has its columns.
    pub fn new(
        base: Scenario,
        bounds: Vec<Bound>,
        trace: Trace,
        origin: &str,
    ) -> Result<FitProblem, FitError> {
        if trace.t.len() < 2 {
            return Err(FitError::TooShort {
                origin: origin.into(),
                values: trace.len(),
                parameters: bounds.len(),
            });
        }
        let columns: Vec<&'static str> = trace.columns.iter().map(|c| c.name).collect();
        let mut base = base;
        base.set(keys::T_END.path, Value::Real(trace.t[trace.t.len() - 1]))?;
        FitProblem::checked(base, bounds, Data::Trace(trace), origin, &columns)
    }

    /// Checks that there are more points than parameters and that the model has their columns.
    pub fn points(
        base: Scenario,
        bounds: Vec<Bound>,
        points: Vec<Point>,
        origin: &str,
    ) -> Result<FitProblem, FitError> {
        let columns: Vec<&'static str> = points.iter().filter_map(|p| p.measure.column()).collect();
        FitProblem::checked(base, bounds, Data::Points(points), origin, &columns)
    }

    fn checked(
        base: Scenario,
        bounds: Vec<Bound>,
        data: Data,
        origin: &str,
        columns: &[&'static str],
    ) -> Result<FitProblem, FitError> {
        let p = FitProblem { base, bounds, data, origin: origin.into(), budget: Budget::default() };
        let (values, parameters) = (p.len(), p.bounds.len());
        if values <= parameters {
            return Err(FitError::TooShort { origin: origin.into(), values, parameters });
        }
        let (model, _) = Model::from_scenario(&p.base)?;
        if let Some(c) = columns.iter().find(|c| **c != "a1" && !model.state_names().contains(c)) {
            return Err(FitError::NotInModel {
                origin: origin.into(),
                column: c.to_string(),
                kind: model.kind(),
            });
        }
        Ok(p)
    }

    /// The problem with every run bounded by `budget` (Ctrl-C's cancel flag, a deadline).
    pub fn within(self, budget: Budget) -> FitProblem {
        FitProblem { budget, ..self }
    }

    /// The integrator options of scenario `s` under the problem's budget.
    fn options(&self, s: &Scenario) -> Options {
        Options { budget: self.budget.clone(), ..s.options() }
    }

    /// Number of fitted values.
    pub fn len(&self) -> usize {
        match &self.data {
            Data::Trace(t) => t.len(),
            Data::Points(p) => p.len(),
        }
    }

    /// Whether there is no fitted value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scenario at the key values `x`.
    pub fn scenario(&self, x: &[f64]) -> Result<Scenario, ScenarioError> {
        let mut s = self.base.clone();
        for (b, v) in self.bounds.iter().zip(x) {
            s.set(b.key.path, value_for(b.key, *v))?;
        }
        Ok(s)
    }

    /// The model's values at the times of `trace`, column by column.
    pub fn predict_trace(&self, trace: &Trace, x: &[f64]) -> Result<Vec<Vec<f64>>, PointError> {
        let s = self.scenario(x)?;
        let (model, _) = Model::from_scenario(&s)?;
        let run = model.run(s.t_end(), &self.options(&s), &s.record_options())?;
        let tr = &run.trajectory;
        Ok(trace
            .columns
            .iter()
            .map(|c| {
                let ys = samples(tr, c.name);
                trace.t.iter().map(|t| interpolate(&tr.t, ys, *t)).collect()
            })
            .collect())
    }

    /// The model's value of each point. The points of one frequency share a run from rest
    /// to the latest of their times and one steady-state search; the frequencies run in
    /// parallel.
    pub fn predict_points(&self, points: &[Point], x: &[f64]) -> Result<Vec<f64>, PointError> {
        let s = self.scenario(x)?;
        let mut frequencies: Vec<Option<f64>> = Vec::new();
        for p in points {
            if !frequencies.contains(&p.frequency_hz) {
                frequencies.push(p.frequency_hz);
            }
        }
        let runs: Vec<(Option<Trajectory>, Option<f64>)> = frequencies
            .par_iter()
            .map(|f| -> Result<_, PointError> {
                let mut sf = s.clone();
                if let Some(f) = f {
                    sf.set(spec::FREQUENCY.path, Value::Real(*f))?;
                }
                let group = points.iter().filter(|p| p.frequency_hz == *f);
                let t_end = group
                    .clone()
                    .filter_map(|p| p.measure.t_end())
                    .fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.max(t))));
                let trajectory = match t_end {
                    Some(t) => {
                        sf.set(keys::T_END.path, Value::Real(t))?;
                        let (model, _) = Model::from_scenario(&sf)?;
                        Some(model.run(sf.t_end(), &self.options(&sf), &sf.record_options())?.trajectory)
                    }
                    None => None,
                };
                let steady = if group.clone().any(|p| p.measure == Measure::SteadyMeanSpeed) {
                    sf.set(keys::T_END.path, Value::Real(points::STEADY_T_MAX))?;
                    Some(
                        steady_point(&sf, &StudyOptions::default(), &self.budget)?
                            .steady
                            .steady_mean_speed_m_s,
                    )
                } else {
                    None
                };
                Ok((trajectory, steady))
            })
            .collect::<Result<_, _>>()?;
        Ok(points
            .iter()
            .map(|p| {
                let (tr, steady) =
                    &runs[frequencies.iter().position(|f| *f == p.frequency_hz).expect("grouped")];
                let tr = || tr.as_ref().expect("a run to the point's time");
                let window = |column: &str, from: f64, to: f64| {
                    let tr = tr();
                    tr.t.iter()
                        .zip(samples(tr, column))
                        .filter(move |(t, _)| **t >= from && **t <= to)
                        .map(|(_, y)| *y)
                };
                match p.measure {
                    Measure::At { column, t } => interpolate(&tr().t, samples(tr(), column), t),
                    Measure::Min { column, from, to } => {
                        window(column, from, to).fold(f64::INFINITY, f64::min)
                    }
                    Measure::Max { column, from, to } => {
                        window(column, from, to).fold(f64::NEG_INFINITY, f64::max)
                    }
                    Measure::SteadyMeanSpeed => steady.expect("a steady state at the point's frequency"),
                }
            })
            .collect())
    }

    /// The columns of the Jacobian of a trace's residuals at `x`, `sqrt(w) d(model)/dx_j`,
    /// that the sensitivities give, one entry per key: from one run with the sensitivities to
    /// every key that takes a real value ([`vibrobot_core::Model::parameter_sensitivity_at`]), at the model's
    /// samples that bracket the trace's times (those its values are interpolated from).
    /// `None` for a key without one (a key that takes no real value, or one that moves a
    /// breakpoint of the forcing), and for every key when the data are points or the run fails.
    pub fn sensitivity_columns(&self, x: &[f64]) -> Vec<Option<Vec<f64>>> {
        self.sampled_columns(x).unwrap_or_else(|| vec![None; self.bounds.len()])
    }

    /// [`Self::sensitivity_columns`]; `None` where every entry is.
    fn sampled_columns(&self, x: &[f64]) -> Option<Vec<Option<Vec<f64>>>> {
        let Data::Trace(trace) = &self.data else {
            return None;
        };
        let s = self.scenario(x).ok()?;
        let (model, _) = Model::from_scenario(&s).ok()?;
        let (keys, near): (Vec<usize>, Vec<Neighbours>) = self
            .bounds
            .iter()
            .zip(x)
            .enumerate()
            .filter_map(|(j, (b, v))| Some((j, Neighbours::of(&s, b.key.path, *v).ok()?)))
            .unzip();
        if near.is_empty() {
            return None;
        }
        // The samples of a run, as its recorder takes them: `k dt <= t_end`, `dt = 1 / sample_hz`.
        let dt = 1.0 / s.sample_hz();
        let grid: Vec<f64> = (0..).map(|k| k as f64 * dt).take_while(|t| *t <= s.t_end()).collect();
        let mut at: Vec<f64> = trace
            .t
            .iter()
            .flat_map(|t| {
                let k = grid.partition_point(|g| g < t).min(grid.len() - 1);
                [grid[k.saturating_sub(1)], grid[k]]
            })
            .collect();
        at.sort_by(f64::total_cmp);
        at.dedup();
        let sens =
            model.parameter_sensitivity_at(&Neighbours::parameters(&near), &at, &self.options(&s)).ok()?;
        if sens.y.len() < at.len() {
            return None;
        }
        let names = model.state_names();
        let index = |name: &str| names.iter().position(|n| *n == name).expect("a state of the model");
        let column = |k: usize| -> Vec<f64> {
            trace
                .columns
                .iter()
                .flat_map(|c| {
                    let d: Vec<f64> = match c.name {
                        "a1" => sens.drate_dp[k].iter().map(|r| r[index("v1")]).collect(),
                        name => sens.dy_dp[k].iter().map(|r| r[index(name)]).collect(),
                    };
                    let at = &at;
                    trace.t.iter().zip(&c.weights).map(move |(t, w)| w.sqrt() * interpolate(at, &d, *t))
                })
                .collect()
        };
        let mut columns = vec![None; self.bounds.len()];
        for (k, j) in keys.into_iter().enumerate() {
            columns[j] = (sens.moved_breakpoints[k] == 0).then(|| column(k));
        }
        Some(columns)
    }

    /// The weighted residuals at `x`: `sqrt(w) (model − data)` of a trace, `(model − value) /
    /// tolerance` of points.
    pub fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, PointError> {
        match &self.data {
            Data::Trace(trace) => {
                let p = self.predict_trace(trace, x)?;
                Ok(trace
                    .columns
                    .iter()
                    .zip(&p)
                    .flat_map(|(c, m)| {
                        c.values.iter().zip(&c.weights).zip(m).map(|((d, w), m)| w.sqrt() * (m - d))
                    })
                    .collect())
            }
            Data::Points(points) => {
                let m = self.predict_points(points, x)?;
                Ok(points.iter().zip(&m).map(|(p, m)| (m - p.value) / p.tolerance).collect())
            }
        }
    }
}

/// A column of a trajectory by name (`a1` included).
fn samples<'a>(tr: &'a Trajectory, column: &str) -> &'a [f64] {
    if column == "a1" {
        &tr.a1
    } else {
        tr.column(column).expect("a column of the model, checked when the problem was made")
    }
}

/// A finished fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted values, one per bound, in the keys' units.
    pub x: Vec<f64>,
    /// Standard error of each value, `sqrt(cov_jj)`, in its key's unit (NaN where `JᵀJ`
    /// is singular).
    pub standard_errors: Vec<f64>,
    /// Correlation matrix of the values, `n × n`, in `[-1, 1]` (NaN where `JᵀJ` is singular).
    pub correlation: Vec<Vec<f64>>,
    /// The residuals at `x` (of points: each point's normalised residual).
    pub residuals: Vec<f64>,
    /// `sqrt(Σ r²)`.
    pub residual_norm: f64,
    /// Degrees of freedom, `m − n`.
    pub dof: usize,
    /// Starts tried.
    pub starts: usize,
    /// Levenberg–Marquardt iterations of the best start.
    pub iterations: usize,
    /// Of each parameter, whether its Jacobian column at `x` came from the sensitivity
    /// (else central differences).
    pub sensitivity: Vec<bool>,
}

/// The starts of a fit: the scenario's own values (clamped into the bounds), then `extra`,
/// then points drawn uniformly in the bounds from `seed`, `starts` in all.
fn start_points(p: &FitProblem, extra: Option<&[f64]>, starts: usize, seed: u64) -> Vec<Vec<f64>> {
    let own: Vec<f64> = p
        .bounds
        .iter()
        .map(|b| p.base.values.given(b.key).and_then(real).unwrap_or(0.5 * (b.lo + b.hi)).clamp(b.lo, b.hi))
        .collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut points = vec![own];
    points.extend(extra.map(<[f64]>::to_vec));
    while points.len() < starts.max(1) {
        points.push(p.bounds.iter().map(|b| b.lo + rng.random::<f64>() * (b.hi - b.lo)).collect());
    }
    points
}

/// The lowest of LM runs from `points`, in parallel (`None`: the model failed at every one).
fn best_of(p: &FitProblem, points: &[Vec<f64>]) -> Option<lm::Solution> {
    let (lo, hi): (Vec<f64>, Vec<f64>) = p.bounds.iter().map(|b| (b.lo, b.hi)).unzip();
    let f = |x: &[f64]| p.residuals(x).ok();
    let columns = |x: &[f64]| p.sensitivity_columns(x);
    let runs: Vec<Option<lm::Solution>> =
        points.par_iter().map(|x0| lm::minimise(&f, Some(&columns), x0, &lo, &hi)).collect();
    runs.into_iter().flatten().min_by(|a, b| a.cost.total_cmp(&b.cost))
}

/// Fits from `starts` starts (the first the scenario's own values, clamped into the bounds),
/// in parallel; the others are drawn from `seed`.
pub fn fit(p: &FitProblem, starts: usize, seed: u64) -> Result<Fit, FitError> {
    let points = start_points(p, None, starts, seed);
    let Some(best) = best_of(p, &points) else {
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
        residuals: best.residuals,
        residual_norm: best.cost.sqrt(),
        dof,
        starts: points.len(),
        iterations: best.iterations,
        sensitivity: best.given_columns,
    })
}

fn real(v: &Value) -> Option<f64> {
    match v {
        Value::Real(x) => Some(*x),
        Value::Count(n) => Some(*n as f64),
        _ => None,
    }
}

/// Of each point of a points fit, the least `|normalised residual|` found for it alone in
/// the bounds: its residual in the fit `f` where that is within tolerance (`<= 1`), else
/// that of fits to the point by itself from up to `starts` starts (`f`'s values, the
/// scenario's, then drawn from `seed`), tried in turn until one brings it within tolerance;
/// the points run in parallel. A value above 1 means no value in the bounds that these
/// starts reach reproduces the point. A trace fit has no points: empty.
pub fn reach(p: &FitProblem, f: &Fit, starts: usize, seed: u64) -> Vec<f64> {
    let Data::Points(points) = &p.data else {
        return Vec::new();
    };
    let (lo, hi): (Vec<f64>, Vec<f64>) = p.bounds.iter().map(|b| (b.lo, b.hi)).unzip();
    points
        .par_iter()
        .zip(&f.residuals)
        .map(|(point, r)| {
            let mut best = r.abs();
            if best <= 1.0 {
                return best;
            }
            let alone = FitProblem { data: Data::Points(vec![point.clone()]), ..p.clone() };
            let residual = |x: &[f64]| alone.residuals(x).ok();
            let mut x0 = start_points(&alone, None, starts, seed);
            x0.insert(0, f.x.clone());
            x0.truncate(starts.max(1));
            for x in &x0 {
                if let Some(s) = lm::minimise(&residual, None, x, &lo, &hi) {
                    best = best.min(s.cost.sqrt());
                }
                if best <= 1.0 {
                    break;
                }
            }
            best
        })
        .collect()
}

/// `fit.json`: parameters with standard errors and bounds, the correlation matrix, the
/// residual norm, the degrees of freedom, and the fitted columns (a trace) or each point
/// with its model value and normalised residual (points).
pub fn fit_json(p: &FitProblem, f: &Fit) -> Json {
    let params: Vec<Json> = p
        .bounds
        .iter()
        .zip(&f.x)
        .zip(&f.standard_errors)
        .zip(&f.sensitivity)
        .map(|(((b, x), se), sens)| {
            let jacobian = if *sens { "sensitivity" } else { "finite differences" };
            json!({"key": b.key.path, "value": x, "standard_error": se, "bounds": [b.lo, b.hi], "jacobian": jacobian})
        })
        .collect();
    let mut json = json!({
        "parameters": params,
        "correlation": f.correlation,
        "residual_norm": f.residual_norm,
        "values": p.len(),
        "dof": f.dof,
        "starts": f.starts,
        "iterations": f.iterations,
        "method": "Levenberg-Marquardt, multi-start; each parameter's Jacobian column from the sensitivity (variational equations) or central differences, as its `jacobian` says",
    });
    match &p.data {
        Data::Trace(trace) => {
            json["trace"] = json!(p.origin);
            json["columns"] = json!(trace.columns.iter().map(|c| c.name).collect::<Vec<_>>());
        }
        Data::Points(points) => {
            json["points_file"] = json!(p.origin);
            json["points"] = points
                .iter()
                .zip(&f.residuals)
                .map(|(pt, r)| {
                    json!({
                        "quantity": pt.describe(),
                        "frequency_hz": pt.frequency_hz,
                        "value": pt.value,
                        "tolerance": pt.tolerance,
                        "model": pt.value + r * pt.tolerance,
                        "normalised_residual": r,
                        "source": pt.source,
                    })
                })
                .collect();
        }
    }
    json
}

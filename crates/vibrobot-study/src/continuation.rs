//! Pseudo-arclength continuation of a periodic orbit in one scenario parameter.
//!
//! Unknowns `u = (r, q)`: the relative state `r` at the section and the scaled parameter
//! `q = (p - p_start) / |p_stop - p_start|`. A branch point solves `F(r, q) = P(r; p) - r = 0`
//! (the period-`n` stroboscopic map). From a point `u` with unit tangent `t` (the null vector
//! of `[F_r F_q]`, oriented as the previous one), the predictor `u + ds t` is corrected by
//! Newton on
//!
//! ```text
//! [ F_r  F_q ] du = -[ F(u)              ]     F_r = DP - I  (exact: sensitivities through events)
//! [    t^T   ]       [ t . (u - u_pred)  ]     F_q = dP/dq   (parameter sensitivity)
//! ```
//!
//! (Keller's pseudo-arclength method; Doedel, Keller & Kernevez 1991). `F_q` comes from the
//! parameter sensitivity integrated with the state's ([`vibrobot_core::sensitivity`]), so one
//! corrector iteration is one run of `n` periods. The predictor is bent by the branch's
//! curvature (the tangent's change per unit length over the last step). Newton stops when the
//! residual is below `tol` or its step below `step_tol`: after such a step the point is within
//! `C step^2` of the branch, and its speed is the last evaluation's corrected to first order
//! along the step (the multipliers and the event sequence are the last evaluation's, one step
//! away). Step control: the step grows by 1.3 after a corrector that took at most 3 iterations,
//! halves after one that failed.
//! Between consecutive points the labels are:
//! - `fold`: `dp/ds` changes sign (a multiplier through +1);
//! - `period_doubling`: `det(DP + I)` changes sign (a real multiplier through -1);
//! - `torus`: the number of complex multipliers outside the unit circle changes;
//! - `event_sequence`: the sequence of events on the orbit changes (a grazing, a stick phase
//!   appearing or vanishing: the discontinuity-induced bifurcations).

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use thiserror::Error;
use vibrobot_core::events::EventKind;
use vibrobot_core::orbit::{MapEval, OrbitError, OrbitOptions, Stability};
use vibrobot_core::spec::Value;
use vibrobot_core::steady::Periodicity;
use vibrobot_core::SimError;
use vibrobot_plot::{xy, Curve, PlotError, Scale, Style};
use vibrobot_scenario::output::Num;
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::sweep::StudyOptions;

/// Settings of a continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationOptions {
    /// The scenario key continued in.
    pub key: String,
    pub start: f64,
    pub stop: f64,
    /// Period multiple of the orbit (default: the period a simulation from rest finds at
    /// `start`).
    pub multiple: Option<usize>,
    /// Largest step, as a fraction of the parameter range (an arclength step near folds).
    pub max_step: f64,
    /// Most branch points computed.
    pub max_points: usize,
    /// Newton tolerance on `|F| / (1 + |r|)`.
    pub tol: f64,
    /// Newton also stops once its step is below `step_tol (1 + |r|)`: the point after that
    /// step is within `C step^2` of the branch (quadratic convergence; `1e-6` leaves that far
    /// below `tol` for any `C` under 100), and its speed is the last evaluation's, corrected
    /// to first order along the step.
    pub step_tol: f64,
}

impl ContinuationOptions {
    pub fn new(key: &str, start: f64, stop: f64) -> Self {
        ContinuationOptions {
            key: key.to_string(),
            start,
            stop,
            multiple: None,
            max_step: 0.005,
            max_points: 5000,
            tol: 1e-10,
            step_tol: 1e-6,
        }
    }
}

/// A special point between the previous branch point and this one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    Fold,
    PeriodDoubling,
    Torus,
    EventSequence,
}

impl Label {
    pub fn name(&self) -> &'static str {
        match self {
            Label::Fold => "fold",
            Label::PeriodDoubling => "period_doubling",
            Label::Torus => "torus",
            Label::EventSequence => "event_sequence",
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    pub parameter: f64,
    pub mean_speed_m_s: f64,
    /// Relative state at the section.
    pub relative: Vec<f64>,
    /// Floquet multipliers `(re, im)`, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    pub stability: Stability,
    /// The kinds of the events of one orbit, in order.
    pub events: Vec<EventKind>,
    /// What happened between the previous point and this one.
    pub labels: Vec<Label>,
}

/// A branch and why it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    pub multiple: usize,
    pub points: Vec<BranchPoint>,
    /// `None`: the branch reached the end of the range.
    pub stopped: Option<String>,
    /// Simulated time spent on the branch (every run, in excitation periods).
    pub periods_simulated: f64,
}

/// Why no branch could start.
#[derive(Debug, Error)]
pub enum ContinuationError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Simulation(#[from] SimError),
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    #[error("--vary {key}: this key does not take a number")]
    NotNumeric { key: String },
    #[error("the motion from rest at {key} = {value} is {what}: give --multiple n")]
    NoPeriod { key: String, value: f64, what: String },
    #[error("the range {start}..{stop} is empty")]
    EmptyRange { start: f64, stop: f64 },
}

/// The model at parameter value `p`.
struct Family<'a> {
    base: &'a Scenario,
    key: &'a str,
}

impl Family<'_> {
    fn at(&self, p: f64) -> Result<(Scenario, Model), ContinuationError> {
        let mut s = self.base.clone();
        s.set(self.key, Value::Real(p))?;
        let (model, _) = Model::from_scenario(&s)?;
        Ok((s, model))
    }
}

/// What one corrector evaluation gives: the residual, `[F_r F_q]`, the map's evaluation and
/// the orbit's period.
struct Eval {
    f: DVector<f64>,
    jac: DMatrix<f64>,
    map: MapEval,
    /// Mean speed of the orbit, m/s, and its gradient with respect to `u = (r, q)`.
    speed: f64,
    speed_gradient: DVector<f64>,
}

impl Eval {
    fn events(&self) -> Vec<EventKind> {
        self.map.events.iter().map(|e| e.1).collect()
    }
}

/// Continues the orbit from `opts.start` to `opts.stop`.
pub fn continue_orbit(base: &Scenario, opts: &ContinuationOptions) -> Result<Branch, ContinuationError> {
    let range = opts.stop - opts.start;
    if range == 0.0 || !range.is_finite() {
        return Err(ContinuationError::EmptyRange { start: opts.start, stop: opts.stop });
    }
    let family = Family { base, key: &opts.key };
    let param = |q: f64| opts.start + q * range;
    let mut periods = 0.0;

    // The start: the attractor from rest, then Newton.
    let (s0, model0) = family.at(opts.start)?;
    let st = model0.steady(&s0, &StudyOptions::default().steady(&s0), None, false)?;
    periods += st.t_end_s / model0.period();
    let multiple = match (opts.multiple, st.periodicity) {
        (Some(n), _) => n,
        (None, Periodicity::Periodic(n)) => n,
        (None, other) => {
            return Err(ContinuationError::NoPeriod {
                key: opts.key.clone(),
                value: opts.start,
                what: other.label(),
            })
        }
    };
    let oopts = OrbitOptions { multiple, tol: opts.tol, ..OrbitOptions::default() };
    let first = model0.orbit(&s0, &st.strobe_state, &oopts)?;
    periods += (first.iterations + 1) as f64 * multiple as f64;
    let m = first.relative.len();

    let eval = |u: &DVector<f64>, periods: &mut f64| -> Result<Eval, ContinuationError> {
        let p = param(u[m]);
        let r: Vec<f64> = u.rows(0, m).iter().copied().collect();
        let (s, model) = family.at(p)?;
        let near = Neighbours::of(&s, family.key, p)?;
        let ev = model.map_eval_with_parameter(&s, &near, &r, multiple)?;
        *periods += multiple as f64;
        let f = DVector::from_iterator(m, ev.image.iter().zip(&r).map(|(a, b)| a - b));
        let mut jac = DMatrix::zeros(m, m + 1);
        jac.view_mut((0, 0), (m, m)).copy_from(&(&ev.jacobian - DMatrix::identity(m, m)));
        let dp = ev.parameter.as_ref().expect("map_eval_with_parameter gives dP/dp");
        for i in 0..m {
            jac[(i, m)] = dp[i] * range;
        }
        // speed = advance / (n T(p)).
        let period = multiple as f64 * model.period();
        let dperiod = multiple as f64 * (near.plus.period() - near.minus.period()) / (2.0 * near.h);
        let speed = ev.advance / period;
        let dadvance = ev.advance_parameter.expect("map_eval_with_parameter gives it");
        let speed_gradient = DVector::from_iterator(
            m + 1,
            ev.advance_gradient
                .iter()
                .map(|g| g / period)
                .chain([(dadvance / period - speed * dperiod / period) * range]),
        );
        Ok(Eval { f, jac, map: ev, speed, speed_gradient })
    };
    let tangent = |jac: &DMatrix<f64>, prev: &DVector<f64>| -> Option<DVector<f64>> {
        let mut a = DMatrix::zeros(m + 1, m + 1);
        a.view_mut((0, 0), (m, m + 1)).copy_from(jac);
        a.row_mut(m).copy_from(&prev.transpose());
        let mut b = DVector::zeros(m + 1);
        b[m] = 1.0;
        let t = a.lu().solve(&b)?;
        Some(&t / t.norm())
    };
    let point = |u: &DVector<f64>, e: &Eval, speed: f64, labels: Vec<Label>| {
        let (multipliers, stability) = e.map.multipliers();
        BranchPoint {
            parameter: param(u[m]),
            mean_speed_m_s: speed,
            relative: u.rows(0, m).iter().copied().collect(),
            multipliers,
            stability,
            events: e.events(),
            labels,
        }
    };

    let mut u = DVector::from_iterator(m + 1, first.relative.iter().copied().chain([0.0]));
    let mut e = eval(&u, &mut periods)?;
    let mut t = {
        let mut dir = DVector::zeros(m + 1);
        dir[m] = 1.0;
        tangent(&e.jac, &dir).ok_or(OrbitError::Singular)?
    };
    if t[m] < 0.0 {
        t = -t;
    }
    let mut points = vec![point(&u, &e, e.speed, Vec::new())];
    let mut ds = opts.max_step;
    let mut curvature: Option<DVector<f64>> = None;
    let min_step = opts.max_step * 1e-4;
    let mut stopped = None;
    while points.len() < opts.max_points {
        if u[m] >= 1.0 {
            break;
        }
        // The step is measured along the parameter (`ds` in `q`), so the relative state's
        // fast changes do not shrink it; near a fold (`t_q -> 0`) it becomes an arclength.
        // A second-order predictor: the tangent's change per unit length over the last step
        // (the branch's curvature) bends the Euler predictor, so one Newton step usually
        // suffices (the residual at the predictor falls from order ds^2 to ds^3).
        let sigma = ds / t[m].abs().max(0.1);
        let mut pred = &u + &t * sigma;
        if let Some(k) = &curvature {
            pred += k * (0.5 * sigma * sigma);
        }
        let mut v = pred.clone();
        let mut converged = None;
        for iteration in 0..8 {
            let ev = match eval(&v, &mut periods) {
                Ok(ev) => ev,
                Err(_) => break,
            };
            let resid = ev.f.amax();
            if resid <= opts.tol * (1.0 + v.rows(0, m).amax()) {
                converged = Some((ev.speed, ev, iteration));
                break;
            }
            let mut a = DMatrix::zeros(m + 1, m + 1);
            a.view_mut((0, 0), (m, m + 1)).copy_from(&ev.jac);
            a.row_mut(m).copy_from(&t.transpose());
            let mut rhs = DVector::zeros(m + 1);
            rhs.rows_mut(0, m).copy_from(&(-&ev.f));
            rhs[m] = -t.dot(&(&v - &pred));
            let Some(dv) = a.lu().solve(&rhs) else { break };
            let small = dv.amax() <= opts.step_tol * (1.0 + v.rows(0, m).amax());
            v += &dv;
            if small {
                converged = Some((ev.speed + ev.speed_gradient.dot(&dv), ev, iteration + 1));
                break;
            }
        }
        let Some((speed, ev, iterations)) = converged else {
            ds *= 0.5;
            if ds < min_step {
                stopped = Some(format!("the corrector failed at {} = {}", opts.key, param(u[m])));
                break;
            }
            continue;
        };
        let Some(mut t_new) = tangent(&ev.jac, &t) else {
            stopped = Some(format!("singular tangent at {} = {}", opts.key, param(v[m])));
            break;
        };
        if t_new.dot(&t) < 0.0 {
            t_new = -t_new;
        }
        let mut labels = Vec::new();
        if t_new[m].signum() != t[m].signum() {
            labels.push(Label::Fold);
        }
        let pd = |e: &Eval| (&e.map.jacobian + DMatrix::identity(m, m)).determinant();
        if pd(&e).signum() != pd(&ev).signum() {
            labels.push(Label::PeriodDoubling);
        }
        let complex_out =
            |e: &Eval| e.map.multipliers().0.iter().filter(|z| z.1 != 0.0 && z.0.hypot(z.1) > 1.0).count();
        if complex_out(&e) != complex_out(&ev) {
            labels.push(Label::Torus);
        }
        if ev.events() != e.events() {
            labels.push(Label::EventSequence);
        }
        points.push(point(&v, &ev, speed, labels));
        let moved = (&v - &u).norm();
        curvature = (moved > 0.0).then(|| (&t_new - &t) / moved);
        u = v;
        e = ev;
        t = t_new;
        if iterations <= 3 {
            ds = (ds * 1.3).min(opts.max_step);
        }
    }
    Ok(Branch { multiple, points, stopped, periods_simulated: periods })
}

/// `branch.csv`: a row per branch point: the parameter, the mean speed, the section's relative
/// state, the multipliers' moduli (and the largest's real and imaginary parts), the stability,
/// the event sequence of one orbit (kinds joined by `;`) and the labels.
pub fn branch_csv(branch: &Branch, key: &str, relative_names: &[&str]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let m = relative_names.len();
    let mut header = vec![key.to_string(), "mean_speed_m_s".into()];
    header.extend(relative_names.iter().map(|n| format!("section_{n}")));
    header.extend((1..=m).map(|i| format!("multiplier_{i}_modulus")));
    header.extend([
        "multiplier_1_re".into(),
        "multiplier_1_im".into(),
        "stability".into(),
        "events".into(),
        "label".into(),
    ]);
    w.write_record(&header).expect("writing to memory");
    for p in &branch.points {
        let num = |v: f64| Num(v).to_string();
        let mut row = vec![num(p.parameter), num(p.mean_speed_m_s)];
        row.extend(p.relative.iter().map(|v| num(*v)));
        row.extend(p.multipliers.iter().map(|z| num(z.0.hypot(z.1))));
        let first = p.multipliers.first().copied().unwrap_or((f64::NAN, f64::NAN));
        row.extend([num(first.0), num(first.1), stability_name(p.stability).into()]);
        row.push(p.events.iter().map(|e| e.name()).collect::<Vec<_>>().join(";"));
        row.push(p.labels.iter().map(|l| l.name()).collect::<Vec<_>>().join(";"));
        w.write_record(&row).expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("flushing to memory")).expect("CSV of UTF-8 fields")
}

pub fn stability_name(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Neutral => "neutral",
        Stability::Unstable => "unstable",
    }
}

/// `STEM.png/.svg`: mean speed against the parameter, stable parts solid, unstable ones
/// dashed, the labelled points marked.
pub fn branch_figure(
    stem: &Path,
    title: &str,
    key: &str,
    branch: &Branch,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut runs: Vec<(Stability, Vec<f64>, Vec<f64>)> = Vec::new();
    for (i, p) in branch.points.iter().enumerate() {
        let new_run = runs.last().is_none_or(|r| r.0 != p.stability);
        if new_run {
            let mut run = (p.stability, Vec::new(), Vec::new());
            // Start where the previous run ended, so the curve has no gap.
            if let Some(prev) = i.checked_sub(1).map(|j| &branch.points[j]) {
                run.1.push(prev.parameter);
                run.2.push(prev.mean_speed_m_s);
            }
            runs.push(run);
        }
        let run = runs.last_mut().expect("a run exists");
        run.1.push(p.parameter);
        run.2.push(p.mean_speed_m_s);
    }
    let mut curves: Vec<Curve> = runs
        .iter()
        .map(|(stab, x, y)| Curve {
            label: stability_name(*stab).into(),
            x,
            y,
            style: if *stab == Stability::Stable { Style::Line } else { Style::Reference },
        })
        .collect();
    let marked: Vec<&BranchPoint> =
        branch.points.iter().filter(|p| p.labels.iter().any(|l| *l != Label::EventSequence)).collect();
    let (mx, my): (Vec<f64>, Vec<f64>) = marked.iter().map(|p| (p.parameter, p.mean_speed_m_s)).unzip();
    if !mx.is_empty() {
        curves.push(Curve {
            label: "fold / period doubling / torus".into(),
            x: &mx,
            y: &my,
            style: Style::Markers,
        });
    }
    xy(stem, title, key, "mean speed, m/s", &curves, Scale::default())
}

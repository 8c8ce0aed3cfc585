//! The gradient polish of the search's best point, where the objective has a derivative: the
//! steady mean speed of a periodic motion (`max:` or `min:steady_mean_speed_m_s` over real
//! keys).
//!
//! At a period-`n` orbit the relative state `r*` at the section is a fixed point of the
//! stroboscopic map, `P(r*, p) = r*`, so by the implicit function theorem
//!
//! ```text
//! dr*/dp = (I - DP)^-1 dP/dp
//! v      = a(r*, p) / (n T(p))
//! dv/dp  = (da/dr . dr*/dp + da/dp) / (n T) - v n T'(p) / (n T)
//! ```
//!
//! with `a` the body's advance over the orbit; `DP`, `dP/dp`, `da/dr` and `da/dp` come from the
//! variational equations through every event ([`vibrobot_core::orbit::map_eval_with_parameters`]),
//! `T'` from the neighbouring members. The orbit is found by Newton's method from the steady
//! run's last stroboscopic state, so it is the attractor the evaluation reached.
//!
//! The polish minimises the search's score (`-v` for `max:`) in the unit box by projected BFGS
//! (Nocedal & Wright, *Numerical Optimization*, 2006, secs. 3.5, 6.1, 16.7): a coordinate at a
//! bound whose gradient points out of the box is held there, the free ones take the
//! quasi-Newton step `d_F = -(B_FF)^-1 g_F` of the Hessian model `B = H^-1` restricted to them;
//! the step is cut back by safeguarded quadratic interpolation until the Armijo condition
//! `f(x + s) <= f(x) + 1e-4 g.s` holds. The first step has length [`FIRST_STEP`] along `-g` (no
//! curvature is known yet); `H` starts as `(s.y / y.y) I` after it.
//!
//! The search's best point is run once more for its steady state (not counted: it repeats an
//! evaluation). Every trial point is a full evaluation (the steady search from rest, like the
//! search's), so a polished value means what the search's values mean; a trial that breaks a
//! constraint is cut back like one that does not descend, and the polish stops after that line
//! search: it moves inside the feasible set but not along a constraint (the constraints have
//! no gradient here). It stops when the predicted gain `|g.d|` is below [`GAIN_TOL`] of the
//! objective, when no step descends (a kink: an event appearing, a change of attractor; or the
//! objective's own round-off), or after its iteration limit.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{DMatrix, DVector};
use vibrobot_core::orbit::OrbitOptions;
use vibrobot_core::spec::Domain;
use vibrobot_core::steady::{Periodicity, SteadyState};
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::Model;

use super::{Evaluation, Outcome, Problem, Record, Sense, Stage};

/// The field that has a gradient.
pub const SPEED: &str = "steady_mean_speed_m_s";
/// Length (largest unit-box coordinate) of the first step.
pub const FIRST_STEP: f64 = 1e-3;
/// Converged once the predicted gain `|g.d|` is below this fraction of `1 + |objective|`.
pub const GAIN_TOL: f64 = 1e-12;
/// Armijo's sufficient-decrease constant.
const ARMIJO: f64 = 1e-4;
/// Trials of one line search.
const TRIALS: usize = 30;

/// How the polish ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// The predicted gain of the next step is below [`GAIN_TOL`].
    Converged,
    /// No step along the quasi-Newton direction improved the point (or met the constraints).
    NoDescent,
    /// A trial point broke a constraint: the polish stops at the best feasible point of that
    /// line search (the constraints have no gradient to follow).
    AtConstraint,
    /// The iteration limit was reached.
    Iterations,
    /// Ctrl-C.
    Interrupted,
    /// The gradient was not available at a point it reached: why.
    NoGradient(String),
    /// Not polished: why.
    Skipped(String),
}

impl Status {
    /// `converged`, `no descent`, ... as `optimum.json` names it.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Converged => "converged",
            Status::NoDescent => "no descent",
            Status::AtConstraint => "at a constraint",
            Status::Iterations => "iteration limit",
            Status::Interrupted => "interrupted",
            Status::NoGradient(_) => "no gradient",
            Status::Skipped(_) => "skipped",
        }
    }

    /// Why, for the two statuses that carry a reason.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Status::NoGradient(r) | Status::Skipped(r) => Some(r),
            _ => None,
        }
    }
}

/// What the polish did.
#[derive(Debug, Clone, PartialEq)]
pub struct Polish {
    /// How it ended.
    pub status: Status,
    /// Accepted steps.
    pub iterations: usize,
    /// Trial points it evaluated (added to the history).
    pub evaluations: usize,
    /// The objective at its start (the search's best), in the field's unit.
    pub before: Option<f64>,
    /// The objective at its end, in the field's unit.
    pub after: Option<f64>,
    /// `d objective / d key` at its end point, in key units.
    pub gradient: Option<Vec<f64>>,
    /// Of each key, whether it is held at a bound at the end.
    pub at_bound: Vec<bool>,
}

impl Polish {
    pub(super) fn skipped(p: &Problem, reason: String) -> Polish {
        Polish {
            status: Status::Skipped(reason),
            iterations: 0,
            evaluations: 0,
            before: None,
            after: None,
            gradient: None,
            at_bound: vec![false; p.bounds.len()],
        }
    }
}

/// Why the problem's objective has no gradient, if it has none.
fn unsupported(p: &Problem) -> Option<String> {
    if p.objective.field.name != SPEED {
        return Some(format!("{} has no sensitivity (only {SPEED} has)", p.objective.field.name));
    }
    p.bounds
        .iter()
        .find(|b| matches!(b.key.domain, Domain::Count { .. }))
        .map(|b| format!("{} takes a count, which has no derivative", b.key.path))
}

/// `d(steady mean speed)/d(key)` of each varied key, in key units, at `values` whose steady
/// motion is `steady`, through its periodic orbit (see the module doc); `Err`: why there is none.
pub fn speed_gradient(p: &Problem, values: &[f64], steady: &SteadyState) -> Result<Vec<f64>, String> {
    let Periodicity::Periodic(n) = steady.periodicity else {
        return Err(format!("the steady motion is {}, not periodic", steady.periodicity.label()));
    };
    let s = p.scenario(values).map_err(|e| e.to_string())?;
    let (model, _) = Model::from_scenario(&s).map_err(|e| e.to_string())?;
    let oopts = OrbitOptions { multiple: n, ..OrbitOptions::default() };
    let orbit = model
        .orbit(&steady.strobe_state, &s.options(), &oopts)
        .map_err(|e| format!("no periodic orbit: {e}"))?;
    let m = orbit.relative.len();
    let period = n as f64 * model.period();
    let near: Vec<Neighbours> = p
        .bounds
        .iter()
        .zip(values)
        .map(|(b, v)| Neighbours::of(&s, b.key.path, *v))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    // One run for every key: DP and each dP/dp.
    let ev = model
        .map_eval_with_parameters(&Neighbours::parameters(&near), &orbit.relative, n, &s.options())
        .map_err(|e| e.to_string())?;
    if let Some(b) = p.bounds.iter().zip(&ev.moved_breakpoints).find(|(_, moved)| **moved > 0).map(|(b, _)| b)
    {
        return Err(format!("{} moves a breakpoint of the forcing", b.key.path));
    }
    let lu = (DMatrix::identity(m, m) - &ev.jacobian).lu();
    near.iter()
        .zip(&ev.parameters)
        .zip(&ev.advance_parameters)
        .map(|((near, dp), dadvance_dp)| {
            let dr = lu
                .solve(&DVector::from_column_slice(dp))
                .ok_or_else(|| "I - DP is singular (a multiplier at 1)".to_string())?;
            let dperiod = n as f64 * (near.plus.period() - near.minus.period()) / (2.0 * near.h);
            let dadvance: f64 =
                ev.advance_gradient.iter().zip(dr.iter()).map(|(a, b)| a * b).sum::<f64>() + dadvance_dp;
            Ok(dadvance / period - orbit.mean_speed_m_s * dperiod / period)
        })
        .collect()
}

/// A point of the polish: where, its evaluation, and the score's gradient in the unit box.
struct Point {
    u: DVector<f64>,
    score: f64,
    /// `d objective / d key` (key units).
    gradient: Vec<f64>,
    /// `d score / d u`.
    g: DVector<f64>,
}

impl Problem {
    fn polish_point(&self, e: &Evaluation, steady: &SteadyState) -> Result<Point, String> {
        let gradient = speed_gradient(self, &e.values, steady)?;
        let sign = if self.objective.sense == Sense::Max { -1.0 } else { 1.0 };
        let g = DVector::from_iterator(
            gradient.len(),
            gradient.iter().zip(&self.bounds).map(|(d, b)| sign * d * (b.hi - b.lo)),
        );
        let score = self.objective.score(e.objective.expect("a feasible point"));
        Ok(Point { u: DVector::from_column_slice(&e.u), score, gradient, g })
    }
}

/// Whether coordinate `j` of `x` is held at its bound by a gradient `g` pointing out of the box.
fn held(x: &DVector<f64>, g: &DVector<f64>, j: usize) -> bool {
    (x[j] <= 0.0 && g[j] > 0.0) || (x[j] >= 1.0 && g[j] < 0.0)
}

/// The quasi-Newton step in the free coordinates, `d_F = -(B_FF)^-1 g_F` with `B = H^-1` the
/// Hessian model (its free block, not `H`'s, which would overshoot along a coupled held
/// coordinate), `d = 0` in the held ones; `None` if `H` cannot be inverted.
fn reduced_step(h: &DMatrix<f64>, g: &DVector<f64>, free: &[bool]) -> Option<DVector<f64>> {
    let b = h.clone().try_inverse()?;
    let idx: Vec<usize> = (0..free.len()).filter(|j| free[*j]).collect();
    let bff = DMatrix::from_fn(idx.len(), idx.len(), |i, j| b[(idx[i], idx[j])]);
    let gf = DVector::from_iterator(idx.len(), idx.iter().map(|j| g[*j]));
    let df = bff.lu().solve(&gf)?;
    let mut d = DVector::zeros(free.len());
    idx.iter().zip(df.iter()).for_each(|(j, v)| d[*j] = -v);
    Some(d)
}

/// Polishes the best point of `o` (see the module doc) for at most `iterations` steps; its
/// trial points are appended to the history (stage [`Stage::Polish`]) and the best is moved
/// to the polished point when it improves. `done` is called after each evaluation.
pub fn polish(
    p: &Problem,
    o: &mut Outcome,
    iterations: usize,
    cancel: &AtomicBool,
    done: &(dyn Fn() + Sync),
) {
    let Some(best) = o.best().cloned() else {
        o.polish = Polish::skipped(p, "no feasible point to start from".into());
        return;
    };
    if let Some(reason) = unsupported(p) {
        o.polish = Polish::skipped(p, reason);
        return;
    }
    if iterations == 0 {
        o.polish = Polish::skipped(p, "--polish 0".into());
        return;
    }
    let (restart, k) = (o.history.last().map_or(0, |r| r.restart), best.u.len());
    let steady = match p.evaluate_point(&best.u).1 {
        Ok(steady) => steady,
        Err(e) => {
            o.polish = Polish::skipped(p, format!("the best point's run failed on a re-run: {e}"));
            return;
        }
    };
    let mut out =
        Polish { before: best.objective, after: best.objective, ..Polish::skipped(p, String::new()) };
    let mut x = match p.polish_point(&best, &steady) {
        Ok(x) => x,
        Err(reason) => {
            o.polish = Polish::skipped(p, reason);
            return;
        }
    };
    let mut h: Option<DMatrix<f64>> = None;
    out.status = Status::Iterations;
    for iteration in 0..iterations {
        if cancel.load(Ordering::Relaxed) {
            out.status = Status::Interrupted;
            break;
        }
        let free: Vec<bool> = (0..k).map(|j| !held(&x.u, &x.g, j)).collect();
        let gf = DVector::from_iterator(k, (0..k).map(|j| if free[j] { x.g[j] } else { 0.0 }));
        let mut d = match h.as_ref().and_then(|h| reduced_step(h, &x.g, &free)) {
            Some(d) => d,
            None => -&gf * (FIRST_STEP / gf.amax().max(f64::MIN_POSITIVE)),
        };
        if d.dot(&x.g) >= 0.0 {
            d = -&gf;
        }
        let slope = d.dot(&x.g);
        if -slope <= GAIN_TOL * (1.0 + x.score.abs()) {
            out.status = Status::Converged;
            break;
        }
        let mut alpha = 1.0;
        let mut accepted = None;
        let mut blocked = false;
        for _ in 0..TRIALS {
            let u = (&x.u + &d * alpha).map(|v| v.clamp(0.0, 1.0));
            let step = &u - &x.u;
            if step.amax() <= 1e-15 {
                break;
            }
            let (e, steady) = p.evaluate_point(u.as_slice());
            done();
            out.evaluations += 1;
            let score = e.objective.filter(|_| e.feasible()).map(|v| p.objective.score(v));
            blocked |= e.objective.is_some() && !e.feasible();
            o.history.push(Record {
                stage: Stage::Polish,
                restart,
                generation: iteration,
                evaluation: e.clone(),
            });
            match (score, steady) {
                (Some(f), Ok(steady)) if f < x.score && f <= x.score + ARMIJO * x.g.dot(&step) => {
                    accepted = Some((o.history.len() - 1, e, steady));
                    break;
                }
                // The minimiser of the quadratic through f(0), f'(0) and f(alpha), kept in
                // [alpha / 10, alpha / 2].
                (Some(f), _) => {
                    let q = -slope * alpha * alpha / (2.0 * (f - x.score - slope * alpha));
                    alpha = q.clamp(0.1 * alpha, 0.5 * alpha);
                }
                (None, _) => alpha *= 0.5,
            }
        }
        let Some((index, e, steady)) = accepted else {
            out.status = if blocked { Status::AtConstraint } else { Status::NoDescent };
            break;
        };
        o.best = Some(index);
        out.after = e.objective;
        out.iterations += 1;
        let next = match p.polish_point(&e, &steady) {
            Ok(next) => next,
            Err(reason) => {
                out.status = Status::NoGradient(reason);
                break;
            }
        };
        if blocked {
            out.status = Status::AtConstraint;
            x = next;
            break;
        }
        let (s, y) = (&next.u - &x.u, &next.g - &x.g);
        let sy = s.dot(&y);
        if sy > 1e-12 * s.norm() * y.norm() {
            let hk = h.take().unwrap_or_else(|| DMatrix::identity(k, k) * (sy / y.dot(&y)));
            let rho = 1.0 / sy;
            let left = DMatrix::identity(k, k) - &s * y.transpose() * rho;
            h = Some(&left * hk * left.transpose() + &s * s.transpose() * rho);
        }
        x = next;
    }
    out.at_bound = (0..k).map(|j| held(&x.u, &x.g, j)).collect();
    if !matches!(out.status, Status::NoGradient(_)) {
        out.gradient = Some(x.gradient);
    }
    o.polish = out;
}

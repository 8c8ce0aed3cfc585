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
use vibrobot_core::{Budget, Options, SimError};
use vibrobot_plot::{xy, Curve, Marker, PlotError, Scale, Style};
use vibrobot_scenario::output::Num;
use vibrobot_scenario::registry::Neighbours;
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::sweep::{OptionError, StudyOptions};

pub mod two_parameter;

/// Settings of a continuation.
#[derive(Debug, Clone)]
pub struct ContinuationOptions {
    /// The scenario key continued in.
    pub key: String,
    /// The key's value where the branch starts (at the attractor from rest there), in the
    /// key's unit.
    pub start: f64,
    /// The key's value where the branch ends, in its unit; may be below `start`.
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
    /// Switch onto the period-`2n` branch at each period doubling of a branch.
    pub switch: bool,
    /// How many doublings deep the switching goes: 1 switches at the primary branch's
    /// doublings only, 2 at those of the doubled branches too (period `n -> 2n -> 4n`), and so
    /// on (a cascade).
    pub depth: usize,
    /// Every run's budget (a cancel flag, a deadline; none by default): once it is spent the
    /// runs fail at their next step, the branches end there, and the continuation returns.
    pub budget: Budget,
}

impl ContinuationOptions {
    /// The defaults for continuing in `key` from `start` to `stop`: the period found at
    /// `start`, `max_step` 0.005, `max_points` 5000, `tol` 1e-10, `step_tol` 1e-6, switching
    /// at period doublings 3 deep.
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
            switch: true,
            depth: 3,
            budget: Budget::default(),
        }
    }

    /// The integrator options of scenario `s` under the continuation's budget.
    pub(crate) fn run_options(&self, s: &Scenario) -> Options {
        Options { budget: self.budget.clone(), ..s.options() }
    }

    /// These settings, checked (the front ends name the options their own way, from the
    /// error's `name`): the range's ends finite, `max_step` in `(0, 1]`, `multiple` at least 1,
    /// `depth` at most [`MAX_DEPTH`].
    pub fn checked(self) -> Result<Self, OptionError> {
        let bad =
            |name, value: String, expected: &str| Err(OptionError { name, value, expected: expected.into() });
        for (name, v) in [("start", self.start), ("stop", self.stop)] {
            if !v.is_finite() {
                return bad(name, v.to_string(), "a finite number");
            }
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0 && self.max_step <= 1.0) {
            return bad(
                "max_step",
                self.max_step.to_string(),
                "in (0, 1] (a fraction of the parameter range)",
            );
        }
        if self.multiple == Some(0) {
            return bad("multiple", "0".into(), "at least 1 (or none: the period found)");
        }
        if self.depth > MAX_DEPTH {
            return bad("depth", self.depth.to_string(), "at most 10 (period 1024 n)");
        }
        Ok(self)
    }
}

/// The deepest cascade [`ContinuationOptions::checked`] accepts.
pub const MAX_DEPTH: usize = 10;

/// A special point between the previous branch point and this one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    /// `dp/ds` changed sign: a multiplier went through +1.
    Fold,
    /// `det(DP + I)` changed sign: a real multiplier went through -1.
    PeriodDoubling,
    /// The number of complex multipliers outside the unit circle changed.
    Torus,
    /// The sequence of events on the orbit changed (a grazing, a stick phase appearing or
    /// vanishing).
    EventSequence,
}

impl Label {
    /// `fold`, `period_doubling`, `torus` or `event_sequence`, as `branch.csv` writes it.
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
    /// The continued key's value, in its unit.
    pub parameter: f64,
    /// Mean speed of the body over the orbit, m/s.
    pub mean_speed_m_s: f64,
    /// Relative state at the section.
    pub relative: Vec<f64>,
    /// Floquet multipliers `(re, im)`, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    /// The orbit's stability, from the multipliers' moduli.
    pub stability: Stability,
    /// The kinds of the events of one orbit, in order.
    pub events: Vec<EventKind>,
    /// What happened between the previous point and this one.
    pub labels: Vec<Label>,
}

/// A branch and why it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Period multiple `n`: the orbit repeats after `n` excitation periods.
    pub multiple: usize,
    /// `period-n` for the primary branch, `period-2n from P` for one switched onto at
    /// the period doubling at parameter `P` (the `branch` column of `branch.csv`).
    pub name: String,
    /// Its points, in order along the branch.
    pub points: Vec<BranchPoint>,
    /// `None`: the branch reached the end of the range.
    pub stopped: Option<End>,
    /// Simulated time spent on the branch (every run, in excitation periods; for a doubled
    /// branch, locating its doubling and switching included).
    pub periods_simulated: f64,
    /// Period doublings of this branch where no doubled branch was found, and why.
    pub switch_failures: Vec<String>,
}

/// Where a branch ended before the end of the range, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct End {
    /// The parameter of the branch's last point.
    pub parameter: f64,
    /// What happened there, in words.
    pub reason: String,
    /// Whether a doubled branch ended by meeting the primary branch again.
    pub returned: bool,
}

impl End {
    fn at(parameter: f64, reason: impl Into<String>) -> End {
        End { parameter, reason: reason.into(), returned: false }
    }
}

/// Why no branch could start.
#[derive(Debug, Error)]
pub enum ContinuationError {
    /// The scenario is invalid, or refuses the key's value at `start`.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run at `start` failed (the one from rest or one of the orbit's).
    #[error(transparent)]
    Simulation(#[from] SimError),
    /// No periodic orbit at `start` (Newton's method failed), or no tangent to the branch
    /// there.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    /// A continued key that does not take a number, for a front end that checks it first;
    /// [`continue_orbit`] itself reports such a key as [`ContinuationError::Scenario`].
    #[error("{key} cannot be varied: it does not take a number")]
    NotNumeric {
        /// The key's path.
        key: String,
    },
    /// The motion from rest at the start is not periodic within the time limit: a period
    /// multiple must be given (each front end names its own argument).
    #[error("the motion from rest at {key} = {value} is {what}: give the period multiple n of the orbit to follow")]
    NoPeriod {
        /// The continued key.
        key: String,
        /// Its value at the start, in its unit.
        value: f64,
        /// What the motion is instead: `not periodic` or `undecided`.
        what: String,
    },
    /// No period-doubled orbit was found next to a period doubling.
    #[error(
        "no period-doubled orbit next to the period doubling at {value}: the corrector from both sides \
         of the critical eigenvector failed or came back to the undoubled orbit"
    )]
    NoDoubledOrbit {
        /// The key's value at the period doubling.
        value: f64,
    },
    /// `start` equals `stop` (or their difference is not finite).
    #[error("the range {start}..{stop} is empty")]
    EmptyRange {
        /// The range's start.
        start: f64,
        /// The range's end.
        stop: f64,
    },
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

/// Continues the orbit from `opts.start` to `opts.stop`: the primary branch first, then (with
/// [`ContinuationOptions::switch`]) a period-`2n` branch from each of its period doublings,
/// and from theirs in turn down to [`ContinuationOptions::depth`] doublings (a cascade); the
/// branches come in the order they were found.
pub fn continue_orbit(base: &Scenario, opts: &ContinuationOptions) -> Result<Vec<Branch>, ContinuationError> {
    let range = opts.stop - opts.start;
    if range == 0.0 || !range.is_finite() {
        return Err(ContinuationError::EmptyRange { start: opts.start, stop: opts.stop });
    }
    let family = Family { base, key: &opts.key };
    let mut periods = 0.0;

    // The start: the attractor from rest, then Newton.
    let (s0, model0) = family.at(opts.start)?;
    let st = model0.steady(None, &opts.run_options(&s0), &StudyOptions::default().steady(&s0), false)?;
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
    let first = model0.orbit(&st.strobe_state, &opts.run_options(&s0), &oopts)?;
    periods += (first.iterations + 1) as f64 * multiple as f64;
    let m = first.relative.len();
    let tracer = Tracer { family, opts, range, m };

    let u = DVector::from_iterator(m + 1, first.relative.iter().copied().chain([0.0]));
    let e = tracer.eval(&u, multiple, &mut periods)?;
    let mut dir = DVector::zeros(m + 1);
    dir[m] = 1.0;
    let t = tangent(&e.jac, &dir).ok_or(OrbitError::Singular)?;
    let t = if t[m] < 0.0 { -t } else { t };
    let start = tracer.point(&u, &e, e.speed, Vec::new());
    let primary = tracer.follow(multiple, format!("period-{multiple}"), vec![start], u, e, t, None, periods);
    let mut branches = vec![primary];
    let mut next = 0;
    while opts.switch && next < branches.len() {
        let depth = (branches[next].multiple / multiple).trailing_zeros() as usize;
        if depth < opts.depth {
            let doubled = tracer.switch_all(&mut branches[next]);
            branches.extend(doubled);
        }
        next += 1;
    }
    Ok(branches)
}

/// Why a branch ends where the corrector finds no orbit even at the smallest step, in words
/// that say where: next to a change of the event sequence (among the last few points) the map
/// is not smooth, the usual end of a branch of a hybrid system.
fn corrector_failed(points: &[BranchPoint]) -> String {
    let near = points.iter().rev().take(5).find(|p| p.labels.contains(&Label::EventSequence));
    failure_near(near.map(|p| vibrobot_scenario::number::significant(p.parameter, 6)), "branch")
}

/// [`corrector_failed`]'s words of a `what` (`branch`, `curve`), given where the nearby change
/// of the event sequence is (if there is one): `at` names the place.
fn failure_near(at: Option<String>, what: &str) -> String {
    match at {
        Some(at) => format!(
            "the corrector did not converge next to the change of the event sequence at {at}, where the \
             map is not smooth; the {what} is followed no further"
        ),
        None => format!(
            "the corrector did not converge even at the smallest step; the {what} is followed no further"
        ),
    }
}

/// The unit null vector of the `k x (k + 1)` matrix `jac` (of a curve's defining equations)
/// with a positive component along `prev`: the curve's tangent.
fn tangent(jac: &DMatrix<f64>, prev: &DVector<f64>) -> Option<DVector<f64>> {
    let k = jac.nrows();
    let mut a = DMatrix::zeros(k + 1, k + 1);
    a.view_mut((0, 0), (k, k + 1)).copy_from(jac);
    a.row_mut(k).copy_from(&prev.transpose());
    let mut b = DVector::zeros(k + 1);
    b[k] = 1.0;
    let t = a.lu().solve(&b)?;
    Some(&t / t.norm())
}

/// What the continuation of any branch shares: the family, the settings, the unknowns' size.
struct Tracer<'a> {
    family: Family<'a>,
    opts: &'a ContinuationOptions,
    range: f64,
    /// Size of the relative state.
    m: usize,
}

impl Tracer<'_> {
    fn param(&self, q: f64) -> f64 {
        self.opts.start + q * self.range
    }

    /// `F`, `[F_r F_q]` and the speed at `u` of the period-`multiple` map.
    fn eval(&self, u: &DVector<f64>, multiple: usize, periods: &mut f64) -> Result<Eval, ContinuationError> {
        let (m, range) = (self.m, self.range);
        let p = self.param(u[m]);
        let r: Vec<f64> = u.rows(0, m).iter().copied().collect();
        let (s, model) = self.family.at(p)?;
        let near = Neighbours::of(&s, self.family.key, p)?;
        let ev = model.map_eval_with_parameters(
            &Neighbours::parameters(std::slice::from_ref(&near)),
            &r,
            multiple,
            &self.opts.run_options(&s),
        )?;
        *periods += multiple as f64;
        let f = DVector::from_iterator(m, ev.image.iter().zip(&r).map(|(a, b)| a - b));
        let mut jac = DMatrix::zeros(m, m + 1);
        jac.view_mut((0, 0), (m, m)).copy_from(&(&ev.jacobian - DMatrix::identity(m, m)));
        let dp = &ev.parameters[0];
        for i in 0..m {
            jac[(i, m)] = dp[i] * range;
        }
        // speed = advance / (n T(p)).
        let period = multiple as f64 * model.period();
        let dperiod = multiple as f64 * (near.plus.period() - near.minus.period()) / (2.0 * near.h);
        let speed = ev.advance / period;
        let dadvance = ev.advance_parameters[0];
        let speed_gradient = DVector::from_iterator(
            m + 1,
            ev.advance_gradient
                .iter()
                .map(|g| g / period)
                .chain([(dadvance / period - speed * dperiod / period) * range]),
        );
        Ok(Eval { f, jac, map: ev, speed, speed_gradient })
    }

    fn point(&self, u: &DVector<f64>, e: &Eval, speed: f64, labels: Vec<Label>) -> BranchPoint {
        let (multipliers, stability) = e.map.multipliers();
        BranchPoint {
            parameter: self.param(u[self.m]),
            mean_speed_m_s: speed,
            relative: u.rows(0, self.m).iter().copied().collect(),
            multipliers,
            stability,
            events: e.events(),
            labels,
        }
    }

    /// Newton from `pred` on `F = 0` and `normal . (u - pred) = 0`: the point, its speed (see
    /// [`ContinuationOptions::step_tol`]), its last evaluation and the iterations taken.
    fn correct(
        &self,
        pred: &DVector<f64>,
        normal: &DVector<f64>,
        multiple: usize,
        periods: &mut f64,
    ) -> Option<(DVector<f64>, f64, Eval, usize)> {
        let (m, opts) = (self.m, self.opts);
        let mut v = pred.clone();
        for iteration in 0..8 {
            let ev = self.eval(&v, multiple, periods).ok()?;
            let resid = ev.f.amax();
            if resid <= opts.tol * (1.0 + v.rows(0, m).amax()) {
                return Some((v, ev.speed, ev, iteration));
            }
            let mut a = DMatrix::zeros(m + 1, m + 1);
            a.view_mut((0, 0), (m, m + 1)).copy_from(&ev.jac);
            a.row_mut(m).copy_from(&normal.transpose());
            let mut rhs = DVector::zeros(m + 1);
            rhs.rows_mut(0, m).copy_from(&(-&ev.f));
            rhs[m] = -normal.dot(&(&v - pred));
            let dv = a.lu().solve(&rhs)?;
            let small = dv.amax() <= opts.step_tol * (1.0 + v.rows(0, m).amax());
            v += &dv;
            if small {
                let speed = ev.speed + ev.speed_gradient.dot(&dv);
                return Some((v, speed, ev, iteration + 1));
            }
        }
        None
    }

    /// `r - P_n(r)`: the difference of a period-`2n` orbit's two section states `nT` apart
    /// (zero on the period-`n` branch it doubled from).
    fn half_gap(
        &self,
        u: &DVector<f64>,
        n: usize,
        periods: &mut f64,
    ) -> Result<DVector<f64>, ContinuationError> {
        let r: Vec<f64> = u.rows(0, self.m).iter().copied().collect();
        let (s, model) = self.family.at(self.param(u[self.m]))?;
        let image = model.map(&r, n, &self.opts.run_options(&s))?;
        *periods += n as f64;
        Ok(DVector::from_iterator(self.m, r.iter().zip(&image).map(|(a, b)| a - b)))
    }

    /// Pseudo-arclength continuation from the last of `points` (at `u`, evaluated `e`, unit
    /// tangent `t`) until the branch leaves the range or, with `from: Some(n)` (a branch
    /// doubled from a period-`n` one), returns to it: its two section states `nT` apart swap.
    #[allow(clippy::too_many_arguments)]
    fn follow(
        &self,
        multiple: usize,
        name: String,
        mut points: Vec<BranchPoint>,
        mut u: DVector<f64>,
        mut e: Eval,
        mut t: DVector<f64>,
        from: Option<usize>,
        mut periods: f64,
    ) -> Branch {
        let (m, opts) = (self.m, self.opts);
        let mut ds = opts.max_step;
        let mut curvature: Option<DVector<f64>> = None;
        let min_step = opts.max_step * 1e-4;
        let mut stopped = None;
        let mut gap = match from {
            Some(n) => self.half_gap(&u, n, &mut periods).ok(),
            None => None,
        };
        while points.len() < opts.max_points {
            if u[m] >= 1.0 || u[m] < 0.0 {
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
            let Some((v, speed, ev, iterations)) = self.correct(&pred, &t, multiple, &mut periods) else {
                ds *= 0.5;
                if ds < min_step {
                    stopped = Some(End::at(self.param(u[m]), corrector_failed(&points)));
                    break;
                }
                continue;
            };
            let Some(mut t_new) = tangent(&ev.jac, &t) else {
                stopped = Some(End::at(self.param(v[m]), "the tangent is singular here"));
                break;
            };
            if t_new.dot(&t) < 0.0 {
                t_new = -t_new;
            }
            if let (Some(n), Some(g)) = (from, &gap) {
                match self.half_gap(&v, n, &mut periods) {
                    Ok(g_new) if g_new.dot(g) < 0.0 => {
                        stopped = Some(End {
                            parameter: self.param(v[m]),
                            reason: format!("it meets the period-{n} branch again at a period doubling"),
                            returned: true,
                        });
                        break;
                    }
                    Ok(g_new) => gap = Some(g_new),
                    Err(err) => {
                        stopped = Some(End::at(self.param(v[m]), err.to_string()));
                        break;
                    }
                }
            }
            let mut labels = Vec::new();
            if t_new[m].signum() != t[m].signum() {
                labels.push(Label::Fold);
            }
            if pd_test(&e.map.jacobian).signum() != pd_test(&ev.map.jacobian).signum() {
                labels.push(Label::PeriodDoubling);
            }
            let complex_out = |e: &Eval| {
                e.map.multipliers().0.iter().filter(|z| z.1 != 0.0 && z.0.hypot(z.1) > 1.0).count()
            };
            if complex_out(&e) != complex_out(&ev) {
                labels.push(Label::Torus);
            }
            if ev.events() != e.events() {
                labels.push(Label::EventSequence);
            }
            points.push(self.point(&v, &ev, speed, labels));
            let moved = (&v - &u).norm();
            curvature = (moved > 0.0).then(|| (&t_new - &t) / moved);
            u = v;
            e = ev;
            t = t_new;
            if iterations <= 3 {
                ds = (ds * 1.3).min(opts.max_step);
            }
        }
        Branch { multiple, name, points, stopped, periods_simulated: periods, switch_failures: Vec::new() }
    }

    /// The period-`2n` branches born at the period doublings of `branch` (a doubling that a
    /// branch found earlier came back to needs no switch); the doublings where none was found
    /// go into its `switch_failures`, the periods spent into its `periods_simulated`.
    fn switch_all(&self, branch: &mut Branch) -> Vec<Branch> {
        let (n, reach) = (branch.multiple, 2.0 * self.opts.max_step * self.range.abs());
        let mut returned: Vec<f64> = Vec::new();
        let mut doubled = Vec::new();
        let doublings: Vec<usize> = (1..branch.points.len())
            .filter(|&i| branch.points[i].labels.contains(&Label::PeriodDoubling))
            .collect();
        for i in doublings {
            let (a, b) = (&branch.points[i - 1], &branch.points[i]);
            let (lo, hi) = (a.parameter.min(b.parameter) - reach, a.parameter.max(b.parameter) + reach);
            if returned.iter().any(|p| (lo..=hi).contains(p)) {
                continue;
            }
            let mut spent = 0.0;
            let found = self.switch(n, a, b, &mut spent);
            branch.periods_simulated += spent;
            match found {
                Ok(d) => {
                    if d.stopped.as_ref().is_some_and(|end| end.returned) {
                        returned.extend(d.points.last().map(|p| p.parameter));
                    }
                    doubled.push(d);
                }
                Err(err) => branch
                    .switch_failures
                    .push(format!("no switch at the period doubling near {}: {err}", b.parameter)),
            }
        }
        doubled
    }

    /// The period doubling of the period-`n` branch between its points `a` and `b`: the
    /// root of `det(DP + I)` along the branch, by regula falsi (Illinois) in the parameter
    /// inside the bracket of the two points (Newton on the `n`-map at each trial parameter:
    /// `DP - I` is regular there, the multiplier being -1), to `1e-10` in `q`. The point
    /// `u* = (r*, q*)` and its evaluation.
    fn doubling(
        &self,
        n: usize,
        a: &BranchPoint,
        b: &BranchPoint,
        periods: &mut f64,
    ) -> Result<(DVector<f64>, Eval), ContinuationError> {
        let m = self.m;
        let u_of = |p: &BranchPoint| {
            DVector::from_iterator(
                m + 1,
                p.relative.iter().copied().chain([(p.parameter - self.opts.start) / self.range]),
            )
        };
        let (ua, ub) = (u_of(a), u_of(b));
        // The period-n orbit at q, from the chord's guess; det(DP + I) there.
        let on_branch = |q: f64, periods: &mut f64| -> Result<(DVector<f64>, Eval), ContinuationError> {
            let w = (q - ua[m]) / (ub[m] - ua[m]);
            let mut u = &ua + (&ub - &ua) * w;
            u[m] = q;
            for _ in 0..20 {
                let e = self.eval(&u, n, periods)?;
                if e.f.amax() <= self.opts.tol * (1.0 + u.rows(0, m).amax()) {
                    return Ok((u, e));
                }
                let fr = e.jac.view((0, 0), (m, m)).clone_owned();
                let dr = fr.lu().solve(&(-&e.f)).ok_or(OrbitError::Singular)?;
                let mut r = u.rows_mut(0, m);
                r += &dr;
            }
            Err(OrbitError::NoConvergence { iterations: 20, residual: f64::NAN }.into())
        };
        // The root of det(DP + I) between the two points, where it changes sign: regula falsi
        // with the Illinois modification (the bracket is kept, so no trial leaves the interval
        // between the points: an unguarded secant step once jumped to a negative frequency).
        let (mut q0, mut q1) = (ua[m], ub[m]);
        let (_, ea) = on_branch(q0, periods)?;
        let (mut u1, mut e1) = on_branch(q1, periods)?;
        let (mut g0, mut g1) = (pd_test(&ea.map.jacobian), pd_test(&e1.map.jacobian));
        if g0.signum() == g1.signum() {
            return Err(ContinuationError::NoDoubledOrbit { value: self.param(q1) });
        }
        for _ in 0..40 {
            if (q1 - q0).abs() <= 1e-10 || g1 == 0.0 {
                break;
            }
            let q = q1 - g1 * (q1 - q0) / (g1 - g0);
            let (u, e) = on_branch(q, periods)?;
            let g = pd_test(&e.map.jacobian);
            if g.signum() == g1.signum() {
                g0 *= 0.5;
            } else {
                (q0, g0) = (q1, g1);
            }
            (q1, g1, u1, e1) = (q, g, u, e);
        }
        Ok((u1, e1))
    }

    /// The period-`2n` branch born at the period doubling of the period-`n` branch between
    /// its points `a` and `b`.
    ///
    /// 1. The doubling ([`Tracer::doubling`]).
    /// 2. The critical eigenvector `v`: the null vector of `DP + I` there (smallest singular
    ///    vector). At `(r*, q*)` the `2n`-map's `[F_r F_q]` has a two-dimensional null space,
    ///    the period-`n` tangent `t` and `(v, 0)`; the doubled branch leaves along
    ///    `w = (v, 0) - ((v, 0) . t) t`.
    /// 3. Its first point: the corrector from `u* + eps w` on the hyperplane normal to `w`
    ///    (`eps = 1e-3 (1 + |r*|)`), rejected if it is the period-`n` orbit (its two section
    ///    states `nT` apart coincide), the other side `-eps w` tried then.
    /// 4. Then pseudo-arclength away from the doubling ([`Tracer::follow`]). The branch's first
    ///    point is the doubling itself, labelled `period_doubling`.
    fn switch(
        &self,
        n: usize,
        a: &BranchPoint,
        b: &BranchPoint,
        periods: &mut f64,
    ) -> Result<Branch, ContinuationError> {
        let m = self.m;
        let (ustar, estar) = self.doubling(n, a, b, periods)?;
        let pd_param = self.param(ustar[m]);
        let svd = (&estar.map.jacobian + DMatrix::identity(m, m)).svd(false, true);
        let v_t = svd.v_t.expect("asked for V^T");
        let k = svd.singular_values.imin();
        let mut w = DVector::zeros(m + 1);
        w.rows_mut(0, m).copy_from(&v_t.row(k).transpose());
        let mut along = DVector::zeros(m + 1);
        along[m] = 1.0;
        let t1 = tangent(&estar.jac, &along).ok_or(OrbitError::Singular)?;
        w -= &t1 * w.dot(&t1);
        w /= w.norm();

        let doubled = 2 * n;
        let e2 = self.eval(&ustar, doubled, periods)?;
        let pd_point = self.point(&ustar, &e2, e2.speed, vec![Label::PeriodDoubling]);
        let eps = 1e-3 * (1.0 + ustar.rows(0, m).amax());
        let mut start = None;
        for side in [1.0, -1.0] {
            let dir = &w * side;
            let pred = &ustar + &dir * eps;
            let Some((u, speed, e, _)) = self.correct(&pred, &dir, doubled, periods) else { continue };
            let gap = self.half_gap(&u, n, periods)?;
            if gap.amax() > 100.0 * self.opts.tol * (1.0 + u.rows(0, m).amax()) {
                start = Some((u, speed, e, dir));
                break;
            }
        }
        let (u, speed, e, dir) = start.ok_or(ContinuationError::NoDoubledOrbit { value: pd_param })?;
        let t = tangent(&e.jac, &dir).ok_or(OrbitError::Singular)?;
        let first = self.point(&u, &e, speed, Vec::new());
        let name = format!("period-{doubled} from {pd_param:.4}");
        let branch = self.follow(doubled, name, vec![pd_point, first], u, e, t, Some(n), *periods);
        *periods = 0.0;
        Ok(branch)
    }
}

/// `det(DP + I)`: changes sign where a real multiplier crosses -1.
fn pd_test(jacobian: &DMatrix<f64>) -> f64 {
    (jacobian + DMatrix::identity(jacobian.nrows(), jacobian.ncols())).determinant()
}

/// `branch.csv`: a row per branch point: the branch's name ([`Branch::name`]), the parameter,
/// the mean speed, the section's relative state, the multipliers' moduli (and the largest's
/// real and imaginary parts), the stability, the event sequence of one orbit (kinds joined by
/// `;`) and the labels. A period-`2n` branch has the same columns: its section state is the
/// one at `t = 0` of the `2n`-periodic orbit, its multipliers those of the `2n`-map.
pub fn branch_csv(branches: &[Branch], key: &str, relative_names: &[&str]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let m = relative_names.len();
    let mut header = vec!["branch".to_string(), key.to_string(), "mean_speed_m_s".into()];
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
    for b in branches {
        for p in &b.points {
            let num = |v: f64| Num(v).to_string();
            let mut row = vec![b.name.clone(), num(p.parameter), num(p.mean_speed_m_s)];
            row.extend(p.relative.iter().map(|v| num(*v)));
            row.extend(p.multipliers.iter().map(|z| num(z.0.hypot(z.1))));
            let first = p.multipliers.first().copied().unwrap_or((f64::NAN, f64::NAN));
            row.extend([num(first.0), num(first.1), stability_name(p.stability).into()]);
            row.push(p.events.iter().map(|e| e.name()).collect::<Vec<_>>().join(";"));
            row.push(p.labels.iter().map(|l| l.name()).collect::<Vec<_>>().join(";"));
            w.write_record(&row).expect("writing to memory");
        }
    }
    String::from_utf8(w.into_inner().expect("flushing to memory")).expect("CSV of UTF-8 fields")
}

/// `stable`, `neutral` or `unstable`, as `branch.csv` writes it.
pub fn stability_name(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Neutral => "neutral",
        Stability::Unstable => "unstable",
    }
}

/// `STEM.png/.svg`: mean speed against the parameter, every branch in its own colour, its
/// stable stretches solid and its unstable (or neutral) ones dashed in the same colour, the
/// labelled points marked, over `attractors` (the mean speeds of the attractors a sweep from
/// rest finds, `(parameter, speed)`; may be empty) in small grey dots.
pub fn branch_figure(
    stem: &Path,
    title: &str,
    key: &str,
    branches: &[Branch],
    attractors: &[(f64, f64)],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut runs: Vec<(&str, bool, Vec<f64>, Vec<f64>)> = Vec::new();
    for b in branches {
        for (i, p) in b.points.iter().enumerate() {
            let stable = p.stability == Stability::Stable;
            if i == 0 || runs.last().is_none_or(|r| r.1 != stable) {
                let mut run = (b.name.as_str(), stable, Vec::new(), Vec::new());
                // Start where the previous run ended, so the curve has no gap.
                if let Some(prev) = i.checked_sub(1).map(|j| &b.points[j]) {
                    run.2.push(prev.parameter);
                    run.3.push(prev.mean_speed_m_s);
                }
                runs.push(run);
            }
            let run = runs.last_mut().expect("a run exists");
            run.2.push(p.parameter);
            run.3.push(p.mean_speed_m_s);
        }
    }
    let (ax, ay): (Vec<f64>, Vec<f64>) = attractors.iter().copied().unzip();
    let mut curves = Vec::new();
    if !ax.is_empty() {
        curves.push(Curve {
            label: "attractor from rest (sweep)".into(),
            x: &ax,
            y: &ay,
            style: Style::Underlay,
        });
    }
    curves.extend(runs.iter().map(|(name, stable, x, y)| Curve {
        label: name.to_string(),
        x,
        y,
        style: if *stable { Style::Line } else { Style::Dashed },
    }));
    if runs.iter().any(|r| !r.1) {
        curves.push(Curve {
            label: "dashed: unstable or neutral".into(),
            x: &[],
            y: &[],
            style: Style::Reference,
        });
    }
    // One marker shape per kind of bifurcation, so that they differ without colour.
    let kinds = [
        (Label::Fold, "fold", Marker::Triangle),
        (Label::PeriodDoubling, "period doubling", Marker::Square),
        (Label::Torus, "torus (Neimark–Sacker)", Marker::Diamond),
    ];
    let marked: Vec<(&str, Marker, Vec<f64>, Vec<f64>)> = kinds
        .iter()
        .map(|&(label, name, marker)| {
            let (x, y): (Vec<f64>, Vec<f64>) = branches
                .iter()
                .flat_map(|b| &b.points)
                .filter(|p| p.labels.contains(&label))
                .map(|p| (p.parameter, p.mean_speed_m_s))
                .unzip();
            (name, marker, x, y)
        })
        .filter(|(.., x, _)| !x.is_empty())
        .collect();
    for (name, marker, x, y) in &marked {
        curves.push(Curve { label: name.to_string(), x, y, style: Style::Mark(*marker) });
    }
    let x_label = crate::figure::key_label(key);
    xy(stem, title, &x_label, "mean speed over the orbit, m/s", &curves, Scale::default())
}

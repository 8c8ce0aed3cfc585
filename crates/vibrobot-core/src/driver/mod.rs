//! The driver: adaptive step-size control, event location on the dense output, mode
//! transitions and restarts.
//!
//! Each attempted step of the embedded pair is accepted when its scaled error norm is `<= 1`;
//! the next step size comes from a PI controller (Gustafsson; Hairer–Wanner II.4)
//!
//! ```text
//! h_new = h * clamp(0.9 * err^-(1/q - 0.75 beta) * err_prev^beta, 0.2, 10),  beta = 0.04
//! ```
//!
//! (no growth right after a rejection). After an accepted step on `[t0, t1]` the guards of
//! the current mode are evaluated at `t0`, at `guard_samples` interior points of the dense
//! output and at `t1`; the first sub-interval where a guard changes sign in its direction is
//! refined by an ITP (interpolate, truncate, project) bracketing search on the interpolant until
//! the bracket is narrower than `event_tol`. The earliest crossing wins; ties go to the guard
//! listed first. The step is truncated at the event time, the state there is taken from the
//! interpolant (so every guard sees exactly the values the search saw), the jump map is
//! applied and integration restarts with a fresh `f(t, y)`.
//!
//! Re-firing and simultaneity: the event time is the end of the final bracket that lies past
//! the surface, so the guard just handled starts the next step on its far side. Guards that
//! keep their name across the jump carry their last value known to be before the surface;
//! at every restart (event or breakpoint) a guard whose carried value and current value
//! differ in its direction fires at once. This handles two surfaces crossed at the same
//! instant, and a forcing that jumps at a breakpoint (a square wave releasing the clutch).
//!
//! Zeno/chattering: more than `zeno_events` consecutive events each within `zeno_window`
//! of the previous one stops the run with [`SimError::Chattering`], naming time and guard.
//!
//! The code follows these steps: the state of a run is one struct whose methods are the steps
//! (attempt a step, scan the guards, take the event or the plain step, fire, restart check,
//! cross a breakpoint); `control.rs` holds the step-size controller, `locate.rs` the event
//! location (`first_crossing`, ITP `locate`, `carry`). Observers see each accepted step as a
//! [`Segment`], not as the Runge–Kutta dense output, so that other solver families can feed them.
//!
//! [`Driver::run`] runs to the end (as [`crate::solve::simulate`] does for a Runge–Kutta
//! method); [`Driver::step`] takes the same run one step at a time. The
//! [`Budget`] of the options (a cancellation flag, a wall-clock deadline) is checked before
//! every attempted step, so a run stops within one step of being cancelled.

mod control;
mod locate;
mod switching;

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::error::SimError;
use crate::events::EventKind;
use crate::hybrid::HybridSystem;
use crate::stepper::{Dense, Method, Stepper};
use control::{initial_step, Controller};
pub(crate) use locate::locate;
use locate::{first_crossing, Crossing};
pub(crate) use switching::{Context, Switching};

/// Integrator settings. `Options::default()` is DOP853 at `rtol = 1e-9`, `atol = 1e-12`.
#[derive(Debug, Clone)]
pub struct Options {
    /// The solver.
    pub method: Method,
    /// Relative tolerance (> 0).
    pub rtol: f64,
    /// Absolute tolerance (> 0), in the units of each state component (m, m/s).
    pub atol: f64,
    /// Largest step, s. `None`: the system's own bound (a quarter excitation period).
    pub max_step: Option<f64>,
    /// Interior points of each step at which guards are sampled (0: ends only).
    pub guard_samples: usize,
    /// Width of the final bracket of an event time, s.
    pub event_tol: f64,
    /// Hard cap on accepted plus rejected steps.
    pub max_steps: u64,
    /// Chattering guard: consecutive events allowed within `zeno_window` of each other.
    pub zeno_events: u32,
    /// Chattering guard: time window, s.
    pub zeno_window: f64,
    /// Cancellation and a wall-clock limit, checked at every step.
    pub budget: Budget,
}

/// What may stop a run from outside, checked at every attempted step: a flag that another
/// thread sets ([`SimError::Cancelled`]), and a wall-clock deadline ([`SimError::OutOfTime`]).
/// Both default to none. A server bounds each request's work with them; the command line and
/// Python stop a run on Ctrl-C with the flag.
#[derive(Debug, Clone, Default)]
pub struct Budget {
    /// The run stops at its next step once this is set.
    pub cancel: Option<Arc<AtomicBool>>,
    /// The run stops at the first step after this instant.
    pub deadline: Option<Instant>,
}

impl Budget {
    /// Steps between two readings of the clock (a reading costs about as much as a step).
    const CLOCK_EVERY: u64 = 64;

    /// The budget's verdict before attempt number `step` at time `t` (the clock is read every
    /// 64th step): [`SimError::Cancelled`] once the flag is set, [`SimError::OutOfTime`] past
    /// the deadline.
    pub fn check(&self, step: u64, t: f64) -> Result<(), SimError> {
        if self.cancel.as_ref().is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(SimError::Cancelled { t });
        }
        if let Some(deadline) = self.deadline {
            if step % Self::CLOCK_EVERY == 0 && Instant::now() >= deadline {
                return Err(SimError::OutOfTime { t });
            }
        }
        Ok(())
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Dop853,
            rtol: 1e-9,
            atol: 1e-12,
            max_step: None,
            guard_samples: 4,
            event_tol: 1e-13,
            max_steps: 10_000_000,
            zeno_events: 100,
            zeno_window: 1e-9,
            budget: Budget::default(),
        }
    }
}

/// A located switching event, with the state after the jump.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time, s.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// The guard surface that was crossed.
    pub guard: &'static str,
    /// The state (after the event's jump, for an event).
    pub y: Vec<f64>,
}

/// Work counters of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    /// The method that ran (never [`Method::Auto`]).
    pub method: Method,
    /// Steps accepted.
    pub accepted_steps: u64,
    /// Steps rejected by the error control.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Events of each kind.
    pub events: BTreeMap<EventKind, u64>,
}

impl Stats {
    /// Events of `kind`.
    pub fn event_count(&self, kind: EventKind) -> u64 {
        self.events.get(&kind).copied().unwrap_or(0)
    }

    /// Events per kind, by name (as `summary.json` lists them).
    pub fn events_by_name(&self) -> BTreeMap<&'static str, u64> {
        self.events.iter().map(|(k, n)| (k.name(), *n)).collect()
    }
}

/// Why a run ended normally.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Reached the requested end time.
    EndTime,
    /// The observer asked to stop.
    Observer,
}

/// Final state and statistics.
#[derive(Debug, Clone)]
pub struct Outcome<M> {
    /// Time, s.
    pub t: f64,
    /// The state (after the event's jump, for an event).
    pub y: Vec<f64>,
    /// The final mode.
    pub mode: M,
    /// Why the run ended.
    pub stop: StopReason,
    /// Work counters.
    pub stats: Stats,
}

/// The solution on one accepted step as observers see it: the state on `[t0, t1]`, all of it
/// in one mode. The Runge–Kutta dense output is one such segment; a solver of another family
/// (an exact piecewise-linear one, an implicit one) would hand out its own.
pub trait Segment {
    /// Start of the interval, s.
    fn t0(&self) -> f64;
    /// End of the interval, s: the end of the step, or the last instant before an event.
    fn t1(&self) -> f64;
    /// The state at `t` (meant for `t0 <= t <= t1`), one value per component into `out`.
    fn eval(&self, t: f64, out: &mut [f64]);
    /// Component `i` at `t` with its first and second time derivatives (of the same
    /// interpolant as [`Segment::eval`]).
    fn eval_rates(&self, t: f64, i: usize) -> [f64; 3];
}

impl Segment for Dense {
    #[inline]
    fn t0(&self) -> f64 {
        self.t0
    }

    #[inline]
    fn t1(&self) -> f64 {
        self.t_end
    }

    #[inline]
    fn eval(&self, t: f64, out: &mut [f64]) {
        Dense::eval(self, t, out);
    }

    fn eval_rates(&self, t: f64, i: usize) -> [f64; 3] {
        Dense::eval_rates(self, t, i)
    }
}

/// Receives the solution as it is computed (so long runs need not keep trajectories).
pub trait Observer<S: HybridSystem> {
    /// One accepted step, all of `segment` in `mode`.
    fn on_step(&mut self, sys: &S, mode: &S::Mode, segment: &impl Segment) -> ControlFlow<()>;
    /// One event, after its jump.
    fn on_event(&mut self, _event: &Event) {}
}

/// An observer that keeps nothing.
pub struct NoObserver;

impl<S: HybridSystem> Observer<S> for NoObserver {
    fn on_step(&mut self, _: &S, _: &S::Mode, _: &impl Segment) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Smallest relative tolerance, about ten machine epsilons (`10 eps = 2.22e-15`): below it
/// the error estimate is round-off (Hairer's DOPRI5 and DOP853 codes refuse such tolerances
/// too).
pub const MIN_RTOL: f64 = 2.2e-15;

/// Magnitude of a state component or rate beyond which the integration is meaningless: the
/// error norm squares scaled components, which overflows f64 near 1e154.
pub const OVERFLOW: f64 = 1e150;

/// A step proposed within this factor of the distance to the next stop (a breakpoint or the
/// end time) is stretched or shrunk to land on it, instead of leaving a sliver.
const LAND_FACTOR: f64 = 1.01;

/// Smallest step the driver attempts at `t`: sixteen ulps of `t` (of 1 ms near `t = 0`).
fn min_step(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1e-3)
}

/// Width to which an event time at `t` is located: `event_tol`, or four ulps of `t` where
/// that is wider.
fn event_tol(opts: &Options, t: f64) -> f64 {
    opts.event_tol.max(4.0 * f64::EPSILON * t.abs())
}

pub(crate) fn validate(opts: &Options, t0: f64, t_end: f64) -> Result<(), SimError> {
    let bad = |option, value: &dyn std::fmt::Display, expected| {
        Err(SimError::InvalidOption { option, value: value.to_string(), expected })
    };
    if !(opts.rtol.is_finite() && opts.rtol >= MIN_RTOL) {
        return bad("rtol", &opts.rtol, "at least 2.2e-15 (10 machine epsilons: f64 cannot deliver less)");
    }
    if !(opts.atol > 0.0 && opts.atol.is_finite()) {
        return bad("atol", &opts.atol, "a finite number > 0");
    }
    if !(t_end.is_finite() && t0.is_finite() && t_end >= t0) {
        return bad("time span", &format!("[{t0}, {t_end}]"), "a finite forward interval");
    }
    if let Some(h) = opts.max_step.filter(|h| h.is_nan() || *h <= 0.0) {
        return bad("max_step", &h, "> 0");
    }
    if opts.max_steps == 0 {
        return bad("max_steps", &0, "at least 1");
    }
    Ok(())
}

/// The first state component or rate beyond [`OVERFLOW`] (or not finite), as an error.
pub(crate) fn overflow<S: HybridSystem>(sys: &S, t: f64, y: &[f64], dy: &[f64]) -> Result<(), SimError> {
    let bad = |v: f64| v.is_nan() || v.abs() > OVERFLOW;
    let name =
        |i: usize| sys.state_names().get(i).map_or_else(|| format!("state component {i}"), |n| n.to_string());
    if let Some(i) = y.iter().position(|&v| bad(v)) {
        return Err(SimError::Overflow { t, what: name(i), value: y[i] });
    }
    if let Some(i) = dy.iter().position(|&v| bad(v)) {
        return Err(SimError::Overflow { t, what: format!("the rate of {}", name(i)), value: dy[i] });
    }
    Ok(())
}

/// An accepted step on `[t, t1]`, its dense output built.
struct Accepted {
    /// Its size as attempted (`t1 - t` up to rounding when it lands).
    hs: f64,
    t1: f64,
    /// Whether it was fitted to end at `t_stop`, the next breakpoint or the end time.
    lands: bool,
    t_stop: f64,
    /// Size the controller proposes for the next step.
    h_next: f64,
}

/// One Runge–Kutta run of [`crate::solve::simulate`], taken a step at a time: [`Driver::step`] attempts one step
/// (accepted or rejected, an event handled) and says whether the run has ended; in between the
/// caller may read [`Driver::t`], [`Driver::state`] and [`Driver::mode`] and stop whenever it
/// likes ([`Driver::finish`]). Each step of the algorithm is a method.
pub struct Driver<'a, S: HybridSystem, O> {
    sys: &'a S,
    opts: &'a Options,
    obs: &'a mut O,
    t_end: f64,
    hmax: f64,
    st: Stepper,
    ctl: Controller,
    t: f64,
    y: Vec<f64>,
    /// `f(t, y)` in the current mode: the next step's first stage.
    f0: Vec<f64>,
    /// The mode, its guards and their carried values.
    sw: Switching<S::Mode>,
    next_bp: f64,
    steps_taken: u64,
    stats: Stats,
    /// Why the run ended, once it has.
    stopped: Option<StopReason>,
    // Work space. The guard rows hold one value per guard of the current mode and are
    // resized when the mode's guards change (without allocating once they have grown).
    samples_t: Vec<f64>,
    samples_g: Vec<f64>,
    ybuf: Vec<f64>,
    /// Guard values at the end of the step.
    g_end: Vec<f64>,
}

impl<'a, S: HybridSystem, O: Observer<S>> Driver<'a, S, O> {
    /// The run from `(t0, y0)` to `t_end`: the initial mode, its guards and `f`, and the first
    /// step size. Fails on invalid options or an inadmissible initial state.
    pub fn new(
        sys: &'a S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &'a Options,
        obs: &'a mut O,
    ) -> Result<Self, SimError> {
        validate(opts, t0, t_end)?;
        if let Method::Exact | Method::Auto = opts.method {
            let expected = "a Runge-Kutta pair (exact and auto run through simulate)";
            let value = opts.method.name().into();
            return Err(SimError::InvalidOption { option: "method", value, expected });
        }
        assert_eq!(y0.len(), sys.dim(), "initial state has the wrong dimension");
        let n = sys.dim();
        let hmax = opts.max_step.unwrap_or_else(|| sys.max_step());
        let mut stats = Stats { method: opts.method, ..Stats::default() };
        let st = Stepper::new(opts.method, n, opts.rtol, opts.atol);
        let y = y0.to_vec();
        let sw = Switching::new(sys, t0, &y)?;
        let mode = sw.mode;
        let mut f0 = vec![0.0; n];
        sys.rhs(&mode, t0, &y, &mut f0);
        stats.rhs_evals += 1;
        overflow(sys, t0, &y, &f0)?;
        let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| sys.rhs(&mode, tt, yy, dy);
        let order = opts.method.error_exponent();
        let h = initial_step(&mut f, t0, &y, &f0, order, opts, hmax.min((t_end - t0).max(f64::MIN_POSITIVE)));
        stats.rhs_evals += 1;
        let ng = sw.guards.len();
        Ok(Driver {
            sys,
            opts,
            obs,
            t_end,
            hmax,
            st,
            ctl: Controller::new(opts.method, h),
            t: t0,
            y,
            f0,
            sw,
            next_bp: sys.next_breakpoint(t0),
            steps_taken: 0,
            stats,
            stopped: None,
            samples_t: Vec::with_capacity(opts.guard_samples + 4),
            samples_g: Vec::new(),
            ybuf: vec![0.0; n],
            g_end: vec![0.0; ng],
        })
    }

    /// The whole run: [`Self::step`] until it stops.
    pub fn run(mut self) -> Result<Outcome<S::Mode>, SimError> {
        loop {
            if let Some(stop) = self.step()? {
                return Ok(self.finish(stop));
            }
        }
    }

    /// One pass of the algorithm: restart check, the budget, one attempted step, the guard
    /// scan, then the event or the plain step. `Some(reason)`: the run has ended (and stays
    /// ended: a further call returns the same).
    pub fn step(&mut self) -> Result<Option<StopReason>, SimError> {
        if self.stopped.is_none() {
            self.stopped = self.advance()?;
        }
        Ok(self.stopped)
    }

    fn advance(&mut self) -> Result<Option<StopReason>, SimError> {
        self.check_restart()?;
        if self.t >= self.t_end {
            return Ok(Some(StopReason::EndTime));
        }
        if self.steps_taken >= self.opts.max_steps {
            return Err(SimError::TooManySteps { t: self.t, max_steps: self.opts.max_steps });
        }
        self.opts.budget.check(self.steps_taken, self.t)?;
        self.steps_taken += 1;
        let Some(step) = self.attempt()? else {
            return Ok(None);
        };
        let flow = match self.scan(&step) {
            Some(c) => self.take_event(c, step.h_next)?,
            None => self.take_step(&step),
        };
        if flow.is_break() {
            return Ok(Some(StopReason::Observer));
        }
        if self.next_bp <= self.t {
            self.next_bp = self.sys.next_breakpoint(self.t);
        }
        Ok(None)
    }

    /// The run as it stands: its time, state, mode and statistics, stopped for `stop`.
    pub fn finish(self, stop: StopReason) -> Outcome<S::Mode> {
        Outcome { t: self.t, y: self.y, mode: self.sw.mode, stop, stats: self.stats }
    }

    /// Time reached, s.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// State at [`Self::t`].
    pub fn state(&self) -> &[f64] {
        &self.y
    }

    /// Mode at [`Self::t`].
    pub fn mode(&self) -> &S::Mode {
        &self.sw.mode
    }

    /// Work counters so far.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// Attempts one step from `(t, y)` of the controller's size, shortened to land on the
    /// next stop; builds its dense output if accepted (`None`: rejected, retry smaller).
    fn attempt(&mut self) -> Result<Option<Accepted>, SimError> {
        let (sys, mode, t) = (self.sys, self.sw.mode, self.t);
        let t_stop = self.t_end.min(self.next_bp);
        let mut hs = self.ctl.h.min(self.hmax);
        let lands = t + LAND_FACTOR * hs >= t_stop;
        if lands {
            hs = t_stop - t;
        }
        let hmin = min_step(t);
        if hs < hmin && !lands {
            overflow(sys, t, &self.y, &self.f0)?;
            return Err(SimError::StepSizeTooSmall { t, h: hs });
        }
        let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| sys.rhs(&mode, tt, yy, dy);
        let err = self.st.step(&mut f, t, &self.y, &self.f0, hs);
        if !err.is_finite() || err > 1.0 {
            self.stats.rejected_steps += 1;
            self.ctl.reject(hs, err);
            if !err.is_finite() && hs <= hmin {
                overflow(sys, t, &self.y, &self.f0)?;
                return Err(SimError::NonFinite { t });
            }
            return Ok(None);
        }
        self.stats.accepted_steps += 1;
        let h_next = self.ctl.accept(hs, err);
        self.st.build_dense(&mut f, &self.y);
        let t1 = if lands { t_stop } else { t + hs };
        if !self.st.y1.iter().all(|v| v.is_finite()) {
            overflow(sys, t1, &self.st.y1, &self.st.f1)?;
            return Err(SimError::NonFinite { t: t1 });
        }
        Ok(Some(Accepted { hs, t1, lands, t_stop, h_next }))
    }

    /// Samples the guards on the accepted step (ends and `guard_samples` interior points of
    /// the dense output) and locates the earliest crossing, if any.
    fn scan(&mut self, step: &Accepted) -> Option<Crossing> {
        let (sys, mode, t, ng) = (self.sys, self.sw.mode, self.t, self.sw.guards.len());
        self.g_end.resize(ng, 0.0);
        sys.guard_values(&mode, step.t1, &self.st.y1, &mut self.g_end);
        if ng == 0 {
            return None;
        }
        let m = self.opts.guard_samples;
        let work = &mut self.sw.g_work;
        work.resize(ng, 0.0);
        self.samples_t.clear();
        self.samples_g.clear();
        self.samples_t.push(t);
        self.samples_g.extend_from_slice(&self.sw.g_prev);
        for j in 1..=m {
            let ts = t + step.hs * j as f64 / (m + 1) as f64;
            self.st.dense.eval(ts, &mut self.ybuf);
            sys.guard_values(&mode, ts, &self.ybuf, work);
            self.samples_t.push(ts);
            self.samples_g.extend_from_slice(work);
        }
        self.samples_t.push(step.t1);
        self.samples_g.extend_from_slice(&self.g_end);
        let (dense, ybuf) = (&self.st.dense, &mut self.ybuf);
        let mut eval = |tt: f64, out: &mut [f64]| {
            dense.eval(tt, ybuf);
            sys.guard_values(&mode, tt, ybuf, out);
        };
        let tol = event_tol(self.opts, step.t1);
        first_crossing(
            self.sw.guards,
            &mut self.samples_t,
            &mut self.samples_g,
            &mut eval,
            tol,
            &mut self.sw.g_work,
        )
    }

    /// Ends the step at crossing `c` and fires it. The state at the event comes from the
    /// interpolant, so the guards see exactly the values the location found. The observer
    /// gets the step up to the last instant known to be before the surface; the final
    /// bracket (under `event_tol` wide) belongs to the next mode.
    fn take_event(&mut self, c: Crossing, h_next: f64) -> Result<ControlFlow<()>, SimError> {
        self.st.dense.t_end = c.before;
        let flow = self.obs.on_step(self.sys, &self.sw.mode, &self.st.dense);
        self.t = c.t;
        self.st.dense.eval(self.t, &mut self.y);
        self.count_stepper_rhs();
        if flow.is_break() {
            return Ok(flow);
        }
        self.sw.guards_now(self.sys, self.t, &self.y);
        self.fire(c.index)?;
        self.ctl.after_event(h_next);
        Ok(flow)
    }

    /// Completes a step without an event: moves to its end and crosses the breakpoint
    /// there, if it landed on one.
    fn take_step(&mut self, step: &Accepted) -> ControlFlow<()> {
        let flow = self.obs.on_step(self.sys, &self.sw.mode, &self.st.dense);
        self.t = step.t1;
        self.y.copy_from_slice(&self.st.y1);
        if flow.is_break() {
            self.count_stepper_rhs();
            return flow;
        }
        self.f0.copy_from_slice(&self.st.f1);
        self.sw.g_prev.copy_from_slice(&self.g_end);
        if step.lands && step.t_stop == self.next_bp && self.t < self.t_end {
            self.cross_breakpoint();
        }
        self.count_stepper_rhs();
        self.ctl.after_step(step.h_next, step.lands);
        flow
    }

    /// At breakpoint `t`: the mode of the next smooth piece (see
    /// [`Switching::cross_breakpoint`]) with a fresh `f(t, y)` if it changed, and the next
    /// breakpoint.
    fn cross_breakpoint(&mut self) {
        if self.sw.cross_breakpoint(self.sys, self.t, &self.y) {
            self.refresh_rhs();
        }
        self.next_bp = self.sys.next_breakpoint(self.t);
    }

    /// Restart check ([`Switching::check_restart`]), with a fresh `f(t, y)` after each jump.
    fn check_restart(&mut self) -> Result<(), SimError> {
        let (sys, f0, t) = (self.sys, &mut self.f0, self.t);
        let mut fresh = 0;
        let mut cx = Context { sys, opts: self.opts, obs: &mut *self.obs, stats: &mut self.stats };
        let done = self.sw.check_restart(&mut cx, t, &mut self.y, |mode, y| {
            sys.rhs(mode, t, y, f0);
            fresh += 1;
        });
        self.stats.rhs_evals += fresh;
        done
    }

    /// Applies the jump of guard `index` at `(t, y)` ([`Switching::fire`]), with a fresh
    /// `f(t, y)`.
    fn fire(&mut self, index: usize) -> Result<(), SimError> {
        let mut cx = Context { sys: self.sys, opts: self.opts, obs: &mut *self.obs, stats: &mut self.stats };
        self.sw.fire(&mut cx, index, self.t, &mut self.y)?;
        self.refresh_rhs();
        Ok(())
    }

    /// `f(t, y)` in the current mode, after a jump or a mode change.
    fn refresh_rhs(&mut self) {
        self.sys.rhs(&self.sw.mode, self.t, &self.y, &mut self.f0);
        self.stats.rhs_evals += 1;
    }

    /// Adds the stepper's right-hand-side evaluations since the last call to the statistics.
    fn count_stepper_rhs(&mut self) {
        self.stats.rhs_evals += self.st.rhs_evals;
        self.st.rhs_evals = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{Direction, Guard, Jump};
    use crate::reference::{BouncingBall as Ball, BALL_G as G};
    use crate::solve::simulate;

    /// Recording observer.
    #[derive(Default)]
    struct Log {
        events: Vec<Event>,
    }

    impl<S: HybridSystem> Observer<S> for Log {
        fn on_step(&mut self, _: &S, _: &S::Mode, _: &impl Segment) -> ControlFlow<()> {
            ControlFlow::Continue(())
        }
        fn on_event(&mut self, e: &Event) {
            self.events.push(e.clone());
        }
    }

    #[test]
    fn bounce_times_are_located_to_1e_12() {
        let ball = Ball { e: 0.8 };
        let mut log = Log::default();
        for method in [Method::Dop853, Method::Dopri5] {
            log.events.clear();
            let opts = Options { method, rtol: 1e-10, atol: 1e-12, ..Options::default() };
            simulate(&ball, 0.0, &[1.0, 0.0], 3.0, &opts, &mut log).unwrap();
            // Impact k at t_k = t_1 (1 + 2 (e + ... + e^(k-1))), t_1 = sqrt(2/g).
            let t1 = (2.0 / G).sqrt();
            let mut expect = t1;
            let mut dt = 2.0 * t1;
            for (k, ev) in log.events.iter().take(8).enumerate() {
                if k > 0 {
                    dt *= ball.e;
                    expect += dt;
                }
                assert!((ev.t - expect).abs() < 1e-12, "{method:?} bounce {k}: {} vs {expect}", ev.t);
            }
        }
    }

    /// A surface the flow pushes straight back through after every reset: Zeno in the limit.
    struct Chatter;
    static WALL: [Guard; 1] = [Guard { name: "wall", direction: Direction::Down }];
    impl HybridSystem for Chatter {
        type Mode = ();
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _: &(), _: f64, _: &[f64], dy: &mut [f64]) {
            dy[0] = -1.0;
        }
        fn guards(&self, _: &()) -> &'static [Guard] {
            &WALL
        }
        fn guard_values(&self, _: &(), _: f64, y: &[f64], out: &mut [f64]) {
            out[0] = y[0];
        }
        fn jump(&self, _: &(), _: usize, _: f64, y: &mut [f64]) -> Jump<()> {
            y[0] = 0.0;
            Jump { mode: (), kind: Some(EventKind::other("hit")) }
        }
        fn initial_mode(&self, _: f64, _: &[f64]) {}
    }

    #[test]
    fn chattering_stops_with_time_and_guard() {
        let err = simulate(&Chatter, 0.0, &[0.5], 2.0, &Options::default(), &mut NoObserver).unwrap_err();
        match err {
            SimError::Chattering { t, guard, events, .. } => {
                assert_eq!(guard, "wall");
                assert!((t - 0.5).abs() < 1e-9, "t = {t}");
                assert!(events > Options::default().zeno_events);
            }
            other => panic!("expected chattering, got {other:?}"),
        }
        let msg = simulate(&Chatter, 0.0, &[0.5], 2.0, &Options::default(), &mut NoObserver)
            .unwrap_err()
            .to_string();
        assert!(msg.starts_with("chattering at t = 0.5"), "{msg}");
    }

    #[test]
    fn tolerances_f64_cannot_deliver_are_refused() {
        let opts = Options { rtol: 1e-16, ..Options::default() };
        let err = simulate(&Ball { e: 0.8 }, 0.0, &[1.0, 0.0], 1.0, &opts, &mut NoObserver).unwrap_err();
        assert!(matches!(&err, SimError::InvalidOption { option: "rtol", .. }), "{err:?}");
        assert!(err.to_string().contains("10 machine epsilons"), "{err}");
    }

    #[test]
    fn runaway_state_names_what_grew() {
        let err = simulate(&Ball { e: 0.8 }, 0.0, &[1.0, 1e200], 1.0, &Options::default(), &mut NoObserver)
            .unwrap_err();
        assert_eq!(err, SimError::Overflow { t: 0.0, what: "state component 1".into(), value: 1e200 });
    }

    #[test]
    fn stepping_by_hand_is_simulate() {
        let (ball, opts) = (Ball { e: 0.8 }, Options::default());
        let (mut log_a, mut log_b) = (Log::default(), Log::default());
        let whole = simulate(&ball, 0.0, &[1.0, 0.0], 3.0, &opts, &mut log_a).unwrap();
        let mut d = Driver::new(&ball, 0.0, &[1.0, 0.0], 3.0, &opts, &mut log_b).unwrap();
        let mut steps = 0;
        let stop = loop {
            assert!(d.t() <= 3.0 && d.state().len() == 2);
            steps += 1;
            if let Some(stop) = d.step().unwrap() {
                break stop;
            }
        };
        assert_eq!(stop, StopReason::EndTime);
        assert_eq!(d.step().unwrap(), Some(StopReason::EndTime), "an ended run stays ended");
        let by_hand = d.finish(stop);
        assert_eq!((by_hand.t, &by_hand.y, &by_hand.stats), (whole.t, &whole.y, &whole.stats));
        assert_eq!(log_a.events, log_b.events);
        let s = &whole.stats;
        assert_eq!(steps as u64, s.accepted_steps + s.rejected_steps + 1, "one call per attempt, one to end");
    }

    #[test]
    fn a_set_cancel_flag_stops_the_run_at_its_next_step() {
        let flag = Arc::new(AtomicBool::new(false));
        let opts =
            Options { budget: Budget { cancel: Some(flag.clone()), deadline: None }, ..Options::default() };
        let ball = Ball { e: 0.8 };
        let mut log = Log::default();
        let mut d = Driver::new(&ball, 0.0, &[1.0, 0.0], 3.0, &opts, &mut log).unwrap();
        for _ in 0..5 {
            assert_eq!(d.step().unwrap(), None);
        }
        let t = d.t();
        flag.store(true, Ordering::Relaxed);
        assert_eq!(d.step().unwrap_err(), SimError::Cancelled { t });
        let err = simulate(&ball, 0.0, &[1.0, 0.0], 3.0, &opts, &mut NoObserver).unwrap_err();
        assert_eq!(err, SimError::Cancelled { t: 0.0 }, "a flag set before the start stops at once");
    }

    #[test]
    fn a_past_deadline_stops_the_run() {
        let deadline = Some(Instant::now());
        let opts = Options { budget: Budget { cancel: None, deadline }, ..Options::default() };
        let err = simulate(&Ball { e: 0.8 }, 0.0, &[1.0, 0.0], 3.0, &opts, &mut NoObserver).unwrap_err();
        assert_eq!(err, SimError::OutOfTime { t: 0.0 });
        assert_eq!(err.to_string(), "run stopped at t = 0 s: its wall-clock budget is spent");
    }

    #[test]
    fn step_cap_is_an_error() {
        let opts = Options { max_steps: 5, ..Options::default() };
        let err = simulate(&Ball { e: 0.8 }, 0.0, &[1.0, 0.0], 3.0, &opts, &mut NoObserver).unwrap_err();
        assert!(matches!(err, SimError::TooManySteps { max_steps: 5, .. }), "{err:?}");
    }

    /// Two surfaces crossed at the same instant: both fire, in guard order, at that instant,
    /// and neither fires again.
    struct Twin;
    static TWIN: [Guard; 2] =
        [Guard { name: "a", direction: Direction::Up }, Guard { name: "b", direction: Direction::Down }];
    static AFTER_A: [Guard; 1] = [Guard { name: "b", direction: Direction::Down }];
    static NONE: [Guard; 0] = [];
    impl HybridSystem for Twin {
        type Mode = u8;
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _: &u8, _: f64, _: &[f64], dy: &mut [f64]) {
            dy[0] = 1.0;
        }
        fn guards(&self, m: &u8) -> &'static [Guard] {
            match m {
                0 => &TWIN,
                1 => &AFTER_A,
                _ => &NONE,
            }
        }
        fn guard_values(&self, m: &u8, _: f64, y: &[f64], out: &mut [f64]) {
            match m {
                0 => {
                    out[0] = y[0] - 0.5;
                    out[1] = 0.5 - y[0];
                }
                1 => out[0] = 0.5 - y[0],
                _ => {}
            }
        }
        fn jump(&self, m: &u8, i: usize, _: f64, _: &mut [f64]) -> Jump<u8> {
            let kind = self.guards(m)[i].name;
            Jump { mode: m + 1, kind: Some(EventKind::other(kind)) }
        }
        fn initial_mode(&self, _: f64, _: &[f64]) -> u8 {
            0
        }
    }

    #[test]
    fn simultaneous_events_fire_once_each_in_order() {
        let mut log = Log::default();
        simulate(&Twin, 0.0, &[0.0], 1.0, &Options::default(), &mut log).unwrap();
        let kinds: Vec<_> = log.events.iter().map(|e| e.kind.name()).collect();
        assert_eq!(kinds, ["a", "b"]);
        assert!(log.events.iter().all(|e| (e.t - 0.5).abs() < 1e-12));
    }

    /// A mode with more guards than the driver's work space once had room for (16): each
    /// level `y = (k + 1) / 21` is crossed once, in order.
    struct Ladder;
    const RUNG_NAMES: [&str; 20] = [
        "r0", "r1", "r2", "r3", "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "r13", "r14", "r15",
        "r16", "r17", "r18", "r19",
    ];
    static RUNGS: [Guard; 20] = {
        let mut g = [Guard { name: "", direction: Direction::Up }; 20];
        let mut k = 0;
        while k < 20 {
            g[k].name = RUNG_NAMES[k];
            k += 1;
        }
        g
    };
    impl HybridSystem for Ladder {
        type Mode = ();
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _: &(), _: f64, _: &[f64], dy: &mut [f64]) {
            dy[0] = 1.0;
        }
        fn guards(&self, _: &()) -> &'static [Guard] {
            &RUNGS
        }
        fn guard_values(&self, _: &(), _: f64, y: &[f64], out: &mut [f64]) {
            for (k, g) in out.iter_mut().enumerate() {
                *g = y[0] - (k + 1) as f64 / 21.0;
            }
        }
        fn jump(&self, _: &(), _: usize, _: f64, _: &mut [f64]) -> Jump<()> {
            Jump { mode: (), kind: Some(EventKind::other("rung")) }
        }
        fn initial_mode(&self, _: f64, _: &[f64]) {}
    }

    #[test]
    fn a_mode_may_have_many_guards() {
        let mut log = Log::default();
        simulate(&Ladder, 0.0, &[0.0], 1.0, &Options::default(), &mut log).unwrap();
        assert_eq!(log.events.len(), 20);
        for (k, e) in log.events.iter().enumerate() {
            let expect = (k + 1) as f64 / 21.0;
            assert!((e.t - expect).abs() < 1e-12, "rung {k}: t = {} vs {expect}", e.t);
        }
    }
}

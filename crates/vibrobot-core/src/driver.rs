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

use std::collections::BTreeMap;
use std::ops::ControlFlow;

use thiserror::Error;

use crate::hybrid::{Direction, Guard, HybridSystem};
use crate::stepper::{Dense, Method, Stepper};

/// Integrator settings. `Options::default()` is DOP853 at `rtol = 1e-9`, `atol = 1e-12`.
#[derive(Debug, Clone)]
pub struct Options {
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
        }
    }
}

/// A located switching event, with the state after the jump.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub t: f64,
    /// What happened (`clutch_lock`, `clutch_release`, `clutch_graze`, `contact_close`, ...).
    pub kind: &'static str,
    /// The guard surface that was crossed.
    pub guard: &'static str,
    pub y: Vec<f64>,
}

/// Work counters of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Stats {
    pub accepted_steps: u64,
    pub rejected_steps: u64,
    pub rhs_evals: u64,
    pub events: BTreeMap<&'static str, u64>,
}

impl Stats {
    pub fn event_count(&self, kind: &str) -> u64 {
        self.events.get(kind).copied().unwrap_or(0)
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

/// Why a run failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error("step size {h:e} s too small at t = {t} s (tolerances too tight, or a singularity)")]
    StepSizeTooSmall { t: f64, h: f64 },
    #[error("step limit of {max_steps} steps reached at t = {t} s (raise simulation.max_steps)")]
    TooManySteps { t: f64, max_steps: u64 },
    #[error(
        "chattering at t = {t} s: {events} events of guard `{guard}` within {window:e} s of each \
         other (Zeno behaviour; the model has no regularisation for it)"
    )]
    Chattering { t: f64, guard: &'static str, events: u32, window: f64 },
    #[error("state became non-finite at t = {t} s")]
    NonFinite { t: f64 },
    #[error(
        "{what} reached {value:e} at t = {t} s, beyond what the integrator can represent (|value| > \
         1e150): a parameter is implausibly large (a force amplitude, a stiffness) or a mass \
         implausibly small"
    )]
    Overflow { t: f64, what: String, value: f64 },
    #[error("invalid integrator option: {0}")]
    InvalidOption(String),
}

/// Final state and statistics.
#[derive(Debug, Clone)]
pub struct Outcome<M> {
    pub t: f64,
    pub y: Vec<f64>,
    pub mode: M,
    pub stop: StopReason,
    pub stats: Stats,
}

/// Receives the solution as it is computed (so long runs need not keep trajectories).
pub trait Observer<S: HybridSystem> {
    /// One accepted step; `dense` covers `[dense.t0, dense.t1()]`, all of it in `mode`.
    fn on_step(&mut self, sys: &S, mode: &S::Mode, dense: &Dense) -> ControlFlow<()>;
    /// One event, after its jump.
    fn on_event(&mut self, _event: &Event) {}
}

/// An observer that keeps nothing.
pub struct NoObserver;

impl<S: HybridSystem> Observer<S> for NoObserver {
    fn on_step(&mut self, _: &S, _: &S::Mode, _: &Dense) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;

/// Smallest relative tolerance, about ten machine epsilons (`10 eps = 2.22e-15`): below it
/// the error estimate is round-off (Hairer's DOPRI5 and DOP853 codes refuse such tolerances
/// too).
pub const MIN_RTOL: f64 = 2.2e-15;

/// Magnitude of a state component or rate beyond which the integration is meaningless: the
/// error norm squares scaled components, which overflows f64 near 1e154.
pub const OVERFLOW: f64 = 1e150;

fn validate(opts: &Options, t0: f64, t_end: f64) -> Result<(), SimError> {
    let bad = |what: String| Err(SimError::InvalidOption(what));
    if !(opts.rtol > 0.0 && opts.rtol.is_finite()) {
        return bad(format!("rtol = {} must be positive", opts.rtol));
    }
    if opts.rtol < MIN_RTOL {
        return bad(format!(
            "rtol = {:e} is below 10 machine epsilons ({MIN_RTOL:e}): f64 cannot deliver it",
            opts.rtol
        ));
    }
    if !(opts.atol > 0.0 && opts.atol.is_finite()) {
        return bad(format!("atol = {} must be positive", opts.atol));
    }
    if !(t_end.is_finite() && t0.is_finite() && t_end >= t0) {
        return bad(format!("time span [{t0}, {t_end}] is not a finite forward interval"));
    }
    if opts.max_step.is_some_and(|h| h.is_nan() || h <= 0.0) {
        return bad(format!("max_step = {:?} must be positive", opts.max_step));
    }
    if opts.max_steps == 0 {
        return bad("max_steps must be at least 1".into());
    }
    Ok(())
}

/// The first state component or rate beyond [`OVERFLOW`] (or not finite), as an error.
fn overflow<S: HybridSystem>(sys: &S, t: f64, y: &[f64], dy: &[f64]) -> Result<(), SimError> {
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

/// RMS norm of `v / (atol + rtol |y|)`.
fn scaled_norm(v: &[f64], y: &[f64], rtol: f64, atol: f64) -> f64 {
    let s: f64 = v.iter().zip(y).map(|(vi, yi)| (vi / (atol + rtol * yi.abs())).powi(2)).sum();
    (s / v.len() as f64).sqrt()
}

/// Hairer's starting step size (`hinit` of `dopri5.f`).
fn initial_step<F: FnMut(f64, &[f64], &mut [f64])>(
    f: &mut F,
    t0: f64,
    y0: &[f64],
    f0: &[f64],
    order: f64,
    opts: &Options,
    hmax: f64,
) -> f64 {
    let d0 = scaled_norm(y0, y0, opts.rtol, opts.atol);
    let d1 = scaled_norm(f0, y0, opts.rtol, opts.atol);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
    h0 = h0.min(hmax);
    let y1: Vec<f64> = y0.iter().zip(f0).map(|(y, f)| y + h0 * f).collect();
    let mut f1 = vec![0.0; y0.len()];
    f(t0 + h0, &y1, &mut f1);
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let d2 = scaled_norm(&diff, y0, opts.rtol, opts.atol) / h0;
    let dm = d1.max(d2);
    let h1 = if dm <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dm).powf(1.0 / order) };
    (100.0 * h0).min(h1).min(hmax)
}

/// Where guard `i` of the current step first crosses, refined on the interpolant.
struct Crossing {
    /// End of the final bracket, past the surface: the event time.
    t: f64,
    /// Start of the final bracket, before the surface.
    before: f64,
    index: usize,
}

/// ITP search (Oliveira & Takahashi, ACM TOMS 47(1), 2021) for the crossing in `[a, b]`
/// where `fa` is before the surface (or on it) and `fb` past it. Returns the final bracket
/// `(before, past)`, at most `tol` wide.
///
/// ITP interpolates like regula falsi, truncates the step towards the midpoint and projects
/// it into a shrinking window around the midpoint, so it converges superlinearly on simple
/// roots and never needs more than one evaluation beyond bisection's count, also at the
/// nearly tangent crossings of a graze where regula falsi stalls.
fn locate(
    g: &mut impl FnMut(f64) -> f64,
    dir: Direction,
    mut a: f64,
    fa: f64,
    mut b: f64,
    fb: f64,
    tol: f64,
) -> (f64, f64) {
    // Oriented so that "before" is <= 0 and "past" is > 0.
    let orient = |v: f64| match dir {
        Direction::Up => v,
        Direction::Down => -v,
    };
    let (mut fa, mut fb) = (orient(fa), orient(fb));
    let eps = 0.5 * tol;
    if b - a <= tol {
        return (a, b);
    }
    let kappa1 = 0.2 / (b - a);
    let n_max = ((b - a) / tol).log2().ceil() as i32 + 1;
    // eps 2^(n_max - j) at iteration j.
    let mut reach = eps * 2f64.powi(n_max);
    let mut j = 0;
    while b - a > tol {
        let mid = 0.5 * (a + b);
        let radius = reach - 0.5 * (b - a);
        reach *= 0.5;
        let delta = kappa1 * (b - a) * (b - a);
        let xf = (b * fa - a * fb) / (fa - fb);
        let sigma = (mid - xf).signum();
        let xt = if delta <= (mid - xf).abs() { xf + sigma * delta } else { mid };
        let mut x = if (xt - mid).abs() <= radius { xt } else { mid - sigma * radius };
        // Keep the probe strictly inside, at least a quarter tolerance from either end.
        let margin = 0.25 * tol;
        if !(x > a + margin && x < b - margin) {
            x = mid;
        }
        let fx = orient(g(x));
        if fx > 0.0 {
            b = x;
            fb = fx;
        } else {
            a = x;
            fa = fx;
        }
        j += 1;
        if j > 200 {
            break;
        }
    }
    (a, b)
}

/// For guards that keep their name across a jump, the value to compare with at restart:
/// the last value known to be before the surface.
fn carry(
    old: &[Guard],
    before: &[f64],
    at: &[f64],
    skip: Option<usize>,
    new: &[Guard],
    fresh: &[f64],
) -> Vec<f64> {
    new.iter()
        .zip(fresh)
        .map(|(g, &now)| {
            match old
                .iter()
                .enumerate()
                .find(|(j, o)| Some(*j) != skip && o.name == g.name && o.direction == g.direction)
            {
                Some((j, o)) => {
                    if o.direction.crossed(before[j], at[j]) {
                        before[j]
                    } else {
                        at[j]
                    }
                }
                None => now,
            }
        })
        .collect()
}

/// Earliest guard crossing on the sampled step (`ts` sorted, `gs` row-major, one row of guard
/// values per sample), refined by [`locate`]. Both ends of each located bracket are added as
/// samples and the scan repeated: a guard that crossed and came back between two samples (a
/// shallow dip, as of `v1` at a graze) shows up against the new samples, and its earlier
/// crossing wins.
fn first_crossing(
    guards: &[Guard],
    ts: &mut Vec<f64>,
    gs: &mut Vec<f64>,
    eval: &mut impl FnMut(f64, &mut [f64]),
    tol: f64,
    row: &mut [f64],
) -> Option<Crossing> {
    let ng = guards.len();
    let mut best: Option<Crossing> = None;
    let row = &mut row[..ng];
    for _ in 0..8 {
        let mut found: Option<Crossing> = None;
        for (i, guard) in guards.iter().enumerate() {
            let dir = guard.direction;
            let Some(j) = (0..ts.len() - 1).find(|&j| dir.crossed(gs[j * ng + i], gs[(j + 1) * ng + i]))
            else {
                continue;
            };
            if found.as_ref().is_some_and(|c| c.t <= ts[j]) {
                continue;
            }
            let mut g = |tt: f64| {
                eval(tt, &mut *row);
                row[i]
            };
            let (before, te) =
                locate(&mut g, dir, ts[j], gs[j * ng + i], ts[j + 1], gs[(j + 1) * ng + i], tol);
            if found.as_ref().is_none_or(|c| te < c.t) {
                found = Some(Crossing { t: te, before, index: i });
            }
        }
        let Some(c) = found else {
            return best;
        };
        if best.as_ref().is_some_and(|b| b.t == c.t && b.index == c.index) {
            return best;
        }
        // Both ends of the final bracket become samples, so the rescan sees this crossing
        // again on a bracket already narrower than `tol` and needs no new search.
        for tc in [c.before, c.t] {
            let pos = ts.partition_point(|&s| s < tc);
            if ts.get(pos) != Some(&tc) {
                eval(tc, &mut *row);
                ts.insert(pos, tc);
                let at = pos * ng;
                gs.splice(at..at, row.iter().copied());
            }
        }
        best = Some(c);
    }
    best
}

/// Integrates `sys` from `(t0, y0)` to `t_end`, reporting steps and events to `obs`.
pub fn simulate<S: HybridSystem, O: Observer<S>>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    opts: &Options,
    obs: &mut O,
) -> Result<Outcome<S::Mode>, SimError> {
    validate(opts, t0, t_end)?;
    let n = sys.dim();
    assert_eq!(y0.len(), n, "initial state has the wrong dimension");
    let method = opts.method;
    let q = method.error_exponent();
    let alpha = 1.0 / q - 0.75 * BETA;
    let hmax = opts.max_step.unwrap_or_else(|| sys.max_step());

    let mut stats = Stats::default();
    let mut st = Stepper::new(method, n, opts.rtol, opts.atol);
    let mut t = t0;
    let mut y = y0.to_vec();
    let mut mode = sys.initial_mode(t, &y);
    let mut guards = sys.guards(&mode);
    let mut g_prev = vec![0.0; guards.len()];
    sys.guard_values(&mode, t, &y, &mut g_prev);
    let mut f0 = vec![0.0; n];
    sys.rhs(&mode, t, &y, &mut f0);
    stats.rhs_evals += 1;
    overflow(sys, t, &y, &f0)?;
    let mut h = {
        let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| sys.rhs(&mode, tt, yy, dy);
        stats.rhs_evals += 1;
        initial_step(&mut f, t, &y, &f0, q, opts, hmax.min((t_end - t).max(f64::MIN_POSITIVE)))
    };
    let mut err_prev: f64 = 1e-4;
    // Step proposal of the last step with non-trivial dynamics: a mode whose flow is exactly
    // polynomial (a held body) lets the proposal grow to `hmax`, which must not carry over
    // into the next mode.
    let mut h_active = h;
    let mut last_rejected = false;
    let mut next_bp = sys.next_breakpoint(t);
    let mut restart = false;
    let mut last_event_t = f64::NEG_INFINITY;
    let mut burst = 0u32;
    let m = opts.guard_samples;
    let mut samples_t: Vec<f64> = Vec::with_capacity(m + 4);
    let mut samples_g: Vec<f64> = Vec::new();
    let mut ybuf = vec![0.0; n];
    // Guard value buffers; no mode has more than a few guards.
    let mut gbuf = vec![0.0; 16];
    let mut g_end = vec![0.0; 8];
    let mut g_row = vec![0.0; 8];
    let mut steps_taken: u64 = 0;

    // Applies the jump of guard `index` at the current (t, y); updates the mode bookkeeping.
    macro_rules! fire {
        ($index:expr, $before:expr, $at:expr) => {{
            let index: usize = $index;
            let old_guards = guards;
            let jump = sys.jump(&mode, index, t, &mut y);
            let name = old_guards[index].name;
            if let Some(kind) = jump.kind {
                *stats.events.entry(kind).or_insert(0) += 1;
                obs.on_event(&Event { t, kind, guard: name, y: y.clone() });
                if t - last_event_t <= opts.zeno_window {
                    burst += 1;
                    if burst > opts.zeno_events {
                        return Err(SimError::Chattering {
                            t,
                            guard: name,
                            events: burst,
                            window: opts.zeno_window,
                        });
                    }
                } else {
                    burst = 0;
                }
                last_event_t = t;
            }
            mode = jump.mode;
            guards = sys.guards(&mode);
            let mut fresh = vec![0.0; guards.len()];
            sys.guard_values(&mode, t, &y, &mut fresh);
            // The guard just handled never carries over: it starts on its far side.
            g_prev = carry(old_guards, $before, $at, Some(index), guards, &fresh);
            sys.rhs(&mode, t, &y, &mut f0);
            stats.rhs_evals += 1;
            restart = true;
        }};
    }

    loop {
        // Restart check: a guard whose carried value and current value differ fires now.
        while restart {
            restart = false;
            let ng = guards.len();
            if gbuf.len() < ng {
                gbuf.resize(ng, 0.0);
            }
            sys.guard_values(&mode, t, &y, &mut gbuf[..ng]);
            let now = gbuf[..ng].to_vec();
            if let Some(i) = (0..ng).find(|&i| guards[i].direction.crossed(g_prev[i], now[i])) {
                let before = g_prev.clone();
                fire!(i, &before, &now);
            } else {
                g_prev.copy_from_slice(&now);
            }
        }
        if t >= t_end {
            return Ok(Outcome { t, y, mode, stop: StopReason::EndTime, stats });
        }
        if steps_taken >= opts.max_steps {
            return Err(SimError::TooManySteps { t, max_steps: opts.max_steps });
        }
        steps_taken += 1;

        let t_stop = t_end.min(next_bp);
        let mut hs = h.min(hmax);
        let mut lands = false;
        if t + 1.01 * hs >= t_stop {
            hs = t_stop - t;
            lands = true;
        }
        let hmin = 16.0 * f64::EPSILON * t.abs().max(1e-3);
        if hs < hmin && !lands {
            overflow(sys, t, &y, &f0)?;
            return Err(SimError::StepSizeTooSmall { t, h: hs });
        }

        let err = {
            let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| sys.rhs(&mode, tt, yy, dy);
            st.step(&mut f, t, &y, &f0, hs)
        };
        if !err.is_finite() || err > 1.0 {
            stats.rejected_steps += 1;
            let fac = if err.is_finite() { (SAFETY * err.powf(-alpha)).max(FAC_MIN) } else { FAC_MIN };
            h = hs * fac;
            last_rejected = true;
            if !err.is_finite() && hs <= hmin {
                overflow(sys, t, &y, &f0)?;
                return Err(SimError::NonFinite { t });
            }
            continue;
        }
        stats.accepted_steps += 1;
        let fac = if err == 0.0 {
            FAC_MAX
        } else {
            (SAFETY * err.powf(-alpha) * err_prev.powf(BETA)).clamp(FAC_MIN, FAC_MAX)
        };
        let h_next = if last_rejected { hs * fac.min(1.0) } else { hs * fac };
        if err > 0.0 {
            h_active = h_next;
        }
        err_prev = err.max(1e-4);
        last_rejected = false;
        {
            let mut f = |tt: f64, yy: &[f64], dy: &mut [f64]| sys.rhs(&mode, tt, yy, dy);
            st.build_dense(&mut f, &y);
        }
        let t1 = if lands { t_stop } else { t + hs };
        if !st.y1.iter().all(|v| v.is_finite()) {
            overflow(sys, t1, &st.y1, &st.f1)?;
            return Err(SimError::NonFinite { t: t1 });
        }

        // Guard sampling on [t, t1]: ends, `m` interior points, then refinement.
        let ng = guards.len();
        g_end.resize(ng, 0.0);
        sys.guard_values(&mode, t1, &st.y1, &mut g_end[..ng]);
        let crossing = if ng == 0 {
            None
        } else {
            samples_t.clear();
            samples_g.clear();
            samples_t.push(t);
            samples_g.extend_from_slice(&g_prev);
            for j in 1..=m {
                let ts = t + hs * j as f64 / (m + 1) as f64;
                st.dense.eval(ts, &mut ybuf);
                sys.guard_values(&mode, ts, &ybuf, &mut gbuf[..ng]);
                samples_t.push(ts);
                samples_g.extend_from_slice(&gbuf[..ng]);
            }
            samples_t.push(t1);
            samples_g.extend_from_slice(&g_end[..ng]);
            let dense = &st.dense;
            let mut eval = |tt: f64, out: &mut [f64]| {
                dense.eval(tt, &mut ybuf);
                sys.guard_values(&mode, tt, &ybuf, out);
            };
            let tol = opts.event_tol.max(4.0 * f64::EPSILON * t1.abs());
            g_row.resize(ng, 0.0);
            first_crossing(guards, &mut samples_t, &mut samples_g, &mut eval, tol, &mut g_row)
        };

        match crossing {
            Some(c) => {
                // Truncate the step at the event: the state there comes from the interpolant,
                // so the guards see exactly the values the location found. The observer gets
                // the step up to the last instant known to be before the surface; the final
                // bracket (under `event_tol` wide) belongs to the next mode.
                st.dense.t_end = c.before;
                if obs.on_step(sys, &mode, &st.dense).is_break() {
                    stats.rhs_evals += st.rhs_evals;
                    st.dense.eval(c.t, &mut y);
                    return Ok(Outcome { t: c.t, y, mode, stop: StopReason::Observer, stats });
                }
                t = c.t;
                st.dense.eval(t, &mut y);
                let mut at = vec![0.0; ng];
                sys.guard_values(&mode, t, &y, &mut at);
                let before = g_prev.clone();
                stats.rhs_evals += st.rhs_evals;
                st.rhs_evals = 0;
                fire!(c.index, &before, &at);
                h = h_next.min(h_active);
            }
            None => {
                if obs.on_step(sys, &mode, &st.dense).is_break() {
                    stats.rhs_evals += st.rhs_evals;
                    return Ok(Outcome { t: t1, y: st.y1.clone(), mode, stop: StopReason::Observer, stats });
                }
                t = t1;
                y.copy_from_slice(&st.y1);
                f0.copy_from_slice(&st.f1);
                g_prev.copy_from_slice(&g_end[..ng]);
                if lands && t_stop == next_bp && t < t_end {
                    let new_mode = sys.mode_after_breakpoint(&mode, t);
                    if new_mode != mode {
                        mode = new_mode;
                        let new_guards = sys.guards(&mode);
                        if new_guards != guards {
                            let mut fresh = vec![0.0; new_guards.len()];
                            sys.guard_values(&mode, t, &y, &mut fresh);
                            g_prev = carry(guards, &g_prev, &g_prev, None, new_guards, &fresh);
                            guards = new_guards;
                        }
                        sys.rhs(&mode, t, &y, &mut f0);
                        stats.rhs_evals += 1;
                        restart = true;
                    }
                    next_bp = sys.next_breakpoint(t);
                }
                stats.rhs_evals += st.rhs_evals;
                st.rhs_evals = 0;
                if !lands {
                    h = h_next;
                } else {
                    h = h_next.max(h);
                }
            }
        }
        if next_bp <= t {
            next_bp = sys.next_breakpoint(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::Jump;

    /// Recording observer.
    #[derive(Default)]
    struct Log {
        events: Vec<Event>,
    }

    impl<S: HybridSystem> Observer<S> for Log {
        fn on_step(&mut self, _: &S, _: &S::Mode, _: &Dense) -> ControlFlow<()> {
            ControlFlow::Continue(())
        }
        fn on_event(&mut self, e: &Event) {
            self.events.push(e.clone());
        }
    }

    /// A ball dropped from height 1 m on a floor with restitution `e`.
    struct Ball {
        e: f64,
    }
    const G: f64 = 9.81;
    static FLOOR: [Guard; 1] = [Guard { name: "floor", direction: Direction::Down }];

    impl HybridSystem for Ball {
        type Mode = ();
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, _: &(), _: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = y[1];
            dy[1] = -G;
        }
        fn guards(&self, _: &()) -> &'static [Guard] {
            &FLOOR
        }
        fn guard_values(&self, _: &(), _: f64, y: &[f64], out: &mut [f64]) {
            out[0] = y[0];
        }
        fn jump(&self, _: &(), _: usize, _: f64, y: &mut [f64]) -> Jump<()> {
            y[1] *= -self.e;
            Jump { mode: (), kind: Some("bounce") }
        }
        fn initial_mode(&self, _: f64, _: &[f64]) {}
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
            Jump { mode: (), kind: Some("hit") }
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
        assert!(matches!(&err, SimError::InvalidOption(m) if m.contains("10 machine epsilons")), "{err:?}");
    }

    #[test]
    fn runaway_state_names_what_grew() {
        let err = simulate(&Ball { e: 0.8 }, 0.0, &[1.0, 1e200], 1.0, &Options::default(), &mut NoObserver)
            .unwrap_err();
        assert_eq!(err, SimError::Overflow { t: 0.0, what: "state component 1".into(), value: 1e200 });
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
            Jump { mode: m + 1, kind: Some(kind) }
        }
        fn initial_mode(&self, _: f64, _: &[f64]) -> u8 {
            0
        }
    }

    #[test]
    fn simultaneous_events_fire_once_each_in_order() {
        let mut log = Log::default();
        simulate(&Twin, 0.0, &[0.0], 1.0, &Options::default(), &mut log).unwrap();
        let kinds: Vec<_> = log.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, ["a", "b"]);
        assert!(log.events.iter().all(|e| (e.t - 0.5).abs() < 1e-12));
    }
}

//! Steady state: transient length, steady mean speed and periodicity, from the
//! stroboscopic map.
//!
//! The run is sampled at `t_k = k T` (`T` the excitation period): the body position
//! `x_k = x1(t_k)` and the *relative state* `S_k` (the components that repeat in a periodic
//! motion: `v1`, and for the solenoid robot `x2 - x1`, `v2`). After each sample:
//!
//! ```text
//! periodic, period nT:  |S_(k-j) - S_(k-j-n)|_i <= state_tol * scale_i   for j = 0 .. K-1
//!                       (smallest n <= max_multiple; scale_i = max_k |S_k,i|, at least 1e-9)
//! mean converged:       |u_(k-j) - u_(k-j-1)| <= tol * |u_k|             for j = 0 .. K-1,
//!                       u_k = (x_k - x_(k-1)) / T  (the per-period mean speed)
//! ```
//!
//! Minimal period. A decaying deviation that rotates (complex multipliers) can make a
//! multiple of the period pass the test before the period itself. So when `n` passes, each
//! proper divisor `m` of `n` must be decided too: it is the period once it passes the same
//! test; it is ruled out once its residual stays above `SEPARATION * state_tol * scale_i`
//! (in some component) for `K` consecutive samples, i.e. the points `m` periods apart are
//! distinct. Sampling goes on until every divisor is decided (at most `K * max_multiple`
//! periods; then `n` stands). For a genuine period-`n` motion the divisors are usually ruled
//! out on the very samples that accepted `n`, so this costs nothing there.
//!
//! The run stops at the periodic decision, or `K * max_multiple` periods after the
//! mean speed converged without the states repeating (then: not periodic), or at the time
//! limit. The transient ends at the first sample of the window that satisfied the test; the
//! steady mean speed is `(x_k - x_(k-n)) / (nT)` for period-n motion, else the mean over the
//! last `K` periods (converged) or over the last half of the run (time limit).
//! Speed and acceleration extrema are those of the dense output over the steady window only
//! ([`crate::extrema`]).
//!
//! Energy over the steady motion: from the state at the last stroboscopic sample the run is
//! continued, with the [`crate::energy`] account, over one steady period `nT` (periodic) or
//! `K` periods (otherwise); its mean input power `W_in / (nT)`, cost of transport
//! `W_in / (M_g g |Δx1|)` and speed per input power `steady_mean_speed / mean power` are the
//! steady ones; where the net work is round-off of a lossless exchange
//! ([`crate::energy::NO_NET_INPUT`] of the gross work `∫ |P_in| dt`) the motion takes no net
//! input power, and the last two are none. (The continuation is not part of the search: its steps are not counted in
//! the statistics, and the search's inner loop carries no energy account.)

use crate::extrema::Extrema;
use std::collections::BTreeMap;
use std::ops::ControlFlow;

use crate::driver::{Event, NoObserver, Observer, Options, Segment, Stats};
use crate::energy::{Meter, Metered};
use crate::error::SimError;
use crate::events::{EventClass, EventKind};
use crate::hybrid::HybridSystem;
use crate::model::{Model, Robot};
use crate::registry::with_robot;
use crate::solve::simulate;

/// Settings of the steady-state search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyOptions {
    /// Relative tolerance on the per-period mean speed.
    pub tol: f64,
    /// Consecutive periods `K` the tests must hold for.
    pub periods: usize,
    /// Relative tolerance on the stroboscopic relative state.
    pub state_tol: f64,
    /// Largest period multiple `n` looked for.
    pub max_multiple: usize,
    /// Time limit, s.
    pub t_max: f64,
    /// Stop as soon as the motion is classified (else run to `t_max`, classify at the first
    /// detection and measure over everything after it).
    pub stop_early: bool,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        SteadyOptions {
            tol: 1e-6,
            periods: 5,
            state_tol: 1e-6,
            max_multiple: 8,
            t_max: 100.0,
            stop_early: true,
        }
    }
}

/// How the steady motion repeats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Periodicity {
    /// The stroboscopic map repeats every `n` periods.
    Periodic(usize),
    /// The mean speed converged but the states did not repeat within `max_multiple` periods.
    NotPeriodic,
    /// Neither test held before the time limit.
    Undecided,
}

impl Periodicity {
    /// `period-n`, `not periodic` or `undecided`.
    pub fn label(&self) -> String {
        match self {
            Periodicity::Periodic(n) => format!("period-{n}"),
            Periodicity::NotPeriodic => "not periodic".into(),
            Periodicity::Undecided => "undecided".into(),
        }
    }
}

/// Result of a steady-state search.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// What the motion settled into.
    pub periodicity: Periodicity,
    /// Whether the mean speed converged (always true for a periodic motion).
    pub converged: bool,
    /// End of the transient, s.
    pub transient_s: f64,
    /// Mean speed of the steady motion, m/s.
    pub steady_mean_speed_m_s: f64,
    /// Least body speed over the steady window, m/s.
    pub min_speed_m_s: f64,
    /// Greatest body speed over it, m/s.
    pub max_speed_m_s: f64,
    /// Least body acceleration over it, m/s^2.
    pub min_accel_m_s2: f64,
    /// Greatest body acceleration over it, m/s^2.
    pub max_accel_m_s2: f64,
    /// Events per excitation period in the steady window, by kind.
    pub events_per_period: BTreeMap<EventKind, f64>,
    /// Simulated time, s.
    pub t_end_s: f64,
    /// Work counters of the search.
    pub stats: Stats,
    /// Stroboscopic samples `(t_k, state)` kept when asked for (bifurcation diagrams).
    pub strobe: Vec<(f64, Vec<f64>)>,
    /// State at the last stroboscopic sample `t = k T` (a start in phase with the forcing,
    /// to continue the attractor from).
    pub strobe_state: Vec<f64>,
    /// Mean input power over the steady motion (see the module doc), W.
    pub steady_mean_input_power_w: f64,
    /// Cost of transport over the steady motion (`None`: it does not move, or takes no net
    /// input power).
    pub steady_cost_of_transport: Option<f64>,
    /// The steady motion takes no net input power: its mean input power is round-off of a
    /// lossless exchange (see [`crate::energy::NO_NET_INPUT`]), and the cost of transport and
    /// speed per power are none.
    pub steady_no_net_input_power: bool,
}

/// A divisor `m` of an accepted period `n` is ruled out when its stroboscopic residual stays
/// above this many `state_tol` (relative to the component's scale) for `K` samples.
pub const SEPARATION: f64 = 100.0;

/// A period that passed the test while a divisor of it is still undecided.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    n: usize,
    window_start: usize,
    accepted_at: usize,
}

impl SteadyState {
    /// Steady mean speed per mean input power, m/J (`None`: no net input power).
    pub fn speed_per_power_m_per_j(&self) -> Option<f64> {
        (!self.steady_no_net_input_power && self.steady_mean_input_power_w != 0.0)
            .then(|| self.steady_mean_speed_m_s / self.steady_mean_input_power_w)
    }

    /// Events of `class` per excitation period in the steady window.
    pub fn per_period(&self, class: EventClass) -> f64 {
        // From +0.0, so that no events gives 0, not -0.
        self.events_per_period.iter().filter(|(k, _)| k.class() == class).fold(0.0, |sum, (_, n)| sum + n)
    }

    /// Events per period by kind name (as `steady.json` lists them).
    pub fn events_per_period_by_name(&self) -> BTreeMap<&'static str, f64> {
        self.events_per_period.iter().map(|(k, n)| (k.name(), *n)).collect()
    }
}

/// Observer of a steady-state search.
struct Stroboscope<'r, R: Robot> {
    robot: &'r R,
    opts: SteadyOptions,
    period: f64,
    next_k: u64,
    x: Vec<f64>,
    rel: Vec<Vec<f64>>,
    scale: Vec<f64>,
    /// Per period: the extrema of `v1` and `a1` over it.
    extrema: Vec<Extrema>,
    events: Vec<(f64, EventKind)>,
    decided: Option<(Periodicity, usize, usize)>,
    candidate: Option<Candidate>,
    converged_at: Option<usize>,
    /// Full state at the last stroboscopic sample.
    last: Vec<f64>,
    y: Vec<f64>,
}

impl<R: Robot> Stroboscope<'_, R> {
    fn u(&self, k: usize) -> f64 {
        (self.x[k] - self.x[k - 1]) / self.period
    }

    /// Largest relative residual `|S_i - S_(i-n)|_c / scale_c` over the components.
    fn residual(&self, i: usize, n: usize) -> f64 {
        let (a, b) = (&self.rel[i], &self.rel[i - n]);
        a.iter().zip(b).zip(&self.scale).map(|((a, b), s)| (a - b).abs() / s).fold(0.0, f64::max)
    }

    /// Whether the last `K` samples up to `k` repeat with period `n` (to `state_tol`).
    fn repeats(&self, k: usize, n: usize) -> bool {
        let kk = self.opts.periods;
        k + 1 >= kk + n
            && (0..kk).all(|j| {
                let (a, b) = (&self.rel[k - j], &self.rel[k - j - n]);
                a.iter().zip(b).zip(&self.scale).all(|((a, b), s)| (a - b).abs() <= self.opts.state_tol * s)
            })
    }

    /// Whether the last `K` samples up to `k` are `m` periods apart from distinct points.
    fn separated(&self, k: usize, m: usize) -> bool {
        let kk = self.opts.periods;
        k + 1 >= kk + m && (0..kk).all(|j| self.residual(k - j, m) > SEPARATION * self.opts.state_tol)
    }

    /// Decides an accepted period `n` against its proper divisors at sample `k`: the smallest
    /// divisor that repeats, or `n` once every divisor is ruled out or the budget is spent;
    /// `None` while some divisor is undecided.
    fn minimal_period(&self, k: usize, c: Candidate) -> Option<(Periodicity, usize, usize)> {
        let kk = self.opts.periods;
        let divisors = (1..c.n).filter(|m| c.n % m == 0);
        if let Some(m) = divisors.clone().find(|&m| self.repeats(k, m)) {
            return Some((Periodicity::Periodic(m), k + 1 - kk - m, m));
        }
        let budget_spent = k >= c.accepted_at + kk * self.opts.max_multiple;
        (budget_spent || divisors.into_iter().all(|m| self.separated(k, m))).then_some((
            Periodicity::Periodic(c.n),
            c.window_start,
            c.n,
        ))
    }

    /// Tests after sample `k`; sets `decided` to (periodicity, window start, n).
    fn decide(&mut self) {
        let k = self.rel.len() - 1;
        let kk = self.opts.periods;
        if let Some(c) = self.candidate {
            self.decided = self.minimal_period(k, c);
            return;
        }
        if let Some(n) = (1..=self.opts.max_multiple).find(|&n| self.repeats(k, n)) {
            let c = Candidate { n, window_start: k + 1 - kk - n, accepted_at: k };
            self.decided = self.minimal_period(k, c);
            if self.decided.is_none() {
                self.candidate = Some(c);
            }
            return;
        }
        if self.converged_at.is_none() && k > kk {
            let uk = self.u(k).abs();
            if (0..kk).all(|j| (self.u(k - j) - self.u(k - j - 1)).abs() <= self.opts.tol * uk) {
                self.converged_at = Some(k);
            }
        }
        if let Some(c) = self.converged_at {
            if k >= c + kk * self.opts.max_multiple {
                self.decided = Some((Periodicity::NotPeriodic, c - kk, kk));
            }
        }
    }
}

impl<R: Robot> Observer<R> for Stroboscope<'_, R> {
    fn on_step(&mut self, _: &R, _: &<R as HybridSystem>::Mode, dense: &impl Segment) -> ControlFlow<()> {
        let t1 = dense.t1();
        // The step's pieces in each period it touches.
        let (mut a, mut p) = (dense.t0(), (dense.t0() / self.period) as usize);
        loop {
            let b = t1.min((p + 1) as f64 * self.period);
            while self.extrema.len() <= p {
                self.extrema.push(Extrema::new(self.period));
            }
            self.extrema[p].over(dense, a, b);
            if b >= t1 {
                break;
            }
            (a, p) = (b, p + 1);
        }
        loop {
            let tk = self.next_k as f64 * self.period;
            if tk > t1 {
                break;
            }
            dense.eval(tk, &mut self.y);
            let rel = self.robot.relative_state(&self.y);
            for (s, r) in self.scale.iter_mut().zip(&rel) {
                *s = s.max(r.abs());
            }
            self.x.push(self.y[0]);
            self.rel.push(rel);
            self.last.copy_from_slice(&self.y);
            self.next_k += 1;
            if self.decided.is_none() {
                self.decide();
                if self.decided.is_some() && self.opts.stop_early {
                    return ControlFlow::Break(());
                }
            }
        }
        ControlFlow::Continue(())
    }

    fn on_event(&mut self, e: &Event) {
        self.events.push((e.t, e.kind));
    }
}

/// Runs `robot` from `y0` (at rest when `None`) until its motion is steady or `t_max` is
/// reached. With `keep_strobe`, the stroboscopic samples of the steady window are returned.
pub fn steady_state<R: Robot>(
    robot: &R,
    y0: Option<&[f64]>,
    opts: &Options,
    sopts: &SteadyOptions,
    keep_strobe: bool,
) -> Result<SteadyState, SimError> {
    let bad = |option, value: &dyn std::fmt::Display, expected| {
        Err(SimError::InvalidOption { option, value: value.to_string(), expected })
    };
    if !(sopts.t_max > 0.0 && sopts.t_max.is_finite()) {
        return bad("t_max", &sopts.t_max, "a finite number > 0");
    }
    if sopts.periods == 0 {
        return bad("periods", &0, "at least 1");
    }
    let period = robot.excitation().period();
    let n = robot.dim();
    let nrel = robot.relative_state(&vec![0.0; n]).len();
    let mut obs = Stroboscope {
        robot,
        opts: *sopts,
        period,
        next_k: 0,
        x: Vec::new(),
        rel: Vec::new(),
        scale: vec![1e-9; nrel],
        extrema: Vec::new(),
        events: Vec::new(),
        decided: None,
        candidate: None,
        converged_at: None,
        last: vec![0.0; n],
        y: vec![0.0; n],
    };
    let start = y0.map_or_else(|| robot.rest_state(), <[f64]>::to_vec);
    let out = simulate(robot, 0.0, &start, sopts.t_max, opts, &mut obs)?;
    let k_last = obs.x.len().saturating_sub(1);
    let (periodicity, converged, window_start, speed) = match obs.decided {
        Some((p @ Periodicity::Periodic(m), start, _)) => {
            (p, true, start, (obs.x[k_last] - obs.x[k_last - m]) / (m as f64 * period))
        }
        Some((p, start, kk)) => (p, true, start, (obs.x[k_last] - obs.x[k_last - kk]) / (kk as f64 * period)),
        None => {
            // Time limit: the last half of the run, in whole periods.
            let half = (k_last / 2).max(1).min(k_last);
            let start = k_last - half;
            let speed = if half > 0 {
                (obs.x[k_last] - obs.x[start]) / (half as f64 * period)
            } else {
                out.y[0] / out.t
            };
            (Periodicity::Undecided, false, start, speed)
        }
    };
    let transient_s = window_start as f64 * period;
    let steady_periods = (k_last - window_start).max(1) as f64;
    let mut ext = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for e in obs.extrema.iter().take(k_last.max(1)).skip(window_start) {
        ext = [ext[0].min(e.speed.0), ext[1].max(e.speed.1), ext[2].min(e.accel.0), ext[3].max(e.accel.1)];
    }
    let t_window_end = k_last as f64 * period;
    let mut counts: BTreeMap<EventKind, u64> = BTreeMap::new();
    for &(t, kind) in &obs.events {
        if t >= transient_s && t < t_window_end {
            *counts.entry(kind).or_insert(0) += 1;
        }
    }
    let events_per_period = counts.into_iter().map(|(k, c)| (k, c as f64 / steady_periods)).collect();
    let energy_periods = match periodicity {
        Periodicity::Periodic(m) => m,
        _ => sopts.periods,
    };
    let energy =
        steady_energy(robot, k_last as f64 * period, &obs.last, energy_periods as f64 * period, opts)?;
    let strobe = if keep_strobe {
        (window_start..=k_last).map(|k| (k as f64 * period, obs.rel[k].clone())).collect()
    } else {
        Vec::new()
    };
    Ok(SteadyState {
        periodicity,
        converged,
        transient_s,
        steady_mean_speed_m_s: speed,
        min_speed_m_s: ext[0],
        max_speed_m_s: ext[1],
        min_accel_m_s2: ext[2],
        max_accel_m_s2: ext[3],
        events_per_period,
        t_end_s: out.t,
        stats: out.stats,
        strobe,
        strobe_state: obs.last,
        steady_mean_input_power_w: energy.mean_input_power_w,
        steady_cost_of_transport: energy.cost_of_transport,
        steady_no_net_input_power: !energy.has_net_input(),
    })
}

/// The energy account of the run from `(t0, y0)` over `span` (the steady window's
/// continuation, see the module doc).
fn steady_energy<R: Robot>(
    robot: &R,
    t0: f64,
    y0: &[f64],
    span: f64,
    opts: &Options,
) -> Result<crate::energy::EnergySummary, SimError> {
    let mut meter = Meter::new(robot, t0, y0, None);
    let out =
        simulate(robot, t0, y0, t0 + span, opts, &mut Metered { inner: &mut NoObserver, meter: &mut meter })?;
    Ok(meter.finish(robot, out.t, &out.y))
}

/// Observer of [`stroboscope`].
struct Strobe<'r, R: Robot> {
    robot: &'r R,
    period: f64,
    skip: u64,
    next_k: u64,
    samples: Vec<Vec<f64>>,
    last: Vec<f64>,
    y: Vec<f64>,
}

impl<R: Robot> Observer<R> for Strobe<'_, R> {
    fn on_step(&mut self, _: &R, _: &<R as HybridSystem>::Mode, dense: &impl Segment) -> ControlFlow<()> {
        loop {
            let tk = self.next_k as f64 * self.period;
            if tk > dense.t1() {
                return ControlFlow::Continue(());
            }
            if self.next_k >= self.skip {
                dense.eval(tk, &mut self.y);
                self.samples.push(self.robot.relative_state(&self.y));
                self.last.copy_from_slice(&self.y);
            }
            self.next_k += 1;
        }
    }
}

/// Stroboscopic map for a bifurcation diagram: from `y0` (at rest when `None`), discards
/// `skip` periods, then returns the relative state at the next `count` instants `t = kT`
/// and the full state at the last of them (to continue the attractor from).
pub fn stroboscope<R: Robot>(
    robot: &R,
    y0: Option<&[f64]>,
    opts: &Options,
    skip: usize,
    count: usize,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError> {
    let period = robot.excitation().period();
    let start = y0.map_or_else(|| robot.rest_state(), <[f64]>::to_vec);
    let n = start.len();
    let mut obs = Strobe {
        robot,
        period,
        skip: skip as u64,
        next_k: 0,
        samples: Vec::with_capacity(count),
        last: start.clone(),
        y: vec![0.0; n],
    };
    let t_end = (skip + count.max(1) - 1) as f64 * period;
    simulate(robot, 0.0, &start, t_end, opts, &mut obs)?;
    Ok((obs.samples, obs.last))
}

/// Steady states of a built model. These sample the stroboscopic map at `t = kT` from
/// `t = 0`: without a state `y0` they start from the model's state at `t = 0`, its
/// `initial.*` state if given (else at rest), and refuse a start time `initial.t_s` other
/// than 0.
impl Model {
    /// Steady-state search from `y0` (the model's start when `None`; see [`steady_state`]).
    pub fn steady(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        sopts: &SteadyOptions,
        keep_strobe: bool,
    ) -> Result<SteadyState, SimError> {
        let start = self.start_at_zero(y0)?;
        with_robot!(self, r => steady_state(r, start.as_deref(), opts, sopts, keep_strobe))
    }

    /// `count` stroboscopic samples after `skip` periods from `y0` (the model's start when
    /// `None`; see [`stroboscope`]).
    pub fn stroboscope(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        skip: usize,
        count: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError> {
        let start = self.start_at_zero(y0)?;
        with_robot!(self, r => stroboscope(r, start.as_deref(), opts, skip, count))
    }

    /// The state at `t = 0` to start from: `y0`, else the `initial.*` state (`None`: at rest);
    /// an `initial.t_s` other than 0 is an error.
    pub fn start_at_zero(&self, y0: Option<&[f64]>) -> Result<Option<Vec<f64>>, SimError> {
        match (y0, self.given_start()) {
            (Some(y), _) => Ok(Some(y.to_vec())),
            (None, None) => Ok(None),
            (None, Some(start)) if start.t == 0.0 => Ok(Some(start.y.clone())),
            (None, Some(start)) => Err(SimError::InvalidOption {
                option: crate::initial::T0.path,
                value: start.t.to_string(),
                expected: "0 for a steady-state study (its stroboscope samples t = kT from t = 0; \
                           the initial.* state applies there)",
            }),
        }
    }
}

//! Running a robot model and summarising the motion.
//!
//! A run covers `[t0, t0 + t_end]` from its start ([`crate::initial::Start`]: at rest at
//! `t0 = 0` unless the `initial.*` keys say otherwise); below, `x1(t_end)` is the state at its
//! end, and the displacements and times are counted from `t0`.
//!
//! [`Recorder`] observes a run: it samples the dense output at a uniform rate (or at given
//! times, [`run_at`]) into a [`Sink`] (which may keep the samples, as [`run`] does, or write
//! them out as they come, as `vibrobot run` does), passes the events on, and tracks the
//! figures of the summary:
//!
//! ```text
//! mean_speed        = x1(t_end) / t_end
//! steady_mean_speed = (x1(t_end) - x1(t_s)) / (t_end - t_s),  t_s = t_end - n T,
//!                     n = max(1, floor(t_end / (2T)))  (the last half, whole periods)
//! min/max speed, min/max acceleration: of the dense output of every step ([`crate::extrema`]),
//!                     with the samples (a1 from the mode's RHS)
//! min_normal_load   = min of W(t) over [0, t_end], exact where W is a function of time
//!                     alone; where it depends on the state (the DC motor), [`LoadWatch`]
//! first_lift_off    = where W first falls through zero: the first `lift_off` event where
//!                     the ground watches W (t0 for a robot in the air from the start), else
//!                     the closed form of W, or [`LoadWatch`]
//! airborne_fraction = time between `lift_off` and `landing` events / t_end (in flight only)
//! energy            = the balance of [`crate::energy`]: input work, losses, stored energy
//! ```

use std::ops::ControlFlow;

use crate::ground;

use crate::driver::{Event, Observer, Options, Segment, Stats};
use crate::energy::{EnergySample, EnergySummary, Meter, Metered};
use crate::error::SimError;
use crate::extrema::Extrema;
use crate::hybrid::HybridSystem;
use crate::initial::Start;
use crate::model::{Model, Robot};
use crate::registry::with_robot;
use crate::sensitivity::{
    parameter_sensitivity, parameter_sensitivity_at, Parameter, ParameterSensitivity, SampledSensitivity,
};
use crate::solve::simulate;

/// Uniform samples of a run: `t`, each state component, and the body acceleration `a1`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    /// Names of the state components (the columns of `y`).
    pub names: Vec<&'static str>,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// `y[i][k]`: component `i` at sample `k`.
    pub y: Vec<Vec<f64>>,
    /// Body acceleration `a1` at each sample, m/s^2 (from the mode's right-hand side).
    pub a1: Vec<f64>,
}

impl Trajectory {
    /// A trajectory with these component names and no samples.
    pub fn empty(names: &[&'static str]) -> Self {
        Trajectory { names: names.to_vec(), y: vec![Vec::new(); names.len()], ..Default::default() }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Column of a named state component (`"x1"`, `"v1"`, ...).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| *n == name).map(|i| self.y[i].as_slice())
    }
}

/// Figures of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Simulated time, s (the run's span, from its start `t0`).
    pub t_end_s: f64,
    /// `x1` at the end less `x1(t0)`, m.
    pub final_displacement_m: f64,
    /// The final displacement over `t_end_s`, m/s.
    pub mean_speed_m_s: f64,
    /// Mean speed over the steady window (the last half, in whole periods), m/s.
    pub steady_mean_speed_m_s: f64,
    /// Start of the steady-speed window, s (a time, `t0` and after).
    pub steady_window_start_s: f64,
    /// Least body speed, m/s (of the dense output, see [`crate::extrema`]).
    pub min_speed_m_s: f64,
    /// Greatest body speed, m/s.
    pub max_speed_m_s: f64,
    /// Least body acceleration, m/s^2.
    pub min_accel_m_s2: f64,
    /// Greatest body acceleration, m/s^2.
    pub max_accel_m_s2: f64,
    /// The state at the end, `t0 + t_end_s`.
    pub final_state: Vec<f64>,
    /// Work counters and the method that ran.
    pub stats: Stats,
    /// The figures of the contact with the floor (`None`: a run of another engine).
    pub ground: Option<GroundSummary>,
    /// The energy balance (`None`: a run of another engine).
    pub energy: Option<EnergySummary>,
}

/// The figures of a lumped run's contact with the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundSummary {
    /// Minimum of the normal load `W(t)` over the run, N (negative: the robot would lift off).
    pub min_normal_load_n: f64,
    /// When `W` first falls through zero, s (`None`: never).
    pub first_lift_off_s: Option<f64>,
    /// Share of the run spent off the floor (`None`: flight not enabled).
    pub airborne_fraction: Option<f64>,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The uniform samples (empty unless kept).
    pub trajectory: Trajectory,
    /// The event log (empty unless kept).
    pub events: Vec<Event>,
    /// The summary figures.
    pub summary: Summary,
    /// The cumulative energy account at step ends, about `energy_hz` apart (empty unless
    /// asked for, see [`run_into`]).
    pub energy: Vec<EnergySample>,
}

/// What to record.
#[derive(Debug, Clone, Copy)]
pub struct RecordOptions {
    /// Uniform output rate, Hz (the summary's extrema are the dense output's, whatever it is).
    pub sample_hz: f64,
    /// Keep the samples (false: only the extrema are tracked).
    pub keep_samples: bool,
    /// Keep the event log.
    pub keep_events: bool,
}

/// Receives the uniform samples and the events of a run as they are produced (see
/// [`run_into`]), so that nothing of the trajectory need be stored.
pub trait Sink {
    /// One uniform sample: time, state and body acceleration `a1`. `Break` stops the run.
    fn sample(&mut self, t: f64, y: &[f64], a1: f64) -> ControlFlow<()>;
    /// One event, after its jump.
    fn event(&mut self, event: &Event);
}

/// The sink behind [`run`]: keeps what [`RecordOptions`] asks for in memory.
struct Keep {
    keep_samples: bool,
    keep_events: bool,
    trajectory: Trajectory,
    events: Vec<Event>,
}

impl Sink for Keep {
    fn sample(&mut self, t: f64, y: &[f64], a1: f64) -> ControlFlow<()> {
        if self.keep_samples {
            let tr = &mut self.trajectory;
            tr.t.push(t);
            for (col, yi) in tr.y.iter_mut().zip(y) {
                col.push(*yi);
            }
            tr.a1.push(a1);
        }
        ControlFlow::Continue(())
    }

    fn event(&mut self, event: &Event) {
        if self.keep_events {
            self.events.push(event.clone());
        }
    }
}

/// When a [`Recorder`] samples the dense output: `t = k dt` for `k = next, next + 1, ...`, or
/// `times[next..]`, each from the first step that reaches it (so the instant of an event, which
/// the step before it ends just short of, gives the state after the jump).
enum Times<'t> {
    Uniform { dt: f64, next: u64 },
    Given { times: &'t [f64], next: usize },
}

impl Times<'_> {
    /// The next time to sample, if any is left.
    fn peek(&self) -> Option<f64> {
        match self {
            Times::Uniform { dt, next } => Some(*next as f64 * dt),
            Times::Given { times, next } => times.get(*next).copied(),
        }
    }

    fn advance(&mut self) {
        match self {
            Times::Uniform { next, .. } => *next += 1,
            Times::Given { next, .. } => *next += 1,
        }
    }
}

/// What makes sample times unfit for a run over `[t0, t0 + t_end]` ([`check_times`]): the index of
/// the first time at fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimesFlaw {
    /// Not a finite number.
    NotFinite(usize),
    /// Not greater than the time before it.
    NotIncreasing(usize),
    /// Outside the run's span `[t0, t0 + t_end]`.
    OutsideSpan(usize),
}

impl TimesFlaw {
    /// The index of the time at fault.
    pub fn index(self) -> usize {
        match self {
            TimesFlaw::NotFinite(i) | TimesFlaw::NotIncreasing(i) | TimesFlaw::OutsideSpan(i) => i,
        }
    }

    /// What that time must be, in words.
    pub fn expected(self) -> &'static str {
        match self {
            TimesFlaw::NotFinite(_) => "a finite number",
            TimesFlaw::NotIncreasing(_) => "greater than the time before it",
            TimesFlaw::OutsideSpan(_) => "within [t0, t0 + t_end]",
        }
    }
}

/// Whether `times` can sample a run over `[t0, t0 + t_end]` ([`run_at`]): finite, increasing
/// and within the span; else the first time at fault.
pub fn check_times(times: &[f64], t0: f64, t_end: f64) -> Result<(), TimesFlaw> {
    for (i, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(TimesFlaw::NotFinite(i));
        }
        if i > 0 && t <= times[i - 1] {
            return Err(TimesFlaw::NotIncreasing(i));
        }
        if !(t0..=t0 + t_end).contains(&t) {
            return Err(TimesFlaw::OutsideSpan(i));
        }
    }
    Ok(())
}

/// Observer behind [`run_into`] and [`run_at`]: samples the dense output at a uniform rate or
/// at given times into a [`Sink`], passes the events on, and tracks the extrema and the
/// steady-window probe of the summary.
pub struct Recorder<'s> {
    times: Times<'s>,
    t_end: f64,
    probe_t: f64,
    probe_x: Option<f64>,
    sink: &'s mut dyn Sink,
    extrema: Extrema,
    first_lift_off: Option<f64>,
    /// Start of the current flight, and the time spent in finished flights.
    flight_start: Option<f64>,
    airborne_s: f64,
    y: Vec<f64>,
    dy: Vec<f64>,
}

impl<'s> Recorder<'s> {
    fn new(
        n: usize,
        t_end: f64,
        probe_t: f64,
        times: Times<'s>,
        period: f64,
        sink: &'s mut dyn Sink,
    ) -> Self {
        Recorder {
            times,
            t_end,
            probe_t,
            probe_x: None,
            sink,
            extrema: Extrema::new(period),
            first_lift_off: None,
            flight_start: None,
            airborne_s: 0.0,
            y: vec![0.0; n],
            dy: vec![0.0; n],
        }
    }
}

impl<S: HybridSystem> Observer<S> for Recorder<'_> {
    fn on_step(&mut self, sys: &S, mode: &S::Mode, dense: &impl Segment) -> ControlFlow<()> {
        let t1 = dense.t1();
        self.extrema.step(dense);
        if self.probe_x.is_none() && self.probe_t <= t1 {
            dense.eval(self.probe_t.max(dense.t0()), &mut self.y);
            self.probe_x = Some(self.y[0]);
        }
        while let Some(ts) = self.times.peek().filter(|&ts| ts <= t1 && ts <= self.t_end) {
            dense.eval(ts, &mut self.y);
            sys.rhs(mode, ts, &self.y, &mut self.dy);
            let a = self.dy[1];
            self.extrema.add(self.y[1], a);
            self.sink.sample(ts, &self.y, a)?;
            self.times.advance();
        }
        ControlFlow::Continue(())
    }

    fn on_event(&mut self, event: &Event) {
        match event.kind {
            ground::LIFT_OFF => {
                self.first_lift_off.get_or_insert(event.t);
                self.flight_start.get_or_insert(event.t);
            }
            ground::LANDING => {
                if let Some(t0) = self.flight_start.take() {
                    self.airborne_s += event.t - t0;
                }
            }
            _ => {}
        }
        self.sink.event(event);
    }
}

/// The normal load of a robot whose `W` depends on its state (the DC motor's), watched along
/// the dense output of every accepted step: the step is sampled at `n + 1` equally spaced
/// instants (`n >= 1`, at most `T / 64` apart); a sample lower than its neighbours in the
/// step (or a step end lower than its one neighbour) by less than the rise to them above
/// the lowest load so far is refined by golden-section search on its bracket to `1e-12` of
/// the bracket, in 58 shrinkings (a parabola cannot dip below the middle sample by more than that rise), and
/// the first instant where `W <= 0` is located by bisection between the last sample with
/// `W > 0` and the first one (or the refined minimum) with `W <= 0`, to `1e-13 s`. The
/// minimum is thus found to the dense output's accuracy wherever `W` is smooth and unimodal
/// between samples `T / 64` apart; a dip narrower than that can be missed.
struct LoadWatch {
    h_max: f64,
    min: f64,
    first_zero: Option<f64>,
    y: Vec<f64>,
}

impl LoadWatch {
    fn new(period: f64, n: usize) -> Self {
        LoadWatch { h_max: period / 64.0, min: f64::INFINITY, first_zero: None, y: vec![0.0; n] }
    }

    fn load<R: Robot>(&mut self, robot: &R, mode: &R::Mode, seg: &impl Segment, t: f64) -> f64 {
        seg.eval(t, &mut self.y);
        robot.normal_load(mode, t, &self.y)
    }

    /// Bisection for the first `W <= 0` in `(a, b]`, `W(a) > 0 >= W(b)`.
    fn zero<R: Robot>(&mut self, robot: &R, mode: &R::Mode, seg: &impl Segment, mut a: f64, mut b: f64) {
        while b - a > 1e-13 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if self.load(robot, mode, seg, m) > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        self.first_zero = Some(b);
    }

    fn step<R: Robot>(&mut self, robot: &R, mode: &R::Mode, seg: &impl Segment) {
        let (t0, t1) = (seg.t0(), seg.t1());
        let n = ((t1 - t0) / self.h_max).ceil().max(1.0) as usize;
        let h = (t1 - t0) / n as f64;
        let ts: Vec<f64> = (0..=n).map(|k| if k == n { t1 } else { t0 + k as f64 * h }).collect();
        let ws: Vec<f64> = ts.iter().map(|&t| self.load(robot, mode, seg, t)).collect();
        if self.first_zero.is_none() && ws[0] <= 0.0 {
            self.first_zero = Some(t0);
        }
        for k in 0..=n {
            if self.first_zero.is_none() && k > 0 && ws[k] <= 0.0 && ws[k - 1] > 0.0 {
                self.zero(robot, mode, seg, ts[k - 1], ts[k]);
            }
            let (lo, hi) = (k.saturating_sub(1), (k + 1).min(n));
            let rise = ws[lo].max(ws[hi]) - ws[k];
            let lowest = ws[k] <= ws[lo] && ws[k] <= ws[hi];
            if !lowest || ws[k] - rise >= self.min {
                self.min = self.min.min(ws[k]);
                continue;
            }
            let (t_min, w_min) = self.golden(robot, mode, seg, ts[lo], ts[hi]);
            self.min = self.min.min(w_min).min(ws[k]);
            if self.first_zero.is_none() && w_min <= 0.0 && ws[lo] > 0.0 {
                // A dip below zero between samples that stay above it.
                self.zero(robot, mode, seg, ts[lo], t_min);
            }
        }
    }

    /// Golden-section search for the minimum of `W` on `[a, b]`: `(t, W(t))`.
    fn golden<R: Robot>(
        &mut self,
        robot: &R,
        mode: &R::Mode,
        seg: &impl Segment,
        a: f64,
        b: f64,
    ) -> (f64, f64) {
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (a, b);
        let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
        let (mut wc, mut wd) = (self.load(robot, mode, seg, c), self.load(robot, mode, seg, d));
        // 58 shrinkings by 0.618 leave 1e-12 of the bracket (a fixed count: a tolerance below
        // the spacing of floating-point times would never be met).
        for _ in 0..58 {
            if wc < wd {
                (b, d, wd) = (d, c, wc);
                c = b - r * (b - a);
                wc = self.load(robot, mode, seg, c);
            } else {
                (a, c, wc) = (c, d, wd);
                d = a + r * (b - a);
                wd = self.load(robot, mode, seg, d);
            }
        }
        if wc < wd {
            (c, wc)
        } else {
            (d, wd)
        }
    }
}

/// Runs an observer with a [`LoadWatch`] beside it.
struct Watched<'w, O> {
    inner: &'w mut O,
    watch: &'w mut LoadWatch,
}

impl<R: Robot, O: Observer<R>> Observer<R> for Watched<'_, O> {
    fn on_step(&mut self, sys: &R, mode: &R::Mode, segment: &impl Segment) -> ControlFlow<()> {
        self.watch.step(sys, mode, segment);
        self.inner.on_step(sys, mode, segment)
    }

    fn on_event(&mut self, event: &Event) {
        self.inner.on_event(event);
    }
}

/// Start of the steady-speed window, from the start of the run: the last half of the run, in
/// whole periods (at least one; the whole run if it is shorter than one period).
pub fn steady_window_start(t_end: f64, period: f64) -> f64 {
    let n = (t_end / (2.0 * period)).floor().max(1.0);
    (t_end - n * period).max(0.0)
}

/// Runs `robot` from rest over `[0, t_end]`, keeping in memory what `rec` asks for.
pub fn run<R: Robot>(robot: &R, t_end: f64, opts: &Options, rec: &RecordOptions) -> Result<Run, SimError> {
    run_from(robot, &Start::rest(robot), t_end, opts, rec)
}

/// Runs `robot` from `start` over `[t0, t0 + t_end]`, keeping in memory what `rec` asks for.
pub fn run_from<R: Robot>(
    robot: &R,
    start: &Start,
    t_end: f64,
    opts: &Options,
    rec: &RecordOptions,
) -> Result<Run, SimError> {
    kept(robot, rec.keep_samples, rec.keep_events, |keep| {
        run_into(robot, start, t_end, opts, rec.sample_hz, None, keep)
    })
}

/// Runs `robot` from `start` over `[t0, t0 + t_end]`, keeping the events and the samples at
/// `times` (increasing, within that span: see [`check_times`]) instead of uniform ones: the
/// dense output there, as [`run`] samples it. The summary is [`run`]'s, its extrema taking in
/// these samples instead of the uniform ones.
pub fn run_at<R: Robot>(
    robot: &R,
    start: &Start,
    t_end: f64,
    opts: &Options,
    times: &[f64],
) -> Result<Run, SimError> {
    check_times(times, start.t, t_end).map_err(|flaw| SimError::InvalidOption {
        option: "times",
        value: format!("{} (times[{}])", times[flaw.index()], flaw.index()),
        expected: flaw.expected(),
    })?;
    kept(robot, true, true, |keep| {
        record(robot, start, t_end, opts, Times::Given { times, next: 0 }, None, keep)
    })
}

/// The run of `go` into a [`Keep`] sink, with what it kept.
fn kept<R: Robot>(
    robot: &R,
    keep_samples: bool,
    keep_events: bool,
    go: impl FnOnce(&mut Keep) -> Result<Run, SimError>,
) -> Result<Run, SimError> {
    let mut keep = Keep {
        keep_samples,
        keep_events,
        trajectory: Trajectory::empty(robot.state_names()),
        events: Vec::new(),
    };
    let summary = go(&mut keep)?.summary;
    Ok(Run { trajectory: keep.trajectory, events: keep.events, summary, energy: Vec::new() })
}

/// Runs `robot` from `start` over `[t0, t0 + t_end]`, handing the uniform samples (at
/// `sample_hz`, `t = k / sample_hz` from the first at or after `t0`) and the events to `sink`
/// as they are produced, so memory does not grow with the run length.
/// The returned [`Run`] holds the summary and the state names; its samples and events are
/// empty. If the sink stops the run, the summary describes the run up to that point.
/// `energy_hz` keeps the cumulative energy account at step ends about that often, for the
/// energy figure ([`Run::energy`]).
pub fn run_into<R: Robot>(
    robot: &R,
    start: &Start,
    t_end: f64,
    opts: &Options,
    sample_hz: f64,
    energy_hz: Option<f64>,
    sink: &mut dyn Sink,
) -> Result<Run, SimError> {
    if !(sample_hz > 0.0 && sample_hz.is_finite()) {
        return Err(SimError::InvalidOption {
            option: "sample_hz",
            value: sample_hz.to_string(),
            expected: "a finite number > 0",
        });
    }
    let dt = 1.0 / sample_hz;
    // The first k with k dt >= t0 (the quotient's rounding corrected either way).
    let mut first = (start.t / dt).ceil() as u64;
    first -= u64::from(first > 0 && (first - 1) as f64 * dt >= start.t);
    first += u64::from((first as f64 * dt) < start.t);
    record(robot, start, t_end, opts, Times::Uniform { dt, next: first }, energy_hz, sink)
}

/// [`run_into`] with its samples at `times`.
fn record<R: Robot>(
    robot: &R,
    start: &Start,
    t_end: f64,
    opts: &Options,
    times: Times<'_>,
    energy_hz: Option<f64>,
    sink: &mut dyn Sink,
) -> Result<Run, SimError> {
    let period = robot.excitation().period();
    let t_s = steady_window_start(t_end, period);
    let names = robot.state_names();
    let (t0, y0) = (start.t, &start.y[..]);
    let t1 = t0 + t_end;
    let mut recorder = Recorder::new(names.len(), t1, t0 + t_s, times, period, sink);
    if robot.ground().flies() && robot.normal_load(&robot.initial_mode(t0, y0), t0, y0) <= 0.0 {
        // Off the floor from the start (no lift-off event): it left the floor at t0.
        recorder.flight_start = Some(t0);
        recorder.first_lift_off = Some(t0);
    }
    let mut meter = Meter::new(robot, t0, y0, energy_hz.map(|hz| 1.0 / hz));
    let mut metered = Metered { inner: &mut recorder, meter: &mut meter };
    let mut watch = LoadWatch::new(period, names.len());
    let out = if robot.ground().load_from_state() {
        simulate(robot, t0, y0, t1, opts, &mut Watched { inner: &mut metered, watch: &mut watch })?
    } else {
        simulate(robot, t0, y0, t1, opts, &mut metered)?
    };
    let energy = meter.finish(robot, out.t, &out.y);
    let x_end = out.y[0];
    let x_s = if t_s <= 0.0 { y0[0] } else { recorder.probe_x.unwrap_or(x_end) };
    let steady = if t_end > t_s { (x_end - x_s) / (t_end - t_s) } else { 0.0 };
    let ground = robot.ground();
    let airborne_s = recorder.airborne_s + recorder.flight_start.map_or(0.0, |t0| out.t - t0);
    let airborne_fraction = ground.flies().then(|| if out.t > t0 { airborne_s / (out.t - t0) } else { 0.0 });
    let summary = Summary {
        t_end_s: t_end,
        final_displacement_m: x_end - y0[0],
        mean_speed_m_s: if t_end > 0.0 { (x_end - y0[0]) / t_end } else { 0.0 },
        steady_mean_speed_m_s: steady,
        steady_window_start_s: t0 + t_s,
        min_speed_m_s: recorder.extrema.speed.0,
        max_speed_m_s: recorder.extrema.speed.1,
        min_accel_m_s2: recorder.extrema.accel.0,
        max_accel_m_s2: recorder.extrema.accel.1,
        final_state: out.y,
        stats: out.stats,
        ground: Some(GroundSummary {
            min_normal_load_n: if ground.load_from_state() {
                watch.min
            } else {
                ground.load.min_over(t0, out.t)
            },
            first_lift_off_s: if ground.watches_lift() {
                recorder.first_lift_off
            } else if ground.load_from_state() {
                watch.first_zero
            } else {
                ground.load.first_zero(t0, out.t)
            },
            airborne_fraction,
        }),
        energy: Some(energy),
    };
    Ok(Run { trajectory: Trajectory::empty(names), events: Vec::new(), summary, energy: meter.samples })
}

/// Runs of a built model from its start ([`Model::start`]: at rest at `t = 0` unless the
/// `initial.*` keys say otherwise), and their sensitivities to parameters.
impl Model {
    /// Runs from the start over `[t0, t0 + t_end]` (see [`run_from`]).
    pub fn run(&self, t_end: f64, opts: &Options, rec: &RecordOptions) -> Result<Run, SimError> {
        let start = self.start();
        with_robot!(self, r => run_from(r, &start, t_end, opts, rec))
    }

    /// Runs from the start over `[t0, t0 + t_end]`, sampled at `times` (see [`run_at`]).
    pub fn run_at(&self, t_end: f64, opts: &Options, times: &[f64]) -> Result<Run, SimError> {
        let start = self.start();
        with_robot!(self, r => run_at(r, &start, t_end, opts, times))
    }

    /// Runs from the start, streaming samples and events into `sink` (see [`run_into`]).
    pub fn run_into(
        &self,
        t_end: f64,
        opts: &Options,
        sample_hz: f64,
        energy_hz: Option<f64>,
        sink: &mut dyn Sink,
    ) -> Result<Run, SimError> {
        let start = self.start();
        with_robot!(self, r => run_into(r, &start, t_end, opts, sample_hz, energy_hz, sink))
    }

    /// The sensitivities of the run from the start over `[t0, t0 + t_end]` to the parameters `params`
    /// (each a family of models built from the same scenario with one value moved), in one
    /// run (see [`parameter_sensitivity`]).
    pub fn parameter_sensitivity(
        &self,
        params: &[Parameter<'_, Model>],
        t_end: f64,
        opts: &Options,
    ) -> Result<ParameterSensitivity, SimError> {
        let Start { t, y } = self.start();
        with_robot!(self, r => parameter_sensitivity(r, families(r, params)?, t, &y, t + t_end, opts))
    }

    /// [`Self::parameter_sensitivity`] sampled at `times` (see [`parameter_sensitivity_at`]).
    pub fn parameter_sensitivity_at(
        &self,
        params: &[Parameter<'_, Model>],
        times: &[f64],
        opts: &Options,
    ) -> Result<SampledSensitivity, SimError> {
        let Start { t, y } = self.start();
        with_robot!(self, r => parameter_sensitivity_at(r, families(r, params)?, t, &y, times, opts))
    }
}

/// The families `params` as families of robots of `robot`'s type `R` (an error names a member
/// of another type, or an `h` that is not > 0).
pub(crate) fn families<'a, R: Robot>(
    _robot: &R,
    params: &[Parameter<'a, Model>],
) -> Result<Vec<Parameter<'a, R>>, SimError> {
    let member = |m: &'a Model| {
        m.downcast::<R>().ok_or_else(|| SimError::InvalidOption {
            option: "parameter",
            value: format!("a member of kind {} ({m:?})", m.kind()),
            expected: "members built from the same scenario as the model (the same model type)",
        })
    };
    params
        .iter()
        .map(|p| {
            let (plus, minus) = (member(p.plus)?, member(p.minus)?);
            if !(p.h > 0.0 && p.h.is_finite()) {
                return Err(SimError::InvalidOption {
                    option: "parameter.h",
                    value: p.h.to_string(),
                    expected: "a finite number > 0",
                });
            }
            Ok(Parameter { plus, minus, h: p.h })
        })
        .collect()
}

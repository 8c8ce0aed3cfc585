//! Running a robot model and summarising the motion.
//!
//! [`Recorder`] observes a run: it samples the dense output at a uniform rate (optional),
//! keeps the event log, and tracks the figures of the summary:
//!
//! ```text
//! mean_speed        = x1(t_end) / t_end
//! steady_mean_speed = (x1(t_end) - x1(t_s)) / (t_end - t_s),  t_s = t_end - n T,
//!                     n = max(1, floor(t_end / (2T)))  (the last half, whole periods)
//! min/max speed, min/max acceleration: over the uniform samples (a1 from the mode's RHS)
//! ```

use std::ops::ControlFlow;

use crate::driver::{simulate, Event, Observer, Options, Segment, SimError, Stats};
use crate::hybrid::HybridSystem;
use crate::models::Robot;

/// Uniform samples of a run: `t`, each state component, and the body acceleration `a1`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub names: Vec<&'static str>,
    pub t: Vec<f64>,
    /// `y[i][k]`: component `i` at sample `k`.
    pub y: Vec<Vec<f64>>,
    pub a1: Vec<f64>,
}

impl Trajectory {
    pub fn len(&self) -> usize {
        self.t.len()
    }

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
    pub t_end_s: f64,
    pub final_displacement_m: f64,
    pub mean_speed_m_s: f64,
    pub steady_mean_speed_m_s: f64,
    /// Start of the steady-speed window, s.
    pub steady_window_start_s: f64,
    pub min_speed_m_s: f64,
    pub max_speed_m_s: f64,
    pub min_accel_m_s2: f64,
    pub max_accel_m_s2: f64,
    pub final_state: Vec<f64>,
    pub stats: Stats,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    pub trajectory: Trajectory,
    pub events: Vec<Event>,
    pub summary: Summary,
}

/// What to record.
#[derive(Debug, Clone, Copy)]
pub struct RecordOptions {
    /// Uniform output rate, Hz; the extrema of the summary are taken over these samples.
    pub sample_hz: f64,
    /// Keep the samples (false: only the extrema are tracked).
    pub keep_samples: bool,
    /// Keep the event log.
    pub keep_events: bool,
}

/// Observer behind [`run`].
pub struct Recorder {
    dt: f64,
    t_end: f64,
    next: u64,
    keep_samples: bool,
    keep_events: bool,
    probe_t: f64,
    probe_x: Option<f64>,
    pub trajectory: Trajectory,
    pub events: Vec<Event>,
    v_range: (f64, f64),
    a_range: (f64, f64),
    y: Vec<f64>,
    dy: Vec<f64>,
}

impl Recorder {
    fn new(names: &'static [&'static str], t_end: f64, probe_t: f64, rec: &RecordOptions) -> Self {
        let n = names.len();
        Recorder {
            dt: 1.0 / rec.sample_hz,
            t_end,
            next: 0,
            keep_samples: rec.keep_samples,
            keep_events: rec.keep_events,
            probe_t,
            probe_x: None,
            trajectory: Trajectory { names: names.to_vec(), y: vec![Vec::new(); n], ..Default::default() },
            events: Vec::new(),
            v_range: (f64::INFINITY, f64::NEG_INFINITY),
            a_range: (f64::INFINITY, f64::NEG_INFINITY),
            y: vec![0.0; n],
            dy: vec![0.0; n],
        }
    }
}

impl<S: HybridSystem> Observer<S> for Recorder {
    fn on_step(&mut self, sys: &S, mode: &S::Mode, dense: &impl Segment) -> ControlFlow<()> {
        let t1 = dense.t1();
        if self.probe_x.is_none() && self.probe_t <= t1 {
            dense.eval(self.probe_t.max(dense.t0()), &mut self.y);
            self.probe_x = Some(self.y[0]);
        }
        loop {
            let ts = self.next as f64 * self.dt;
            if ts > t1 || ts > self.t_end {
                break;
            }
            dense.eval(ts, &mut self.y);
            sys.rhs(mode, ts, &self.y, &mut self.dy);
            let (v, a) = (self.y[1], self.dy[1]);
            self.v_range = (self.v_range.0.min(v), self.v_range.1.max(v));
            self.a_range = (self.a_range.0.min(a), self.a_range.1.max(a));
            if self.keep_samples {
                self.trajectory.t.push(ts);
                for (col, yi) in self.trajectory.y.iter_mut().zip(&self.y) {
                    col.push(*yi);
                }
                self.trajectory.a1.push(a);
            }
            self.next += 1;
        }
        ControlFlow::Continue(())
    }

    fn on_event(&mut self, event: &Event) {
        if self.keep_events {
            self.events.push(event.clone());
        }
    }
}

/// Start of the steady-speed window: the last half of the run, in whole periods (at least one;
/// the whole run if it is shorter than one period).
pub fn steady_window_start(t_end: f64, period: f64) -> f64 {
    let n = (t_end / (2.0 * period)).floor().max(1.0);
    (t_end - n * period).max(0.0)
}

/// Runs `robot` from rest over `[0, t_end]`.
pub fn run<R: Robot>(robot: &R, t_end: f64, opts: &Options, rec: &RecordOptions) -> Result<Run, SimError> {
    if !(rec.sample_hz > 0.0 && rec.sample_hz.is_finite()) {
        return Err(SimError::InvalidOption(format!("sample_hz = {} must be positive", rec.sample_hz)));
    }
    let period = robot.excitation().period();
    let t_s = steady_window_start(t_end, period);
    let mut recorder = Recorder::new(robot.state_names(), t_end, t_s, rec);
    let y0 = robot.rest_state();
    let out = simulate(robot, 0.0, &y0, t_end, opts, &mut recorder)?;
    let x_end = out.y[0];
    let x_s = if t_s <= 0.0 { y0[0] } else { recorder.probe_x.unwrap_or(x_end) };
    let steady = if t_end > t_s { (x_end - x_s) / (t_end - t_s) } else { 0.0 };
    let summary = Summary {
        t_end_s: t_end,
        final_displacement_m: x_end - y0[0],
        mean_speed_m_s: if t_end > 0.0 { (x_end - y0[0]) / t_end } else { 0.0 },
        steady_mean_speed_m_s: steady,
        steady_window_start_s: t_s,
        min_speed_m_s: recorder.v_range.0,
        max_speed_m_s: recorder.v_range.1,
        min_accel_m_s2: recorder.a_range.0,
        max_accel_m_s2: recorder.a_range.1,
        final_state: out.y,
        stats: out.stats,
    };
    Ok(Run { trajectory: recorder.trajectory, events: recorder.events, summary })
}

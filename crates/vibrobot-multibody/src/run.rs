//! Running a multibody robot and recording what the lumped models cannot show.

use vibrobot_core::analysis::steady_window_start;
use vibrobot_core::{Budget, Run, Stats, Summary, Trajectory};

use crate::params::{Exciter, MultibodyError, MultibodyParams};
use crate::robot::Robot3d;

/// One frame of the side-view animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// Position of the frame's centre along `x`, m.
    pub x1: f64,
    /// Height of the frame's centre above the ground, m.
    pub height: f64,
    /// The frame's pitch about the lateral axis, rad (positive: nose up).
    pub pitch: f64,
    /// Rotor angle (rad) or plunger displacement (m).
    pub exciter: f64,
}

/// A finished multibody run.
#[derive(Debug, Clone)]
pub struct MultibodyRun {
    /// Samples, with the columns of the lumped runs and `height`, `pitch`, `load_*`, `slip_*`.
    pub run: Run,
    /// Fraction of the steps with no wheel load (counted from the first contact).
    pub airborne_fraction: f64,
    /// Largest backward rotation any clutch let through in one step, rad.
    pub max_backward_slip_rad: f64,
    /// Time steps taken.
    pub steps: u64,
    /// Side-view animation frames.
    pub frames: Vec<Frame>,
}

const NAMES_CENTRIFUGAL: [&str; 12] = [
    "x1", "v1", "height", "pitch", "load_fl", "load_fr", "load_rl", "load_rr", "slip_fl", "slip_fr",
    "slip_rl", "slip_rr",
];
const NAMES_SOLENOID: [&str; 14] = [
    "x1", "v1", "x2", "v2", "height", "pitch", "load_fl", "load_fr", "load_rl", "load_rr", "slip_fl",
    "slip_fr", "slip_rl", "slip_rr",
];

/// Simulates `p` from rest for `t_end` seconds, sampling every step closest to `sample_hz`
/// and drawing animation frames at `fps`.
pub fn simulate(
    p: &MultibodyParams,
    t_end: f64,
    sample_hz: f64,
    fps: f64,
) -> Result<MultibodyRun, MultibodyError> {
    simulate_within(p, t_end, sample_hz, fps, &Budget::default())
}

/// [`simulate`] bounded by `budget` (a cancel flag, a deadline): the run stops within one
/// step once it is spent, with [`MultibodyError::Budget`].
pub fn simulate_within(
    p: &MultibodyParams,
    t_end: f64,
    sample_hz: f64,
    fps: f64,
    budget: &Budget,
) -> Result<MultibodyRun, MultibodyError> {
    p.validate()?;
    let solenoid = matches!(p.exciter, Exciter::Solenoid { .. });
    let names: Vec<&'static str> =
        if solenoid { NAMES_SOLENOID.to_vec() } else { NAMES_CENTRIFUGAL.to_vec() };
    let mut tr = Trajectory { names: names.clone(), y: vec![Vec::new(); names.len()], ..Default::default() };
    let dt = p.time_step_s;
    let steps = (t_end / dt).round() as u64;
    let stride = ((1.0 / (sample_hz * dt)).round() as u64).max(1);
    let frame_stride = ((1.0 / (fps * dt)).round() as u64).max(1);
    let mut robot = Robot3d::new(p);
    let mut frames = Vec::new();
    let (mut airborne, mut max_slip, mut v_prev, mut touched) = (0u64, 0.0f64, 0.0f64, false);
    let push = |tr: &mut Trajectory, t: f64, a1: f64, values: &[f64]| {
        tr.t.push(t);
        tr.a1.push(a1);
        for (col, v) in tr.y.iter_mut().zip(values) {
            col.push(*v);
        }
    };
    let row = |m: &crate::robot::Measure| -> Vec<f64> {
        let mut v = vec![m.x1, m.v1];
        if solenoid {
            v.extend([m.x2, m.v2]);
        }
        v.extend([m.height, m.pitch]);
        v.extend(m.loads);
        v.extend(m.slips);
        v
    };
    let start = robot.step_zero();
    push(&mut tr, 0.0, 0.0, &row(&start));
    frames.push(Frame {
        t: 0.0,
        x1: start.x1,
        height: start.height,
        pitch: start.pitch,
        exciter: start.exciter,
    });
    for k in 1..=steps {
        budget.check(k, robot.time()).map_err(MultibodyError::Budget)?;
        let m = robot.step();
        if !(m.x1.is_finite() && m.v1.is_finite()) {
            return Err(MultibodyError::NonFinite { t: robot.time() });
        }
        let a1 = (m.v1 - v_prev) / dt;
        v_prev = m.v1;
        // The engine creates the resting contacts during the first step; airborne time counts
        // from the first step with a wheel load.
        touched |= m.loads.iter().any(|&l| l > 0.0);
        if touched && m.loads.iter().all(|&l| l <= 0.0) {
            airborne += 1;
        }
        max_slip = m.slips.iter().copied().fold(max_slip, f64::max);
        let t = k as f64 * dt;
        if k % stride == 0 {
            push(&mut tr, t, a1, &row(&m));
        }
        if k % frame_stride == 0 {
            frames.push(Frame { t, x1: m.x1, height: m.height, pitch: m.pitch, exciter: m.exciter });
        }
    }
    let summary = summarise(&tr, t_end, 1.0 / p.frequency_hz, steps);
    Ok(MultibodyRun {
        run: Run { trajectory: tr, events: Vec::new(), summary, energy: Vec::new() },
        airborne_fraction: airborne as f64 / steps.max(1) as f64,
        max_backward_slip_rad: max_slip,
        steps,
        frames,
    })
}

/// The summary of the lumped runs, from the samples.
fn summarise(tr: &Trajectory, t_end: f64, period: f64, steps: u64) -> Summary {
    let (x, v) = (&tr.y[0], &tr.y[1]);
    let last = tr.len() - 1;
    let t_s = steady_window_start(t_end, period);
    let k_s = tr.t.partition_point(|&t| t < t_s - 1e-12).min(last);
    let range =
        |c: &[f64]| c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let (vmin, vmax) = range(v);
    let (amin, amax) = range(&tr.a1);
    let steady = if tr.t[last] > tr.t[k_s] { (x[last] - x[k_s]) / (tr.t[last] - tr.t[k_s]) } else { 0.0 };
    Summary {
        t_end_s: t_end,
        final_displacement_m: x[last] - x[0],
        mean_speed_m_s: (x[last] - x[0]) / t_end,
        steady_mean_speed_m_s: steady,
        steady_window_start_s: tr.t[k_s],
        min_speed_m_s: vmin,
        max_speed_m_s: vmax,
        min_accel_m_s2: amin,
        max_accel_m_s2: amax,
        final_state: tr.y.iter().map(|c| c[last]).collect(),
        stats: Stats { accepted_steps: steps, ..Stats::default() },
        ground: None,
        energy: None,
    }
}

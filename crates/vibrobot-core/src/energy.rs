//! Energy accounting of a lumped run (the user guide's energy chapter, `docs/src/models/energy.md`).
//!
//! Over `[0, t]` every lumped model balances
//!
//! ```text
//! W_in(t) = ΔE_kin + ΔE_elastic + ΔE_magnetic + ΔE_grav + Σ D_k(t) + residual
//! ```
//!
//! `W_in` is the actuator's work (prescribed solenoid force `F (v1 - v2)`, coil `u i`,
//! constant-speed rotor `tau w`, DC motor `T(Omega) Omega`); the stored energies are
//! functions of `(t, y)` alone ([`Stored`], each model's [`crate::model::Robot::stored_energy`]);
//! the losses `D_k` are of two kinds:
//! - continuous ([`Loss`]): the integral of a dissipation rate that depends on the mode
//!   ([`crate::model::Robot::power`]): rolling resistance `F_r v1` and `c_r v1^2` (clutch
//!   law, rolling), dry friction `mu_k W |v1|` (Coulomb law, slipping), the plunger damper
//!   `c1 d'^2`, the buffer's damping `(F_c - k2 delta^n) delta'` (closed: the Kelvin–Voigt or
//!   Hunt–Crossley damper; clamped: the elastic energy the rubber gives up while it pushes
//!   nothing, booked exactly as the potential's difference over each step,
//!   [`crate::model::Robot::step_losses`]), the coil's `R i^2` and the bearing's `b Omega^2`;
//! - at jumps ([`JumpLoss`]): a reset of the state (a plastic landing's `y' := 0` with the
//!   law's friction impulse; a clutch lock's `v1 := 0`, a diode's `i := 0`) loses
//!   `E- + W_impulsive - E+`, booked at the jump, where `W_impulsive` is the work of a
//!   kinematic drive's impulse ([`crate::model::Robot::impulsive_work`]: the constant-speed
//!   rotor's, which keeps its speed through a landing), added to `W_in` too.
//!
//! The residual is what the numbers leave over; a test keeps it below `1e-7 W_in` on every
//! shipped scenario.
//!
//! Accuracy. The powers are integrated over each accepted step by four-point Gauss–Legendre
//! quadrature of the dense output on that step (the step is smooth and in one mode: events
//! end steps), on sub-intervals of at most 1/16 of the excitation period. The quadrature is
//! exact for polynomials of degree 7, so its error per step is `O(h^9)`; the interpolant it
//! samples has the local accuracy of the method (DOP853's dense output is of order 7,
//! DOPRI5's of order 4, each matching its solution's local error at the tolerance). The
//! sub-intervals matter where the state is trivial and the steps long while the power still
//! oscillates with the excitation (a held body: on quarter-period steps the quadrature of
//! the rotor's shaft power was off by 1.5e-7 of the work, on sixteenths by 1.3e-11). The energy thus costs four evaluations of the powers per step and
//! none of the stepper's stages; it is not part of the error norm, the events or the step
//! size (the run is bit for bit the one without it), as SUNDIALS' quadrature variables are
//! not. Rejected steps cost nothing. A jump is found by comparing the state at the start of a
//! step with the state at the end of the previous one; the difference of stored energies is
//! booked under [`JumpLoss::PlasticLanding`] after a landing and [`JumpLoss::OtherResets`]
//! otherwise (this includes the sub-`event_tol` stretch between the last instant before an
//! event that the observers see and the event itself, which is of the order of `event_tol`
//! times the power).

use std::ops::ControlFlow;

use crate::driver::{Event, Observer, Segment};
use crate::ground;
use crate::model::Robot;
pub use crate::power::{JumpLoss, Loss, Power, Stored};

/// The energy figures of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergySummary {
    /// The actuator's work `W_in`, J.
    pub input_work_j: f64,
    /// Each continuous loss (by [`Loss::ALL`]) and each jump loss (by [`JumpLoss::ALL`]), J.
    pub losses: Vec<(&'static str, f64)>,
    /// Change of each stored energy over the run, J.
    pub stored_change: Stored,
    /// `W_in - ΔE - Σ D`, J.
    pub residual_j: f64,
    /// `|residual| / |W_in|` (`None`: no input work).
    pub relative_residual: Option<f64>,
    /// `W_in / t`, W.
    pub mean_input_power_w: f64,
    /// The gross work `∫ |P_in| dt`, J: the scale that [`EnergySummary::has_net_input`]
    /// compares the net work with.
    pub gross_input_work_j: f64,
    /// `W_in / (M_g g |x1(t) - x1(0)|)` (`None`: the robot did not move, no gravity, or no
    /// net input work).
    pub cost_of_transport: Option<f64>,
}

/// The net input work counts as none when `|W_in|` is at most this fraction of the gross
/// work `∫ |P_in| dt`. A lossless robot in periodic motion gives back what it takes: its net
/// work over a period is the round-off of its exchange (on the ideal centrifugal robot of
/// Fig. 6 a steady power of 9e-13 W, where the rotor's power swings by tenths of a watt),
/// while a lossy robot's net work exceeds the quadrature's error (about 1e-11 of the work,
/// see the module doc) by far, and this threshold leaves it alone.
pub const NO_NET_INPUT: f64 = 1e-9;

impl EnergySummary {
    /// Whether the actuator did net work: `|W_in| > NO_NET_INPUT * ∫ |P_in| dt`.
    pub fn has_net_input(&self) -> bool {
        self.input_work_j.abs() > NO_NET_INPUT * self.gross_input_work_j
    }
}

/// One sample of the cumulative account (for the energy figure).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySample {
    /// Time, s.
    pub t: f64,
    /// Input work so far, J.
    pub input_j: f64,
    /// Cumulative losses: continuous by [`Loss::ALL`], then jump by [`JumpLoss::ALL`].
    pub losses_j: [f64; 9],
    /// Stored energy minus that at the start, J.
    pub stored_j: f64,
}

impl EnergySample {
    /// `W_in - ΔE - Σ D` so far, J.
    pub fn residual_j(&self) -> f64 {
        self.input_j - self.stored_j - self.losses_j.iter().sum::<f64>()
    }
}

/// Four-point Gauss–Legendre nodes on `[0, 1]` and weights summing to 1.
const GAUSS: [(f64, f64); 4] = {
    let a = 0.069_431_844_202_973_71;
    let b = 0.330_009_478_207_571_87;
    let wa = 0.173_927_422_568_726_93;
    let wb = 0.326_072_577_431_273_07;
    [(a, wa), (b, wb), (1.0 - b, wb), (1.0 - a, wa)]
};

/// Integrates the powers of a run along its steps and books the jumps (see the module doc).
#[derive(Debug, Clone)]
pub struct Meter {
    t0: f64,
    /// Longest quadrature sub-interval, s.
    h_max: f64,
    start: Stored,
    x0: f64,
    input: f64,
    /// `∫ |P_in| dt`.
    gross: f64,
    losses: [f64; 9],
    /// The state at the end of the last step (or the start).
    last_y: Vec<f64>,
    landing: bool,
    y: Vec<f64>,
    /// Samples of the account at `sample_dt` intervals, if asked for.
    sample_dt: Option<f64>,
    /// The account at the sampled instants.
    pub samples: Vec<EnergySample>,
}

impl Meter {
    /// A meter from `(t0, y0)`; `sample_dt` keeps the account every so often (at step ends).
    pub fn new<R: Robot>(robot: &R, t0: f64, y0: &[f64], sample_dt: Option<f64>) -> Meter {
        let start = robot.stored_energy(t0, y0);
        let mut m = Meter {
            t0,
            h_max: robot.excitation().period() / 16.0,
            start,
            x0: y0[0],
            input: 0.0,
            gross: 0.0,
            losses: [0.0; 9],
            last_y: y0.to_vec(),
            landing: false,
            y: vec![0.0; y0.len()],
            sample_dt,
            samples: Vec::new(),
        };
        if sample_dt.is_some() {
            m.samples.push(EnergySample { t: t0, input_j: 0.0, losses_j: [0.0; 9], stored_j: 0.0 });
        }
        m
    }

    /// Books a jump from the last state to `y`: the actuator's impulsive work, and what the
    /// jump loses, `E- + W_impulsive - E+`.
    fn book_jump<R: Robot>(&mut self, robot: &R, t: f64, y: &[f64]) {
        if y != self.last_y.as_slice() {
            let work = robot.impulsive_work(t, &self.last_y, y);
            self.input += work;
            self.gross += work.abs();
            let lost =
                robot.stored_energy(t, &self.last_y).total() + work - robot.stored_energy(t, y).total();
            let k = if self.landing { JumpLoss::PlasticLanding } else { JumpLoss::OtherResets };
            self.losses[7 + k as usize] += lost;
        }
        self.landing = false;
    }

    /// One accepted step in `mode`.
    pub fn step<R: Robot>(&mut self, robot: &R, mode: &R::Mode, seg: &impl Segment) {
        let (t0, t1) = (seg.t0(), seg.t1());
        seg.eval(t0, &mut self.y);
        let y = std::mem::take(&mut self.y);
        self.book_jump(robot, t0, &y);
        self.y = y;
        let pieces = ((t1 - t0) / self.h_max).ceil().max(1.0);
        let h = (t1 - t0) / pieces;
        for piece in 0..pieces as usize {
            let start = t0 + piece as f64 * h;
            for (node, weight) in GAUSS {
                let t = start + node * h;
                seg.eval(t, &mut self.y);
                let p = robot.power(mode, t, &self.y);
                self.input += weight * h * p.input;
                self.gross += weight * h * p.input.abs();
                for (acc, rate) in self.losses.iter_mut().zip(p.loss) {
                    *acc += weight * h * rate;
                }
            }
        }
        let mut exact = Power::default();
        seg.eval(t0, &mut self.y);
        seg.eval(t1, &mut self.last_y);
        robot.step_losses(mode, &self.y, &self.last_y, &mut exact);
        for (acc, lost) in self.losses.iter_mut().zip(exact.loss) {
            *acc += lost;
        }
        if let Some(dt) = self.sample_dt {
            if self.samples.last().is_none_or(|s| t1 - s.t >= dt) {
                let stored = robot.stored_energy(t1, &self.last_y).total() - self.start.total();
                self.samples.push(EnergySample {
                    t: t1,
                    input_j: self.input,
                    losses_j: self.losses,
                    stored_j: stored,
                });
            }
        }
    }

    /// One event (after its jump): a landing (of the body or of one of its wheels, or a wheel's
    /// touch in flight) names the jump it follows.
    pub fn event(&mut self, event: &Event) {
        if [ground::LANDING, ground::WHEEL_LANDING, ground::WHEEL_TOUCH].contains(&event.kind) {
            self.landing = true;
        }
    }

    /// The account at the end `(t, y)` of the run.
    pub fn finish<R: Robot>(&mut self, robot: &R, t: f64, y: &[f64]) -> EnergySummary {
        self.book_jump(robot, t, y);
        let end = robot.stored_energy(t, y);
        let stored_change = end.change_from(&self.start);
        let lost: f64 = self.losses.iter().sum();
        let residual_j = self.input - stored_change.total() - lost;
        let names = Loss::ALL.iter().map(|l| l.name()).chain(JumpLoss::ALL.iter().map(|l| l.name()));
        let distance = (y[0] - self.x0).abs();
        let weight = robot.ground().carried_weight();
        let duration = t - self.t0;
        if self.sample_dt.is_some() && self.samples.last().is_none_or(|s| t > s.t) {
            let stored_j = stored_change.total();
            self.samples.push(EnergySample { t, input_j: self.input, losses_j: self.losses, stored_j });
        }
        let net = self.input.abs() > NO_NET_INPUT * self.gross;
        EnergySummary {
            input_work_j: self.input,
            losses: names.zip(self.losses).collect(),
            stored_change,
            residual_j,
            relative_residual: (self.input != 0.0).then(|| residual_j.abs() / self.input.abs()),
            mean_input_power_w: if duration > 0.0 { self.input / duration } else { 0.0 },
            gross_input_work_j: self.gross,
            cost_of_transport: (net && distance > 0.0 && weight > 0.0)
                .then(|| self.input / (weight * distance)),
        }
    }
}

/// Runs an [`Observer`] and a [`Meter`] side by side.
pub struct Metered<'m, O> {
    /// The observer that gets every step and event too.
    pub inner: &'m mut O,
    /// The account.
    pub meter: &'m mut Meter,
}

impl<R: Robot, O: Observer<R>> Observer<R> for Metered<'_, O> {
    fn on_step(&mut self, sys: &R, mode: &R::Mode, segment: &impl Segment) -> ControlFlow<()> {
        self.meter.step(sys, mode, segment);
        self.inner.on_step(sys, mode, segment)
    }

    fn on_event(&mut self, event: &Event) {
        self.meter.event(event);
        self.inner.on_event(event);
    }
}

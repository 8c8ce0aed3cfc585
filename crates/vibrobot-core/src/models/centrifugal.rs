//! Robot 1: centrifugal exciter (unbalanced rotor), paper Fig. 4, eqs (5)–(7).
//!
//! One coordinate `x1` (body plus rotor, total mass `M = m1 + m2`). The rotor of mass `m2`
//! and eccentricity `r` turns at the constant rate `w = 2 pi f`, starting at phase `phi0`:
//!
//! ```text
//! N(t)   = F_c(t) = m2 r w^2 cos(w t + phi0)           (6)
//! Roll:  M a1 = F_c(t)                                 (5) with F_fr = 0
//! Stuck: a1 = 0                                        (7): the clutch reaction cancels F_c
//! ```
//!
//! With rolling resistance (an extension, default 0; see [`crate::clutch`]) the rolling
//! equation reads `M a1 = F_c(t) - F_r - c_r v1`.
//!
//! State `[x1, v1]`. Closed-form solution from rest: [`crate::reference::centrifugal`].

use crate::clutch::{Chassis, Clutch};
use crate::error::{non_negative, positive, ParamError};
use crate::excitation::{reduced_phase, Excitation, Level, Waveform};
use crate::hybrid::{Guard, HybridSystem, Jump};
use crate::models::Robot;

/// Parameters of the centrifugal robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentrifugalParams {
    /// Body mass `m1`, kg. Paper: 1.05. Range: > 0.
    pub m1: f64,
    /// Unbalanced rotor mass `m2`, kg. Paper: 0.1. Range: > 0.
    pub m2: f64,
    /// Rotor eccentricity `r`, m. Paper: 0.028. Range: > 0.
    pub r: f64,
    /// Rotation frequency `f`, Hz. Paper: 3, 6, 9. Range: > 0.
    pub frequency_hz: f64,
    /// Initial rotor phase `phi0`, rad. Paper: 0. Range: `|phi0| <= 1e6`, taken modulo `2 pi`.
    pub phase_rad: f64,
    /// Coulomb rolling resistance `F_r`, N. Not in the paper: default 0. Range: >= 0.
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m. Not in the paper: default 0. Range: >= 0.
    pub damping_n_s_m: f64,
    /// Clutch graze threshold, m/s (see [`crate::clutch`]). Default 1e-8. Range: >= 0.
    pub graze_speed: f64,
}

impl Default for CentrifugalParams {
    fn default() -> Self {
        CentrifugalParams {
            m1: 1.05,
            m2: 0.1,
            r: 0.028,
            frequency_hz: 6.0,
            phase_rad: 0.0,
            resistance_n: 0.0,
            damping_n_s_m: 0.0,
            graze_speed: 1e-8,
        }
    }
}

/// The centrifugal robot as a hybrid system with modes [`Clutch`].
#[derive(Debug, Clone)]
pub struct CentrifugalRobot {
    pub params: CentrifugalParams,
    /// Total mass `M = m1 + m2`, kg.
    pub total_mass: f64,
    chassis: Chassis,
    excitation: Excitation,
}

impl CentrifugalRobot {
    pub fn new(params: CentrifugalParams) -> Result<Self, ParamError> {
        positive("m1", params.m1)?;
        positive("m2", params.m2)?;
        positive("r", params.r)?;
        positive("frequency_hz", params.frequency_hz)?;
        let phase_rad = reduced_phase(params.phase_rad)?;
        non_negative("resistance_n", params.resistance_n)?;
        non_negative("damping_n_s_m", params.damping_n_s_m)?;
        non_negative("graze_speed", params.graze_speed)?;
        let w = std::f64::consts::TAU * params.frequency_hz;
        let excitation = Excitation {
            amplitude: params.m2 * params.r * w * w,
            frequency_hz: params.frequency_hz,
            phase_rad,
            waveform: Waveform::Harmonic,
        };
        let total_mass = params.m1 + params.m2;
        let chassis = Chassis {
            body_mass: total_mass,
            resistance_n: params.resistance_n,
            damping_n_s_m: params.damping_n_s_m,
            graze_speed: params.graze_speed,
        };
        Ok(CentrifugalRobot { params, total_mass, chassis, excitation })
    }

    /// The closed-form steady mean speed `m2 r w / (m1 + m2)`, m/s, when it applies (no
    /// rolling resistance).
    pub fn ideal_mean_speed(&self) -> Option<f64> {
        let p = &self.params;
        (p.resistance_n == 0.0 && p.damping_n_s_m == 0.0)
            .then(|| crate::reference::centrifugal_mean_speed(p.m1, p.m2, p.r, p.frequency_hz))
    }

    /// Centrifugal force `F_c(t)`, N.
    pub fn force(&self, t: f64) -> f64 {
        self.excitation.force(t, Level::Smooth)
    }
}

impl HybridSystem for CentrifugalRobot {
    type Mode = Clutch;

    fn dim(&self) -> usize {
        2
    }

    fn state_names(&self) -> &'static [&'static str] {
        &["x1", "v1"]
    }

    fn rhs(&self, mode: &Clutch, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = self.chassis.accel(*mode, self.force(t), y[1]);
    }

    fn guards(&self, mode: &Clutch) -> &'static [Guard] {
        mode.guards()
    }

    fn guard_values(&self, mode: &Clutch, t: f64, y: &[f64], out: &mut [f64]) {
        let rate = || self.excitation.force_rate(t, Level::Smooth);
        self.chassis.guard_values(*mode, y[1], self.force(t), rate, out);
    }

    fn jump(&self, mode: &Clutch, index: usize, t: f64, y: &mut [f64]) -> Jump<Clutch> {
        let rate = self.excitation.force_rate(t, Level::Smooth);
        let (mode, kind) = self.chassis.jump(*mode, index, &mut y[1], self.force(t), rate);
        Jump { mode, kind }
    }

    fn initial_mode(&self, t: f64, y: &[f64]) -> Clutch {
        self.chassis.initial(y[1], self.force(t))
    }

    fn max_step(&self) -> f64 {
        0.25 * self.excitation.period()
    }
}

impl Robot for CentrifugalRobot {
    const KIND: &'static str = "centrifugal";

    fn excitation(&self) -> &Excitation {
        &self.excitation
    }

    fn rest_state(&self) -> Vec<f64> {
        vec![0.0, 0.0]
    }

    fn relative_names(&self) -> &'static [&'static str] {
        &["v1"]
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        vec![y[1]]
    }
}

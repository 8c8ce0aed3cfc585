//! Parameters of the multibody robots: the lumped model's physics plus geometry and inertias.

use thiserror::Error;
use vibrobot_core::excitation::{reduced_phase, Waveform};
use vibrobot_core::models::solenoid::SolenoidParams;

/// Gravitational acceleration, m/s².
pub const GRAVITY: f64 = 9.81;

/// How the unbalanced rotor acts on the frame.
///
/// The rotor is driven at exactly constant speed (a kinematic drive, as a motor with a speed
/// set-point in SolidWorks Motion): its point mass `m2` turns on a circle of radius `r` about
/// a lateral axle on the frame, so its force on the frame is the bearing force
/// `m2 r w^2 (cos(wt + phi0), sin(wt + phi0))` at the axle plus its weight and inertia, which
/// ride with the frame (the mass `m2` sits on the frame at the axle). The coupling of the
/// rotor's angular momentum with the frame's pitching is left out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotorModel {
    /// Both components of the bearing force: the vertical one modulates the wheel loads and
    /// lifts the robot off once `m2 r w^2 > (m1 + m2 + wheels) g`.
    Full,
    /// The horizontal component only (the vertical switched off), as in the lumped model.
    HorizontalForce,
}

/// The exciter and its own parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exciter {
    Centrifugal {
        /// Unbalanced mass, kg.
        m2: f64,
        /// Eccentricity, m.
        r: f64,
        rotor: RotorModel,
    },
    Solenoid {
        /// Plunger mass, kg.
        m2: f64,
        /// Return spring, N/m.
        k1: f64,
        /// Plunger damping, N s/m.
        c1: f64,
        /// Buffer stiffness, N/m.
        k2: f64,
        /// Buffer damping, N s/m.
        c2: f64,
        /// Impact gap, m.
        delta0: f64,
        /// Force amplitude `F0`, N.
        amplitude_n: f64,
        waveform: Waveform,
    },
}

impl Exciter {
    /// The solenoid exciter of a lumped solenoid robot with parameters `p`.
    pub fn solenoid(p: &SolenoidParams) -> Exciter {
        Exciter::Solenoid {
            m2: p.m2,
            k1: p.k1,
            c1: p.c1,
            k2: p.k2,
            c2: p.c2,
            delta0: p.delta0,
            amplitude_n: p.amplitude_n,
            waveform: p.waveform,
        }
    }
}

/// A multibody robot: frame, four wheels on one-way clutches, and its exciter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyParams {
    pub exciter: Exciter,
    /// Frame (body) mass `m1`, kg. Paper: 1.05.
    pub m1: f64,
    /// Excitation frequency, Hz.
    pub frequency_hz: f64,
    /// Excitation phase, rad.
    pub phase_rad: f64,
    /// Wheel radius, m. Default 0.02.
    pub wheel_radius_m: f64,
    /// Mass of one wheel (a solid sphere), kg. Default 0.02.
    pub wheel_mass_kg: f64,
    /// Distance between front and rear axles, m. Default 0.12.
    pub wheelbase_m: f64,
    /// Distance between left and right wheels, m. Default 0.10.
    pub track_m: f64,
    /// Height of the rotor axle (or plunger line) above the frame's centre, m. Default 0.03.
    pub exciter_height_m: f64,
    /// Wheel–ground friction coefficient. Default 0.9.
    pub friction: f64,
    /// Time step, s. Default 1e-4.
    pub time_step_s: f64,
    /// Solver iterations per step. Default 4 (rapier's).
    pub solver_iterations: usize,
}

impl MultibodyParams {
    /// The paper's robots with the default geometry.
    pub fn new(exciter: Exciter, frequency_hz: f64) -> Self {
        MultibodyParams {
            exciter,
            m1: 1.05,
            frequency_hz,
            phase_rad: 0.0,
            wheel_radius_m: 0.02,
            wheel_mass_kg: 0.02,
            wheelbase_m: 0.12,
            track_m: 0.10,
            exciter_height_m: 0.03,
            friction: 0.9,
            time_step_s: 1e-4,
            solver_iterations: 4,
        }
    }

    /// Exciter mass `m2`, kg.
    pub fn m2(&self) -> f64 {
        match self.exciter {
            Exciter::Centrifugal { m2, .. } | Exciter::Solenoid { m2, .. } => m2,
        }
    }

    /// Frequency, Hz, at which the rotor's vertical force `m2 r w^2` equals the weight of
    /// everything it lifts, `(m1 + m2 + 4 m_w) g` (centrifugal robot only).
    pub fn lift_off_frequency_hz(&self) -> Option<f64> {
        match self.exciter {
            Exciter::Centrifugal { m2, r, .. } => {
                let weight = (self.m1 + m2 + 4.0 * self.wheel_mass_kg) * GRAVITY;
                Some((weight / (m2 * r)).sqrt() / std::f64::consts::TAU)
            }
            Exciter::Solenoid { .. } => None,
        }
    }

    /// Factor by which the wheels' inertia slows rolling compared with a lumped robot of
    /// mass `m1 + m2`: `(m1 + m2) / (m1 + m2 + 4 m_w (1 + 2/5))` (solid-sphere wheels).
    pub fn wheel_inertia_factor(&self) -> f64 {
        let m = self.m1 + self.m2();
        m / (m + self.rolling_wheels_kg())
    }

    /// The inertia the four rolling wheels add to the body's, `4 m_w (1 + 2/5)`, kg: their
    /// mass plus their spin (solid spheres, `I = 2/5 m_w r_w^2`, rolling without slip).
    pub fn rolling_wheels_kg(&self) -> f64 {
        4.0 * self.wheel_mass_kg * 1.4
    }

    pub fn validate(&self) -> Result<(), MultibodyError> {
        let pos = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(MultibodyError::Param { name, value: v, expected: "a finite number > 0" })
            }
        };
        pos("m1", self.m1)?;
        pos("m2", self.m2())?;
        pos("frequency_hz", self.frequency_hz)?;
        pos("wheel_radius_m", self.wheel_radius_m)?;
        pos("wheel_mass_kg", self.wheel_mass_kg)?;
        pos("wheelbase_m", self.wheelbase_m)?;
        pos("track_m", self.track_m)?;
        pos("friction", self.friction)?;
        pos("time_step_s", self.time_step_s)?;
        if let Err(e) = reduced_phase(self.phase_rad) {
            return Err(MultibodyError::Param { name: "phase_rad", value: e.value, expected: e.expected });
        }
        if !self.exciter_height_m.is_finite() {
            return Err(MultibodyError::Param {
                name: "exciter_height_m",
                value: self.exciter_height_m,
                expected: "finite",
            });
        }
        if self.time_step_s > 1e-2 {
            return Err(MultibodyError::Param {
                name: "time_step_s",
                value: self.time_step_s,
                expected: "at most 0.01",
            });
        }
        if self.solver_iterations == 0 {
            return Err(MultibodyError::Param {
                name: "solver_iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        match self.exciter {
            Exciter::Centrifugal { r, .. } => pos("r", r)?,
            Exciter::Solenoid { k1, c1, k2, c2, delta0, amplitude_n, .. } => {
                pos("k2", k2)?;
                pos("amplitude_n", amplitude_n)?;
                for (name, v) in [("k1", k1), ("c1", c1), ("c2", c2), ("delta0", delta0)] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(MultibodyError::Param {
                            name,
                            value: v,
                            expected: "a finite number >= 0",
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// A bad multibody parameter.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MultibodyError {
    #[error("{name} = {value}: must be {expected}")]
    Param { name: &'static str, value: f64, expected: &'static str },
    #[error("the multibody simulation became non-finite at t = {t} s")]
    NonFinite { t: f64 },
}

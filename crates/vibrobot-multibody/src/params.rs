//! Parameters of the multibody robots: the lumped model's physics plus geometry and inertias.

use thiserror::Error;
use vibrobot_core::error::ParamError;
use vibrobot_core::excitation::{reduced_phase, Waveform};
use vibrobot_core::models::solenoid::{SolenoidParams, AMPLITUDE, C1, C2, DELTA0, K1, K2};
use vibrobot_core::spec::{check_real, Key, Value, Values, FREQUENCY, M1, M2, R};
use vibrobot_core::SimError;
use vibrobot_scenario::keys::{
    EXCITER_HEIGHT, FRICTION, SOLVER_ITERATIONS, TIME_STEP, TRACK, WHEELBASE, WHEEL_MASS, WHEEL_RADIUS,
};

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
    /// An unbalanced rotor turning at the excitation frequency about a lateral axle.
    Centrifugal {
        /// Unbalanced mass, kg.
        m2: f64,
        /// Eccentricity, m.
        r: f64,
        /// Which components of the bearing force act on the frame.
        rotor: RotorModel,
    },
    /// A plunger on a prismatic joint along the frame, with its return spring, its
    /// one-sided buffer and the solenoid force.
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
        /// Waveform of the solenoid force.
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

/// A multibody robot: frame, four wheels on one-way clutches, and its exciter. Units,
/// defaults and ranges: the keys named.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultibodyParams {
    /// The exciter and its parameters.
    pub exciter: Exciter,
    /// Frame (body) mass `m1`, kg ([`M1`]).
    pub m1: f64,
    /// Excitation frequency, Hz ([`FREQUENCY`]).
    pub frequency_hz: f64,
    /// Excitation phase, rad.
    pub phase_rad: f64,
    /// Wheel radius, m ([`WHEEL_RADIUS`]).
    pub wheel_radius_m: f64,
    /// Mass of one wheel (a solid sphere), kg ([`WHEEL_MASS`]).
    pub wheel_mass_kg: f64,
    /// Distance between front and rear axles, m ([`WHEELBASE`]).
    pub wheelbase_m: f64,
    /// Distance between left and right wheels, m ([`TRACK`]).
    pub track_m: f64,
    /// Height of the rotor axle (or plunger line) above the frame's centre, m ([`EXCITER_HEIGHT`]).
    pub exciter_height_m: f64,
    /// Wheel–ground friction coefficient ([`FRICTION`]).
    pub friction: f64,
    /// Time step, s ([`TIME_STEP`]).
    pub time_step_s: f64,
    /// Solver iterations per step ([`SOLVER_ITERATIONS`]; rapier's default).
    pub solver_iterations: usize,
}

impl MultibodyParams {
    /// The paper's robots with the geometry of `v` (absent keys at their defaults).
    pub fn with_geometry(exciter: Exciter, frequency_hz: f64, v: &Values) -> Self {
        MultibodyParams {
            exciter,
            m1: v.real(&M1),
            frequency_hz,
            phase_rad: 0.0,
            wheel_radius_m: v.real(&WHEEL_RADIUS),
            wheel_mass_kg: v.real(&WHEEL_MASS),
            wheelbase_m: v.real(&WHEELBASE),
            track_m: v.real(&TRACK),
            exciter_height_m: v.real(&EXCITER_HEIGHT),
            friction: v.real(&FRICTION),
            time_step_s: v.real(&TIME_STEP),
            solver_iterations: v.count(&SOLVER_ITERATIONS) as usize,
        }
    }

    /// The paper's robots with the default geometry.
    pub fn new(exciter: Exciter, frequency_hz: f64) -> Self {
        MultibodyParams::with_geometry(exciter, frequency_hz, &Values::new())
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

    /// Checks every parameter against its key.
    pub fn validate(&self) -> Result<(), MultibodyError> {
        let mut reals: Vec<(&'static Key, f64)> = vec![
            (&M1, self.m1),
            (&M2, self.m2()),
            (&FREQUENCY, self.frequency_hz),
            (&WHEEL_RADIUS, self.wheel_radius_m),
            (&WHEEL_MASS, self.wheel_mass_kg),
            (&WHEELBASE, self.wheelbase_m),
            (&TRACK, self.track_m),
            (&EXCITER_HEIGHT, self.exciter_height_m),
            (&FRICTION, self.friction),
            (&TIME_STEP, self.time_step_s),
        ];
        match self.exciter {
            Exciter::Centrifugal { r, .. } => reals.push((&R, r)),
            Exciter::Solenoid { k1, c1, k2, c2, delta0, amplitude_n, waveform, .. } => {
                reals.extend([
                    (&K1, k1),
                    (&C1, c1),
                    (&K2, k2),
                    (&C2, c2),
                    (&DELTA0, delta0),
                    (&AMPLITUDE, amplitude_n),
                ]);
                waveform.check()?;
            }
        }
        for (key, v) in reals {
            check_real(key, v)?;
        }
        SOLVER_ITERATIONS.check(Value::Count(self.solver_iterations as u64))?;
        reduced_phase(self.phase_rad)?;
        Ok(())
    }
}

/// A bad multibody parameter, or a run that failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MultibodyError {
    /// A parameter out of its key's range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The frame's position or speed became NaN or infinite.
    #[error("the multibody simulation became non-finite at t = {t} s")]
    NonFinite {
        /// Time of the step, s.
        t: f64,
    },
    /// The run's budget was spent (its cancel flag set, its deadline passed).
    #[error(transparent)]
    Budget(SimError),
}

//! The centrifugal robot driven by a DC motor (`excitation.source = "motor"`): the rotor's
//! speed is a state, not a prescribed `w` (the user guide's actuator chapter, `docs/src/models/actuators.md`; Sommerfeld's non-ideal
//! energy source, as in Kononenko's *Vibrating Systems with a Limited Power Supply*).
//!
//! The unbalance `m2` sits at `(x1 + r cos(phi), y + r sin(phi))` (`y`: the body's height, 0
//! on the floor); the motor's torque falls on a straight line from the stall torque `T_s` to
//! zero at the no-load speed `Omega_0`, the bearing loses `b Omega`, and the rotor's inertia
//! about its axle is `J_a = J_r + m2 r^2`. The Lagrangian gives, with `M = m1 + m2`,
//! `c = m2 r sin(phi)`, `s = m2 r cos(phi)` and the slope `alpha` (`ground.incline_deg`; `phi`
//! is measured from the ground's direction):
//!
//! ```text
//! T(Omega)   = T_s (1 - Omega / Omega_0)
//! M x1''     = s Omega^2 + c Omega' - M g sin(alpha) + R          R: the ground's tangential force
//! M y''      = c Omega^2 - s Omega' - M g cos(alpha) + N          N: the floor's normal force
//! J_a Omega' = T(Omega) - b Omega - m2 g r cos(phi + alpha) + c x1'' - s y''
//! ```
//!
//! On the floor `y'' = 0`, so `N = W = M g cos(alpha) - m2 r (Omega^2 sin(phi) - Omega' cos(phi))`.
//!
//! Held body (`x1'' = y'' = 0`): `Omega'_h = (T - b Omega - m2 g r cos(phi + alpha)) / J_a`, the
//! force the ground must hold `P_h = s Omega^2 + c Omega'_h - M g sin(alpha)` and the load
//! `W_h = M g cos(alpha) - c Omega^2 + s Omega'_h`. The ground ([`crate::ground`]: the clutch or
//! the Coulomb law, slopes, flight) decides on these, as the clutch decides on the force
//! it must hold: release (`P_h - F_r` rising through 0) and lock, the static band
//! `-mu_s_back W_h <= P_h <= mu_s W_h` and its edges, stick or reverse at a stop, the mode after
//! a landing; the extremum guards use their rates along the held flow (`held_force_rate`,
//! `held_load_rate`).
//!
//! Moving body. In each mode the ground's accelerations are affine in the loads
//! ([`Ground::response`]): `x1'' = A_h + a_P dP + a_W dW` and `y'' = B_h + b_W dW`, with
//! `A_h`, `B_h` its accelerations under `P_h`, `W_h`, and
//!
//! ```text
//! Roll (clutch)   a_P = 1/M                  A_h = (P_h - F_r - c_r v1) / M
//! SlipForward     a_P = 1/M, a_W = -mu_k/M   A_h = (P_h - mu_k W_h) / M
//! SlipBackward    a_P = 1/M, a_W = mu_k_back/M
//! Airborne        a_P = 1/M, b_W = -1/M      A_h = P_h / M, B_h = -W_h / M  (no ground force)
//! Stuck, Stick    all 0                      x1'' = 0
//! ```
//!
//! Since `Omega' = Omega'_h + q / J_a` with `q = c x1'' - s y''`, the changes are `dP = c q / J_a`
//! and `dW = s q / J_a`, and body, height and rotor solve together through one equation:
//!
//! ```text
//! q (1 - (a_P c^2 + a_W c s - b_W s^2) / J_a) = c A_h - s B_h
//! ```
//!
//! (solved together: under the Coulomb law `mu_k W` is linear in `Omega'`, so
//! the slip equations are linear in `(x1'', Omega')`). On the floor this is
//! `x1'' = A_h / det`: the sign of the slip force `P_h -+ mu_k W_h` (and of the clutch's drive)
//! is the sign of `x1''`, so the law's guards on the held loads are those of the constant-speed robot. The determinant
//! `det` is `1 - c^2 / (M J_a) > 0` rolling (`J_a >= m2 r^2`, `M > m2`) and
//! `1 - (m2 r)^2 / (M J_a) > 0` in flight; slipping, its minimum over `phi` is
//! `1 - (m2 r)^2 (1 + sqrt(1 + mu^2)) / (2 M J_a)`, so a kinetic coefficient at or above
//! `sqrt(K (K - 2))`, `K = 2 M J_a / (m2 r)^2`, leaves no unique solution (Painlevé's paradox)
//! and is refused (168.7 for the paper's robot on the shipped gearmotor).
//!
//! Normal load and lift-off. `W` in a mode is `W_h + s q / J_a` ([`Robot::normal_load`]); the
//! ground is built [`Ground::with_state_load`], so the summary's `min_normal_load_n` and
//! `first_lift_off_s` watch it along the run. Under the clutch law without flight the robot
//! stays on the floor (the paper's model) and the run reports where it would have lifted off;
//! under the Coulomb law without flight `W` reaching 0 stops the run with an error; with
//! `ground.flight = true` the body flies there: `y`, `y'` join the state after the motor's
//! components, and the body stays off the floor where the law's mode would carry no load. The
//! landing is plastic (`y' := 0`) with the law's tangential impulse, and the motor gives no
//! impulsive torque: the rotor's momentum `p_phi = J_a Omega + s y' - c x1'` is conserved, so
//! `Omega` jumps by `(c Δx1' - s Δy') / J_a`. With `Δy' = -y'-` and `det = M J_a - c^2` the
//! momentum equations give `x1'+ = x1'- - c s Δy' / det + Λt J_a / det` and the normal impulse
//! `Λn = M Δy' (M J_a - (m2 r)^2) / det + (c s / det) Λt` ([`Loads::landing`]). Every jump
//! conserves `p_phi` this way (the clutch's lock and dry friction's stop too, where `x1'` is
//! already 0 to round-off).
//!
//! With `Omega` held constant (`T_s` huge, `Omega_0 = w`, started at `w`) this is eq. (6), on
//! every ground. The robot starts at rest, `phi(0) = phi0`, `Omega(0) = Omega_start` (default 0:
//! the run includes the spin-up). A motor whose stall torque is below the unbalance's weight
//! torque `m2 g r` cannot turn the rotor over the top: the rotor rocks, which is no error.
//!
//! State `[x1, v1, phi, omega]` (in flight `[x1, v1, phi, omega, y, vy]`); modes
//! [`GroundMode`]. The averaging windows and the step bound use the no-load period
//! `2 pi / Omega_0` (the running speed is an outcome, not a parameter).

use std::f64::consts::TAU;

use crate::error::{ParamError, SimError};
use crate::excitation::{reduced_phase, unread_by_source, Excitation, Waveform, SOURCE, WAVEFORM};
use crate::ground::{self, Body, Ground, GroundMode, GroundParams, Landing, LawKind, Loads, Response};
use crate::hybrid::{Guard, HybridSystem, Jump};
use crate::initial::{above_floor, StateFlaw};
use crate::model::{Built, Robot};
use crate::power::{Loss, Power, Stored};
use crate::spec::{check_real, real_key, required, DefaultValue, Domain, Key, Range, Value, Values};
use crate::spec::{FREQUENCY, GRAZE_SPEED, M1, M2, PHASE, R, ROLLING_DAMPING, ROLLING_RESISTANCE};

const WHEN: &str = "excitation.source = motor";

real_key!(
    STALL_TORQUE,
    "motor.stall_torque_nm",
    "N m",
    DefaultValue::Required,
    Range::Positive,
    "DC motor stall torque T_s, at the rotor shaft (source = motor)"
);
real_key!(
    NO_LOAD_SPEED,
    "motor.no_load_speed_rad_s",
    "rad/s",
    DefaultValue::Required,
    Range::Positive,
    "DC motor no-load speed Omega_0, at the rotor shaft (source = motor)"
);
real_key!(
    ROTOR_INERTIA,
    "motor.rotor_inertia_kg_m2",
    "kg m^2",
    DefaultValue::Required,
    Range::NonNegative,
    "rotor inertia J_r about its axle without the unbalance (armature and gears reflected; source = motor)"
);
real_key!(
    BEARING_DAMPING,
    "motor.bearing_damping_nm_s",
    "N m s",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "viscous bearing loss b Omega (source = motor)"
);
real_key!(
    START_SPEED,
    "motor.start_speed_rad_s",
    "rad/s",
    DefaultValue::Real(0.0),
    Range::Finite,
    "rotor speed at t = 0 (0: the run includes the spin-up; source = motor)"
);
/// The keys only the motor reads (notes say they are ignored under another source).
pub const KEYS: &[&Key] = &[&STALL_TORQUE, &NO_LOAD_SPEED, &ROTOR_INERTIA, &BEARING_DAMPING, &START_SPEED];

/// Builds the motor-driven centrifugal robot (the centrifugal spec's build, for
/// `excitation.source = "motor"`; any other non-force source is an error).
pub fn build(v: &Values) -> Result<Built, ParamError> {
    if v.word(&SOURCE) != "motor" {
        return Err(ParamError::new(
            SOURCE.path,
            &v.word(&SOURCE),
            "force or motor for the centrifugal robot",
        ));
    }
    let mut built = Built::new(MotorRobot::new(MotorParams::from_values(v)?)?);
    built.notes.extend(GroundParams::notes(v));
    built.notes.extend(unread_by_source(v, &[&FREQUENCY, &WAVEFORM]));
    Ok(built)
}

/// Parameters of the motor-driven centrifugal robot (units, defaults, ranges: the keys named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorParams {
    /// Body mass `m1`, kg ([`M1`]).
    pub m1: f64,
    /// Unbalanced mass `m2`, kg ([`M2`]).
    pub m2: f64,
    /// Eccentricity `r`, m ([`R`]).
    pub r: f64,
    /// Rotor angle at `t = 0`, rad ([`PHASE`]).
    pub phase_rad: f64,
    /// `T_s`, N m ([`STALL_TORQUE`]).
    pub stall_torque_nm: f64,
    /// `Omega_0`, rad/s ([`NO_LOAD_SPEED`]).
    pub no_load_speed_rad_s: f64,
    /// `J_r`, kg m^2 ([`ROTOR_INERTIA`]).
    pub rotor_inertia_kg_m2: f64,
    /// `b`, N m s ([`BEARING_DAMPING`]).
    pub bearing_damping_nm_s: f64,
    /// `Omega_start`, rad/s ([`START_SPEED`]).
    pub start_speed_rad_s: f64,
    /// The ground ([`crate::ground`]'s keys; the motor feels the unbalance's weight torque
    /// `m2 g r cos(phi + alpha)`).
    pub ground: GroundParams,
    /// Coulomb rolling resistance `F_r`, N ([`ROLLING_RESISTANCE`]).
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m ([`ROLLING_DAMPING`]).
    pub damping_n_s_m: f64,
    /// Clutch graze threshold, m/s ([`GRAZE_SPEED`]).
    pub graze_speed: f64,
}

impl MotorParams {
    /// The parameters of `v`; the motor's stall torque, no-load speed and rotor inertia must
    /// be given.
    pub fn from_values(v: &Values) -> Result<Self, ParamError> {
        Ok(MotorParams {
            m1: v.real(&M1),
            m2: v.real(&M2),
            r: v.real(&R),
            phase_rad: v.real(&PHASE),
            stall_torque_nm: required(v, &STALL_TORQUE, WHEN)?,
            no_load_speed_rad_s: required(v, &NO_LOAD_SPEED, WHEN)?,
            rotor_inertia_kg_m2: required(v, &ROTOR_INERTIA, WHEN)?,
            bearing_damping_nm_s: v.real(&BEARING_DAMPING),
            start_speed_rad_s: v.real(&START_SPEED),
            ground: GroundParams::from_values(v),
            resistance_n: v.real(&ROLLING_RESISTANCE),
            damping_n_s_m: v.real(&ROLLING_DAMPING),
            graze_speed: v.real(&GRAZE_SPEED),
        })
    }

    /// Each real parameter with its key.
    fn keyed(&self) -> [(&'static Key, f64); 12] {
        [
            (&M1, self.m1),
            (&M2, self.m2),
            (&R, self.r),
            (&PHASE, self.phase_rad),
            (&STALL_TORQUE, self.stall_torque_nm),
            (&NO_LOAD_SPEED, self.no_load_speed_rad_s),
            (&ROTOR_INERTIA, self.rotor_inertia_kg_m2),
            (&BEARING_DAMPING, self.bearing_damping_nm_s),
            (&START_SPEED, self.start_speed_rad_s),
            (&ROLLING_RESISTANCE, self.resistance_n),
            (&ROLLING_DAMPING, self.damping_n_s_m),
            (&GRAZE_SPEED, self.graze_speed),
        ]
    }
}

/// The motor-driven centrifugal robot as a hybrid system with modes [`GroundMode`].
#[derive(Debug, Clone)]
pub struct MotorRobot {
    /// Its parameters.
    pub params: MotorParams,
    /// Total mass `M = m1 + m2`, kg.
    pub total_mass: f64,
    /// Rotor inertia about its axle `J_a = J_r + m2 r^2`, kg m^2.
    pub axle_inertia: f64,
    /// The ground, its normal load from the state ([`Ground::with_state_load`]).
    ground: Ground,
    /// [`Ground::response`] of every mode, by [`GroundMode::index`].
    responses: [Response; 7],
    /// The rotation at the no-load speed: its period sets windows and the step bound.
    nominal: Excitation,
}

/// The rotor's kinematics at one instant, and the loads of the held body (`x1'' = y'' = 0`).
#[derive(Debug, Clone, Copy)]
struct Rotor {
    /// `c = m2 r sin(phi)`, kg m.
    c: f64,
    /// `s = m2 r cos(phi)`, kg m.
    s: f64,
    /// `Omega'_held`, rad/s^2.
    accel_held: f64,
    /// The force the ground must hold, `P_held` (the weight along the slope included), N.
    p: f64,
    /// The normal load of the held body, `W_held`, N.
    w: f64,
}

/// The accelerations of one mode, body and rotor solved together, and the normal load there.
#[derive(Debug, Clone, Copy)]
struct Motion {
    a1: f64,
    ay: f64,
    omega_dot: f64,
    /// `W` in the mode, N.
    w: f64,
}

/// The held body's loads as the ground reads them ([`Loads`]).
struct Held<'r> {
    robot: &'r MotorRobot,
    rotor: Rotor,
}

impl Loads for Held<'_> {
    fn p(&self) -> f64 {
        self.rotor.p
    }

    fn w(&self) -> f64 {
        self.rotor.w
    }

    fn w_in(&self, mode: GroundMode, y: &[f64]) -> f64 {
        self.robot.motion(mode, y, &self.rotor).w
    }

    /// The landing's momentum equations with the rotor's momentum conserved (see the module
    /// doc): with `dvy = -vy-` and `det = M J_a - c^2`, `v1_free = v1- - c s dvy / det`,
    /// tangential mass `det / J_a`, `Λn = M dvy (M J_a - (m2 r)^2) / det + (c s / det) Λt`.
    fn landing(&self, y: &[f64]) -> Option<Landing> {
        let (m, ja) = (self.robot.total_mass, self.robot.axle_inertia);
        let Rotor { c, s, .. } = self.rotor;
        let dvy = -y[5];
        let det = m * ja - c * c;
        Some(Landing {
            v1_free: y[1] - c * s * dvy / det,
            tangential_mass: det / ja,
            normal_free: m * dvy * (m * ja - c * c - s * s) / det,
            normal_per_tangential: c * s / det,
        })
    }
}

impl MotorRobot {
    /// The robot of `params`, checked (Painlevé's bound on dry friction included).
    pub fn new(params: MotorParams) -> Result<Self, ParamError> {
        for (key, v) in params.keyed() {
            check_real(key, v)?;
        }
        let phase_rad = reduced_phase(params.phase_rad)?;
        let w0 = params.no_load_speed_rad_s;
        let nominal = Excitation {
            amplitude: params.m2 * params.r * w0 * w0,
            frequency_hz: w0 / TAU,
            phase_rad,
            waveform: Waveform::Harmonic,
        };
        let total_mass = params.m1 + params.m2;
        let axle_inertia = params.rotor_inertia_kg_m2 + params.m2 * params.r * params.r;
        let body = Body {
            mass: total_mass,
            carried_mass: total_mass,
            lift_n: 0.0,
            omega: w0,
            phase: phase_rad,
            dim: 4,
            resistance_n: params.resistance_n,
            damping_n_s_m: params.damping_n_s_m,
            graze_speed: params.graze_speed,
        };
        let ground = Ground::new(&params.ground, body)?.with_state_load();
        let responses = GroundMode::ALL.map(|mode| ground.response(mode));
        let params = MotorParams { phase_rad, ..params };
        let robot = MotorRobot { params, total_mass, axle_inertia, ground, responses, nominal };
        robot.check_slip_solvable()?;
        Ok(robot)
    }

    /// Under dry friction the slip equations' determinant
    /// `1 - (c^2 -+ mu_k c s) / (M J_a)` must stay positive at every `phi`: its minimum is
    /// `1 - (m2 r)^2 (1 + sqrt(1 + mu^2)) / (2 M J_a)`, so `mu < sqrt(K (K - 2))` with
    /// `K = 2 M J_a / (m2 r)^2` (beyond it Coulomb friction has no unique solution: Painlevé's
    /// paradox). `K > 2` always; the shipped gearmotor robot allows `mu < 168.7`.
    fn check_slip_solvable(&self) -> Result<(), ParamError> {
        let g = &self.params.ground;
        if g.law != LawKind::Coulomb {
            return Ok(());
        }
        let arm = self.params.m2 * self.params.r;
        let k = 2.0 * self.total_mass * self.axle_inertia / (arm * arm);
        let bound = (k * (k - 2.0)).sqrt();
        for (key, mu) in [(&ground::MU_K, g.mu_k), (&ground::MU_K_BACK, g.mu_k_back)] {
            if mu >= bound {
                return Err(ParamError::new(
                    key.path,
                    &mu,
                    format!(
                        "< {bound:.6} for excitation.source = motor with these masses (sqrt(K (K - 2)), \
                         K = 2 (m1 + m2) J_a / (m2 r)^2: at and above it dry friction leaves the slip \
                         equations of body and rotor without a unique solution, Painlevé's paradox)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Motor torque on the torque-speed line, `T(Omega)`, N m.
    pub fn torque(&self, omega: f64) -> f64 {
        self.params.stall_torque_nm * (1.0 - omega / self.params.no_load_speed_rad_s)
    }

    /// Slope `alpha`, rad.
    fn incline(&self) -> f64 {
        self.params.ground.incline_deg.to_radians()
    }

    /// Torque on the rotor other than the body's coupling: motor, bearing, weight, N m.
    fn drive_torque(&self, phi: f64, omega: f64) -> f64 {
        let p = &self.params;
        let weight = p.m2 * p.ground.g * p.r * (phi + self.incline()).cos();
        self.torque(omega) - p.bearing_damping_nm_s * omega - weight
    }

    fn rotor(&self, y: &[f64]) -> Rotor {
        let p = &self.params;
        let (phi, omega) = (y[2], y[3]);
        let (sin, cos) = phi.sin_cos();
        let (c, s) = (p.m2 * p.r * sin, p.m2 * p.r * cos);
        let accel_held = self.drive_torque(phi, omega) / self.axle_inertia;
        let square = omega * omega;
        Rotor {
            c,
            s,
            accel_held,
            p: c * accel_held + s * square - self.total_mass * self.ground.slope_accel,
            w: self.ground.load.static_n - c * square + s * accel_held,
        }
    }

    /// The motion in `mode` from the ground's accelerations under the held loads, `a_held`
    /// and `ay_held` (`A_h`, `B_h`), solved with the rotor's equation (see the module doc);
    /// `q` here is `q / J_a = Omega' - Omega'_h`.
    fn solve(&self, mode: GroundMode, rotor: &Rotor, a_held: f64, ay_held: f64) -> Motion {
        let Response { a1_per_p, a1_per_w, ay_per_w, .. } = self.responses[mode.index()];
        let (c, s) = (rotor.c, rotor.s);
        let det_ja = self.axle_inertia - (a1_per_p * c * c + a1_per_w * c * s - ay_per_w * s * s);
        let q = (c * a_held - s * ay_held) / det_ja;
        Motion {
            a1: a_held + (a1_per_p * c + a1_per_w * s) * q,
            ay: ay_held + ay_per_w * s * q,
            omega_dot: rotor.accel_held + q,
            w: rotor.w + s * q,
        }
    }

    /// The motion in `mode` at `y`.
    fn motion(&self, mode: GroundMode, y: &[f64], rotor: &Rotor) -> Motion {
        let mut dy = [0.0; 6];
        let n = self.dim();
        self.ground.rhs_with(mode, y, rotor.p, || rotor.w, &mut dy[..n]);
        self.solve(mode, rotor, dy[1], dy[5])
    }

    /// `Omega''` along the held flow: `J_a Omega'' = (T'(Omega) - b) Omega' + m2 g r sin(phi + alpha) Omega`.
    fn held_jerk(&self, y: &[f64], rotor: &Rotor) -> f64 {
        let p = &self.params;
        let (phi, omega) = (y[2], y[3]);
        let slope = -p.stall_torque_nm / p.no_load_speed_rad_s - p.bearing_damping_nm_s;
        let weight = p.m2 * p.ground.g * p.r * (phi + self.incline()).sin();
        (slope * rotor.accel_held + weight * omega) / self.axle_inertia
    }

    /// `dP_held/dt` along the held flow: `3 Omega Omega' s - Omega^3 c + Omega'' c`.
    fn held_force_rate(&self, y: &[f64], rotor: &Rotor) -> f64 {
        let omega = y[3];
        3.0 * omega * rotor.accel_held * rotor.s - omega.powi(3) * rotor.c
            + self.held_jerk(y, rotor) * rotor.c
    }

    /// `dW_held/dt` along the held flow: `-(3 Omega Omega' c + Omega^3 s - Omega'' s)`.
    fn held_load_rate(&self, y: &[f64], rotor: &Rotor) -> f64 {
        let omega = y[3];
        -(3.0 * omega * rotor.accel_held * rotor.c + omega.powi(3) * rotor.s
            - self.held_jerk(y, rotor) * rotor.s)
    }

    fn held(&self, y: &[f64]) -> Held<'_> {
        Held { robot: self, rotor: self.rotor(y) }
    }

    /// The body's vertical speed `vy` (0 on a robot that cannot fly).
    fn vertical_speed(&self, y: &[f64]) -> f64 {
        if self.ground.flies() {
            y[5]
        } else {
            0.0
        }
    }
}

impl HybridSystem for MotorRobot {
    type Mode = GroundMode;

    fn dim(&self) -> usize {
        4 + self.ground.extra_dim()
    }

    fn state_names(&self) -> &'static [&'static str] {
        if self.ground.flies() {
            &["x1", "v1", "phi", "omega", "y", "vy"]
        } else {
            &["x1", "v1", "phi", "omega"]
        }
    }

    fn rhs(&self, mode: &GroundMode, _t: f64, y: &[f64], dy: &mut [f64]) {
        let rotor = self.rotor(y);
        self.ground.rhs_with(*mode, y, rotor.p, || rotor.w, dy);
        let ay_held = if self.ground.flies() { dy[5] } else { 0.0 };
        let m = self.solve(*mode, &rotor, dy[1], ay_held);
        dy[0] = y[1];
        dy[1] = m.a1;
        dy[2] = y[3];
        dy[3] = m.omega_dot;
        if self.ground.flies() {
            dy[5] = m.ay;
        }
    }

    fn guards(&self, mode: &GroundMode) -> &'static [Guard] {
        self.ground.guards(*mode)
    }

    fn guard_values(&self, mode: &GroundMode, _t: f64, y: &[f64], out: &mut [f64]) {
        let held = self.held(y);
        let rotor = &held.rotor;
        let p_rate = || self.held_force_rate(y, rotor);
        let w_rate = || self.held_load_rate(y, rotor);
        self.ground.guard_values_with(*mode, y, &held, p_rate, w_rate, out);
    }

    fn jump(&self, mode: &GroundMode, index: usize, _t: f64, y: &mut [f64]) -> Jump<GroundMode> {
        let held = self.held(y);
        let rate = self.held_force_rate(y, &held.rotor);
        let before = (y[1], self.vertical_speed(y));
        let (mode, kind) = self.ground.jump_with(*mode, index, y, &held, rate);
        // The motor gives no impulsive torque: the rotor's momentum
        // `p_phi = J_a Omega + s vy - c v1` is the same after the jump.
        let Rotor { c, s, .. } = held.rotor;
        y[3] += (c * (y[1] - before.0) - s * (self.vertical_speed(y) - before.1)) / self.axle_inertia;
        Jump { mode, kind }
    }

    fn initial_mode(&self, _t: f64, y: &[f64]) -> GroundMode {
        self.ground.initial_with(y, &self.held(y))
    }

    fn admissible(&self, mode: &GroundMode, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.ground.admissible_with(*mode, t, || self.held(y).w_in(*mode, y))
    }

    fn max_step(&self) -> f64 {
        0.25 * self.nominal.period()
    }

    fn linear_in_modes(&self) -> Result<f64, String> {
        Err("excitation.source = motor (nonlinear within a mode)".to_string())
    }
}

impl Robot for MotorRobot {
    const KIND: &'static str = super::SPEC.kind;

    /// In flight, the height `y` must not be below the floor.
    fn check_start(&self, _t: f64, y: &[f64]) -> Result<(), StateFlaw> {
        if self.ground.flies() {
            above_floor(y, 4)?;
        }
        Ok(())
    }

    /// Kinetic `1/2 M (v1^2 + vy^2) - m2 r sin(phi) v1 Omega + m2 r cos(phi) vy Omega +
    /// 1/2 J_a Omega^2`, gravitational `M g (x1 sin(alpha) + y cos(alpha)) + m2 g r sin(phi + alpha)`
    /// (the height `y` and its rate in flight, else 0).
    fn stored_energy(&self, _t: f64, y: &[f64]) -> Stored {
        let p = &self.params;
        let (x1, v1, phi, omega) = (y[0], y[1], y[2], y[3]);
        let (h, vy) = if self.ground.flies() { (y[4], y[5]) } else { (0.0, 0.0) };
        let (sin, cos) = phi.sin_cos();
        let lift = p.m2 * p.ground.g * p.r * (phi + self.incline()).sin();
        let m = self.total_mass;
        Stored {
            kinetic: 0.5 * m * (v1 * v1 + vy * vy)
                + p.m2 * p.r * omega * (cos * vy - sin * v1)
                + 0.5 * self.axle_inertia * omega * omega,
            elastic: 0.0,
            magnetic: 0.0,
            gravitational: m * self.ground.slope_accel * x1 + self.ground.load.static_n * h + lift,
        }
    }

    /// `W` with the rotor's `Omega'` in `mode` (see the module doc).
    fn normal_load(&self, mode: &GroundMode, _t: f64, y: &[f64]) -> f64 {
        self.held(y).w_in(*mode, y)
    }

    /// Motor power `T(Omega) Omega`, the bearing's `b Omega^2` and the ground's losses (dry
    /// friction on the normal load of the mode).
    fn power(&self, mode: &GroundMode, _t: f64, y: &[f64]) -> Power {
        let omega = y[3];
        let mut out = Power { input: self.torque(omega) * omega, ..Power::default() };
        out.add(Loss::Bearing, self.params.bearing_damping_nm_s * omega * omega);
        self.ground.losses(*mode, y[1], || self.held(y).w_in(*mode, y), &mut out);
        out
    }

    fn ground(&self) -> &Ground {
        &self.ground
    }

    fn title(&self) -> String {
        format!(
            "Centrifugal robot, DC motor, T_s = {} N m, Omega_0 = {} rad/s",
            self.params.stall_torque_nm, self.params.no_load_speed_rad_s
        )
    }

    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let p = &self.params;
        let real = |name, v| (name, Some(Value::Real(v)));
        let mut out = vec![
            ("source", Some(Value::Word("motor"))),
            real("m1_kg", p.m1),
            real("m2_kg", p.m2),
            real("r_m", p.r),
            real("phase_rad", p.phase_rad),
            real("total_mass_kg", self.total_mass),
            real("stall_torque_nm", p.stall_torque_nm),
            real("no_load_speed_rad_s", p.no_load_speed_rad_s),
            real("rotor_inertia_kg_m2", p.rotor_inertia_kg_m2),
            real("axle_inertia_kg_m2", self.axle_inertia),
            real("bearing_damping_nm_s", p.bearing_damping_nm_s),
            real("start_speed_rad_s", p.start_speed_rad_s),
            real("rolling_resistance_n", p.resistance_n),
            real("rolling_damping_n_s_m", p.damping_n_s_m),
        ];
        out.extend(p.ground.parameters());
        out
    }

    fn excitation(&self) -> &Excitation {
        &self.nominal
    }

    fn rest_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.dim()];
        (y[2], y[3]) = (self.params.phase_rad, self.params.start_speed_rad_s);
        y
    }

    fn relative_names(&self) -> &'static [&'static str] {
        if self.ground.flies() {
            &["v1", "cos_phi", "sin_phi", "omega", "y", "vy"]
        } else {
            &["v1", "cos_phi", "sin_phi", "omega"]
        }
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![y[1], y[2].cos(), y[2].sin(), y[3]];
        out.extend_from_slice(&y[4..]);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clutch::Clutch;
    use crate::ground::coulomb::Slip;

    fn robot_on(law: &str, flight: bool) -> MotorRobot {
        let mut v = Values::new();
        v.set(&SOURCE, Value::Word("motor")).unwrap();
        v.set(&STALL_TORQUE, Value::Real(0.6)).unwrap();
        v.set(&NO_LOAD_SPEED, Value::Real(55.0)).unwrap();
        v.set(&ROTOR_INERTIA, Value::Real(5e-4)).unwrap();
        v.set(&BEARING_DAMPING, Value::Real(1e-3)).unwrap();
        v.set(&ground::LAW, Value::Word(if law == "coulomb" { "coulomb" } else { "clutch" })).unwrap();
        v.set(&ground::MU_K_BACK, Value::Real(0.2)).unwrap();
        v.set(&ground::INCLINE, Value::Real(4.0)).unwrap();
        v.set(&ground::FLIGHT, Value::Flag(flight)).unwrap();
        MotorRobot::new(MotorParams::from_values(&v).unwrap()).unwrap()
    }

    fn robot() -> MotorRobot {
        robot_on("clutch", false)
    }

    #[test]
    fn held_rates_are_the_derivatives_along_the_held_flow() {
        let r = robot();
        let y = [0.0, 0.0, 0.7, 31.0];
        let mut dy = [0.0; 4];
        r.rhs(&GroundMode::Clutch(Clutch::Stuck), 0.0, &y, &mut dy);
        let h = 1e-6;
        let at = |s: f64| {
            let ys: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + s * b).collect();
            r.rotor(&ys)
        };
        let rotor = r.rotor(&y);
        for (name, fd, exact) in [
            ("P", (at(h).p - at(-h).p) / (2.0 * h), r.held_force_rate(&y, &rotor)),
            ("W", (at(h).w - at(-h).w) / (2.0 * h), r.held_load_rate(&y, &rotor)),
        ] {
            assert!((fd - exact).abs() < 1e-6 * exact.abs(), "{name}: fd {fd}, exact {exact}");
        }
    }

    /// The residuals of the body's, the rotor's and (in flight) the vertical equation with the
    /// ground's tangential reaction `fx` and normal reaction `n` (module doc).
    fn residuals(r: &MotorRobot, y: &[f64], dy: &[f64], fx: f64, n: f64) -> [f64; 3] {
        let p = r.params;
        let (phi, om, a1, al) = (y[2], y[3], dy[1], dy[3]);
        let ay = if r.ground.flies() { dy[5] } else { 0.0 };
        let (g, alpha) = (p.ground.g, r.incline());
        let m = r.total_mass;
        let (c, s) = (p.m2 * p.r * phi.sin(), p.m2 * p.r * phi.cos());
        [
            m * a1 - (s * om * om + c * al - m * g * alpha.sin() + fx),
            m * ay - (c * om * om - s * al - m * g * alpha.cos() + n),
            r.axle_inertia * al
                - (r.torque(om) - p.bearing_damping_nm_s * om + c * a1
                    - s * ay
                    - p.m2 * g * p.r * (phi + alpha).cos()),
        ]
    }

    #[test]
    fn each_mode_solves_body_and_rotor_together() {
        let y = [0.0, 0.2, 1.1, 40.0, 0.0, 0.0];
        let (clutch, dry, flying) = (robot(), robot_on("coulomb", false), robot_on("coulomb", true));
        let mk = |r: &MotorRobot| (r.params.ground.mu_k, r.params.ground.mu_k_back);
        let cases: [(&MotorRobot, GroundMode, f64); 4] = [
            (&clutch, GroundMode::Clutch(Clutch::Roll), 0.0),
            (&dry, GroundMode::Coulomb(Slip::Forward), -mk(&dry).0),
            (&dry, GroundMode::Coulomb(Slip::Backward), mk(&dry).1),
            (&flying, GroundMode::Airborne, 0.0),
        ];
        for (r, mode, mu) in cases {
            let y = &y[..r.dim()];
            let mut dy = [0.0; 6];
            r.rhs(&mode, 0.0, y, &mut dy[..r.dim()]);
            let n = if mode == GroundMode::Airborne { 0.0 } else { r.normal_load(&mode, 0.0, y) };
            let res = residuals(r, y, &dy, mu * n, n);
            println!("{mode:?}: a1 = {:.6}, Omega' = {:.6}, W = {n:.6}, residuals {res:?}", dy[1], dy[3]);
            assert!(dy[1] != 0.0 && n > 1.0 || mode == GroundMode::Airborne, "{mode:?}: a1 {}, W {n}", dy[1]);
            assert!(res.iter().all(|e| e.abs() < 1e-12), "{mode:?}: residuals {res:?}");
        }
        // In flight the height follows M y'' = F_y - M g cos(alpha), here nonzero.
        let mut dy = [0.0; 6];
        flying.rhs(&GroundMode::Airborne, 0.0, &y, &mut dy);
        assert!(dy[5].abs() > 1.0, "y'' = {}", dy[5]);
    }

    #[test]
    fn friction_beyond_the_painleve_bound_is_refused() {
        // A light body under a bare unbalance: M = 0.12 kg, J_a = m2 r^2 = 1e-5 kg m^2, (m2 r)^2 = 1e-6:
        // K = 2 M J_a / (m2 r)^2 = 2.4, bound sqrt(2.4 * 0.4) = 0.98.
        let mut p = robot_on("coulomb", false).params;
        (p.m1, p.m2, p.r, p.rotor_inertia_kg_m2) = (0.02, 0.1, 0.01, 0.0);
        p.ground.mu_s = 1.0;
        p.ground.mu_s_back = 1.0;
        (p.ground.mu_k, p.ground.mu_k_back) = (0.97, 0.2);
        assert!(MotorRobot::new(p).is_ok());
        p.ground.mu_k = 0.99;
        let err = MotorRobot::new(p).unwrap_err();
        assert_eq!(err.key, "ground.mu_k");
        assert!(
            err.to_string()
                .starts_with("ground.mu_k = 0.99: must be < 0.979796 for excitation.source = motor"),
            "{err}"
        );
        (p.ground.mu_k, p.ground.mu_k_back) = (0.2, 0.99);
        assert_eq!(MotorRobot::new(p).unwrap_err().key, "ground.mu_k_back");
    }
}

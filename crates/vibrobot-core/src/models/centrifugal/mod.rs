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
//! On any ground law ([`crate::ground`]) the active force along the ground is
//! `P = F_c(t) - M g sin(alpha)` and the normal load `W = M g cos(alpha) - m2 r w^2 sin(w t + phi0)`
//! (the rotor's vertical force); the body inertia is `M` under every law.
//!
//! State `[x1, v1]` (in flight `[x1, v1, y, vy]`). Closed-form solution from rest:
//! [`crate::reference::centrifugal`].

pub mod motor;
pub mod planar;
pub mod unbalance;

use crate::chassis::{EXCITER_HEIGHT, FRICTION, WHEELBASE, WHEEL_MASS, WHEEL_RADIUS};
use crate::error::{ParamError, SimError};
use crate::excitation::{reduced_phase, unread_by_source, Excitation, Level, Waveform, SOURCE, WAVEFORM};
use crate::ground::{self, Body, Ground, GroundMode, GroundParams};
use crate::hybrid::{Guard, HybridSystem, Jump};
use crate::initial::{above_floor, StateFlaw};
use crate::model::{Built, ModelSpec, Robot};
use crate::power::{Power, Stored};
use crate::spec::{check_real, Key, Value, Values, BODY};
use crate::spec::{FREQUENCY, GRAZE_SPEED, M1, M2, PHASE, R, ROLLING_DAMPING, ROLLING_RESISTANCE};
use unbalance::{Turn, Unbalance};

/// The centrifugal robot in the registry: `robot.kind = "centrifugal"`.
pub const SPEC: ModelSpec = ModelSpec {
    kind: "centrifugal",
    keys: &[
        &M1,
        &M2,
        &R,
        &ROLLING_RESISTANCE,
        &ROLLING_DAMPING,
        &FREQUENCY,
        &PHASE,
        &WAVEFORM,
        &GRAZE_SPEED,
        &SOURCE,
        &motor::STALL_TORQUE,
        &motor::NO_LOAD_SPEED,
        &motor::ROTOR_INERTIA,
        &motor::BEARING_DAMPING,
        &motor::START_SPEED,
        &ground::LAW,
        &ground::MU_S,
        &ground::MU_K,
        &ground::MU_S_BACK,
        &ground::MU_K_BACK,
        &ground::INCLINE,
        &ground::G,
        &ground::FLIGHT,
        &BODY,
        &planar::PITCH_INERTIA,
        &WHEEL_RADIUS,
        &WHEEL_MASS,
        &WHEELBASE,
        &EXCITER_HEIGHT,
        &FRICTION,
    ],
    build: |v| {
        if v.word(&BODY) == "planar" {
            return planar::build(v);
        }
        let mut built = if v.word(&SOURCE) != "force" { motor::build(v)? } else { build_point(v)? };
        built.notes.extend(planar::unread_by_point(v));
        Ok(built)
    },
};

/// The point-mass robot at constant speed.
fn build_point(v: &Values) -> Result<Built, ParamError> {
    harmonic(v)?;
    let mut built = Built::new(CentrifugalRobot::new(CentrifugalParams::from_values(v))?);
    built.notes.extend(unread_by_source(v, motor::KEYS));
    built.notes.extend(GroundParams::notes(v));
    Ok(built)
}

/// The rotor's force is harmonic: any other `excitation.waveform` is an error.
fn harmonic(v: &Values) -> Result<(), ParamError> {
    if v.word(&WAVEFORM) != "harmonic" {
        return Err(ParamError::new(
            WAVEFORM.path,
            &v.word(&WAVEFORM),
            "harmonic for the centrifugal robot (an unbalanced rotor's force is)",
        ));
    }
    Ok(())
}

/// Steady mean speed of the paper's robot on the clutch, flat and without rolling resistance,
/// `m2 r w / (m1 + m2)`, m/s: from `3T/4` on `v1 = (A/w)(1 + sin(w t))`, `A = m2 r w^2 / M`,
/// grazes zero once a period and never sticks again (the guide's robots chapter derives it).
pub fn closed_form_mean_speed(m1: f64, m2: f64, r: f64, frequency_hz: f64) -> f64 {
    m2 * r * std::f64::consts::TAU * frequency_hz / (m1 + m2)
}

/// Parameters of the centrifugal robot (units, defaults and ranges: the keys named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentrifugalParams {
    /// Body mass `m1`, kg ([`M1`]).
    pub m1: f64,
    /// Unbalanced rotor mass `m2`, kg ([`M2`]).
    pub m2: f64,
    /// Rotor eccentricity `r`, m ([`R`]).
    pub r: f64,
    /// Rotation frequency `f`, Hz ([`FREQUENCY`]; paper: 3, 6, 9).
    pub frequency_hz: f64,
    /// Initial rotor phase `phi0`, rad ([`PHASE`]; taken modulo `2 pi`).
    pub phase_rad: f64,
    /// Coulomb rolling resistance `F_r`, N ([`ROLLING_RESISTANCE`]; not in the paper).
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m ([`ROLLING_DAMPING`]; not in the paper).
    pub damping_n_s_m: f64,
    /// Clutch graze threshold, m/s ([`GRAZE_SPEED`]; see [`crate::clutch`]).
    pub graze_speed: f64,
    /// The ground ([`crate::ground`]'s keys).
    pub ground: GroundParams,
}

impl CentrifugalParams {
    /// The parameters of `v` (absent keys take their defaults).
    pub fn from_values(v: &Values) -> Self {
        CentrifugalParams {
            m1: v.real(&M1),
            m2: v.real(&M2),
            r: v.real(&R),
            frequency_hz: v.real(&FREQUENCY),
            phase_rad: v.real(&PHASE),
            resistance_n: v.real(&ROLLING_RESISTANCE),
            damping_n_s_m: v.real(&ROLLING_DAMPING),
            graze_speed: v.real(&GRAZE_SPEED),
            ground: GroundParams::from_values(v),
        }
    }

    /// Each parameter with its key.
    fn keyed(&self) -> [(&'static Key, f64); 8] {
        [
            (&M1, self.m1),
            (&M2, self.m2),
            (&R, self.r),
            (&FREQUENCY, self.frequency_hz),
            (&PHASE, self.phase_rad),
            (&ROLLING_RESISTANCE, self.resistance_n),
            (&ROLLING_DAMPING, self.damping_n_s_m),
            (&GRAZE_SPEED, self.graze_speed),
        ]
    }
}

impl Default for CentrifugalParams {
    /// The paper's robot at 6 Hz: every key at its default.
    fn default() -> Self {
        CentrifugalParams::from_values(&Values::new())
    }
}

/// The centrifugal robot as a hybrid system with modes [`GroundMode`].
#[derive(Debug, Clone)]
pub struct CentrifugalRobot {
    /// Its parameters.
    pub params: CentrifugalParams,
    /// Total mass `M = m1 + m2`, kg.
    pub total_mass: f64,
    /// The ground it stands on.
    pub ground: Ground,
    excitation: Excitation,
}

impl CentrifugalRobot {
    /// The robot of `params`, checked.
    pub fn new(params: CentrifugalParams) -> Result<Self, ParamError> {
        for (key, v) in params.keyed() {
            check_real(key, v)?;
        }
        let phase_rad = reduced_phase(params.phase_rad)?;
        let w = std::f64::consts::TAU * params.frequency_hz;
        let excitation = Excitation {
            amplitude: params.m2 * params.r * w * w,
            frequency_hz: params.frequency_hz,
            phase_rad,
            waveform: Waveform::Harmonic,
        };
        let total_mass = params.m1 + params.m2;
        let body = Body {
            mass: total_mass,
            carried_mass: total_mass,
            lift_n: excitation.amplitude,
            omega: w,
            phase: phase_rad,
            dim: 2,
            resistance_n: params.resistance_n,
            damping_n_s_m: params.damping_n_s_m,
            graze_speed: params.graze_speed,
        };
        let ground = Ground::new(&params.ground, body)?;
        Ok(CentrifugalRobot { params, total_mass, ground, excitation })
    }

    /// Centrifugal force `F_c(t)`, N.
    pub fn force(&self, t: f64) -> f64 {
        self.excitation.force(t, Level::Smooth)
    }

    /// The rotor's angle at `t`, and gravity along the slope and normal to it per unit mass
    /// (`g sin(alpha)`, `g cos(alpha)`).
    fn rotation(&self, t: f64) -> (Turn, f64, f64) {
        let g_normal = self.ground.load.static_n / self.total_mass;
        (Turn::at(&self.excitation, t), self.ground.slope_accel, g_normal)
    }

    /// The rotor.
    fn unbalance(&self) -> Unbalance {
        Unbalance { m2: self.params.m2, r: self.params.r }
    }

    /// Active force along the ground `P = F_c(t) - M g sin(alpha)`, N.
    pub fn active_force(&self, t: f64) -> f64 {
        self.force(t) - self.total_mass * self.ground.slope_accel
    }
}

impl HybridSystem for CentrifugalRobot {
    type Mode = GroundMode;

    fn dim(&self) -> usize {
        2 + self.ground.extra_dim()
    }

    fn state_names(&self) -> &'static [&'static str] {
        if self.ground.flies() {
            &["x1", "v1", "y", "vy"]
        } else {
            &["x1", "v1"]
        }
    }

    fn rhs(&self, mode: &GroundMode, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        self.ground.rhs(*mode, t, y, self.active_force(t), dy);
    }

    fn jacobian(&self, mode: &GroundMode, _t: f64, _y: &[f64], jac: &mut [f64]) {
        self.state_jacobian(*mode, jac);
    }

    fn guards(&self, mode: &GroundMode) -> &'static [Guard] {
        self.ground.guards(*mode)
    }

    fn guard_values(&self, mode: &GroundMode, t: f64, y: &[f64], out: &mut [f64]) {
        let rate = || self.excitation.force_rate(t, Level::Smooth);
        self.ground.guard_values(*mode, t, y, self.active_force(t), rate, out);
    }

    fn jump(&self, mode: &GroundMode, index: usize, t: f64, y: &mut [f64]) -> Jump<GroundMode> {
        let rate = self.excitation.force_rate(t, Level::Smooth);
        let (mode, kind) = self.ground.jump(*mode, index, t, y, self.active_force(t), rate);
        Jump { mode, kind }
    }

    fn initial_mode(&self, t: f64, y: &[f64]) -> GroundMode {
        self.ground.initial(t, y, self.active_force(t))
    }

    fn admissible(&self, mode: &GroundMode, t: f64, _y: &[f64]) -> Result<(), SimError> {
        self.ground.admissible(*mode, t)
    }

    fn max_step(&self) -> f64 {
        0.25 * self.excitation.period()
    }

    /// Linear within each mode: the rotor's forces are harmonic at `w`.
    fn linear_in_modes(&self) -> Result<f64, String> {
        Ok(self.excitation.omega())
    }
}

impl Robot for CentrifugalRobot {
    const KIND: &'static str = SPEC.kind;

    /// In flight, the height `y` must not be below the floor.
    fn check_start(&self, _t: f64, y: &[f64]) -> Result<(), StateFlaw> {
        if self.ground.flies() {
            above_floor(y, 2)?;
        }
        Ok(())
    }

    /// The unbalance at `(x1 + r cos(phi), y + r sin(phi))` turning at `w` (as the user guide's
    /// energy chapter writes it, with the height `y` and its rate in flight): kinetic
    /// `1/2 M (v1^2 + vy^2) - m2 r w sin(phi) v1 + m2 r w cos(phi) vy + 1/2 m2 r^2 w^2`,
    /// gravitational `M g (x1 sin(alpha) + y cos(alpha)) + m2 g r sin(phi + alpha)`.
    fn stored_energy(&self, t: f64, y: &[f64]) -> Stored {
        let (turn, gs, gc) = self.rotation(t);
        let (h, vy) = if self.ground.flies() { (y[2], y[3]) } else { (0.0, 0.0) };
        let m = self.total_mass;
        let rotor = self.unbalance();
        Stored {
            kinetic: rotor.kinetic(&turn, 0.5 * m * (y[1] * y[1] + vy * vy), [y[1], vy]),
            elastic: 0.0,
            magnetic: 0.0,
            gravitational: rotor.gravitational(&turn, m * (gs * y[0] + gc * h), gs, gc),
        }
    }

    /// Shaft power `tau w`, `tau = m2 g r cos(phi + alpha) - m2 r x1'' sin(phi) + m2 r y'' cos(phi)`
    /// (the torque that holds the speed; `y'' = 0` on the floor), and the ground's losses.
    fn power(&self, mode: &GroundMode, t: f64, y: &[f64]) -> Power {
        let (turn, gs, gc) = self.rotation(t);
        let mut dy = [0.0; 4];
        self.rhs(mode, t, y, &mut dy[..y.len()]);
        let ay = if self.ground.flies() { dy[3] } else { 0.0 };
        let tau = self.unbalance().torque(&turn, [dy[1], ay], gs, gc);
        let mut out = Power { input: tau * turn.w, ..Power::default() };
        self.ground.losses(*mode, y[1], || self.ground.load.at(t), &mut out);
        out
    }

    /// The drive keeps `w` through a jump: it supplies the impulsive torque
    /// `Λphi = Δp_phi = m2 r (cos(phi) Δvy - sin(phi) Δv1)`, and its work `w Λphi`.
    fn impulsive_work(&self, t: f64, before: &[f64], after: &[f64]) -> f64 {
        let (turn, _, _) = self.rotation(t);
        let dvy = if self.ground.flies() { after[3] - before[3] } else { 0.0 };
        self.unbalance().impulsive_work(&turn, [after[1] - before[1], dvy])
    }

    fn title(&self) -> String {
        format!("Centrifugal robot, f = {} Hz", self.params.frequency_hz)
    }

    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let p = &self.params;
        let real = |name, v| (name, Some(Value::Real(v)));
        let mut out = vec![
            real("m1_kg", p.m1),
            real("m2_kg", p.m2),
            real("r_m", p.r),
            real("frequency_hz", p.frequency_hz),
            real("phase_rad", p.phase_rad),
            real("total_mass_kg", self.total_mass),
            real("rolling_resistance_n", p.resistance_n),
            real("rolling_damping_n_s_m", p.damping_n_s_m),
            real("force_amplitude_n", self.excitation.amplitude),
            ("waveform", Some(Value::Word("harmonic"))),
        ];
        out.extend(p.ground.parameters());
        out
    }

    /// The closed-form steady mean speed `m2 r w / (m1 + m2)`, m/s, when it applies (the
    /// clutch law on flat ground without rolling resistance, and without lift-off).
    fn reference_mean_speed(&self) -> Option<f64> {
        let p = &self.params;
        (p.resistance_n == 0.0
            && p.damping_n_s_m == 0.0
            && p.ground.law == ground::LawKind::Clutch
            && p.ground.incline_deg == 0.0
            && !(p.ground.flight && self.ground.load.static_n <= self.ground.load.lift_n))
            .then(|| closed_form_mean_speed(p.m1, p.m2, p.r, p.frequency_hz))
    }

    fn excitation(&self) -> &Excitation {
        &self.excitation
    }

    fn rest_state(&self) -> Vec<f64> {
        vec![0.0; self.dim()]
    }

    fn ground(&self) -> &Ground {
        &self.ground
    }

    fn relative_names(&self) -> &'static [&'static str] {
        if self.ground.flies() {
            &["v1", "y", "vy"]
        } else {
            &["v1"]
        }
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        y[1..].to_vec()
    }
}

/// The analytic state Jacobian (the active force depends on time alone).
impl CentrifugalRobot {
    /// `df/dy` of `mode`, row-major: `x1' = v1`, and the ground law's rows.
    fn state_jacobian(&self, mode: GroundMode, jac: &mut [f64]) {
        let n = self.dim();
        jac.fill(0.0);
        jac[1] = 1.0;
        self.ground.jacobian_rows(mode, &[0.0; 4][..n], jac);
    }
}

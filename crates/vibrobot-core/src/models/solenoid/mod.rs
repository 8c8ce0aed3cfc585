//! Robot 2: solenoid exciter with impacts (vibro-impact), paper Fig. 3, eqs (1)–(4).
//!
//! Body `x1`, plunger `x2` (absolute), relative displacement `d = x2 - x1`. The return
//! spring `k1` (with optional damping `c1`, the plunger's guide friction) joins plunger and
//! body; the rubber buffer is a one-sided spring `k2` (with optional Kelvin–Voigt damping
//! `c2`) that acts while the contact is closed, i.e. from the instant `d` rises through the
//! gap `delta0` until it falls back through it. The solenoid force `F(t)` acts on the body
//! with `+` and on the plunger with `-`:
//!
//! ```text
//! contact = k2 (d - delta0) + c2 (v2 - v1)   while closed, else 0     (3), never < 0
//! N(t, y) = F(t) + k1 d + c1 (v2 - v1) + contact                      net active body force
//! Roll:   M_b a1 = N - F_r - c_r v1                                   (1), F_r = c_r = 0 in the paper
//!         m2 a2  = -F(t) - k1 d - c1 (v2 - v1) - contact              (2)
//! Stuck:  a1 = 0,  plunger as in (2)                                  (4)
//! ```
//!
//! `c1`, `c2`, `F_r` and `c_r` are extensions (default 0). Without any damping the plunger's
//! free oscillation never decays, and the motion never becomes periodic.
//!
//! The buffer never pulls (the user guide's buffer chapter, `docs/src/models/buffer.md`): with `delta = d - delta0` its force is
//! `max(0, k2 delta + c2 delta')`. With `c2 > 0` the damped force reaches zero before the gap
//! reopens (the plunger leaves faster than the rubber recovers): the clamp engages
//! (`contact_clamp`, contact [`Contact::Clamped`], no buffer force while `delta > 0`) and lets
//! go if `k2 delta + c2 delta'` rises through zero again (`contact_unclamp`) or the gap reopens
//! (`contact_open`). With `c2 = 0` the clamp and the gap coincide and no clamp guard exists.
//!
//! `robot.contact_law = "hunt_crossley"` replaces the linear law by Hunt and Crossley's
//! `k2 delta^n (1 + lambda delta')` ([`ContactLaw`]; `k2` then in N/m^n, `n` =
//! `contact_exponent`, `lambda` = `contact_damping_s_m`; `c2` must stay 0). Its damping grows
//! with the penetration, so the force is continuous at closing; the clamp (`1 + lambda delta'`
//! through 0 while `delta > 0`, i.e. the plunger leaving faster than `1/lambda`) is the same
//! switching event. With `n = 1`, `lambda = 0` it is the paper's undamped linear law; with
//! `n = 1`, `lambda > 0` it is *not* a Kelvin–Voigt law (its damper `k2 lambda delta delta'`
//! grows with the penetration).
//!
//! `M_b` is the body inertia of eq. (1): the paper prints `m1 + m2`, which counts the
//! plunger twice (it has its own equation, (2)); [`BodyInertia`] offers both. Eq. (4) prints
//! the `k2` term with the sign flipped against eq. (1); the text ("the sum of all the active
//! forces exerted on the robot's body") gives `N` above, which is what is used.
//!
//! On any ground law ([`crate::ground`]) the active force along the ground is
//! `P = N - m1 g sin(alpha)` (the body's own weight, whatever `body_inertia` says) and the
//! plunger carries its own `-m2 g sin(alpha)`; the normal load is `(m1 + m2) g cos(alpha)`,
//! constant. On the Coulomb law with `body_inertia = "physical"` this is the capsule robot of
//! Liu, Wiercigroch and Pavlovskaia (shell `m1`, inner mass `m2`, spring `k1`/`c1`, secondary
//! spring `k2` at gap `delta0`).
//!
//! State `[x1, v1, x2, v2]` (in flight `[x1, v1, x2, v2, y, vy]`); modes
//! `(GroundMode, Contact, Level)`.

pub mod coil;
pub mod restitution;

use crate::error::{ParamError, SimError};
use crate::events::{EventClass, EventKind};
use crate::excitation::{
    reduced_phase, unread_by_source, Excitation, Level, Waveform, DUTY, SOURCE, WAVEFORM,
};
use crate::ground::{self, Body, Ground, GroundMode, GroundParams};
use crate::hybrid::{Direction, Guard, GuardList, HybridSystem, Jump};
use crate::initial::{above_floor, StateFlaw};
use crate::model::{Built, ModelSpec, Robot};
use crate::power::{Loss, Power, Stored};
use crate::spec::{check_real, real_key, DefaultValue, Domain, Key, Range, Value, Values};
use crate::spec::{BODY, FREQUENCY, GRAZE_SPEED, M1, M2, PHASE, R, ROLLING_DAMPING, ROLLING_RESISTANCE};

/// The plunger reaches the buffer.
pub const CONTACT_CLOSE: EventKind = EventKind::new("contact_close", EventClass::Impact);
/// The plunger leaves the buffer.
pub const CONTACT_OPEN: EventKind = EventKind::new("contact_open", EventClass::Other);
/// The damped buffer's force reaches zero before the gap reopens (it cannot pull).
pub const CONTACT_CLAMP: EventKind = EventKind::new("contact_clamp", EventClass::Other);
/// The damped buffer pushes again.
pub const CONTACT_UNCLAMP: EventKind = EventKind::new("contact_unclamp", EventClass::Other);

real_key!(
    K1,
    "robot.k1",
    "N/m",
    DefaultValue::Real(22.0),
    Range::NonNegative,
    "plunger return spring (solenoid)"
);
real_key!(
    C1,
    "robot.c1",
    "N s/m",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "plunger damping parallel to k1 (solenoid; not in the paper)"
);
real_key!(
    K2,
    "robot.k2",
    "N/m",
    DefaultValue::Real(1000.0),
    Range::Positive,
    "rubber buffer stiffness (solenoid); in N/m^n under contact_law = hunt_crossley"
);
real_key!(
    C2,
    "robot.c2",
    "N s/m",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "buffer damping, Kelvin-Voigt, clamped so the buffer never pulls (solenoid; not in the paper)"
);
real_key!(
    DELTA0,
    "robot.delta0",
    "m",
    DefaultValue::Real(0.009),
    Range::NonNegative,
    "impact gap between plunger and buffer at rest (solenoid)"
);
/// Key `robot.contact_law`.
pub const CONTACT_LAW: Key = Key {
    path: "robot.contact_law",
    unit: "-",
    default: DefaultValue::Word("linear"),
    domain: Domain::Choice(&["linear", "hunt_crossley"]),
    meaning: "buffer law: linear = max(0, k2 delta + c2 delta'), hunt_crossley = max(0, k2 delta^n (1 + lambda delta')) (solenoid)",
};
real_key!(
    CONTACT_EXPONENT,
    "robot.contact_exponent",
    "-",
    DefaultValue::Real(1.5),
    Range::Positive,
    "Hunt-Crossley exponent n (solenoid, contact_law = hunt_crossley)"
);
real_key!(
    CONTACT_DAMPING,
    "robot.contact_damping_s_m",
    "s/m",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "Hunt-Crossley damping lambda (solenoid, contact_law = hunt_crossley); or give contact_restitution and contact_impact_speed_m_s"
);
real_key!(
    CONTACT_RESTITUTION,
    "robot.contact_restitution",
    "-",
    DefaultValue::Derived("none: contact_damping_s_m is used"),
    Range::Interval { lo: 0.0, lo_open: true, hi: 1.0, hi_open: false },
    "Hunt-Crossley restitution e at contact_impact_speed_m_s, converted exactly to lambda (solenoid, contact_law = hunt_crossley)"
);
real_key!(
    CONTACT_IMPACT_SPEED,
    "robot.contact_impact_speed_m_s",
    "m/s",
    DefaultValue::Derived("none"),
    Range::Positive,
    "impact speed at which contact_restitution holds (solenoid, contact_law = hunt_crossley)"
);
/// Key `robot.body_inertia`.
pub const BODY_INERTIA: Key = Key {
    path: "robot.body_inertia",
    unit: "-",
    default: DefaultValue::Word("paper"),
    domain: Domain::Choice(&["paper", "physical"]),
    meaning: "body inertia of eq. (1): paper = m1 + m2 as printed, physical = m1 (solenoid)",
};
real_key!(
    AMPLITUDE,
    "excitation.amplitude_n",
    "N",
    DefaultValue::Derived("m2 r (2 pi f)^2"),
    Range::Positive,
    "solenoid force amplitude F0 (centrifugal: always m2 r w^2, not settable)"
);

/// The solenoid robot in the registry: `robot.kind = "solenoid"`.
pub const SPEC: ModelSpec = ModelSpec {
    kind: "solenoid",
    keys: &[
        &M1,
        &M2,
        &R,
        &K1,
        &C1,
        &K2,
        &C2,
        &CONTACT_LAW,
        &CONTACT_EXPONENT,
        &CONTACT_DAMPING,
        &CONTACT_RESTITUTION,
        &CONTACT_IMPACT_SPEED,
        &DELTA0,
        &BODY_INERTIA,
        &ROLLING_RESISTANCE,
        &ROLLING_DAMPING,
        &FREQUENCY,
        &PHASE,
        &WAVEFORM,
        &AMPLITUDE,
        &DUTY,
        &GRAZE_SPEED,
        &SOURCE,
        &coil::VOLTAGE,
        &coil::RESISTANCE,
        &coil::L_INF,
        &coil::L0,
        &coil::A,
        &coil::GAP0,
        &ground::LAW,
        &ground::MU_S,
        &ground::MU_K,
        &ground::MU_S_BACK,
        &ground::MU_K_BACK,
        &ground::INCLINE,
        &ground::G,
        &ground::FLIGHT,
        &BODY,
    ],
    build: |v| {
        if v.word(&BODY) != "point" {
            return Err(ParamError::new(
                BODY.path,
                &v.word(&BODY),
                "point for the solenoid robot (the planar body is the centrifugal robot's)",
            ));
        }
        ContactLaw::check_restitution(v)?;
        if v.word(&SOURCE) != "force" {
            return coil::build(v);
        }
        let mut built = Built::new(SolenoidRobot::new(SolenoidParams::from_values(v))?);
        built.notes.extend(GroundParams::notes(v));
        built.notes.extend(ContactLaw::notes(v));
        if v.has(&AMPLITUDE) && v.has(&R) {
            built.notes.push(format!("{} is ignored: {} is given", R.path, AMPLITUDE.path));
        }
        if v.has(&DUTY) && v.word(&WAVEFORM) == "harmonic" {
            built.notes.push(format!("{} is ignored: the waveform is harmonic", DUTY.path));
        }
        built.notes.extend(unread_by_source(v, coil::KEYS));
        Ok(built)
    },
};

/// Body inertia `M_b` in eq. (1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyInertia {
    /// `M_b = m1 + m2`, as printed in the paper (reproduces its figures).
    Paper,
    /// `M_b = m1`: the plunger's inertia appears once, in eq. (2).
    Physical,
}

/// The buffer's force law (the user guide's buffer chapter), with `delta = d - delta0`; the
/// buffer never pulls, so either law's force is `max(0, law)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactLaw {
    /// `k2 delta + c2 delta'`: eq. (3) with the optional Kelvin–Voigt damper `c2`.
    Linear,
    /// `k2 delta^n (1 + lambda delta')` (Hunt and Crossley 1975): `k2` in N/m^n, the damping
    /// vanishes with the penetration, so the force starts and ends at zero.
    HuntCrossley {
        /// `n` ([`CONTACT_EXPONENT`]).
        exponent: f64,
        /// `lambda`, s/m ([`CONTACT_DAMPING`]).
        damping_s_m: f64,
    },
}

impl ContactLaw {
    /// The law of `v` ([`CONTACT_LAW`] and its keys): the damping as given, or converted from
    /// a restitution at an impact speed ([`restitution::damping_for`]).
    pub fn from_values(v: &Values) -> Self {
        let damping_s_m = match (v.real_opt(&CONTACT_RESTITUTION), v.real_opt(&CONTACT_IMPACT_SPEED)) {
            (Some(e), Some(speed)) => restitution::damping_for(e, speed),
            _ => v.real(&CONTACT_DAMPING),
        };
        match v.word(&CONTACT_LAW) {
            "hunt_crossley" => ContactLaw::HuntCrossley { exponent: v.real(&CONTACT_EXPONENT), damping_s_m },
            _ => ContactLaw::Linear,
        }
    }

    /// Under Hunt–Crossley, a restitution needs its impact speed and the other way round, and
    /// excludes a damping given beside it (under the linear law all three are ignored, and
    /// noted).
    fn check_restitution(v: &Values) -> Result<(), ParamError> {
        if v.word(&CONTACT_LAW) != "hunt_crossley" {
            return Ok(());
        }
        let (e, speed) = (v.real_opt(&CONTACT_RESTITUTION), v.real_opt(&CONTACT_IMPACT_SPEED));
        let missing = |given: &Key, value: f64, other: &Key| {
            ParamError::new(
                given.path,
                &value,
                format!("given with {} (the impact speed it holds at)", other.path),
            )
        };
        match (e, speed) {
            (Some(e), None) => Err(missing(&CONTACT_RESTITUTION, e, &CONTACT_IMPACT_SPEED)),
            (None, Some(s)) => Err(missing(&CONTACT_IMPACT_SPEED, s, &CONTACT_RESTITUTION)),
            (Some(e), Some(s)) => {
                check_real(&CONTACT_RESTITUTION, e)?;
                check_real(&CONTACT_IMPACT_SPEED, s)?;
                if v.has(&CONTACT_DAMPING) {
                    let d = v.real(&CONTACT_DAMPING);
                    let expected =
                        format!("absent when {} is given (it sets the damping)", CONTACT_RESTITUTION.path);
                    return Err(ParamError::new(CONTACT_DAMPING.path, &d, expected));
                }
                Ok(())
            }
            (None, None) => Ok(()),
        }
    }

    /// Notes on given Hunt–Crossley keys under the linear law.
    fn notes(v: &Values) -> Vec<String> {
        if v.word(&CONTACT_LAW) != "linear" {
            return Vec::new();
        }
        [&CONTACT_EXPONENT, &CONTACT_DAMPING, &CONTACT_RESTITUTION, &CONTACT_IMPACT_SPEED]
            .into_iter()
            .filter(|k| v.has(k))
            .map(|k| format!("{} is ignored: {} is linear", k.path, CONTACT_LAW.path))
            .collect()
    }

    /// Checks the law's values, and that `c2` (the linear law's damper) is not given beside
    /// the Hunt–Crossley damping: two dampers for one buffer would be a silent surprise.
    fn check(&self, c2: f64) -> Result<(), ParamError> {
        if let ContactLaw::HuntCrossley { exponent, damping_s_m } = *self {
            check_real(&CONTACT_EXPONENT, exponent)?;
            check_real(&CONTACT_DAMPING, damping_s_m)?;
            if c2 != 0.0 {
                return Err(ParamError::new(
                    C2.path,
                    &c2,
                    format!(
                        "0 under {} = hunt_crossley (its damping is {})",
                        CONTACT_LAW.path, CONTACT_DAMPING.path
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Buffer contact state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// `d < delta0`: no buffer force.
    Open,
    /// `d >= delta0` and the buffer pushes with `k2 delta + c2 delta' >= 0`.
    Closed,
    /// `d >= delta0` but `k2 delta + c2 delta' < 0`: the buffer cannot pull, its force is 0
    /// (only with `c2 > 0`).
    Clamped,
}

/// Mode of the solenoid robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SolenoidMode {
    /// The body's mode on the ground.
    pub ground: GroundMode,
    /// The buffer's.
    pub contact: Contact,
    /// Active level of a piecewise waveform.
    pub level: Level,
}

/// Parameters of the solenoid robot (units, defaults and ranges: the keys named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolenoidParams {
    /// Body mass `m1`, kg ([`M1`]).
    pub m1: f64,
    /// Plunger mass `m2`, kg ([`M2`]).
    pub m2: f64,
    /// Return spring stiffness `k1`, N/m ([`K1`]).
    pub k1: f64,
    /// Plunger damping `c1` (parallel to `k1`), N s/m ([`C1`]; not in the paper).
    pub c1: f64,
    /// Buffer (impact) stiffness `k2`, N/m ([`K2`]).
    pub k2: f64,
    /// Buffer damping `c2`, N s/m ([`C2`]; clamped Kelvin–Voigt, not in the paper).
    pub c2: f64,
    /// The buffer's force law ([`CONTACT_LAW`]).
    pub contact_law: ContactLaw,
    /// Impact gap `delta0`, m ([`DELTA0`]).
    pub delta0: f64,
    /// [`BODY_INERTIA`].
    pub body_inertia: BodyInertia,
    /// Solenoid force amplitude `F0`, N ([`AMPLITUDE`]; paper: `m2_rotor r w^2` = 3.979 N at 6 Hz).
    pub amplitude_n: f64,
    /// Excitation frequency `f`, Hz ([`FREQUENCY`]; paper: 6).
    pub frequency_hz: f64,
    /// Excitation phase, rad ([`PHASE`]; taken modulo `2 pi`).
    pub phase_rad: f64,
    /// Force waveform ([`WAVEFORM`], [`DUTY`]).
    pub waveform: Waveform,
    /// Coulomb rolling resistance `F_r`, N ([`ROLLING_RESISTANCE`]; not in the paper).
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m ([`ROLLING_DAMPING`]; not in the paper).
    pub damping_n_s_m: f64,
    /// Clutch graze threshold, m/s ([`GRAZE_SPEED`]; see [`crate::clutch`]).
    pub graze_speed: f64,
    /// The ground ([`crate::ground`]'s keys).
    pub ground: GroundParams,
}

impl SolenoidParams {
    /// The parameters of `v` (absent keys take their defaults; the amplitude's default is
    /// the paper's "equal to that of the centrifugal force of the unbalanced rotor",
    /// `m2 r w^2`).
    pub fn from_values(v: &Values) -> Self {
        let m2 = v.real(&M2);
        let frequency_hz = v.real(&FREQUENCY);
        let w = std::f64::consts::TAU * frequency_hz;
        SolenoidParams {
            m1: v.real(&M1),
            m2,
            k1: v.real(&K1),
            c1: v.real(&C1),
            k2: v.real(&K2),
            c2: v.real(&C2),
            contact_law: ContactLaw::from_values(v),
            delta0: v.real(&DELTA0),
            body_inertia: match v.word(&BODY_INERTIA) {
                "physical" => BodyInertia::Physical,
                _ => BodyInertia::Paper,
            },
            amplitude_n: v.real_opt(&AMPLITUDE).unwrap_or_else(|| m2 * v.real(&R) * w * w),
            frequency_hz,
            phase_rad: v.real(&PHASE),
            waveform: Waveform::from_values(v),
            resistance_n: v.real(&ROLLING_RESISTANCE),
            damping_n_s_m: v.real(&ROLLING_DAMPING),
            graze_speed: v.real(&GRAZE_SPEED),
            ground: GroundParams::from_values(v),
        }
    }

    /// Each real parameter with its key.
    fn keyed(&self) -> [(&'static Key, f64); 12] {
        [
            (&M1, self.m1),
            (&M2, self.m2),
            (&K1, self.k1),
            (&C1, self.c1),
            (&K2, self.k2),
            (&C2, self.c2),
            (&DELTA0, self.delta0),
            (&AMPLITUDE, self.amplitude_n),
            (&FREQUENCY, self.frequency_hz),
            (&ROLLING_RESISTANCE, self.resistance_n),
            (&ROLLING_DAMPING, self.damping_n_s_m),
            (&GRAZE_SPEED, self.graze_speed),
        ]
    }
}

impl Default for SolenoidParams {
    /// The paper's robot at 6 Hz: every key at its default.
    fn default() -> Self {
        SolenoidParams::from_values(&Values::new())
    }
}

/// The solenoid robot as a hybrid system.
#[derive(Debug, Clone)]
pub struct SolenoidRobot {
    /// Its parameters.
    pub params: SolenoidParams,
    /// Body inertia `M_b`, kg.
    pub body_mass: f64,
    /// The ground it stands on.
    pub ground: Ground,
    excitation: Excitation,
}

/// Guard of an open contact: the gap closing (`d - delta0` rising through 0).
pub const CLOSE_GUARD: Guard = Guard { name: "contact_gap", direction: Direction::Up };
/// Guard of a closed or clamped contact: the buffer released (`d - delta0` falling through 0).
pub const OPEN_GUARD: Guard = Guard { name: "contact_gap", direction: Direction::Down };
/// Guard of a closed, damped contact: the buffer force `k2 delta + c2 delta'` falling through 0.
pub const CLAMP_GUARD: Guard = Guard { name: "contact_force", direction: Direction::Down };
/// Guard of a clamped contact: the buffer force rising through 0 again.
pub const UNCLAMP_GUARD: Guard = Guard { name: "contact_force", direction: Direction::Up };

/// The contact's guards: open, closed, closed and damped, clamped.
const CONTACT_GUARDS: [&[Guard]; 4] =
    [&[CLOSE_GUARD], &[OPEN_GUARD], &[OPEN_GUARD, CLAMP_GUARD], &[OPEN_GUARD, UNCLAMP_GUARD]];

/// The guards of every mode: the ground mode's (see [`GroundMode::GUARDS`]) followed by the
/// contact's, by ground mode, lift-off watched or not, and contact guard set.
static GUARDS: [[[GuardList; 4]; 2]; GroundMode::COUNT] = {
    let ground = GroundMode::GUARDS;
    let mut table = [[[GuardList::join(&[], &[]); 4]; 2]; GroundMode::COUNT];
    let mut i = 0;
    while i < GroundMode::COUNT {
        let mut j = 0;
        while j < 4 {
            table[i][0][j] = GuardList::join(ground[i][0].as_slice(), CONTACT_GUARDS[j]);
            table[i][1][j] = GuardList::join(ground[i][1].as_slice(), CONTACT_GUARDS[j]);
            j += 1;
        }
        i += 1;
    }
    table
};

impl SolenoidRobot {
    /// The robot of `params`, checked.
    pub fn new(params: SolenoidParams) -> Result<Self, ParamError> {
        for (key, v) in params.keyed() {
            check_real(key, v)?;
        }
        params.contact_law.check(params.c2)?;
        let phase_rad = reduced_phase(params.phase_rad)?;
        params.waveform.check()?;
        let body_mass = match params.body_inertia {
            BodyInertia::Paper => params.m1 + params.m2,
            BodyInertia::Physical => params.m1,
        };
        let excitation = Excitation {
            amplitude: params.amplitude_n,
            frequency_hz: params.frequency_hz,
            phase_rad,
            waveform: params.waveform,
        };
        let body = Body {
            mass: body_mass,
            carried_mass: params.m1 + params.m2,
            lift_n: 0.0,
            omega: 0.0,
            phase: 0.0,
            dim: 4,
            resistance_n: params.resistance_n,
            damping_n_s_m: params.damping_n_s_m,
            graze_speed: params.graze_speed,
        };
        let ground = Ground::new(&params.ground, body)?;
        Ok(SolenoidRobot { params, body_mass, ground, excitation })
    }

    /// Penetration `delta = d - delta0` and its rate, m and m/s.
    fn penetration(&self, y: &[f64]) -> (f64, f64) {
        (y[2] - y[0] - self.params.delta0, y[3] - y[1])
    }

    /// The unclamped buffer law, N: `k2 delta + c2 delta'` or `k2 delta^n (1 + lambda delta')`
    /// (with `delta^n` read as 0 for `delta <= 0`).
    pub fn buffer_law(&self, y: &[f64]) -> f64 {
        let (delta, rate) = self.penetration(y);
        let p = &self.params;
        match p.contact_law {
            ContactLaw::Linear => p.k2 * delta + p.c2 * rate,
            ContactLaw::HuntCrossley { exponent, damping_s_m } => {
                p.k2 * delta.max(0.0).powf(exponent) * (1.0 + damping_s_m * rate)
            }
        }
    }

    /// The rate of the Hunt–Crossley law `k2 delta^n (1 + lambda delta')` along a flow with
    /// `delta'' = accel`, N/s (0 for `delta <= 0`).
    fn hunt_crossley_rate(&self, y: &[f64], accel: f64, n: f64, lambda: f64) -> f64 {
        let (delta, rate) = self.penetration(y);
        if delta <= 0.0 {
            return 0.0;
        }
        let power = delta.powf(n);
        self.params.k2 * (n * power / delta * rate * (1.0 + lambda * rate) + power * lambda * accel)
    }

    /// The buffer's elastic force `k2 delta^n` (`n = 1`: linear) and its potential
    /// `k2 delta^(n+1) / (n + 1)`, for `delta > 0` (else 0).
    fn buffer_elastic(&self, y: &[f64]) -> (f64, f64) {
        let delta = self.penetration(y).0.max(0.0);
        let p = &self.params;
        match p.contact_law {
            ContactLaw::Linear => (p.k2 * delta, 0.5 * p.k2 * delta * delta),
            ContactLaw::HuntCrossley { exponent: n, .. } => {
                let force = p.k2 * delta.powf(n);
                (force, force * delta / (n + 1.0))
            }
        }
    }

    /// The buffer law's slopes `dF/d(delta)` and `dF/d(delta')` at `y`: `k2`, `c2` (linear);
    /// `k2 n delta^(n-1) (1 + lambda delta')`, `k2 delta^n lambda` (Hunt–Crossley, 0 for
    /// `delta <= 0`).
    fn buffer_slopes(&self, y: &[f64]) -> (f64, f64) {
        let p = &self.params;
        match p.contact_law {
            ContactLaw::Linear => (p.k2, p.c2),
            ContactLaw::HuntCrossley { exponent: n, damping_s_m: lambda } => {
                let (delta, rate) = self.penetration(y);
                if delta <= 0.0 {
                    return (0.0, 0.0);
                }
                let power = delta.powf(n);
                (p.k2 * n * power / delta * (1.0 + lambda * rate), p.k2 * power * lambda)
            }
        }
    }

    /// Whether the buffer is damped, so that its force can reach zero while `delta > 0` (the
    /// clamp guard exists only then).
    fn buffer_damped(&self) -> bool {
        match self.params.contact_law {
            ContactLaw::Linear => self.params.c2 > 0.0,
            ContactLaw::HuntCrossley { damping_s_m, .. } => damping_s_m > 0.0,
        }
    }

    /// Buffer force on the body (and minus that on the plunger), N.
    fn contact(&self, mode: &SolenoidMode, y: &[f64]) -> f64 {
        match mode.contact {
            Contact::Open | Contact::Clamped => 0.0,
            Contact::Closed => self.buffer_law(y),
        }
    }

    /// Spring, damper and buffer force of the plunger on the body, N.
    fn coupling(&self, mode: &SolenoidMode, y: &[f64]) -> f64 {
        let p = &self.params;
        p.k1 * (y[2] - y[0]) + p.c1 * (y[3] - y[1]) + self.contact(mode, y)
    }

    /// Net active force on the body `N = F + k1 d + c1 (v2 - v1) + contact`, N.
    pub fn net_body_force(&self, mode: &SolenoidMode, t: f64, y: &[f64]) -> f64 {
        self.excitation.force(t, mode.level) + self.coupling(mode, y)
    }

    /// Active force along the ground `P = N - m1 g sin(alpha)`, N.
    pub fn active_force(&self, mode: &SolenoidMode, t: f64, y: &[f64]) -> f64 {
        self.net_body_force(mode, t, y) - self.params.m1 * self.ground.slope_accel
    }

    /// `dN/dt` along the flow of `mode`: `F' + (k1 + k2 [closed]) d' + (c1 + c2 [closed]) d''`
    /// for the linear buffer law, with `d'' = a2 - a1`; under Hunt–Crossley the closed buffer
    /// adds the rate of its law instead of `k2 d' + c2 d''`.
    fn net_body_force_rate(&self, mode: &SolenoidMode, t: f64, y: &[f64]) -> f64 {
        let p = &self.params;
        let mut dy = [0.0; 6];
        self.rhs(mode, t, y, &mut dy[..self.dim()]);
        let accel = dy[3] - dy[1];
        let (k, c, buffer) = match (mode.contact, p.contact_law) {
            (Contact::Open | Contact::Clamped, _) => (p.k1, p.c1, 0.0),
            (Contact::Closed, ContactLaw::Linear) => (p.k1 + p.k2, p.c1 + p.c2, 0.0),
            (Contact::Closed, ContactLaw::HuntCrossley { exponent, damping_s_m }) => {
                (p.k1, p.c1, self.hunt_crossley_rate(y, accel, exponent, damping_s_m))
            }
        };
        self.excitation.force_rate(t, mode.level) + k * (y[3] - y[1]) + c * accel + buffer
    }

    /// Which contact state is consistent with the state `y`.
    fn contact_for(&self, y: &[f64]) -> Contact {
        if self.penetration(y).0 < 0.0 {
            Contact::Open
        } else if self.buffer_law(y) < 0.0 {
            Contact::Clamped
        } else {
            Contact::Closed
        }
    }
}

impl HybridSystem for SolenoidRobot {
    type Mode = SolenoidMode;

    fn dim(&self) -> usize {
        4 + self.ground.extra_dim()
    }

    fn state_names(&self) -> &'static [&'static str] {
        if self.ground.flies() {
            &["x1", "v1", "x2", "v2", "y", "vy"]
        } else {
            &["x1", "v1", "x2", "v2"]
        }
    }

    fn rhs(&self, mode: &SolenoidMode, t: f64, y: &[f64], dy: &mut [f64]) {
        let f = self.excitation.force(t, mode.level);
        let coupling = self.coupling(mode, y);
        let slope = self.ground.slope_accel;
        dy[0] = y[1];
        self.ground.rhs(mode.ground, t, y, f + coupling - self.params.m1 * slope, dy);
        dy[2] = y[3];
        dy[3] = (-f - coupling) / self.params.m2 - slope;
    }

    fn jacobian(&self, mode: &SolenoidMode, _t: f64, y: &[f64], jac: &mut [f64]) {
        self.state_jacobian(mode, y, jac);
    }

    fn guards(&self, mode: &SolenoidMode) -> &'static [Guard] {
        let contact = match mode.contact {
            Contact::Open => 0,
            Contact::Closed if self.buffer_damped() => 2,
            Contact::Closed => 1,
            Contact::Clamped => 3,
        };
        GUARDS[mode.ground.index()][usize::from(self.ground.watches_lift())][contact].as_slice()
    }

    fn guard_values(&self, mode: &SolenoidMode, t: f64, y: &[f64], out: &mut [f64]) {
        let p = self.active_force(mode, t, y);
        let rate = || self.net_body_force_rate(mode, t, y);
        let ng = self.ground.guards(mode.ground).len();
        self.ground.guard_values(mode.ground, t, y, p, rate, &mut out[..ng]);
        out[ng] = self.penetration(y).0;
        if let Some(force) = out.get_mut(ng + 1) {
            *force = self.buffer_law(y);
        }
    }

    fn jump(&self, mode: &SolenoidMode, index: usize, t: f64, y: &mut [f64]) -> Jump<SolenoidMode> {
        let mut next = *mode;
        let ng = self.ground.guards(mode.ground).len();
        let kind = if index < ng {
            let p = self.active_force(mode, t, y);
            let rate = self.net_body_force_rate(mode, t, y);
            let (ground, kind) = self.ground.jump(mode.ground, index, t, y, p, rate);
            next.ground = ground;
            kind
        } else {
            let (contact, kind) = match (mode.contact, index - ng) {
                (Contact::Open, _) => (Contact::Closed, CONTACT_CLOSE),
                (Contact::Closed | Contact::Clamped, 0) => (Contact::Open, CONTACT_OPEN),
                (Contact::Closed, _) => (Contact::Clamped, CONTACT_CLAMP),
                (Contact::Clamped, _) => (Contact::Closed, CONTACT_UNCLAMP),
            };
            next.contact = contact;
            Some(kind)
        };
        Jump { mode: next, kind }
    }

    fn initial_mode(&self, t: f64, y: &[f64]) -> SolenoidMode {
        let level = self.excitation.level_after(t);
        let mut mode = SolenoidMode { ground: GroundMode::Airborne, contact: self.contact_for(y), level };
        mode.ground = self.ground.initial(t, y, self.active_force(&mode, t, y));
        mode
    }

    fn admissible(&self, mode: &SolenoidMode, t: f64, _y: &[f64]) -> Result<(), SimError> {
        self.ground.admissible(mode.ground, t)
    }

    fn max_step(&self) -> f64 {
        0.25 * self.excitation.period()
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        self.excitation.next_breakpoint(t)
    }

    fn mode_after_breakpoint(&self, mode: &SolenoidMode, t: f64) -> SolenoidMode {
        SolenoidMode { level: self.excitation.level_after(t), ..*mode }
    }

    /// Linear within each mode under the linear buffer law (the force is harmonic at `w` or
    /// constant on each piece); the Hunt–Crossley law is not.
    fn linear_in_modes(&self) -> Result<f64, String> {
        if let ContactLaw::HuntCrossley { .. } = self.params.contact_law {
            return Err(format!("{} = hunt_crossley (nonlinear within a mode)", CONTACT_LAW.path));
        }
        Ok(self.excitation.omega())
    }
}

impl Robot for SolenoidRobot {
    const KIND: &'static str = SPEC.kind;

    /// In flight, the height `y` must not be below the floor.
    fn check_start(&self, _t: f64, y: &[f64]) -> Result<(), StateFlaw> {
        if self.ground.flies() {
            above_floor(y, 4)?;
        }
        Ok(())
    }

    /// Kinetic `1/2 M_b v1^2 + 1/2 m2 v2^2 (+ 1/2 M_g vy^2 in flight)`, elastic
    /// `1/2 k1 d^2` plus the buffer's potential, gravitational
    /// `(m1 x1 + m2 x2) g sin(alpha) (+ M_g g cos(alpha) y)`.
    fn stored_energy(&self, _t: f64, y: &[f64]) -> Stored {
        let p = &self.params;
        let d = y[2] - y[0];
        let (h, vy) = if self.ground.flies() { (y[4], y[5]) } else { (0.0, 0.0) };
        let carried = p.m1 + p.m2;
        Stored {
            kinetic: 0.5 * (self.body_mass * y[1] * y[1] + p.m2 * y[3] * y[3] + carried * vy * vy),
            elastic: 0.5 * p.k1 * d * d + self.buffer_elastic(y).1,
            magnetic: 0.0,
            gravitational: (p.m1 * y[0] + p.m2 * y[2]) * self.ground.slope_accel
                + self.ground.load.static_n * h,
        }
    }

    /// The force's power `F (v1 - v2)`, the dampers' `c1 d'^2` and, closed,
    /// `(F_c - k2 delta^n) delta'`, and the ground's losses. Clamped, the buffer's damping is
    /// its elastic energy given up while it pushes nothing, booked exactly by
    /// [`Robot::step_losses`] (its rate `-k2 delta^n delta'` is not smooth where `delta^n` is
    /// not, and a quadrature of it converges slowly for `n < 2`).
    fn power(&self, mode: &SolenoidMode, t: f64, y: &[f64]) -> Power {
        let rate = y[3] - y[1];
        let mut out = Power { input: -self.excitation.force(t, mode.level) * rate, ..Power::default() };
        out.add(Loss::PlungerDamping, self.params.c1 * rate * rate);
        if mode.contact == Contact::Closed {
            out.add(Loss::BufferDamping, (self.buffer_law(y) - self.buffer_elastic(y).0) * rate);
        }
        self.ground.losses(mode.ground, y[1], || self.ground.load.at(t), &mut out);
        out
    }

    /// Clamped: the buffer's elastic energy `U(delta)` given up, `U(y0) - U(y1)`.
    fn step_losses(&self, mode: &SolenoidMode, y0: &[f64], y1: &[f64], losses: &mut Power) {
        if mode.contact == Contact::Clamped {
            losses.add(Loss::BufferDamping, self.buffer_elastic(y0).1 - self.buffer_elastic(y1).1);
        }
    }

    fn title(&self) -> String {
        format!("Solenoid robot, f = {} Hz, {} force", self.params.frequency_hz, self.params.waveform.name())
    }

    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let p = &self.params;
        let real = |name, v| (name, Some(Value::Real(v)));
        let duty = match p.waveform {
            Waveform::Harmonic => None,
            Waveform::Square { duty } | Waveform::Pulse { duty } => Some(duty),
        };
        let body_inertia = match p.body_inertia {
            BodyInertia::Paper => "paper",
            BodyInertia::Physical => "physical",
        };
        let mut out = vec![
            real("m1_kg", p.m1),
            real("m2_kg", p.m2),
            real("k1_n_m", p.k1),
            real("c1_n_s_m", p.c1),
            real("k2_n_m", p.k2),
            real("c2_n_s_m", p.c2),
            real("rolling_resistance_n", p.resistance_n),
            real("rolling_damping_n_s_m", p.damping_n_s_m),
            real("delta0_m", p.delta0),
            ("body_inertia", Some(Value::Word(body_inertia))),
            real("body_mass_kg", self.body_mass),
            real("frequency_hz", p.frequency_hz),
            real("phase_rad", p.phase_rad),
            real("force_amplitude_n", p.amplitude_n),
            ("waveform", Some(Value::Word(p.waveform.name()))),
        ];
        out.push(("duty", duty.map(Value::Real)));
        if let ContactLaw::HuntCrossley { exponent, damping_s_m } = p.contact_law {
            out.extend([
                ("contact_law", Some(Value::Word("hunt_crossley"))),
                real("contact_exponent", exponent),
                real("contact_damping_s_m", damping_s_m),
            ]);
        }
        out.extend(p.ground.parameters());
        out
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
            &["v1", "d", "v2", "y", "vy"]
        } else {
            &["v1", "d", "v2"]
        }
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![y[1], y[2] - y[0], y[3]];
        out.extend_from_slice(&y[4..]);
        out
    }
}

/// The analytic state Jacobian (the right-hand side is linear in the state within a mode).
impl SolenoidRobot {
    /// `df/dy` of `mode` at `y`, row-major: the coupling force `k (x2 - x1) + c (v2 - v1)` (with
    /// the buffer law's slopes in `delta` and `delta'` added while the contact is closed) drives
    /// the body through the ground law and the plunger with the opposite sign.
    fn state_jacobian(&self, mode: &SolenoidMode, y: &[f64], jac: &mut [f64]) {
        let p = &self.params;
        let (k, c) = match mode.contact {
            Contact::Open | Contact::Clamped => (p.k1, p.c1),
            Contact::Closed => {
                let (stiffness, damping) = self.buffer_slopes(y);
                (p.k1 + stiffness, p.c1 + damping)
            }
        };
        let n = self.dim();
        let mut coupling = [0.0; 6];
        coupling[..4].copy_from_slice(&[-k, -c, k, c]);
        let coupling = &coupling[..n];
        jac.fill(0.0);
        jac[1] = 1.0;
        jac[2 * n + 3] = 1.0;
        for (a, g) in jac[3 * n..4 * n].iter_mut().zip(coupling) {
            *a = -g / p.m2;
        }
        self.ground.jacobian_rows(mode.ground, coupling, jac);
    }
}

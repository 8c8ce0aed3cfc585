//! The solenoid robot driven by its coil (`excitation.source = "coil"`): the force comes from
//! the coil current, a state, under a voltage waveform (the user guide's actuator chapter, `docs/src/models/actuators.md`; the
//! lumped-reluctance inductance of the electromagnetic-actuator literature).
//!
//! The mechanics are the solenoid robot's ([`crate::models::solenoid`], eqs (1)–(4), its
//! clutch, buffer and options) with the prescribed force `F(t)` replaced by the magnetic pull.
//! The magnetic gap is `s = s0 + d` (`d = x2 - x1`; the plunger is pulled toward `d = -s0`),
//! the inductance `L(s) = L_inf + L0 a / (a + s)`, and
//!
//! ```text
//! u(t) = R i + L(s) di/dt + i L'(s) s',      s' = v2 - v1,  L'(s) = -L0 a / (a + s)^2
//! F_m  = 1/2 i^2 |L'(s)|                     on the plunger toward -x, on the body toward +x
//! ```
//!
//! `u(t)` is the excitation waveform (harmonic, square or pulse with duty) of amplitude `U0`.
//! A freewheeling diode keeps `i >= 0`: when the current falls to zero (`u` driving it
//! negative) the coil is idle (`coil_idle`, `i = 0`, `di/dt = 0`) until `u` rises through zero
//! again (`coil_conduct`; at a square wave's switch-on this happens at the breakpoint). The
//! model has no end stop at the pole piece: the gap reaching zero stops the run with
//! [`crate::error::SimError::Model`], naming the time.
//!
//! How the mechanics are reused: the model holds a [`SolenoidRobot`] of the same mechanical
//! parameters whose own force is held at zero (a pulse waveform at its off level), evaluates
//! its right-hand side, guards, contact jumps and stored energies, and adds the magnetic pull
//! by superposition: `-F_m / m2` on the plunger, and `F_m` in the active force along the
//! ground `P = N - m1 g sin(alpha)` that the mechanics' [`Ground`] sees. So the coil robot has
//! every ground the force-driven one has ([`crate::ground`]: the clutch or the Coulomb law,
//! a slope with `-m1 g sin(alpha)` on the body and `-m2 g sin(alpha)` on the plunger, lift-off
//! and flight; its vertical force is 0, so the normal load `(m1 + m2) g cos(alpha)` is
//! constant). The ground's decisions on the floor need `dP/dt` along the flow, which they get
//! as a central difference of `P(y)` along `y'` (`P` does not depend on `t` explicitly here;
//! the step is `1e-6` of the period, the difference exact for the affine spring and buffer
//! terms and second-order accurate for `F_m`).
//!
//! State `[x1, v1, x2, v2, i]`, in flight `[x1, v1, x2, v2, y, vy, i]` (the current follows
//! the mechanics' components, the height among them); modes [`CoilMode`].

use std::sync::Mutex;

use super::{SolenoidMode, SolenoidParams, SolenoidRobot, AMPLITUDE};
use crate::error::{ParamError, SimError};
use crate::events::{EventClass, EventKind};
use crate::excitation::{reduced_phase, unread_by_source, Excitation, Level, Waveform, SOURCE};
use crate::ground::{Ground, GroundParams};
use crate::hybrid::{Direction, Guard, HybridSystem, Jump};
use crate::initial::StateFlaw;
use crate::model::{Built, Robot};
use crate::power::{Loss, Power, Stored};
use crate::spec::{check_real, real_key, required, DefaultValue, Domain, Key, Range, Value, Values, R};

/// The coil current reaches zero and the freewheeling diode blocks it.
pub const COIL_IDLE: EventKind = EventKind::new("coil_idle", EventClass::Other);
/// The coil voltage turns positive again and the current flows.
pub const COIL_CONDUCT: EventKind = EventKind::new("coil_conduct", EventClass::Other);
/// The coil's magnetic gap reaches zero: a fault, the model has no end stop there.
pub const MAGNETIC_GAP_CLOSED: EventKind = EventKind::fault(
    "magnetic_gap_closed",
    "the coil's magnetic gap reached zero (the plunger hit the pole piece, where the coil \
     model has no end stop): lower coil.voltage_v or the duty, or raise coil.gap0_m or robot.k1",
);

const WHEN: &str = "excitation.source = coil";

real_key!(
    VOLTAGE,
    "coil.voltage_v",
    "V",
    DefaultValue::Required,
    Range::Positive,
    "voltage amplitude U0 (source = coil)"
);
real_key!(
    RESISTANCE,
    "coil.resistance_ohm",
    "ohm",
    DefaultValue::Required,
    Range::Positive,
    "coil resistance R (source = coil)"
);
real_key!(
    L_INF,
    "coil.l_inf_h",
    "H",
    DefaultValue::Required,
    Range::Positive,
    "inductance with the plunger far out, L_inf (source = coil)"
);
real_key!(
    L0,
    "coil.l0_h",
    "H",
    DefaultValue::Required,
    Range::Positive,
    "inductance added by the plunger at zero gap, L0 (source = coil)"
);
real_key!(
    A,
    "coil.a_m",
    "m",
    DefaultValue::Required,
    Range::Positive,
    "gap length scale a of L(s) = L_inf + L0 a / (a + s) (source = coil)"
);
real_key!(
    GAP0,
    "coil.gap0_m",
    "m",
    DefaultValue::Required,
    Range::Positive,
    "magnetic gap s0 at d = 0; the run stops if the gap closes (source = coil)"
);

/// The keys only the coil reads (notes say they are ignored under another source).
pub const KEYS: &[&Key] = &[&VOLTAGE, &RESISTANCE, &L_INF, &L0, &A, &GAP0];

/// Builds the coil-driven solenoid robot (the solenoid spec's build, for
/// `excitation.source = "coil"`; any other non-force source is an error).
pub fn build(v: &Values) -> Result<Built, ParamError> {
    if v.word(&SOURCE) != "coil" {
        return Err(ParamError::new(SOURCE.path, &v.word(&SOURCE), "force or coil for the solenoid robot"));
    }
    let mut built = Built::new(CoilSolenoidRobot::new(CoilParams::from_values(v)?)?);
    built.notes.extend(GroundParams::notes(v));
    built.notes.extend(unread_by_source(v, &[&AMPLITUDE, &R]));
    Ok(built)
}

/// The coil's parameters (units, ranges: the keys named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coil {
    /// `U0`, V ([`VOLTAGE`]).
    pub voltage_v: f64,
    /// `R`, ohm ([`RESISTANCE`]).
    pub resistance_ohm: f64,
    /// `L_inf`, H ([`L_INF`]).
    pub l_inf_h: f64,
    /// `L0`, H ([`L0`]).
    pub l0_h: f64,
    /// `a`, m ([`A`]).
    pub a_m: f64,
    /// `s0`, m ([`GAP0`]).
    pub gap0_m: f64,
}

impl Coil {
    /// Inductance `L(s)`, H.
    pub fn inductance(&self, s: f64) -> f64 {
        self.l_inf_h + self.l0_h * self.a_m / (self.a_m + s)
    }

    /// `|L'(s)| = L0 a / (a + s)^2`, H/m.
    pub fn inductance_slope(&self, s: f64) -> f64 {
        self.l0_h * self.a_m / ((self.a_m + s) * (self.a_m + s))
    }

    /// Magnetic pull `F_m = 1/2 i^2 |L'(s)|`, N.
    pub fn force(&self, i: f64, s: f64) -> f64 {
        0.5 * i * i * self.inductance_slope(s)
    }

    /// `di/dt` of the conducting coil at voltage `u`, current `i`, gap `s` closing at `-s'`.
    pub fn current_rate(&self, u: f64, i: f64, s: f64, s_rate: f64) -> f64 {
        (u - self.resistance_ohm * i + i * self.inductance_slope(s) * s_rate) / self.inductance(s)
    }

    fn keyed(&self) -> [(&'static Key, f64); 6] {
        [
            (&VOLTAGE, self.voltage_v),
            (&RESISTANCE, self.resistance_ohm),
            (&L_INF, self.l_inf_h),
            (&L0, self.l0_h),
            (&A, self.a_m),
            (&GAP0, self.gap0_m),
        ]
    }
}

/// Parameters of the coil-driven solenoid robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoilParams {
    /// The mechanics and the voltage waveform: the solenoid robot's parameters (its force
    /// amplitude is not used).
    pub mechanics: SolenoidParams,
    /// The coil and its drive.
    pub coil: Coil,
}

impl CoilParams {
    /// The parameters of `v`; every coil key must be given.
    pub fn from_values(v: &Values) -> Result<Self, ParamError> {
        let coil = Coil {
            voltage_v: required(v, &VOLTAGE, WHEN)?,
            resistance_ohm: required(v, &RESISTANCE, WHEN)?,
            l_inf_h: required(v, &L_INF, WHEN)?,
            l0_h: required(v, &L0, WHEN)?,
            a_m: required(v, &A, WHEN)?,
            gap0_m: required(v, &GAP0, WHEN)?,
        };
        Ok(CoilParams { mechanics: SolenoidParams::from_values(v), coil })
    }
}

/// State of the coil circuit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoilState {
    /// Current flows (`i > 0`, or `i = 0` with `u > 0`).
    Conducting,
    /// The diode blocks: `i = 0` while `u <= 0`.
    CoilIdle,
}

/// Mode of the coil-driven robot: the solenoid robot's mode (its `level` is the voltage's) and
/// the circuit's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CoilMode {
    /// The mechanics' mode.
    pub mech: SolenoidMode,
    /// The coil's: conducting or idle.
    pub coil: CoilState,
}

/// Guard of a conducting coil: the current falling to zero.
pub const CURRENT_GUARD: Guard = Guard { name: "coil_current", direction: Direction::Down };
/// Guard of an idle coil: the voltage rising through zero.
pub const VOLTAGE_GUARD: Guard = Guard { name: "coil_voltage", direction: Direction::Up };
/// Guard of every mode: the magnetic gap `s` falling to zero (a fault).
pub const GAP_GUARD: Guard = Guard { name: "magnetic_gap", direction: Direction::Down };

/// The solenoid's guard table for a mode followed by the coil's two, as one `'static` slice.
/// The solenoid has a fixed, small set of tables, so the joined ones are made once per process
/// and kept (asked for only when a mode changes, not per step).
fn joined(mech: &'static [Guard], coil: Guard) -> &'static [Guard] {
    static TABLES: Mutex<Vec<&'static [Guard]>> = Mutex::new(Vec::new());
    let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
    let n = mech.len();
    let found = tables.iter().find(|t| t.len() == n + 2 && t[..n] == *mech && t[n] == coil);
    if let Some(table) = found {
        return table;
    }
    let table: &'static [Guard] = Vec::leak(mech.iter().copied().chain([coil, GAP_GUARD]).collect());
    tables.push(table);
    table
}

/// The coil-driven solenoid robot.
#[derive(Debug, Clone)]
pub struct CoilSolenoidRobot {
    /// Its parameters.
    pub params: CoilParams,
    /// The mechanics, with their own force held at zero.
    mechanics: SolenoidRobot,
    /// Index of the current `i` in the state (after the mechanics' components).
    current: usize,
    /// The voltage `u(t)` (amplitude `U0`, V).
    voltage: Excitation,
    /// Time step of the central difference for `dN/dt`, s.
    rate_step: f64,
}

impl CoilSolenoidRobot {
    /// The robot of `params`, checked.
    pub fn new(params: CoilParams) -> Result<Self, ParamError> {
        for (key, v) in params.coil.keyed() {
            check_real(key, v)?;
        }
        let m = params.mechanics;
        let phase_rad = reduced_phase(m.phase_rad)?;
        m.waveform.check()?;
        let unforced = SolenoidParams { amplitude_n: 1.0, waveform: Waveform::Pulse { duty: 1.0 }, ..m };
        let mechanics = SolenoidRobot::new(unforced)?;
        let current = mechanics.dim();
        let voltage = Excitation {
            amplitude: params.coil.voltage_v,
            frequency_hz: m.frequency_hz,
            phase_rad,
            waveform: m.waveform,
        };
        let rate_step = 1e-6 * voltage.period();
        Ok(CoilSolenoidRobot { params, mechanics, current, voltage, rate_step })
    }

    /// The solenoid mode with its own force at the zero level.
    fn unforced(mech: &SolenoidMode) -> SolenoidMode {
        SolenoidMode { level: Level::Off, ..*mech }
    }

    /// Magnetic gap `s = s0 + x2 - x1`, m.
    pub fn gap(&self, y: &[f64]) -> f64 {
        self.params.coil.gap0_m + y[2] - y[0]
    }

    /// The coil current `i`, A.
    pub fn current(&self, y: &[f64]) -> f64 {
        y[self.current]
    }

    /// Magnetic pull `F_m`, N.
    pub fn magnetic_force(&self, y: &[f64]) -> f64 {
        self.params.coil.force(self.current(y), self.gap(y))
    }

    /// Active force along the ground `P`: the solenoid's springs, buffer and the body's weight
    /// along the slope, plus the magnetic pull, N.
    fn active_force(&self, mode: &CoilMode, t: f64, y: &[f64]) -> f64 {
        self.mechanics.active_force(&Self::unforced(&mode.mech), t, y) + self.magnetic_force(y)
    }

    /// `dP/dt` along the flow of `mode`, by a central difference along `y'`.
    fn active_force_rate(&self, mode: &CoilMode, t: f64, y: &[f64]) -> f64 {
        let mut dy = [0.0; 7];
        let dy = &mut dy[..y.len()];
        self.rhs(mode, t, y, dy);
        let h = self.rate_step;
        let at = |s: f64| {
            let ys: [f64; 7] = std::array::from_fn(|k| y.get(k).map_or(0.0, |y| y + s * dy[k]));
            self.active_force(mode, t, &ys[..y.len()])
        };
        (at(h) - at(-h)) / (2.0 * h)
    }

    /// Number of guards of the mechanics in `mode` (the ground's come first).
    fn mech_guards(&self, mode: &CoilMode) -> usize {
        self.mechanics.guards(&mode.mech).len()
    }

    /// Number of guards of the ground in `mode`.
    fn ground_guards(&self, mode: &CoilMode) -> usize {
        self.ground().guards(mode.mech.ground).len()
    }
}

impl HybridSystem for CoilSolenoidRobot {
    type Mode = CoilMode;

    fn dim(&self) -> usize {
        self.current + 1
    }

    fn state_names(&self) -> &'static [&'static str] {
        if self.ground().flies() {
            &["x1", "v1", "x2", "v2", "y", "vy", "i"]
        } else {
            &["x1", "v1", "x2", "v2", "i"]
        }
    }

    fn rhs(&self, mode: &CoilMode, t: f64, y: &[f64], dy: &mut [f64]) {
        let unforced = Self::unforced(&mode.mech);
        let nm = self.current;
        self.mechanics.rhs(&unforced, t, &y[..nm], &mut dy[..nm]);
        let f = self.magnetic_force(y);
        let p = self.mechanics.active_force(&unforced, t, y) + f;
        self.ground().rhs(mode.mech.ground, t, y, p, dy);
        dy[3] -= f / self.params.mechanics.m2;
        dy[nm] = match mode.coil {
            CoilState::Conducting => {
                let u = self.voltage.force(t, mode.mech.level);
                self.params.coil.current_rate(u, y[nm], self.gap(y), y[3] - y[1])
            }
            CoilState::CoilIdle => 0.0,
        };
    }

    fn guards(&self, mode: &CoilMode) -> &'static [Guard] {
        let coil = match mode.coil {
            CoilState::Conducting => CURRENT_GUARD,
            CoilState::CoilIdle => VOLTAGE_GUARD,
        };
        joined(self.mechanics.guards(&mode.mech), coil)
    }

    fn guard_values(&self, mode: &CoilMode, t: f64, y: &[f64], out: &mut [f64]) {
        let n_mech = self.mech_guards(mode);
        self.mechanics.guard_values(&Self::unforced(&mode.mech), t, y, &mut out[..n_mech]);
        let ng = self.ground_guards(mode);
        let p = self.active_force(mode, t, y);
        let rate = || self.active_force_rate(mode, t, y);
        self.ground().guard_values(mode.mech.ground, t, y, p, rate, &mut out[..ng]);
        out[n_mech] = match mode.coil {
            CoilState::Conducting => self.current(y),
            CoilState::CoilIdle => self.voltage.force(t, mode.mech.level),
        };
        out[n_mech + 1] = self.gap(y);
    }

    fn jump(&self, mode: &CoilMode, index: usize, t: f64, y: &mut [f64]) -> Jump<CoilMode> {
        let mut next = *mode;
        let n_mech = self.mech_guards(mode);
        let kind = if index < self.ground_guards(mode) {
            let p = self.active_force(mode, t, y);
            let rate = self.active_force_rate(mode, t, y);
            let (ground, kind) = self.ground().jump(mode.mech.ground, index, t, y, p, rate);
            next.mech.ground = ground;
            kind
        } else if index < n_mech {
            let jump = self.mechanics.jump(&Self::unforced(&mode.mech), index, t, &mut y[..self.current]);
            next.mech = SolenoidMode { level: mode.mech.level, ..jump.mode };
            jump.kind
        } else if index == n_mech {
            match mode.coil {
                CoilState::Conducting => {
                    y[self.current] = 0.0;
                    next.coil = CoilState::CoilIdle;
                    Some(COIL_IDLE)
                }
                CoilState::CoilIdle => {
                    next.coil = CoilState::Conducting;
                    Some(COIL_CONDUCT)
                }
            }
        } else {
            Some(MAGNETIC_GAP_CLOSED)
        };
        Jump { mode: next, kind }
    }

    fn initial_mode(&self, t: f64, y: &[f64]) -> CoilMode {
        let mut mech = self.mechanics.initial_mode(t, &y[..self.current]);
        mech.level = self.voltage.level_after(t);
        let coil = if self.current(y) > 0.0 || self.voltage.force(t, mech.level) > 0.0 {
            CoilState::Conducting
        } else {
            CoilState::CoilIdle
        };
        let mut mode = CoilMode { mech, coil };
        mode.mech.ground = self.ground().initial(t, y, self.active_force(&mode, t, y));
        mode
    }

    fn admissible(&self, mode: &CoilMode, t: f64, _y: &[f64]) -> Result<(), SimError> {
        self.ground().admissible(mode.mech.ground, t)
    }

    fn max_step(&self) -> f64 {
        0.25 * self.voltage.period()
    }

    fn linear_in_modes(&self) -> Result<f64, String> {
        Err("excitation.source = coil (nonlinear within a mode)".to_string())
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        self.voltage.next_breakpoint(t)
    }

    fn mode_after_breakpoint(&self, mode: &CoilMode, t: f64) -> CoilMode {
        let mut next = *mode;
        next.mech.level = self.voltage.level_after(t);
        next
    }
}

impl Robot for CoilSolenoidRobot {
    const KIND: &'static str = super::SPEC.kind;

    /// The mechanics' checks, and an open magnetic gap `s0 + x2 - x1 > 0` (the model has no
    /// end stop at the pole piece).
    fn check_start(&self, t: f64, y: &[f64]) -> Result<(), StateFlaw> {
        self.mechanics.check_start(t, &y[..self.current])?;
        if self.gap(y) > 0.0 {
            return Ok(());
        }
        Err(StateFlaw {
            index: 2,
            expected: format!(
                "> x1 - coil.gap0_m = {} (the magnetic gap coil.gap0_m + x2 - x1 open; it is {})",
                y[0] - self.params.coil.gap0_m,
                self.gap(y)
            ),
        })
    }

    /// The mechanics' energies and the coil's magnetic energy `1/2 L(s) i^2`.
    fn stored_energy(&self, t: f64, y: &[f64]) -> Stored {
        let i = self.current(y);
        let magnetic = 0.5 * self.params.coil.inductance(self.gap(y)) * i * i;
        Stored { magnetic, ..self.mechanics.stored_energy(t, &y[..self.current]) }
    }

    /// Electrical input `u i`, the coil's `R i^2` and the mechanics' losses (the magnetic pull's
    /// work `-F_m d'` is internal: it leaves the magnetic energy for the mechanics).
    fn power(&self, mode: &CoilMode, t: f64, y: &[f64]) -> Power {
        let mut out = self.mechanics.power(&Self::unforced(&mode.mech), t, &y[..self.current]);
        let i = self.current(y);
        out.input = self.voltage.force(t, mode.mech.level) * i;
        out.add(Loss::CoilResistance, self.params.coil.resistance_ohm * i * i);
        out
    }

    fn step_losses(&self, mode: &CoilMode, y0: &[f64], y1: &[f64], losses: &mut Power) {
        let mech = Self::unforced(&mode.mech);
        self.mechanics.step_losses(&mech, &y0[..self.current], &y1[..self.current], losses);
    }

    fn ground(&self) -> &Ground {
        &self.mechanics.ground
    }

    fn title(&self) -> String {
        let m = &self.params.mechanics;
        format!("Solenoid robot, coil, f = {} Hz, {} voltage", m.frequency_hz, m.waveform.name())
    }

    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        let c = &self.params.coil;
        let real = |name, v| (name, Some(Value::Real(v)));
        let mut out = self.mechanics.parameters();
        out.retain(|(name, _)| !matches!(*name, "force_amplitude_n" | "waveform" | "duty"));
        let duty = match self.voltage.waveform {
            Waveform::Harmonic => None,
            Waveform::Square { duty } | Waveform::Pulse { duty } => Some(duty),
        };
        out.extend([
            ("source", Some(Value::Word("coil"))),
            ("waveform", Some(Value::Word(self.voltage.waveform.name()))),
            ("duty", duty.map(Value::Real)),
            real("voltage_v", c.voltage_v),
            real("resistance_ohm", c.resistance_ohm),
            real("l_inf_h", c.l_inf_h),
            real("l0_h", c.l0_h),
            real("a_m", c.a_m),
            real("gap0_m", c.gap0_m),
        ]);
        out
    }

    fn excitation(&self) -> &Excitation {
        &self.voltage
    }

    fn rest_state(&self) -> Vec<f64> {
        vec![0.0; self.dim()]
    }

    fn relative_names(&self) -> &'static [&'static str] {
        if self.ground().flies() {
            &["v1", "d", "v2", "y", "vy", "i"]
        } else {
            &["v1", "d", "v2", "i"]
        }
    }

    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        let mut out = self.mechanics.relative_state(&y[..self.current]);
        out.push(self.current(y));
        out
    }
}

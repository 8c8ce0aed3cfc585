//! Ground law `clutch` (the paper's): the overrunning clutch as a unilateral velocity
//! constraint (spec, "Common part"). On a slope `N` is the active force along the slope,
//! gravity included, and the clutch holds the robot against rolling back.
//!
//! ```text
//! v1 >= 0,   lambda >= 0,   v1 * lambda = 0
//! Roll : M_b a1 = N(t, y)          holds while v1 > 0, or v1 = 0 and N >= 0
//! Stuck: a1 = 0, lambda = -N       holds while v1 = 0 and N < 0
//! ```
//!
//! Transitions: `Roll -> Stuck` when `v1` falls to zero with `N < 0` (and `v1 := 0`);
//! `Stuck -> Roll` when `N` crosses zero upward.
//!
//! Releases while held. The held body's right-hand side is trivial, so steps grow to the
//! driver's bound while `N(t)` keeps oscillating: a positive window of `N` shorter than the
//! spacing of the guard samples would fall between them. While held, the maximum of `D`
//! (its rate `dD/dt` falling through zero) is a guard too, so every local maximum is located
//! and `D` is tested there; a window between samples shows up as a crossing of the release
//! guard before the maximum, and is located like any other. Detection is independent of the
//! window's length.
//!
//! Rolling resistance (not in the paper; default 0) is part of the same law: a Coulomb
//! resistance `F_r` and a viscous one `c_r v1` oppose forward rolling, so
//!
//! ```text
//! Roll:  M_b a1 = N - F_r - c_r v1,   and the clutch decisions use the drive D = N - F_r:
//! lock when v1 falls to 0 with D < 0,  release when D rises through 0.
//! ```
//!
//! (at `v1 = 0` the wheels hold the body against any `N < F_r`, forward or backward).
//!
//! Grazing. The centrifugal robot touches `v1 = 0` tangentially once per period in steady
//! state (`N = 0` and rising there): the exact solution never sticks. Numerically the touch is
//! located a hair early, with `N` slightly negative. A touch is a *graze* when `N >= 0`, or
//! when the backward velocity a free body could build up before `N` turns positive,
//! `dv = N^2 / (2 M_b dN/dt)`, is below `graze_speed`. A graze still obeys the constraint:
//! `v1 := 0`, and if `N < 0` the body is held (state [`Clutch::Touch`], dynamics of `Stuck`)
//! for the instant until `N` turns positive. A touch so shallow that the computed `v1` dips
//! below zero between guard samples without crossing at any of them is caught at the
//! velocity minimum: while rolling, `N` rising through zero is a guard too, and a negative
//! `v1` there is projected to zero and logged as a graze. So `v1 >= 0` holds to round-off
//! everywhere, and the event log tells grazes (`clutch_graze`, `clutch_graze_end`) from real
//! sticking (`clutch_lock`, `clutch_release`).

use super::{Body, GroundLaw, GroundParams, Landing, Loads, Response};
use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard};
use crate::power::{Loss, Power};
use crate::spec::{Key, Value, ROLLING_DAMPING, ROLLING_RESISTANCE};

/// The clutch locks: the body stops with `v1 := 0`.
pub const LOCK: EventKind = EventKind::new("clutch_lock", EventClass::Lock);
/// The locked clutch lets go.
pub const RELEASE: EventKind = EventKind::new("clutch_release", EventClass::Release);
/// The speed touches zero without sticking.
pub const GRAZE: EventKind = EventKind::new("clutch_graze", EventClass::Graze);
/// The end of the instant a graze holds the body.
pub const GRAZE_END: EventKind = EventKind::new("clutch_graze_end", EventClass::Other);

/// Clutch state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clutch {
    /// Free forward rolling.
    Roll,
    /// Locked against backward motion.
    Stuck,
    /// Held at `v1 = 0` for the instant of a graze (same dynamics as `Stuck`).
    Touch,
}

/// Guard of `Roll`: the body velocity `v1` falling to zero.
pub const LOCK_GUARD: Guard = Guard { name: "clutch_velocity", direction: Direction::Down };
/// Guard of `Stuck`: the net active body force `N` rising through zero. While rolling the
/// same surface marks the minimum of `v1`.
pub const FORCE_GUARD: Guard = Guard { name: "clutch_force", direction: Direction::Up };

/// Guard of `Stuck` and `Touch`: the rate of the drive `dD/dt` falling through zero (a local
/// maximum of `D`, where a short release window is tested).
pub const PEAK_GUARD: Guard = Guard { name: "clutch_force_peak", direction: Direction::Down };

static ROLL_GUARDS: [Guard; 2] = [LOCK_GUARD, FORCE_GUARD];
static HELD_GUARDS: [Guard; 2] = [FORCE_GUARD, PEAK_GUARD];

impl Clutch {
    /// Consistent clutch state for body velocity `v1` and net body force `n`.
    pub fn initial(v1: f64, n: f64) -> Clutch {
        if v1 > 0.0 || n >= 0.0 {
            Clutch::Roll
        } else {
            Clutch::Stuck
        }
    }

    /// The guards of this state (two in every state).
    pub const fn guards(self) -> &'static [Guard] {
        match self {
            Clutch::Roll => &ROLL_GUARDS,
            Clutch::Stuck | Clutch::Touch => &HELD_GUARDS,
        }
    }
}

/// The body on its wheels: inertia, rolling resistance and the clutch's graze threshold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chassis {
    /// Body inertia `M_b`, kg.
    pub body_mass: f64,
    /// Coulomb rolling resistance `F_r`, N.
    pub resistance_n: f64,
    /// Viscous rolling resistance `c_r`, N s/m.
    pub damping_n_s_m: f64,
    /// Graze threshold, m/s.
    pub graze_speed: f64,
}

impl GroundLaw for Chassis {
    type Mode = Clutch;
    const NAME: &'static str = "clutch";
    const MODES: &'static [Clutch] = &[Clutch::Roll, Clutch::Stuck, Clutch::Touch];
    const GUARDS: &'static [&'static [Guard]] = &[&ROLL_GUARDS, &HELD_GUARDS, &HELD_GUARDS];
    const NEEDS_LOAD: bool = false;
    const KEYS: &'static [&'static Key] = &[&ROLLING_RESISTANCE, &ROLLING_DAMPING];

    fn new(_: &GroundParams, body: &Body) -> Chassis {
        Chassis {
            body_mass: body.mass,
            resistance_n: body.resistance_n,
            damping_n_s_m: body.damping_n_s_m,
            graze_speed: body.graze_speed,
        }
    }

    fn index(clutch: Clutch) -> usize {
        clutch as usize
    }

    fn body_mass(&self) -> f64 {
        self.body_mass
    }

    /// `M_b a1 = N - F_r - c_r v1` rolling, `a1 = 0` held (`N = p`).
    fn accel(&self, clutch: Clutch, n: f64, v1: f64, _: impl FnOnce() -> f64) -> f64 {
        match clutch {
            Clutch::Roll => (n - self.resistance_n - self.damping_n_s_m * v1) / self.body_mass,
            Clutch::Stuck | Clutch::Touch => 0.0,
        }
    }

    fn response(&self, clutch: Clutch) -> Response {
        let (a1_per_p, a1_per_v1) = match clutch {
            Clutch::Roll => (1.0 / self.body_mass, -self.damping_n_s_m / self.body_mass),
            Clutch::Stuck | Clutch::Touch => (0.0, 0.0),
        };
        Response { a1_per_p, a1_per_v1, a1_per_w: 0.0, ay_per_w: 0.0 }
    }

    /// `[v1, M_b a1]` while rolling, `[D, dD/dt]` while held (`dD/dt = dN/dt`, `N = P`).
    fn guard_values(
        &self,
        clutch: Clutch,
        v1: f64,
        loads: &impl Loads,
        n_rate: impl FnOnce() -> f64,
        _: impl FnOnce() -> f64,
        out: &mut [f64],
    ) {
        let drive = loads.p() - self.resistance_n;
        match clutch {
            Clutch::Roll => {
                out[0] = v1;
                out[1] = drive - self.damping_n_s_m * v1;
            }
            Clutch::Stuck | Clutch::Touch => {
                out[0] = drive;
                out[1] = n_rate();
            }
        }
    }

    /// Resets `v1` when the body comes to rest against the clutch.
    fn jump(
        &self,
        clutch: Clutch,
        index: usize,
        v1: &mut f64,
        loads: &impl Loads,
        n_rate: f64,
    ) -> (Clutch, Option<EventKind>) {
        let drive = loads.p() - self.resistance_n;
        let (body_mass, graze_speed) = (self.body_mass, self.graze_speed);
        match (clutch, index) {
            // A maximum of the drive below zero: still held, nothing to log.
            (Clutch::Stuck | Clutch::Touch, 1) => (clutch, None),
            (Clutch::Stuck, _) => (Clutch::Roll, Some(RELEASE)),
            (Clutch::Touch, _) => (Clutch::Roll, Some(GRAZE_END)),
            // Velocity minimum while rolling: only a dip below zero needs the constraint.
            (Clutch::Roll, 1) if *v1 < 0.0 => {
                *v1 = 0.0;
                (Clutch::Roll, Some(GRAZE))
            }
            (Clutch::Roll, 1) => (Clutch::Roll, None),
            (Clutch::Roll, _) => {
                *v1 = 0.0;
                if drive >= 0.0 {
                    (Clutch::Roll, Some(GRAZE))
                } else if n_rate > 0.0 && drive * drive / (2.0 * body_mass * n_rate) <= graze_speed {
                    (Clutch::Touch, Some(GRAZE))
                } else {
                    (Clutch::Stuck, Some(LOCK))
                }
            }
        }
    }

    /// The drive `D = N - F_r` decides from rest.
    fn initial(&self, v1: f64, loads: &impl Loads) -> Clutch {
        Clutch::initial(v1, loads.p() - self.resistance_n)
    }

    /// No tangential impulse, unless the body would roll back: then the clutch locks
    /// impulsively (`v1+ = 0`, `Λt >= 0`).
    fn land(&self, landing: &Landing) -> f64 {
        landing.v1_free.max(0.0)
    }

    /// Rolling resistance `F_r v1 + c_r v1^2` while rolling, none while held.
    fn losses(&self, clutch: Clutch, v1: f64, _: impl FnOnce() -> f64, power: &mut Power) {
        if clutch == Clutch::Roll {
            power.add(Loss::RollingResistance, self.resistance_n * v1);
            power.add(Loss::RollingDamping, self.damping_n_s_m * v1 * v1);
        }
    }

    fn parameters(_: &GroundParams) -> Vec<(&'static str, Option<Value>)> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::super::Given;
    use super::*;

    /// Active force `n` (the clutch reads no normal load).
    fn n(n: f64) -> Given {
        Given { p: n, w: f64::NAN }
    }

    #[test]
    fn lock_resets_velocity_and_graze_does_not() {
        let ch = Chassis { body_mass: 1.0, resistance_n: 0.0, damping_n_s_m: 0.0, graze_speed: 1e-8 };
        let roll = |v: &mut f64, force, rate| ch.jump(Clutch::Roll, 0, v, &n(force), rate);
        let mut v = -1e-15;
        assert_eq!(roll(&mut v, -1.0, 0.0), (Clutch::Stuck, Some(LOCK)));
        assert_eq!(v, 0.0);
        let mut v = -1e-15;
        // N = -1e-5 N rising at 150 N/s: dv = 1e-10 / 300 ~ 3e-13 m/s, a graze, held briefly.
        assert_eq!(roll(&mut v, -1e-5, 150.0), (Clutch::Touch, Some(GRAZE)));
        assert_eq!(v, 0.0);
        assert_eq!(ch.jump(Clutch::Touch, 0, &mut v, &n(0.0), 150.0), (Clutch::Roll, Some(GRAZE_END)));
        // Touching with N >= 0: keeps rolling.
        assert_eq!(roll(&mut v, 1e-9, 150.0), (Clutch::Roll, Some(GRAZE)));
        // The same force falling: a real lock.
        assert_eq!(roll(&mut v, -1e-5, -150.0).0, Clutch::Stuck);
        assert_eq!(ch.jump(Clutch::Stuck, 0, &mut v, &n(0.0), 1.0), (Clutch::Roll, Some(RELEASE)));
        // Velocity minimum: silent above zero, a projected graze below.
        let mut v = 0.02;
        assert_eq!(ch.jump(Clutch::Roll, 1, &mut v, &n(0.0), 1.0), (Clutch::Roll, None));
        assert_eq!(v, 0.02);
        let mut v = -1e-12;
        assert_eq!(ch.jump(Clutch::Roll, 1, &mut v, &n(0.0), 1.0), (Clutch::Roll, Some(GRAZE)));
        assert_eq!(v, 0.0);
    }

    #[test]
    fn coulomb_resistance_holds_the_body_below_its_threshold() {
        let ch = Chassis { body_mass: 2.0, resistance_n: 0.5, damping_n_s_m: 1.0, graze_speed: 1e-8 };
        assert_eq!(ch.initial(0.0, &n(0.4)), Clutch::Stuck);
        assert_eq!(ch.initial(0.0, &n(0.6)), Clutch::Roll);
        assert_eq!(ch.accel(Clutch::Roll, 1.5, 0.5, || f64::NAN), (1.5 - 0.5 - 0.5) / 2.0);
        let mut g = [0.0; 2];
        ch.guard_values(Clutch::Stuck, 0.0, &n(0.4), || -3.0, || f64::NAN, &mut g);
        assert!((g[0] + 0.1).abs() < 1e-15);
        assert_eq!(g[1], -3.0);
        // A maximum of the drive while held changes nothing.
        let mut v = 0.0;
        assert_eq!(ch.jump(Clutch::Stuck, 1, &mut v, &n(0.4), 0.0), (Clutch::Stuck, None));
        assert_eq!(ch.jump(Clutch::Touch, 1, &mut v, &n(0.4), 0.0), (Clutch::Touch, None));
        // Touching zero with a positive N below the resistance: the wheels hold the body.
        let mut v = 0.0;
        assert_eq!(ch.jump(Clutch::Roll, 0, &mut v, &n(0.3), -1.0), (Clutch::Stuck, Some(LOCK)));
    }

    #[test]
    fn initial_state_follows_the_complementarity_rule() {
        assert_eq!(Clutch::initial(0.0, 1.0), Clutch::Roll);
        assert_eq!(Clutch::initial(0.0, 0.0), Clutch::Roll);
        assert_eq!(Clutch::initial(0.0, -1.0), Clutch::Stuck);
        assert_eq!(Clutch::initial(0.1, -1.0), Clutch::Roll);
    }
}

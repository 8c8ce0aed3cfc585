//! The overrunning clutch as a unilateral velocity constraint (spec, "Common part").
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

use crate::hybrid::{Direction, Guard};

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

static ROLL_GUARDS: [Guard; 2] = [LOCK_GUARD, FORCE_GUARD];
static HELD_GUARDS: [Guard; 1] = [FORCE_GUARD];

pub const LOCK: &str = "clutch_lock";
pub const RELEASE: &str = "clutch_release";
pub const GRAZE: &str = "clutch_graze";
pub const GRAZE_END: &str = "clutch_graze_end";

impl Clutch {
    /// Consistent clutch state for body velocity `v1` and net body force `n`.
    pub fn initial(v1: f64, n: f64) -> Clutch {
        if v1 > 0.0 || n >= 0.0 {
            Clutch::Roll
        } else {
            Clutch::Stuck
        }
    }

    /// Body acceleration in this state.
    pub fn body_accel(self, n: f64, body_mass: f64) -> f64 {
        match self {
            Clutch::Roll => n / body_mass,
            Clutch::Stuck | Clutch::Touch => 0.0,
        }
    }

    /// The guards of this state.
    pub fn guards(self) -> &'static [Guard] {
        match self {
            Clutch::Roll => &ROLL_GUARDS,
            Clutch::Stuck | Clutch::Touch => &HELD_GUARDS,
        }
    }

    /// Values of [`Self::guards`] for body velocity `v1` and net body force `n`.
    pub fn guard_values(self, v1: f64, n: f64, out: &mut [f64]) {
        match self {
            Clutch::Roll => {
                out[0] = v1;
                out[1] = n;
            }
            Clutch::Stuck | Clutch::Touch => out[0] = n,
        }
    }

    /// Jump when guard `index` of this state fires: the new state and the event kind (`None`:
    /// nothing to log). Resets `v1` when the body comes to rest against the clutch.
    pub fn jump(
        self,
        index: usize,
        v1: &mut f64,
        n: f64,
        n_rate: f64,
        body_mass: f64,
        graze_speed: f64,
    ) -> (Clutch, Option<&'static str>) {
        match (self, index) {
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
                if n >= 0.0 {
                    (Clutch::Roll, Some(GRAZE))
                } else if n_rate > 0.0 && n * n / (2.0 * body_mass * n_rate) <= graze_speed {
                    (Clutch::Touch, Some(GRAZE))
                } else {
                    (Clutch::Stuck, Some(LOCK))
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lock_resets_velocity_and_graze_does_not() {
        let roll = |v: &mut f64, n, rate| Clutch::Roll.jump(0, v, n, rate, 1.0, 1e-8);
        let mut v = -1e-15;
        assert_eq!(roll(&mut v, -1.0, 0.0), (Clutch::Stuck, Some(LOCK)));
        assert_eq!(v, 0.0);
        let mut v = -1e-15;
        // N = -1e-5 N rising at 150 N/s: dv = 1e-10 / 300 ~ 3e-13 m/s, a graze, held briefly.
        assert_eq!(roll(&mut v, -1e-5, 150.0), (Clutch::Touch, Some(GRAZE)));
        assert_eq!(v, 0.0);
        assert_eq!(Clutch::Touch.jump(0, &mut v, 0.0, 150.0, 1.0, 1e-8), (Clutch::Roll, Some(GRAZE_END)));
        // Touching with N >= 0: keeps rolling.
        assert_eq!(roll(&mut v, 1e-9, 150.0), (Clutch::Roll, Some(GRAZE)));
        // The same force falling: a real lock.
        assert_eq!(roll(&mut v, -1e-5, -150.0).0, Clutch::Stuck);
        assert_eq!(Clutch::Stuck.jump(0, &mut v, 0.0, 1.0, 1.0, 1e-8), (Clutch::Roll, Some(RELEASE)));
        // Velocity minimum: silent above zero, a projected graze below.
        let mut v = 0.02;
        assert_eq!(Clutch::Roll.jump(1, &mut v, 0.0, 1.0, 1.0, 1e-8), (Clutch::Roll, None));
        assert_eq!(v, 0.02);
        let mut v = -1e-12;
        assert_eq!(Clutch::Roll.jump(1, &mut v, 0.0, 1.0, 1.0, 1e-8), (Clutch::Roll, Some(GRAZE)));
        assert_eq!(v, 0.0);
    }

    #[test]
    fn initial_state_follows_the_complementarity_rule() {
        assert_eq!(Clutch::initial(0.0, 1.0), Clutch::Roll);
        assert_eq!(Clutch::initial(0.0, 0.0), Clutch::Roll);
        assert_eq!(Clutch::initial(0.0, -1.0), Clutch::Stuck);
        assert_eq!(Clutch::initial(0.1, -1.0), Clutch::Roll);
    }
}

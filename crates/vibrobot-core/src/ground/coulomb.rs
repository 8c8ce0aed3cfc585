//! Ground law `coulomb`: dry friction in both directions (extensions spec, section 1).
//!
//! With `P` the active force on the body along the ground (gravity along the slope
//! included) and `W` the normal load:
//!
//! ```text
//! SlipForward : M_b a1 = P - mu_k W            holds while v1 > 0
//! SlipBackward: M_b a1 = P + mu_k_back W       holds while v1 < 0
//! Stick       : a1 = 0 (reaction -P)           holds while v1 = 0, -mu_s_back W <= P <= mu_s W
//! ```
//!
//! Transitions. `Stick -> SlipForward` when the upper edge `P - mu_s W` rises through 0,
//! `Stick -> SlipBackward` when the lower edge `P + mu_s_back W` falls through 0: the edge that
//! was crossed decides the direction, `P` is not tested against the band again there. A slip
//! ends when `v1` reaches 0: the body sticks if `P` lies inside the static band, and reverses
//! (`slip_reverse`) if `P` lies beyond the far edge. From rest the mode follows `P` against
//! the band (strictly outside: slip).
//!
//! Time-dependent guards. While stuck the right-hand side is trivial and steps grow to the
//! driver's bound while `P` and `W` keep changing: an excursion of `P` beyond an edge shorter
//! than the spacing of the guard samples would fall between them. As for the clutch (see
//! [`crate::ground::clutch`]) the extrema of both edges are guards too (the rate of the upper
//! edge falling through zero, of the lower edge rising through zero), so every maximum of
//! `P - mu_s W` and every minimum of `P + mu_s_back W` is located and an excursion between
//! samples shows up there. While sliding, the extremum of `v1` (the slip force `M_b a1`
//! passing through zero) is a guard as well: a stop whose `v1` dips through zero and back
//! between guard samples is caught at it and taken as a stop (`v1 := 0`).

use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard};

/// Dry friction holds the body: it comes to rest inside the static band.
pub const STICK: EventKind = EventKind::new("stick", EventClass::Lock);
/// The body leaves rest forward (the band's upper edge was crossed).
pub const SLIP_FORWARD: EventKind = EventKind::new("slip_forward", EventClass::Release);
/// The body leaves rest backward (the band's lower edge was crossed).
pub const SLIP_BACKWARD: EventKind = EventKind::new("slip_backward", EventClass::Release);
/// The sliding body stops outside the static band on the other side and reverses.
pub const SLIP_REVERSE: EventKind = EventKind::new("slip_reverse", EventClass::Other);


/// Dry-friction state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slip {
    /// At rest, held by static friction.
    Stick,
    /// Sliding forward, `v1 > 0`.
    Forward,
    /// Sliding backward, `v1 < 0`.
    Backward,
}

/// Guard of `Stick`: the upper band edge `P - mu_s W` rising through zero.
pub const UPPER_EDGE: Guard = Guard { name: "friction_upper_edge", direction: Direction::Up };
/// Guard of `Stick`: the lower band edge `P + mu_s_back W` falling through zero.
pub const LOWER_EDGE: Guard = Guard { name: "friction_lower_edge", direction: Direction::Down };
/// Guard of `Stick`: a maximum of the upper edge (its rate falling through zero).
pub const UPPER_PEAK: Guard = Guard { name: "friction_upper_edge_rate", direction: Direction::Down };
/// Guard of `Stick`: a minimum of the lower edge (its rate rising through zero).
pub const LOWER_TROUGH: Guard = Guard { name: "friction_lower_edge_rate", direction: Direction::Up };
/// Guard of `Forward`: `v1` falling to zero.
pub const STOP_FORWARD: Guard = Guard { name: "slip_velocity", direction: Direction::Down };
/// Guard of `Backward`: `v1` rising to zero.
pub const STOP_BACKWARD: Guard = Guard { name: "slip_velocity", direction: Direction::Up };
/// Guard of `Forward`: the slip force `P - mu_k W` rising through zero (a minimum of `v1`).
pub const SLOWEST_FORWARD: Guard = Guard { name: "slip_force", direction: Direction::Up };
/// Guard of `Backward`: the slip force `P + mu_k_back W` falling through zero (a maximum of `v1`).
pub const SLOWEST_BACKWARD: Guard = Guard { name: "slip_force", direction: Direction::Down };

static STICK_GUARDS: [Guard; 4] = [UPPER_EDGE, LOWER_EDGE, UPPER_PEAK, LOWER_TROUGH];
static FORWARD_GUARDS: [Guard; 2] = [STOP_FORWARD, SLOWEST_FORWARD];
static BACKWARD_GUARDS: [Guard; 2] = [STOP_BACKWARD, SLOWEST_BACKWARD];

impl Slip {
    /// The guards of this state.
    pub const fn guards(self) -> &'static [Guard] {
        match self {
            Slip::Stick => &STICK_GUARDS,
            Slip::Forward => &FORWARD_GUARDS,
            Slip::Backward => &BACKWARD_GUARDS,
        }
    }
}

/// The body on dry friction: inertia and the four coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coulomb {
    /// Body inertia `M_b`, kg.
    pub body_mass: f64,
    /// Static and kinetic coefficients against forward motion.
    pub mu_s: f64,
    pub mu_k: f64,
    /// Static and kinetic coefficients against backward motion.
    pub mu_s_back: f64,
    pub mu_k_back: f64,
}

impl Coulomb {
    /// Body acceleration for active force `p` and normal load `w`.
    pub fn accel(&self, slip: Slip, p: f64, w: f64) -> f64 {
        match slip {
            Slip::Forward => (p - self.mu_k * w) / self.body_mass,
            Slip::Backward => (p + self.mu_k_back * w) / self.body_mass,
            Slip::Stick => 0.0,
        }
    }

    /// `(d a1/dp, d a1/dw)` of [`Self::accel`] (constant in each state: it is linear).
    pub fn accel_gradient(&self, slip: Slip) -> (f64, f64) {
        let m = self.body_mass;
        match slip {
            Slip::Forward => (1.0 / m, -self.mu_k / m),
            Slip::Backward => (1.0 / m, self.mu_k_back / m),
            Slip::Stick => (0.0, 0.0),
        }
    }

    /// The mode at rest: `p` against the static band (strictly outside: slip).
    pub fn at_rest(&self, p: f64, w: f64) -> Slip {
        if p > self.mu_s * w {
            Slip::Forward
        } else if p < -self.mu_s_back * w {
            Slip::Backward
        } else {
            Slip::Stick
        }
    }

    /// Consistent mode for speed `v1`.
    pub fn initial(&self, v1: f64, p: f64, w: f64) -> Slip {
        if v1 > 0.0 {
            Slip::Forward
        } else if v1 < 0.0 {
            Slip::Backward
        } else {
            self.at_rest(p, w)
        }
    }

    /// Values of `slip.guards()`; `rates` gives `(dP/dt, dW/dt)` (asked for only while stuck).
    pub fn guard_values(
        &self,
        slip: Slip,
        v1: f64,
        p: f64,
        w: f64,
        rates: impl FnOnce() -> (f64, f64),
        out: &mut [f64],
    ) {
        match slip {
            Slip::Stick => {
                let (p_rate, w_rate) = rates();
                out[0] = p - self.mu_s * w;
                out[1] = p + self.mu_s_back * w;
                out[2] = p_rate - self.mu_s * w_rate;
                out[3] = p_rate + self.mu_s_back * w_rate;
            }
            Slip::Forward => {
                out[0] = v1;
                out[1] = p - self.mu_k * w;
            }
            Slip::Backward => {
                out[0] = v1;
                out[1] = p + self.mu_k_back * w;
            }
        }
    }

    /// Jump when guard `index` of `slip` fires: the new state and the event kind (`None`:
    /// nothing to log). A stop sets `v1 := 0`.
    pub fn jump(&self, slip: Slip, index: usize, v1: &mut f64, p: f64, w: f64) -> (Slip, Option<EventKind>) {
        match (slip, index) {
            (Slip::Stick, 0) => (Slip::Forward, Some(SLIP_FORWARD)),
            (Slip::Stick, 1) => (Slip::Backward, Some(SLIP_BACKWARD)),
            // An extremum of an edge inside the band: still stuck.
            (Slip::Stick, _) => (Slip::Stick, None),
            // The extremum of v1 on its own side of zero: nothing happens.
            (Slip::Forward, 1) if *v1 >= 0.0 => (slip, None),
            (Slip::Backward, 1) if *v1 <= 0.0 => (slip, None),
            // v1 reaches zero (at the guard, or found past it at its extremum).
            (Slip::Forward | Slip::Backward, _) => {
                *v1 = 0.0;
                match self.at_rest(p, w) {
                    Slip::Stick => (Slip::Stick, Some(STICK)),
                    next if next == slip => (slip, None),
                    next => (next, Some(SLIP_REVERSE)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: Coulomb = Coulomb { body_mass: 2.0, mu_s: 0.3, mu_k: 0.2, mu_s_back: 0.5, mu_k_back: 0.4 };

    #[test]
    fn the_band_decides_at_rest_and_the_crossed_edge_on_leaving_it() {
        // Band at W = 10 N: -5 <= P <= 3.
        assert_eq!(LAW.at_rest(3.0, 10.0), Slip::Stick);
        assert_eq!(LAW.at_rest(3.0 + 1e-12, 10.0), Slip::Forward);
        assert_eq!(LAW.at_rest(-5.0, 10.0), Slip::Stick);
        assert_eq!(LAW.at_rest(-5.1, 10.0), Slip::Backward);
        assert_eq!(LAW.initial(-1e-9, 100.0, 10.0), Slip::Backward);
        // At the edge itself P may read a hair inside the band: the edge decides.
        let mut v = 0.0;
        assert_eq!(
            LAW.jump(Slip::Stick, 0, &mut v, 3.0 - 1e-15, 10.0),
            (Slip::Forward, Some(SLIP_FORWARD))
        );
        assert_eq!(LAW.jump(Slip::Stick, 1, &mut v, -5.0 + 1e-15, 10.0).0, Slip::Backward);
        assert_eq!(LAW.jump(Slip::Stick, 2, &mut v, 0.0, 10.0), (Slip::Stick, None));
    }

    #[test]
    fn a_stop_sticks_inside_the_band_and_reverses_beyond_the_far_edge() {
        let mut v = 1e-16;
        assert_eq!(LAW.jump(Slip::Forward, 0, &mut v, 1.0, 10.0), (Slip::Stick, Some(STICK)));
        assert_eq!(v, 0.0);
        let mut v = 1e-16;
        assert_eq!(
            LAW.jump(Slip::Forward, 0, &mut v, -6.0, 10.0),
            (Slip::Backward, Some(SLIP_REVERSE))
        );
        let mut v = -1e-16;
        assert_eq!(
            LAW.jump(Slip::Backward, 0, &mut v, 4.0, 10.0),
            (Slip::Forward, Some(SLIP_REVERSE))
        );
        // The minimum of v1 above zero changes nothing; below zero it is a stop.
        let mut v = 0.01;
        assert_eq!(LAW.jump(Slip::Forward, 1, &mut v, 2.0, 10.0), (Slip::Forward, None));
        assert_eq!(v, 0.01);
        let mut v = -1e-13;
        assert_eq!(LAW.jump(Slip::Forward, 1, &mut v, 2.0, 10.0), (Slip::Stick, Some(STICK)));
        assert_eq!(v, 0.0);
    }

    #[test]
    fn accelerations_and_guards_follow_the_table() {
        assert_eq!(LAW.accel(Slip::Forward, 4.0, 10.0), (4.0 - 2.0) / 2.0);
        assert_eq!(LAW.accel(Slip::Backward, -6.0, 10.0), (-6.0 + 4.0) / 2.0);
        assert_eq!(LAW.accel(Slip::Stick, 100.0, 10.0), 0.0);
        let mut g = [0.0; 4];
        LAW.guard_values(Slip::Stick, 0.0, 1.0, 10.0, || (2.0, -1.0), &mut g);
        assert_eq!(g, [1.0 - 3.0, 1.0 + 5.0, 2.0 + 0.3, 2.0 - 0.5]);
        LAW.guard_values(Slip::Backward, -0.5, 1.0, 10.0, || unreachable!(), &mut g[..2]);
        assert_eq!(&g[..2], &[-0.5, 1.0 + 4.0]);
    }
}

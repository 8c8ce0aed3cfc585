//! Ground law `coulomb`: dry friction in both directions (the user guide's ground chapter, `docs/src/models/ground.md`).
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

use super::{Body, GroundLaw, GroundParams, Landing, Loads, Response};
use crate::events::{EventClass, EventKind};
use crate::hybrid::{Direction, Guard};
use crate::power::{Loss, Power};
use crate::spec::{real_key, DefaultValue, Domain, Key, Range, Value};

real_key!(
    MU_S,
    "ground.mu_s",
    "-",
    DefaultValue::Real(0.3),
    Range::NonNegative,
    "static friction coefficient against forward motion (coulomb)"
);
real_key!(
    MU_K,
    "ground.mu_k",
    "-",
    DefaultValue::Real(0.25),
    Range::NonNegative,
    "kinetic friction coefficient against forward motion, <= mu_s (coulomb)"
);
real_key!(
    MU_S_BACK,
    "ground.mu_s_back",
    "-",
    DefaultValue::Derived("= mu_s"),
    Range::NonNegative,
    "static friction coefficient against backward motion (coulomb)"
);
real_key!(
    MU_K_BACK,
    "ground.mu_k_back",
    "-",
    DefaultValue::Derived("= mu_k"),
    Range::NonNegative,
    "kinetic friction coefficient against backward motion, <= mu_s_back (coulomb)"
);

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
    /// Kinetic coefficient against forward motion.
    pub mu_k: f64,
    /// Static and kinetic coefficients against backward motion.
    pub mu_s_back: f64,
    /// Kinetic coefficient against backward motion.
    pub mu_k_back: f64,
}

impl Coulomb {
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
}

impl GroundLaw for Coulomb {
    type Mode = Slip;
    const NAME: &'static str = "coulomb";
    const MODES: &'static [Slip] = &[Slip::Stick, Slip::Forward, Slip::Backward];
    const GUARDS: &'static [&'static [Guard]] = &[&STICK_GUARDS, &FORWARD_GUARDS, &BACKWARD_GUARDS];
    const NEEDS_LOAD: bool = true;
    const KEYS: &'static [&'static Key] = &[&MU_S, &MU_K, &MU_S_BACK, &MU_K_BACK];

    fn new(params: &GroundParams, body: &Body) -> Coulomb {
        Coulomb {
            body_mass: body.mass,
            mu_s: params.mu_s,
            mu_k: params.mu_k,
            mu_s_back: params.mu_s_back,
            mu_k_back: params.mu_k_back,
        }
    }

    fn index(slip: Slip) -> usize {
        slip as usize
    }

    fn body_mass(&self) -> f64 {
        self.body_mass
    }

    fn accel(&self, slip: Slip, p: f64, _: f64, w: impl FnOnce() -> f64) -> f64 {
        match slip {
            Slip::Forward => (p - self.mu_k * w()) / self.body_mass,
            Slip::Backward => (p + self.mu_k_back * w()) / self.body_mass,
            Slip::Stick => 0.0,
        }
    }

    fn response(&self, slip: Slip) -> Response {
        let m = self.body_mass;
        let (a1_per_p, a1_per_w) = match slip {
            Slip::Forward => (1.0 / m, -self.mu_k / m),
            Slip::Backward => (1.0 / m, self.mu_k_back / m),
            Slip::Stick => (0.0, 0.0),
        };
        Response { a1_per_p, a1_per_v1: 0.0, a1_per_w, ay_per_w: 0.0 }
    }

    /// The band's edges and their rates while stuck; `v1` and the slip force while sliding.
    fn guard_values(
        &self,
        slip: Slip,
        v1: f64,
        loads: &impl Loads,
        p_rate: impl FnOnce() -> f64,
        w_rate: impl FnOnce() -> f64,
        out: &mut [f64],
    ) {
        let (p, w) = (loads.p(), loads.w());
        match slip {
            Slip::Stick => {
                let (p_rate, w_rate) = (p_rate(), w_rate());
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

    /// A stop sets `v1 := 0`.
    fn jump(
        &self,
        slip: Slip,
        index: usize,
        v1: &mut f64,
        loads: &impl Loads,
        _: f64,
    ) -> (Slip, Option<EventKind>) {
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
                match self.at_rest(loads.p(), loads.w()) {
                    Slip::Stick => (Slip::Stick, Some(STICK)),
                    next if next == slip => (slip, None),
                    next => (next, Some(SLIP_REVERSE)),
                }
            }
        }
    }

    fn initial(&self, v1: f64, loads: &impl Loads) -> Slip {
        if v1 > 0.0 {
            Slip::Forward
        } else if v1 < 0.0 {
            Slip::Backward
        } else {
            self.at_rest(loads.p(), loads.w())
        }
    }

    /// The body sticks (`v1+ = 0`) where the impulse `Λt*` that stops it is at most
    /// `mu_s Λn` (`mu_s_back` where it pushes forward, against backward slip); else it slides
    /// on with `Λt = -+ mu_k Λn` (`mu_k_back` likewise), solved with `Λn`'s dependence on `Λt`.
    /// A landing without normal impulse (the body not falling) keeps `v1`.
    fn land(&self, landing: &Landing) -> f64 {
        let Landing { v1_free, tangential_mass, normal_free, normal_per_tangential } = *landing;
        if normal_free <= 0.0 {
            return v1_free;
        }
        let stop = -v1_free * tangential_mass;
        let (mu_s, mu_k, sign) =
            if stop < 0.0 { (self.mu_s, self.mu_k, -1.0) } else { (self.mu_s_back, self.mu_k_back, 1.0) };
        if stop.abs() <= mu_s * (normal_free + normal_per_tangential * stop) {
            return 0.0;
        }
        let impulse = sign * mu_k * normal_free / (1.0 - sign * mu_k * normal_per_tangential);
        v1_free + impulse / tangential_mass
    }

    /// Kinetic friction `mu_k W |v1|` while slipping.
    fn losses(&self, slip: Slip, v1: f64, w: impl FnOnce() -> f64, power: &mut Power) {
        let mu = match slip {
            Slip::Forward => self.mu_k,
            Slip::Backward => self.mu_k_back,
            Slip::Stick => return,
        };
        power.add(Loss::Friction, mu * w() * v1.abs());
    }

    fn parameters(params: &GroundParams) -> Vec<(&'static str, Option<Value>)> {
        let real = |name, v| (name, Some(Value::Real(v)));
        vec![
            real("mu_s", params.mu_s),
            real("mu_k", params.mu_k),
            real("mu_s_back", params.mu_s_back),
            real("mu_k_back", params.mu_k_back),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::super::Given;
    use super::*;

    const LAW: Coulomb = Coulomb { body_mass: 2.0, mu_s: 0.3, mu_k: 0.2, mu_s_back: 0.5, mu_k_back: 0.4 };

    #[test]
    fn the_band_decides_at_rest_and_the_crossed_edge_on_leaving_it() {
        // Band at W = 10 N: -5 <= P <= 3.
        assert_eq!(LAW.at_rest(3.0, 10.0), Slip::Stick);
        assert_eq!(LAW.at_rest(3.0 + 1e-12, 10.0), Slip::Forward);
        assert_eq!(LAW.at_rest(-5.0, 10.0), Slip::Stick);
        assert_eq!(LAW.at_rest(-5.1, 10.0), Slip::Backward);
        assert_eq!(LAW.initial(-1e-9, &Given { p: 100.0, w: 10.0 }), Slip::Backward);
        // At the edge itself P may read a hair inside the band: the edge decides.
        let mut v = 0.0;
        assert_eq!(
            LAW.jump(Slip::Stick, 0, &mut v, &Given { p: 3.0 - 1e-15, w: 10.0 }, 0.0),
            (Slip::Forward, Some(SLIP_FORWARD))
        );
        assert_eq!(
            LAW.jump(Slip::Stick, 1, &mut v, &Given { p: -5.0 + 1e-15, w: 10.0 }, 0.0).0,
            Slip::Backward
        );
        assert_eq!(LAW.jump(Slip::Stick, 2, &mut v, &Given { p: 0.0, w: 10.0 }, 0.0), (Slip::Stick, None));
    }

    #[test]
    fn a_stop_sticks_inside_the_band_and_reverses_beyond_the_far_edge() {
        let mut v = 1e-16;
        assert_eq!(
            LAW.jump(Slip::Forward, 0, &mut v, &Given { p: 1.0, w: 10.0 }, 0.0),
            (Slip::Stick, Some(STICK))
        );
        assert_eq!(v, 0.0);
        let mut v = 1e-16;
        assert_eq!(
            LAW.jump(Slip::Forward, 0, &mut v, &Given { p: -6.0, w: 10.0 }, 0.0),
            (Slip::Backward, Some(SLIP_REVERSE))
        );
        let mut v = -1e-16;
        assert_eq!(
            LAW.jump(Slip::Backward, 0, &mut v, &Given { p: 4.0, w: 10.0 }, 0.0),
            (Slip::Forward, Some(SLIP_REVERSE))
        );
        // The minimum of v1 above zero changes nothing; below zero it is a stop.
        let mut v = 0.01;
        assert_eq!(
            LAW.jump(Slip::Forward, 1, &mut v, &Given { p: 2.0, w: 10.0 }, 0.0),
            (Slip::Forward, None)
        );
        assert_eq!(v, 0.01);
        let mut v = -1e-13;
        assert_eq!(
            LAW.jump(Slip::Forward, 1, &mut v, &Given { p: 2.0, w: 10.0 }, 0.0),
            (Slip::Stick, Some(STICK))
        );
        assert_eq!(v, 0.0);
    }

    #[test]
    fn accelerations_and_guards_follow_the_table() {
        assert_eq!(LAW.accel(Slip::Forward, 4.0, 0.0, || 10.0), (4.0 - 2.0) / 2.0);
        assert_eq!(LAW.accel(Slip::Backward, -6.0, 0.0, || 10.0), (-6.0 + 4.0) / 2.0);
        assert_eq!(LAW.accel(Slip::Stick, 100.0, 0.0, || 10.0), 0.0);
        let mut g = [0.0; 4];
        LAW.guard_values(Slip::Stick, 0.0, &Given { p: 1.0, w: 10.0 }, || 2.0, || -1.0, &mut g);
        assert_eq!(g, [1.0 - 3.0, 1.0 + 5.0, 2.0 + 0.3, 2.0 - 0.5]);
        LAW.guard_values(
            Slip::Backward,
            -0.5,
            &Given { p: 1.0, w: 10.0 },
            || unreachable!(),
            || unreachable!(),
            &mut g[..2],
        );
        assert_eq!(&g[..2], &[-0.5, 1.0 + 4.0]);
    }
}

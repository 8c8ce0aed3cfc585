//! The unbalanced rotor at constant speed, as both bodies of the centrifugal robot carry it: a
//! point mass `m2` at radius `r` from its axle, its angle held at `phi = w t + phi0` (measured
//! in the ground's axes) by a kinematic drive. On the axle it exerts the bearing force
//! `m2 r w^2 (cos(phi), sin(phi))` besides its weight and the inertia of `m2` carried at the
//! axle. Its terms in the energy balance, for an axle moving at `v = (vx, vy)` with
//! acceleration `a` on a slope `alpha` (`gs = g sin(alpha)`, `gc = g cos(alpha)`):
//!
//! ```text
//! kinetic, beyond 1/2 m2 |v|^2 of the axle:   m2 r w (cos(phi) vy - sin(phi) vx) + 1/2 m2 r^2 w^2
//! gravitational, beyond m2 g of the axle:     m2 r (gc sin(phi) + gs cos(phi))
//! shaft torque holding w:                     tau = m2 r (cos(phi) (ay + gc) - sin(phi) (ax + gs))
//! impulsive work when v jumps by dv:          w Λphi = w m2 r (cos(phi) dvy - sin(phi) dvx)
//! ```
//!
//! The drive's power is `tau w`; through a jump of the axle's velocity it keeps `w` with the
//! impulsive torque `Λphi` (the jump of the rotor's momentum along its path).

use crate::excitation::Excitation;

/// The rotor: its mass and eccentricity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unbalance {
    /// `m2`, kg.
    pub m2: f64,
    /// `r`, m.
    pub r: f64,
}

/// The rotor's angle at one instant: `sin(phi)`, `cos(phi)` and the rate `w`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turn {
    /// `sin(phi)`.
    pub sin: f64,
    /// `cos(phi)`.
    pub cos: f64,
    /// `w`, rad/s.
    pub w: f64,
}

impl Turn {
    /// The angle `phi = w t + phi0` of the rotor driven by `excitation` at `t`.
    pub fn at(excitation: &Excitation, t: f64) -> Turn {
        let w = excitation.omega();
        let (sin, cos) = (w * t + excitation.phase_rad).sin_cos();
        Turn { sin, cos, w }
    }
}

impl Unbalance {
    /// The kinetic energy of a body whose own is `body`, its rotor's axle moving at `v`, J.
    pub fn kinetic(&self, turn: &Turn, body: f64, v: [f64; 2]) -> f64 {
        let u = self.m2 * self.r * turn.w;
        body - u * turn.sin * v[0] + u * turn.cos * v[1] + 0.5 * u * self.r * turn.w
    }

    /// The gravitational energy of a body whose own (the rotor's mass at its axle) is `body`,
    /// J.
    pub fn gravitational(&self, turn: &Turn, body: f64, gs: f64, gc: f64) -> f64 {
        body + self.m2 * self.r * (gc * turn.sin + gs * turn.cos)
    }

    /// The shaft torque `tau` that holds the speed while the axle accelerates at `a`, N m.
    pub fn torque(&self, turn: &Turn, a: [f64; 2], gs: f64, gc: f64) -> f64 {
        self.m2 * self.r * (gc * turn.cos - gs * turn.sin - a[0] * turn.sin + a[1] * turn.cos)
    }

    /// The drive's work `w Λphi` through a jump `dv` of the axle's velocity, J.
    pub fn impulsive_work(&self, turn: &Turn, dv: [f64; 2]) -> f64 {
        turn.w * self.m2 * self.r * (turn.cos * dv[1] - turn.sin * dv[0])
    }

    /// The bearing force `m2 r w^2 (cos(phi), sin(phi))` on the axle, N.
    pub fn bearing_force(&self, turn: &Turn) -> [f64; 2] {
        let f0 = self.m2 * self.r * turn.w * turn.w;
        [f0 * turn.cos, f0 * turn.sin]
    }
}

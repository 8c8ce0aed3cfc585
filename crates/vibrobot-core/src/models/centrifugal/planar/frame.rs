//! The planar body's mass properties, from the chassis keys, and its pose at a pitch angle.
//!
//! Measured from the frame's centre `C` (the frame box of [`crate::chassis`], mass `m1`,
//! pitch inertia `I_C` about `C`): the rotor's mass `m2` rides at its axle `E = (0, h)`, each
//! axle carries two wheels of mass `m_w` at `(+-L/2, -a)` (`a` = [`AXLE_BELOW_CENTRE`]). The
//! body's centre of mass `G` lies `g` above `C`, and
//!
//! ```text
//! M   = m1 + m2 + 4 m_w,      g = (m2 h - 4 m_w a) / M,      e = a + g   (G above the axles)
//! I_G = I_C + m1 g^2 + m2 (h - g)^2 + 4 m_w (L^2/4 + e^2)    (the wheels' masses at their axles)
//! J   = 2 (2/5) m_w r_w^2                                     (one axle's two solid-sphere wheels)
//! ```
//!
//! Relative to `G` in the frame's axes the axles are `d_f = (L/2, -e)`, `d_r = (-L/2, -e)` and
//! the rotor axle `d_E = (0, h - g)`; pitched by `theta` they are `D = R(theta) d`.

use crate::chassis::AXLE_BELOW_CENTRE;

/// The planar body's inputs (units and ranges: the keys named in [`super::PlanarParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Build {
    pub m1: f64,
    pub m2: f64,
    pub wheel_mass: f64,
    pub wheel_radius: f64,
    pub wheelbase: f64,
    pub exciter_height: f64,
    /// `I_C`, kg m^2.
    pub frame_inertia: f64,
    /// `mu`, the wheels' friction coefficient on the floor.
    pub friction: f64,
}

/// The planar body's mass properties and the places of its axles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// `M`, kg.
    pub mass: f64,
    /// `I_G`, kg m^2.
    pub inertia: f64,
    /// `J`, kg m^2.
    pub wheel_inertia: f64,
    /// `r_w`, m.
    pub wheel_radius: f64,
    /// `mu`.
    pub friction: f64,
    /// `d_f`, `d_r`, m.
    pub axles: [[f64; 2]; 2],
    /// `d_E`, m.
    pub exciter: [f64; 2],
    /// `M^-1`.
    inverse_mass: [f64; 5],
}

/// The body pitched by `theta`: `D_f`, `D_r` and `D_E` in the ground's axes, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub axles: [[f64; 2]; 2],
    pub exciter: [f64; 2],
}

/// `R(theta) d` for `(sin, cos)` of `theta`.
fn rotate((s, c): (f64, f64), d: [f64; 2]) -> [f64; 2] {
    [c * d[0] - s * d[1], s * d[0] + c * d[1]]
}

impl Frame {
    pub fn new(b: &Build) -> Frame {
        let wheels = 4.0 * b.wheel_mass;
        let mass = b.m1 + b.m2 + wheels;
        let g = (b.m2 * b.exciter_height - wheels * AXLE_BELOW_CENTRE) / mass;
        let e = AXLE_BELOW_CENTRE + g;
        let half = 0.5 * b.wheelbase;
        let lever = b.exciter_height - g;
        let inertia = b.frame_inertia + b.m1 * g * g + b.m2 * lever * lever + wheels * (half * half + e * e);
        let wheel_inertia = 2.0 * 0.4 * b.wheel_mass * b.wheel_radius * b.wheel_radius;
        let (m, j) = (1.0 / mass, 1.0 / wheel_inertia);
        Frame {
            mass,
            inertia,
            wheel_inertia,
            inverse_mass: [m, m, 1.0 / inertia, j, j],
            wheel_radius: b.wheel_radius,
            friction: b.friction,
            axles: [[half, -e], [-half, -e]],
            exciter: [0.0, lever],
        }
    }

    /// The offsets pitched by `theta`.
    pub fn pose(&self, theta: f64) -> Pose {
        // Level on both axles, the frame does not pitch at all.
        let sc = if theta == 0.0 { (0.0, 1.0) } else { theta.sin_cos() };
        Pose {
            axles: [rotate(sc, self.axles[0]), rotate(sc, self.axles[1])],
            exciter: rotate(sc, self.exciter),
        }
    }

    /// The clearance of wheel `i` above the floor, `h_i = y + D_iy - d_iy`, m, for the centre
    /// of mass `y` above its height at rest.
    pub fn clearance(&self, pose: &Pose, i: usize, y: f64) -> f64 {
        y + pose.axles[i][1] - self.axles[i][1]
    }

    /// The inverse of the mass matrix, diagonal in `u = (vx, vy, Omega, omega_f, omega_r)`.
    pub fn inverse_mass(&self) -> &[f64; 5] {
        &self.inverse_mass
    }

    /// The kinetic energy at `u`, J.
    pub fn kinetic(&self, u: &[f64; 5]) -> f64 {
        0.5 * self.mass * (u[0] * u[0] + u[1] * u[1])
            + 0.5 * self.inertia * u[2] * u[2]
            + 0.5 * self.wheel_inertia * (u[3] * u[3] + u[4] * u[4])
    }
}

/// The velocity of the point `D` (from the centre of mass) at `u`, m/s.
pub fn point_velocity(d: [f64; 2], u: &[f64; 5]) -> [f64; 2] {
    [u[0] - u[2] * d[1], u[1] + u[2] * d[0]]
}

/// The acceleration of the point `D` for the accelerations `du` at `u`, m/s^2.
pub fn point_acceleration(d: [f64; 2], u: &[f64; 5], du: &[f64; 5]) -> [f64; 2] {
    let w2 = u[2] * u[2];
    [du[0] - du[2] * d[1] - w2 * d[0], du[1] + du[2] * d[0] - w2 * d[1]]
}

//! The wheeled chassis: the keys of its geometry and of its wheels' friction that the
//! multibody model (`robot.model = "multibody"`, both robots) and the centrifugal robot's
//! planar body ([`crate::models::centrifugal::planar`]) read alike, and the frame they are
//! measured on.
//!
//! The frame is a box [`FRAME_LENGTH`] long and [`FRAME_HEIGHT`] high (its mass is `m1`); the
//! axles lie [`AXLE_BELOW_CENTRE`] below its centre, half the wheelbase ahead of it and behind
//! it; the rotor axle (or plunger line) lies `exciter_height_m` above the centre. One scenario
//! so runs the same robot in both models.

use crate::spec::{real_key, DefaultValue, Domain, Key, Range};

/// Length of the frame box (along the direction of travel), m.
pub const FRAME_LENGTH: f64 = 0.16;
/// Height of the frame box, m.
pub const FRAME_HEIGHT: f64 = 0.04;
/// Width of the frame box, m.
pub const FRAME_WIDTH: f64 = 0.10;
/// Height of the frame's centre above the wheel axles, m.
pub const AXLE_BELOW_CENTRE: f64 = 0.01;

real_key!(
    WHEEL_RADIUS,
    "multibody.wheel_radius_m",
    "m",
    DefaultValue::Real(0.02),
    Range::Positive,
    "wheel radius"
);
real_key!(
    WHEEL_MASS,
    "multibody.wheel_mass_kg",
    "kg",
    DefaultValue::Real(0.02),
    Range::Positive,
    "mass of one wheel (a solid sphere)"
);
real_key!(
    WHEELBASE,
    "multibody.wheelbase_m",
    "m",
    DefaultValue::Real(0.12),
    Range::Positive,
    "distance between front and rear axles"
);
real_key!(
    TRACK,
    "multibody.track_m",
    "m",
    DefaultValue::Real(0.10),
    Range::Positive,
    "distance between left and right wheels"
);
real_key!(
    EXCITER_HEIGHT,
    "multibody.exciter_height_m",
    "m",
    DefaultValue::Real(0.03),
    Range::Finite,
    "rotor axle / plunger line above the frame's centre"
);
real_key!(
    FRICTION,
    "multibody.friction",
    "-",
    DefaultValue::Real(0.9),
    Range::Positive,
    "wheel-ground friction coefficient"
);

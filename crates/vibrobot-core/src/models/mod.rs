//! The robot models, one folder each: the paper's two robots, each with its drives (the
//! centrifugal robot's rotor at constant speed or on a DC motor, the solenoid robot's plunger
//! forced directly or by a coil). Each implements [`crate::model::Robot`] and declares its
//! [`crate::model::ModelSpec`]; [`crate::registry`] lists them.

pub mod centrifugal;
pub mod solenoid;

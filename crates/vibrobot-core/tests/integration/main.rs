//! The core library's integration tests, one binary: models against closed forms and
//! brute force, the integrators, ground laws, steady states, orbits, sensitivities and energy.
//!
//! One binary per crate links the library once and runs every test on the test threads
//! together; each module is one subject.

mod centrifugal;
mod coil;
mod contact_law;
mod cost;
mod energy;
mod exact;
mod ground;
mod initial;
mod motor;
mod multiple_shooting;
mod orbit;
mod planar;
mod planar_reference;
mod properties;
mod release_windows;
mod sensitivity;
mod solenoid;
mod steady;

//! The study crate's integration tests, one binary: sweeps, continuation, optimisation,
//! fitting and the planar model against the multibody engine.
//!
//! One binary per crate links the library once and runs every test on the test threads
//! together; each module is one subject.

mod continuation;
mod curve;
mod fit;
mod optimize;
mod planar_vs_multibody;
mod study;

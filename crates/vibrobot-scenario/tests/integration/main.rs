//! The scenario layer's integration tests, one binary: the shipped scenarios' energy
//! balances, exact-solver agreement and sensitivities, and a fuzz of scenario files.
//!
//! One binary per crate links the library once and runs every test on the test threads
//! together; each module is one subject.

mod common;
mod energy;
mod exact;
mod fuzz;
mod initial;
mod sensitivity;

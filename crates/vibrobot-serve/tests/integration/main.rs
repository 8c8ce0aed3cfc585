//! The page's server tests, one binary: its API through the router and over a loopback socket,
//! its bounds, budgets and error messages.
//!
//! One binary per crate links the library once and runs every test on the test threads
//! together; each module is one subject.

mod api;
mod bounds;
mod budget;
mod common;
mod errors;

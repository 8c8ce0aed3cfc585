//! The command line's tests, one binary: each runs the debug `vibrobot` binary on shipped
//! scenarios and checks its output files and messages.
//!
//! One binary per crate links the library once and runs every test on the test threads
//! together; each module is one subject.

mod cli;
mod common;
mod default_out_cli;
mod figures_cli;
mod multibody_cli;
mod opt_cli;
mod outdir_cli;
mod printing_cli;
mod study_cli;

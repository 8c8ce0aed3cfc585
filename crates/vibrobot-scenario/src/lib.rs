//! # vibrobot-scenario
//!
//! The layer between the physics and the command line:
//! - [`keys`]: every scenario key, from the scenario's own and the registered models';
//! - [`scenario`]: the TOML scenario file as typed values, `--set` overrides and validation;
//! - [`registry`]: which model a scenario's `robot.kind` builds, and running it;
//! - [`output`]: the files a run writes (`timeseries.csv`, `events.csv`, `summary.json`);
//! - [`outdir`]: an output directory that appears whole or not at all;
//! - [`paper`]: the paper's cases, printed parameters and reported figures;
//! - [`number`]: numbers printed to the digits that mean something, never `-0`.

#![warn(missing_docs)]

pub mod keys;
pub mod number;
pub mod outdir;
pub mod output;
pub mod paper;
pub mod registry;
pub mod scenario;

pub use registry::Model;
pub use scenario::{Scenario, ScenarioError};

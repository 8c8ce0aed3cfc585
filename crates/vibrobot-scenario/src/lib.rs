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
//!
//! A scenario from its text, with one override as `--set` gives it, built and run; a key no
//! model knows is refused by name:
//!
//! ```
//! use vibrobot_scenario::{Model, Scenario};
//!
//! let text = "[robot]\nkind = \"centrifugal\"\n\n[simulation]\nt_end_s = 1.0\n";
//! let s = Scenario::parse(text, "example.toml", &["excitation.frequency_hz=9".into()]).unwrap();
//! let (model, _notes) = Model::from_scenario(&s).unwrap();
//! let run = model.run_scenario(&s).unwrap();
//! assert!(run.summary.final_displacement_m > 0.0, "the clutch lets it roll forward only");
//!
//! let wrong = Scenario::parse("[robot]\nmass = 1.0\n", "wrong.toml", &[]).unwrap_err();
//! assert!(wrong.to_string().contains("robot.mass"), "{wrong}");
//! ```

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

//! # vibrobot-study
//!
//! Parameter studies over thousands of designs:
//! - [`argument`]: the arguments a user writes (ranges, bounds, objectives, constraints,
//!   shards) and what is wrong with one, for each front end to name in its own words;
//! - [`grid`]: the varied keys and their values (`key=START:STOP:N[:log]`, `key=a,b,c`);
//! - [`sweep`]: steady-state runs at every grid point, in parallel, in grid order;
//! - [`table`]: the result table as CSV, one row per point;
//! - [`shard`]: a deterministic part of a grid for one cluster task, its manifest, and merging;
//! - [`bifurcation`]: stroboscopic samples against a parameter;
//! - [`continuation`]: a periodic orbit followed in one parameter, with its bifurcations;
//! - [`output`]: the files of a steady-state run (`steady.json`, `strobe.csv`);
//! - [`figure`]: the sweep curve or map and the bifurcation diagram, from the results in memory;
//! - [`orbit`]: the files of a periodic orbit (`orbit.json`, its figures);
//! - [`optimize`]: the design that maximises or minimises a steady-state field, within bounds
//!   and limits (CMA-ES);
//! - [`fit`]: the parameters that best explain a measured trace (Levenberg–Marquardt);
//! - [`reproduction`]: the paper's reported figures beside the model's, the notes on the gaps
//!   and the calibrations to them, as `report.md` of `vibrobot reproduce`;
//! - `compare` (feature `multibody`, which brings in rapier): the lumped models against the
//!   multibody ones, the paper's cases or one scenario file.
//!
//! Results do not depend on the number of threads: every point is an independent,
//! deterministic run, and rows are kept in grid order. Memory is bounded by the table: a
//! point keeps its summary, never its trajectory.
//!
//! A sweep of the centrifugal robot's frequency, each point's steady mean speed against the
//! model's closed form:
//!
//! ```
//! use std::sync::atomic::AtomicBool;
//! use vibrobot_scenario::Scenario;
//! use vibrobot_study::{Grid, Study, StudyOptions};
//!
//! let base = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "example.toml", &[]).unwrap();
//! let grid = Grid::parse(&["excitation.frequency_hz=3:9:3".into()], false).unwrap();
//! let study = Study::of_scenario(base, "example", grid, StudyOptions::default()).unwrap();
//! let rows = study.run(&[0, 1, 2], &AtomicBool::new(false), &|| {});
//! for row in &rows {
//!     let point = row.outcome.as_ref().unwrap();
//!     let (speed, exact) = (point.steady.steady_mean_speed_m_s, point.reference_mean_speed.unwrap());
//!     assert!((speed - exact).abs() <= 1e-6 * exact, "{} Hz: {speed} against {exact}", row.values[0]);
//! }
//! ```

#![warn(missing_docs)]

pub mod argument;
pub mod bifurcation;
pub mod columns;
#[cfg(feature = "multibody")]
pub mod compare;
pub mod continuation;
pub mod figure;
pub mod fit;
pub mod grid;
pub mod optimize;
pub mod orbit;
pub mod output;
pub mod reproduction;
pub mod shard;
pub mod sweep;
pub mod table;

pub use argument::{AboutArgument, Argument, ArgumentError, Flaw};
pub use grid::{Axis, Grid, GridError};
pub use sweep::{OptionError, PointError, Row, Source, Study, StudyOptions};

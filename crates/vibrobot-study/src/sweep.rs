//! Steady-state runs at every point of a grid, in parallel and in grid order.
//!
//! A point is the base scenario (its overrides applied and checked once, when the study is
//! made) with the point's values set; it is validated, built and run through
//! [`vibrobot_core::Model::steady`]. A point that fails
//! (an invalid value, a simulation error) gives a row with its error message; it never stops
//! the study.

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use vibrobot_core::steady::{Periodicity, SteadyOptions, SteadyState};
use vibrobot_core::{Budget, Options, SimError};
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use vibrobot_core::spec::Domain;
use vibrobot_scenario::keys;

use crate::grid::{value_for, Grid};

/// Why one point (of a sweep or a bifurcation diagram) gave no result: its scenario was
/// invalid, or its simulation failed. The row keeps the message; the study goes on.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum PointError {
    /// The point's values make an invalid scenario, or its model cannot be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The point's run failed (or its budget stopped it).
    #[error(transparent)]
    Simulation(#[from] SimError),
}

/// A study that cannot start.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StudyError {
    /// The base scenario, with its overrides, is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A varied key takes neither a real number nor a count.
    #[error("{key} cannot be varied: it does not take a number ({message})")]
    NotNumeric {
        /// The key's path.
        key: String,
        /// What it takes instead (`it takes …`).
        message: String,
    },
}

/// Settings of the steady-state search at each point (the time limit is the scenario's
/// `simulation.t_end_s`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StudyOptions {
    /// Relative tolerance on the per-period mean speed.
    pub tol: f64,
    /// Consecutive periods the tests must hold for.
    pub periods: usize,
    /// Relative tolerance on the stroboscopic state.
    pub state_tol: f64,
    /// Largest period multiple looked for.
    pub max_multiple: usize,
    /// Stop each point once its motion is classified (else every point runs to its time limit).
    pub stop_early: bool,
}

impl Default for StudyOptions {
    fn default() -> Self {
        let d = SteadyOptions::default();
        StudyOptions {
            tol: d.tol,
            periods: d.periods,
            state_tol: d.state_tol,
            max_multiple: d.max_multiple,
            stop_early: d.stop_early,
        }
    }
}

/// A setting out of its range (a steady-state one, `tol`, `periods`, `state_tol`,
/// `max_multiple`, or an optimisation's `evaluations`): its name, the value and what it must
/// be. Each front end names the setting its own way (`--state-tol`, `state_tol=`).
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
#[error("{name} = {value}: must be {expected}")]
pub struct OptionError {
    /// The setting's name in the library (`tol`, `state_tol`, `evaluations`, …).
    pub name: &'static str,
    /// The value given, as text.
    pub value: String,
    /// What it must be, e.g. `a finite number > 0`.
    pub expected: String,
}

impl StudyOptions {
    /// The settings, checked: tolerances finite and > 0, counts at least 1.
    pub fn new(
        tol: f64,
        periods: usize,
        state_tol: f64,
        max_multiple: usize,
        stop_early: bool,
    ) -> Result<StudyOptions, OptionError> {
        for (name, v) in [("tol", tol), ("state_tol", state_tol)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(OptionError {
                    name,
                    value: v.to_string(),
                    expected: "a finite number > 0".into(),
                });
            }
        }
        for (name, n) in [("periods", periods), ("max_multiple", max_multiple)] {
            if n < 1 {
                return Err(OptionError { name, value: n.to_string(), expected: "at least 1".into() });
            }
        }
        Ok(StudyOptions { tol, periods, state_tol, max_multiple, stop_early })
    }

    /// The core's steady-state options at scenario `s` (its time limit).
    pub fn steady(&self, s: &Scenario) -> SteadyOptions {
        SteadyOptions {
            tol: self.tol,
            periods: self.periods,
            state_tol: self.state_tol,
            max_multiple: self.max_multiple,
            t_max: s.t_end(),
            stop_early: self.stop_early,
        }
    }
}

/// Where a study's base scenario came from, as its manifest records it (a merge of shards
/// checks that the parts share it): the scenario's TOML as given and the overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The scenario file's text, as a TOML table (before the overrides).
    pub table: toml::Table,
    /// Name of the base scenario in messages.
    pub origin: String,
    /// Overrides (`key.path=value`), as given.
    pub sets: Vec<String>,
}

/// A study: a base scenario (checked once, with its overrides applied), a grid, the
/// steady-state settings and the budget of its runs.
#[derive(Debug, Clone)]
pub struct Study {
    /// The base scenario, overrides applied and checked; each point sets its values in it.
    pub base: Scenario,
    /// Where the base came from, for the manifest.
    pub source: Source,
    /// The varied keys and their values.
    pub grid: Grid,
    /// The steady-state settings of every point.
    pub options: StudyOptions,
    /// What stops every point's run from outside (none unless [`Study::within`] sets it): a
    /// point whose run its flag or deadline stops gives that error.
    pub budget: Budget,
}

/// What one point gave.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// The steady-state search's result (the fields of `steady.json`).
    pub steady: SteadyState,
    /// Closed-form steady mean speed, m/s, where the model has one.
    pub reference_mean_speed: Option<f64>,
}

/// One row of the result table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The point's grid index (row-major, the last axis fastest).
    pub index: usize,
    /// The point's value of each axis, in the order of the grid's axes, in the keys' units.
    pub values: Vec<f64>,
    /// Its result, or why it has none.
    pub outcome: Result<PointResult, PointError>,
}

impl Study {
    /// The study of the scenario `source` over `grid`: checks the base scenario once, and that
    /// every varied key takes a number.
    pub fn new(source: Source, grid: Grid, options: StudyOptions) -> Result<Study, StudyError> {
        let base = Scenario::from_table(source.table.clone(), &source.origin, &source.sets)?;
        Study::of(base, source, grid, options)
    }

    /// The study of `base`, a scenario already built (from Python, from the page), over `grid`;
    /// `origin` names it in messages and the manifest.
    pub fn of_scenario(
        base: Scenario,
        origin: &str,
        grid: Grid,
        options: StudyOptions,
    ) -> Result<Study, StudyError> {
        let table = base.to_toml().parse().expect("a scenario's TOML parses");
        let source = Source { table, origin: origin.to_string(), sets: Vec::new() };
        Study::of(base, source, grid, options)
    }

    fn of(base: Scenario, source: Source, grid: Grid, options: StudyOptions) -> Result<Study, StudyError> {
        for axis in &grid.axes {
            let key = keys::find(&axis.key).expect("grid keys are checked when parsed");
            if !matches!(key.domain, Domain::Real(_) | Domain::Count { .. }) {
                let message = format!("it takes {}", key.domain.describe());
                return Err(StudyError::NotNumeric { key: axis.key.clone(), message });
            }
        }
        Ok(Study { base, source, grid, options, budget: Budget::default() })
    }

    /// The study with its points' runs bounded by `budget` (a cancellation flag, a wall-clock
    /// deadline): each stops within one step once the flag is set or the deadline passed.
    pub fn within(self, budget: Budget) -> Study {
        Study { budget, ..self }
    }

    /// The scenario at point `index` (the base with the point's values set, typed, and
    /// checked together: the order of the axes does not matter).
    pub fn scenario(&self, index: usize) -> Result<Scenario, ScenarioError> {
        let mut s = self.base.clone();
        let values = self.grid.axes.iter().zip(self.grid.point(index)).map(|(axis, v)| {
            let key = keys::find(&axis.key).expect("grid keys are checked when parsed");
            (key.path, value_for(key, v))
        });
        s.set_all(values)?;
        Ok(s)
    }

    /// Runs point `index`.
    pub fn run_point(&self, index: usize) -> Row {
        let values = self.grid.point(index);
        let outcome = self
            .scenario(index)
            .map_err(PointError::from)
            .and_then(|s| steady_point(&s, &self.options, &self.budget));
        Row { index, values, outcome }
    }

    /// Runs the points `indices` on the current rayon pool, calling `done` after each.
    /// Points not started when `cancel` is set are skipped; the rows come in the order of
    /// `indices`.
    pub fn run(&self, indices: &[usize], cancel: &AtomicBool, done: &(dyn Fn() + Sync)) -> Vec<Row> {
        let rows: Vec<Option<Row>> = indices
            .par_iter()
            .map(|&i| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let row = self.run_point(i);
                done();
                Some(row)
            })
            .collect();
        rows.into_iter().flatten().collect()
    }
}

/// The steady state of scenario `s` (a point of a sweep, or of an optimisation), its run
/// bounded by `budget`.
pub fn steady_point(
    s: &Scenario,
    options: &StudyOptions,
    budget: &Budget,
) -> Result<PointResult, PointError> {
    let (model, _) = Model::from_scenario(s)?;
    let opts = Options { budget: budget.clone(), ..s.options() };
    let steady = model.steady(None, &opts, &options.steady(s), false)?;
    Ok(PointResult { steady, reference_mean_speed: model.reference_mean_speed() })
}

/// `period-n`, `not periodic` or `undecided`, and `n` when periodic.
pub fn periodicity_columns(p: &Periodicity) -> (String, Option<usize>) {
    let n = match p {
        Periodicity::Periodic(n) => Some(*n),
        _ => None,
    };
    (p.label(), n)
}

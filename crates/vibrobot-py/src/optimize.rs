//! `optimize`: the design that maximises or minimises a steady-state field within bounds and
//! limits, as `vibrobot optimize` finds it ([`vibrobot_study::optimize::optimize`]); Ctrl-C
//! stops the search after the evaluations under way and keeps the best so far.

use std::sync::atomic::AtomicUsize;

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use vibrobot_core::spec::Domain;
use vibrobot_scenario::keys;
use vibrobot_study::optimize::{
    history_csv, optimize, optimum_json, Bound as KeyBounds, Constraint, Objective, OptimizeError, Problem,
    Settings, Stop,
};
use vibrobot_study::{Argument, ArgumentError, Flaw};

use crate::convert::json;
use crate::errors;
use crate::interrupt::watched_with;
use crate::progress::{count, Reporter};
use crate::scenario::PyScenario;

/// An optimisation set-up error in the words of the Python arguments: the library names an
/// argument by what it is (``objective `fastest`: ...``), this by the argument it came from.
fn setup_error(py: Python<'_>, e: OptimizeError) -> PyErr {
    match e {
        OptimizeError::Argument(ArgumentError { flaw: Flaw::OutOfRange(source), .. })
        | OptimizeError::Scenario(source) => errors::scenario(py, &source),
        OptimizeError::Argument(a) => argument_error(&a),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// An objective or a constraint that cannot be read, named as `objective` or `constraints`.
fn argument_error(a: &ArgumentError) -> PyErr {
    PyValueError::new_err(match a.what {
        Argument::Objective => format!("objective {}: {}", a.text, a.flaw),
        Argument::Constraint => format!("constraints: {}: {}", a.text, a.flaw),
        _ => a.to_string(),
    })
}

/// The bounds of `vary` (key, low, high), checked: a key of the scenario that takes a
/// number, finite bounds with `low < high`, each key once.
pub fn bounds(py: Python<'_>, vary: Vec<(String, f64, f64)>) -> PyResult<Vec<KeyBounds>> {
    let mut out: Vec<KeyBounds> = Vec::new();
    for (name, lo, hi) in vary {
        let bad =
            |m: String| errors::scenario_error(py, format!("vary {name}: {m}"), Some(name.clone()), None);
        let key = keys::find(&name).ok_or_else(|| bad("no such key (see vibrobot.keys())".into()))?;
        if !matches!(key.domain, Domain::Real(_) | Domain::Count { .. }) {
            return Err(bad(format!("does not take a number (it takes {})", key.domain.describe())));
        }
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(bad(format!("bounds ({lo}, {hi}): must be finite numbers, low < high")));
        }
        if out.iter().any(|b| b.key.path == key.path) {
            return Err(bad("is varied twice".into()));
        }
        out.push(KeyBounds { key, lo, hi });
    }
    if out.is_empty() {
        return Err(PyValueError::new_err("vary = {}: give at least one key and its bounds"));
    }
    Ok(out)
}

/// The outcome as `optimum.json` (a dict), `history.csv` (text: the package reads its
/// columns) and whether Ctrl-C stopped the search; `progress(done, budget)` is called
/// while it runs, if given.
#[pyfunction]
#[pyo3(name = "optimize", signature = (scenario, vary, objective, constraints, seed, evaluations, polish, threads, progress, tol, periods, state_tol, max_multiple, full))]
#[allow(clippy::too_many_arguments)]
pub fn search<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    vary: Vec<(String, f64, f64)>,
    objective: &str,
    constraints: Vec<String>,
    seed: u64,
    evaluations: usize,
    polish: usize,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    tol: f64,
    periods: usize,
    state_tol: f64,
    max_multiple: usize,
    full: bool,
) -> PyResult<(Bound<'py, PyAny>, String, bool)> {
    let options = crate::study::options(tol, periods, state_tol, max_multiple, full)?;
    let bounds = bounds(py, vary)?;
    let objective = Objective::parse(objective).map_err(|e| argument_error(&e))?;
    let constraints = constraints
        .iter()
        .map(|c| Constraint::parse(c))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| argument_error(&e))?;
    let settings = Settings { seed, evaluations, polish, ..Settings::default() };
    settings.check(bounds.len()).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let problem = Problem::new(scenario.inner.clone(), bounds, objective, constraints, options)
        .map_err(|e| setup_error(py, e))?;
    let pool = crate::study::pool(threads)?;
    let done = AtomicUsize::new(0);
    let mut reporter = Reporter::new(&done, progress, evaluations);
    let (outcome, interrupt) = watched_with(py, &mut |py| reporter.tick(py), |cancel| {
        pool.install(|| optimize(&problem, &settings, cancel, &|| count(&done)))
    })?;
    // A Ctrl-C that stopped the search keeps its result (the caller raises with it); any
    // other exception from the watcher (a progress callback's), or a Ctrl-C after the
    // search, is raised as it is.
    if let Some(e) = interrupt {
        if outcome.stop != Stop::Interrupted || !e.is_instance_of::<PyKeyboardInterrupt>(py) {
            return Err(e);
        }
    }
    let fields = json(py, &optimum_json(&problem, &settings, &outcome))?;
    Ok((fields, history_csv(&problem, &outcome), outcome.stop == Stop::Interrupted))
}

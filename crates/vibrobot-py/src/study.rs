//! `steady`, `sweep` and `bifurcation`: the studies of `vibrobot-study`, with the
//! interpreter lock released and Ctrl-C watched ([`crate::interrupt`]). An interrupted
//! sweep lets the points under way finish and returns the finished rows; an interrupted
//! steady state or bifurcation diagram stops at its next step and raises.

use std::sync::atomic::AtomicUsize;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value as Json;
use vibrobot_core::Budget;
use vibrobot_scenario::{keys, Model};
use vibrobot_study::bifurcation::{self, BifurcationOptions};
use vibrobot_study::columns::{Getter, COLUMNS};
use vibrobot_study::grid::MAX_POINTS;
use vibrobot_study::output::steady_json;
use vibrobot_study::sweep::{periodicity_columns, PointResult, Row};
use vibrobot_study::{table, Axis, Grid, Study, StudyOptions};

use crate::convert::json;
use crate::errors;
use crate::interrupt::{cancellable, watched_or_raise, watched_with};
use crate::progress::{count, Reporter};
use crate::scenario::PyScenario;

/// Steady-state settings, checked; errors name the argument and its value.
pub fn options(
    tol: f64,
    periods: usize,
    state_tol: f64,
    max_multiple: usize,
    full: bool,
) -> PyResult<StudyOptions> {
    StudyOptions::new(tol, periods, state_tol, max_multiple, !full)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The steady-state settings of `vibrobot steady` and `vibrobot sweep` by default, as the
/// keyword arguments of `steady` and `sweep`.
pub fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let o = StudyOptions::default();
    let d = PyDict::new(py);
    d.set_item("tol", o.tol)?;
    d.set_item("periods", o.periods)?;
    d.set_item("state_tol", o.state_tol)?;
    d.set_item("max_multiple", o.max_multiple)?;
    d.set_item("full", !o.stop_early)?;
    Ok(d)
}

/// A study of `scenario` over the axes `keys` x `values` (checked).
fn study(
    py: Python<'_>,
    scenario: &PyScenario,
    axes: Vec<(String, Vec<f64>)>,
    options: StudyOptions,
) -> PyResult<Study> {
    let mut grid = Grid { axes: Vec::new() };
    for (key, values) in axes {
        let bad = |value: String, message: &str| {
            errors::scenario_error(py, format!("vary {key} = {value}: {message}"), Some(key.clone()), None)
        };
        if keys::find(&key).is_none() {
            return Err(bad("...".into(), "no such key (see vibrobot.keys())"));
        }
        if values.is_empty() {
            return Err(bad("[]".into(), "needs at least one value"));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(bad(v.to_string(), "every value must be a finite number"));
        }
        grid.axes.push(Axis { key, values });
    }
    if grid.axes.iter().map(|a| a.values.len() as u128).product::<u128>() > MAX_POINTS as u128 {
        return Err(PyValueError::new_err(format!("the grid has more than {MAX_POINTS} points")));
    }
    Study::of_scenario(scenario.inner.clone(), "scenario", grid, options).map_err(|e| errors::study(py, &e))
}

/// The steady state of a scenario from rest: the fields of `vibrobot steady`'s
/// `steady.json`, and its stroboscopic samples.
#[pyfunction]
#[pyo3(signature = (scenario, tol, periods, state_tol, max_multiple, full))]
pub fn steady<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    tol: f64,
    periods: usize,
    state_tol: f64,
    max_multiple: usize,
    full: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let options = options(tol, periods, state_tol, max_multiple, full)?;
    let s = &scenario.inner;
    let (model, _) = Model::from_scenario(s).map_err(|e| errors::scenario(py, &e))?;
    let st = watched_or_raise(py, |cancel| {
        model.steady(None, &cancellable(s.options(), cancel), &options.steady(s), true)
    })?;
    let st = st.map_err(|e| errors::simulation(py, &e))?;
    // steady.json's fields, with its integrator counts flat (the keys `Steady` documents)
    // and without the settings (the caller gave them).
    let mut fields = steady_json(&model, s, &options, &st);
    let map = fields.as_object_mut().expect("steady.json is an object");
    map.remove("settings");
    if let Some(Json::Object(counts)) = map.remove("integrator") {
        map.extend(counts);
    }
    let d = json(py, &fields)?.cast_into::<PyDict>()?;
    d.set_item("period_multiple", periodicity_columns(&st.periodicity).1)?;
    d.set_item("relative_names", model.relative_names().to_vec())?;
    d.set_item("strobe_t", PyArray1::from_iter(py, st.strobe.iter().map(|(t, _)| *t)))?;
    let width = model.relative_names().len();
    let flat: Vec<f64> = st.strobe.iter().flat_map(|(_, v)| v.iter().copied()).collect();
    d.set_item("strobe", PyArray1::from_vec(py, flat).reshape([st.strobe.len(), width])?)?;
    Ok(d)
}

/// A pool of `threads` worker threads (all cores: `None`).
pub fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads = 0: must be at least 1 (or None: all cores)"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the worker threads: {e}")))
}

/// Runs `indices` of `study` on a pool of `threads` (all cores: `None`) while this thread
/// checks for Ctrl-C and reports to `progress(done, total)`, if given; returns the finished
/// rows and the interrupt, if one came.
fn run_points(
    py: Python<'_>,
    study: &Study,
    indices: &[usize],
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Vec<Row>, Option<PyErr>)> {
    let pool = pool(threads)?;
    let done = AtomicUsize::new(0);
    let mut reporter = Reporter::new(&done, progress, indices.len());
    let (rows, interrupt) = watched_with(py, &mut |py| reporter.tick(py), |cancel| {
        pool.install(|| study.run(indices, cancel, &|| count(&done)))
    })?;
    if interrupt.is_none() {
        reporter.tick(py)?;
    }
    Ok((rows, interrupt))
}

/// The sweep table of `rows` by column (the columns of `sweep.csv`): numbers as float64
/// (NaN where the row has none), counts as int64 (0 where none), `converged` as bool,
/// `periodicity` and `error` as lists of text.
fn table_columns<'py>(py: Python<'py>, grid: &Grid, rows: &[Row]) -> PyResult<Bound<'py, PyDict>> {
    fn ok(r: &Row) -> Option<&PointResult> {
        r.outcome.as_ref().ok()
    }
    let mut cols = vec![PyArray1::from_iter(py, rows.iter().map(|r| r.index as i64)).into_any()];
    for i in 0..grid.axes.len() {
        cols.push(PyArray1::from_iter(py, rows.iter().map(|r| r.values[i])).into_any());
    }
    for c in &COLUMNS {
        cols.push(match c.get {
            Getter::Real(f) => {
                PyArray1::from_iter(py, rows.iter().map(|r| ok(r).and_then(f).unwrap_or(f64::NAN))).into_any()
            }
            Getter::Count(f) => {
                PyArray1::from_iter(py, rows.iter().map(|r| ok(r).and_then(f).unwrap_or(0) as i64)).into_any()
            }
            Getter::Flag(f) => PyArray1::from_iter(py, rows.iter().map(|r| ok(r).is_some_and(f))).into_any(),
            Getter::Text(f) => {
                PyList::new(py, rows.iter().map(|r| ok(r).map_or(String::new(), f)))?.into_any()
            }
        });
    }
    let errors = rows.iter().map(|r| r.outcome.as_ref().err().map_or(String::new(), |e| e.to_string()));
    cols.push(PyList::new(py, errors)?.into_any());
    let header = table::header(grid);
    assert_eq!(header.len(), cols.len(), "a column for every column of sweep.csv");
    let d = PyDict::new(py);
    for (name, col) in header.iter().zip(cols) {
        d.set_item(name, col)?;
    }
    Ok(d)
}

/// A steady-state sweep over the grid of `axes` (row-major: the last key varies fastest),
/// at every point or at `points` (grid indices). Returns the table by column, the number of
/// grid points, and the interrupt (KeyboardInterrupt) if one stopped it.
#[pyfunction]
#[pyo3(signature = (scenario, axes, points, threads, progress, tol, periods, state_tol, max_multiple, full))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    axes: Vec<(String, Vec<f64>)>,
    points: Option<Vec<usize>>,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    tol: f64,
    periods: usize,
    state_tol: f64,
    max_multiple: usize,
    full: bool,
) -> PyResult<(Bound<'py, PyDict>, usize, Option<PyErr>)> {
    let study = study(py, scenario, axes, options(tol, periods, state_tol, max_multiple, full)?)?;
    let total = study.grid.len();
    let indices = points.unwrap_or_else(|| (0..total).collect());
    if let Some(i) = indices.iter().find(|&&i| i >= total) {
        return Err(PyValueError::new_err(format!("points: {i} is not a point of a grid of {total}")));
    }
    let (rows, interrupt) = run_points(py, &study, &indices, threads, progress)?;
    Ok((table_columns(py, &study.grid, &rows)?, total, interrupt))
}

/// A bifurcation diagram: component names, samples, the error of each value.
type Diagram<'py> = (Vec<&'static str>, Bound<'py, PyAny>, Vec<Option<String>>);

/// Stroboscopic samples of the relative state against one key. Returns the component
/// names, the samples as an array `(values, samples, components)` (NaN where a value
/// failed) and the error of each value (None where it ran).
#[pyfunction]
#[pyo3(name = "bifurcation", signature = (scenario, key, values, skip, samples, continuation))]
pub fn bifurcation_diagram<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    key: String,
    values: Vec<f64>,
    skip: usize,
    samples: usize,
    continuation: bool,
) -> PyResult<Diagram<'py>> {
    if samples == 0 {
        return Err(PyValueError::new_err("samples = 0: must be at least 1"));
    }
    let study = study(py, scenario, vec![(key, values)], StudyOptions::default())?;
    let names = bifurcation::component_names(&study)
        .map_err(|e| errors::scenario_error(py, e.to_string(), None, None))?;
    let opts = BifurcationOptions { skip, samples, continuation };
    let cols = watched_or_raise(py, |cancel| {
        let budget = Budget { cancel: Some(cancel.clone()), deadline: None };
        bifurcation::bifurcation_within(&study, &opts, &budget)
    })?;
    let mut flat = Vec::with_capacity(cols.len() * samples * names.len());
    let mut errors = Vec::with_capacity(cols.len());
    for c in &cols {
        match &c.outcome {
            Ok(s) => {
                flat.extend(s.iter().flatten());
                errors.push(None);
            }
            Err(e) => {
                flat.extend(std::iter::repeat_n(f64::NAN, samples * names.len()));
                errors.push(Some(e.to_string()));
            }
        }
    }
    let array = PyArray1::from_vec(py, flat).reshape([cols.len(), samples, names.len()])?;
    Ok((names.to_vec(), array.into_any(), errors))
}

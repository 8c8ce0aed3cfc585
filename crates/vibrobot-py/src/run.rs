//! A run of a scenario: the uniform samples (or those at the times `t_eval`) as numpy arrays
//! (the columns of `timeseries.csv`), the event log (the columns of `events.csv`) and the
//! `summary.json` of `vibrobot run` as a dict, made by the same library calls as the command
//! line.

use std::time::Instant;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList};
use vibrobot_core::analysis::{check_times, TimesFlaw};
use vibrobot_core::{Budget, Event, Run};
use vibrobot_scenario::output::summary_json;
use vibrobot_scenario::{Model, Scenario};

use crate::convert::json;
use crate::errors;
use crate::interrupt::{cancellable, watched_or_raise};

/// Runs `s` with the interpreter lock released and wraps the result in `vibrobot.RunResult`:
/// sampled at `output.sample_hz`, or at the times `t_eval` (lumped models only).
pub fn run<'py>(
    py: Python<'py>,
    s: &Scenario,
    t_eval: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let times = t_eval.map(|given| sample_times(given, s)).transpose()?;
    let (run, summary, notes, compute_s) =
        if s.is_multibody() { multibody(py, s)? } else { lumped(py, s, times.as_deref())? };
    let names = run.trajectory.names.clone();
    let columns = columns(py, run.trajectory)?;
    let events = events(py, &names, run.events)?;
    let result = py.import("vibrobot.results")?.getattr("RunResult")?;
    result.call1((columns, events, json(py, &summary)?, notes, compute_s))
}

type Outcome = (Run, serde_json::Value, Vec<String>, f64);

/// `t_eval` as the sample times of a run of `s`: numbers (float64) in one dimension, finite,
/// increasing and within the run's span `[initial.t_s, initial.t_s + simulation.t_end_s]`; the multibody model, which has no dense
/// output, takes none. Errors name `t_eval` and the value given.
fn sample_times(given: &Bound<'_, PyAny>, s: &Scenario) -> PyResult<Vec<f64>> {
    let py = given.py();
    let shown = || given.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
    if s.is_multibody() {
        return Err(PyValueError::new_err(format!(
            "t_eval = {}: the multibody model has no dense output (it is sampled at output.sample_hz)",
            shown()
        )));
    }
    let numbers = py.import("numpy")?.call_method1("asarray", (given, "float64")).map_err(|_| {
        PyTypeError::new_err(format!("t_eval = {}: must be a sequence of times (s)", shown()))
    })?;
    let array = numbers.cast::<PyArray1<f64>>().map_err(|_| {
        let shape = numbers
            .getattr("shape")
            .and_then(|d| d.repr())
            .map_or_else(|_| "?".to_string(), |r| r.to_string());
        PyValueError::new_err(format!("t_eval = {}: must be one-dimensional (got shape {shape})", shown()))
    })?;
    let times = array.readonly().as_array().to_vec(); // any strides (a view, a field of a record array)
    check_times(&times, s.t_start(), s.t_end()).map_err(|flaw| {
        let i = flaw.index();
        let at = PyFloat::new(py, times[i]).repr().map_or_else(|_| times[i].to_string(), |r| r.to_string());
        let expected = match flaw {
            TimesFlaw::OutsideSpan(_) if s.t_start() == 0.0 => {
                format!("within [0, simulation.t_end_s = {}]", s.t_end())
            }
            TimesFlaw::OutsideSpan(_) => format!(
                "within [initial.t_s, initial.t_s + simulation.t_end_s] = [{}, {}]",
                s.t_start(),
                s.t_start() + s.t_end()
            ),
            TimesFlaw::NotIncreasing(_) => format!("greater than t_eval[{}]", i - 1),
            TimesFlaw::NotFinite(_) => flaw.expected().to_string(),
        };
        PyValueError::new_err(format!("t_eval = {}: t_eval[{i}] = {at} must be {expected}", shown()))
    })?;
    Ok(times)
}

fn lumped(py: Python<'_>, s: &Scenario, times: Option<&[f64]>) -> PyResult<Outcome> {
    let (model, notes) = Model::from_scenario(s).map_err(|e| errors::scenario(py, &e))?;
    if times.is_none() {
        s.check_output_size(model.state_names().len() + 2).map_err(|e| errors::scenario(py, &e))?;
    }
    // The scenario's run (`Model::run_scenario`), or the same at the times given, with Ctrl-C
    // stopping it.
    let (run, secs) = watched_or_raise(py, |cancel| {
        let started = Instant::now();
        let options = cancellable(s.options(), cancel);
        let run = match times {
            Some(times) => model.run_at(s.t_end(), &options, times),
            None => model.run(s.t_end(), &options, &s.record_options()),
        };
        (run, started.elapsed().as_secs_f64())
    })?;
    let run = run.map_err(|e| errors::simulation(py, &e))?;
    let summary = summary_json(&model, &s.options(), &run);
    Ok((run, summary, notes, secs))
}

fn multibody(py: Python<'_>, s: &Scenario) -> PyResult<Outcome> {
    use vibrobot_multibody::scenario::{params, summary_json};
    let (p, notes) = params(s).map_err(|e| errors::scenario(py, &e))?;
    // Animation frames are not returned: one frame per run is drawn (they do not enter the
    // physics or the summary).
    let fps = 1.0 / s.t_end();
    let (mb, secs) = watched_or_raise(py, |cancel| {
        let started = Instant::now();
        let budget = Budget { cancel: Some(cancel.clone()), ..Budget::default() };
        let mb = vibrobot_multibody::simulate_within(&p, s.t_end(), s.sample_hz(), fps, &budget);
        (mb, started.elapsed().as_secs_f64())
    })?;
    let mb = mb.map_err(|e| errors::multibody(py, &e))?;
    let summary = summary_json(&p, s, &mb);
    Ok((mb.run, summary, notes, secs))
}

/// `t, x1, v1, a1`, then the other state components, as in `timeseries.csv`.
fn columns(py: Python<'_>, tr: vibrobot_core::Trajectory) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let mut y = tr.y.into_iter();
    let mut names = tr.names.iter();
    d.set_item("t", PyArray1::from_vec(py, tr.t))?;
    for _ in 0..2 {
        if let (Some(n), Some(col)) = (names.next(), y.next()) {
            d.set_item(*n, PyArray1::from_vec(py, col))?;
        }
    }
    d.set_item("a1", PyArray1::from_vec(py, tr.a1))?;
    for (n, col) in names.zip(y) {
        d.set_item(*n, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// The event log by column: `t`, `kind`, `guard`, then the state after each event.
fn events<'py>(py: Python<'py>, names: &[&str], events: Vec<Event>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_iter(py, events.iter().map(|e| e.t)))?;
    d.set_item("kind", PyList::new(py, events.iter().map(|e| e.kind.name()))?)?;
    d.set_item("guard", PyList::new(py, events.iter().map(|e| e.guard))?)?;
    for (i, n) in names.iter().enumerate() {
        d.set_item(n, PyArray1::from_iter(py, events.iter().map(|e| e.y[i])))?;
    }
    Ok(d)
}

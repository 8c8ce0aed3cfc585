//! `continuation`: a periodic orbit followed in one parameter, as `vibrobot continue` does
//! ([`vibrobot_study::continuation::continue_orbit`]): each branch's points as arrays.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vibrobot_core::Budget;
use vibrobot_scenario::{keys, Model};
use vibrobot_study::continuation::{
    continue_orbit, stability_name, Branch, ContinuationError, ContinuationOptions,
};

use crate::errors;
use crate::interrupt::watched_or_raise;
use crate::scenario::PyScenario;

/// A branch by column: `parameter`, `mean_speed_m_s`, `section` (points x components),
/// `multiplier_re`, `multiplier_im` (points x multipliers), `stability`, `events` and
/// `labels` (text, `;`-joined as in `branch.csv`), and the branch's `name`, `multiple`,
/// `stopped`, `periods_simulated` and `switch_failures`.
pub(crate) fn branch<'py>(py: Python<'py>, b: &Branch, width: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = b.points.len();
    let matrix = |f: &dyn Fn(&vibrobot_study::continuation::BranchPoint) -> Vec<f64>, w: usize| {
        let flat: Vec<f64> = b.points.iter().flat_map(f).collect();
        PyArray1::from_vec(py, flat).reshape([n, w])
    };
    d.set_item("name", &b.name)?;
    d.set_item("multiple", b.multiple)?;
    d.set_item("stopped", b.stopped.as_ref().map(|end| end.reason.clone()))?;
    d.set_item("stopped_at", b.stopped.as_ref().map(|end| end.parameter))?;
    d.set_item("periods_simulated", b.periods_simulated)?;
    d.set_item("switch_failures", &b.switch_failures)?;
    d.set_item("parameter", PyArray1::from_iter(py, b.points.iter().map(|p| p.parameter)))?;
    d.set_item("mean_speed_m_s", PyArray1::from_iter(py, b.points.iter().map(|p| p.mean_speed_m_s)))?;
    d.set_item("section", matrix(&|p| p.relative.clone(), width)?)?;
    let m = b.points.first().map_or(width, |p| p.multipliers.len());
    d.set_item("multiplier_re", matrix(&|p| p.multipliers.iter().map(|z| z.0).collect(), m)?)?;
    d.set_item("multiplier_im", matrix(&|p| p.multipliers.iter().map(|z| z.1).collect(), m)?)?;
    let joined = |names: Vec<&str>| names.join(";");
    d.set_item("stability", b.points.iter().map(|p| stability_name(p.stability)).collect::<Vec<_>>())?;
    let events = b.points.iter().map(|p| joined(p.events.iter().map(|e| e.name()).collect()));
    d.set_item("events", events.collect::<Vec<_>>())?;
    let labels = b.points.iter().map(|p| joined(p.labels.iter().map(|l| l.name()).collect()));
    d.set_item("labels", labels.collect::<Vec<_>>())?;
    Ok(d)
}

/// The branches from `start` to `stop` of `key`, and the names of the section's components.
#[pyfunction]
#[pyo3(name = "continuation", signature = (scenario, key, range, multiple, max_step, depth))]
pub fn branches<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    key: String,
    range: (f64, f64),
    multiple: Option<usize>,
    max_step: f64,
    depth: usize,
) -> PyResult<(Vec<&'static str>, Vec<Bound<'py, PyDict>>)> {
    let (start, stop) = range;
    if keys::find(&key).is_none() {
        let e = format!("key = {key:?}: no such key (see vibrobot.keys())");
        return Err(errors::scenario_error(py, e, Some(key), None));
    }
    let opts =
        ContinuationOptions { multiple, max_step, depth, ..ContinuationOptions::new(&key, start, stop) }
            .checked()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let s = &scenario.inner;
    let (model, _) = Model::from_scenario(s).map_err(|e| errors::scenario(py, &e))?;
    let found = watched_or_raise(py, |cancel| {
        let budget = Budget { cancel: Some(cancel.clone()), ..Budget::default() };
        continue_orbit(s, &ContinuationOptions { budget, ..opts })
    })?;
    let found = found.map_err(|e| continuation_error(py, e))?;
    let names = model.relative_names();
    let out = found.iter().map(|b| branch(py, b, names.len())).collect::<PyResult<Vec<_>>>()?;
    Ok((names.to_vec(), out))
}

/// A continuation's error as the exception of `vibrobot.errors` it is: the scenario's, a run's,
/// a ValueError for a setting (the period not found at the start names `multiple=n`).
pub(crate) fn continuation_error(py: Python<'_>, e: ContinuationError) -> PyErr {
    match e {
        ContinuationError::Scenario(e) => errors::scenario(py, &e),
        ContinuationError::Simulation(e) => errors::simulation(py, &e),
        ContinuationError::NoPeriod { key, value, what } => PyValueError::new_err(format!(
            "the motion from rest at {key} = {value} is {what}: give multiple=n"
        )),
        ContinuationError::NotNumeric { .. } | ContinuationError::EmptyRange { .. } => {
            PyValueError::new_err(e.to_string())
        }
        e => errors::simulation_message(py, format!("continuation failed: {e}")),
    }
}

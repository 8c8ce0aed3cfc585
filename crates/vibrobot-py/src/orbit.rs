//! `orbit`: the periodic orbit near the attractor a simulation from rest reaches (or near the
//! initial state), by single or multiple shooting, as `vibrobot orbit` finds it
//! ([`vibrobot_study::orbit::find`]): the fields of `orbit.json` and one period of the state,
//! with Ctrl-C watched.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vibrobot_core::orbit::Shooting;
use vibrobot_scenario::Model;
use vibrobot_study::orbit::{find, orbit_json, FindError, Guess, Search};

use crate::convert::json;
use crate::errors;
use crate::interrupt::{cancellable, watched_or_raise};
use crate::scenario::PyScenario;

/// The orbit's `orbit.json` as a dict, and its time history by column (`t`, then the state).
#[pyfunction]
#[pyo3(name = "orbit", signature = (scenario, multiple, tol, shooting, guess))]
pub fn periodic_orbit<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    multiple: Option<usize>,
    tol: f64,
    shooting: &str,
    guess: &str,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    if !(tol.is_finite() && tol > 0.0) {
        return Err(PyValueError::new_err(format!("tol = {tol}: must be a finite number > 0")));
    }
    if multiple == Some(0) {
        return Err(PyValueError::new_err("multiple = 0: must be at least 1 (or None: the period found)"));
    }
    let shooting = Shooting::parse(shooting).ok_or_else(|| {
        PyValueError::new_err(format!("shooting = {shooting:?}: expected \"single\" or \"multiple\""))
    })?;
    let guess = Guess::parse(guess).ok_or_else(|| {
        PyValueError::new_err(format!("guess = {guess:?}: expected \"attractor\" or \"initial\""))
    })?;
    let search = Search { multiple, tol, shooting, guess };
    let s = &scenario.inner;
    let (model, _) = Model::from_scenario(s).map_err(|e| errors::scenario(py, &e))?;
    let found = watched_or_raise(py, |cancel| find(s, &model, &search, &cancellable(s.options(), cancel)))?;
    let found = found.map_err(|e| match e {
        FindError::Simulation(e) | FindError::Orbit(vibrobot_core::orbit::OrbitError::Simulation(e)) => {
            errors::simulation(py, &e)
        }
        FindError::NoPeriod { motion, t_end } => PyValueError::new_err(format!(
            "the motion from rest is {motion} within simulation.t_end_s = {t_end} s: give multiple=n to look \
             for a period-n orbit near where it ended"
        )),
        e @ FindError::Orbit(_) => errors::simulation_message(py, e.to_string()),
    })?;
    let fields = json(py, &orbit_json(&model, &found.orbit, found.steady_speed))?;
    let trace = PyDict::new(py);
    trace.set_item("t", PyArray1::from_slice(py, &found.t))?;
    for (i, name) in model.state_names().iter().enumerate() {
        trace.set_item(*name, PyArray1::from_iter(py, found.y.iter().map(|y| y[i])))?;
    }
    Ok((fields, trace))
}

//! Rust errors as the Python exceptions of `vibrobot.errors`: `ScenarioError` (a
//! `ValueError` with `.key` and `.value`) and `SimulationError` (a `RuntimeError` with
//! `.time` and `.guard`).

use pyo3::prelude::*;
use pyo3::types::PyString;
use vibrobot_core::SimError;
use vibrobot_multibody::MultibodyError;
use vibrobot_scenario::ScenarioError;
use vibrobot_study::sweep::StudyError;

/// An instance of the exception class `class` of `vibrobot.errors`, made with `args`.
fn raise<'py, A>(py: Python<'py>, class: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    match py.import("vibrobot.errors").and_then(|m| m.getattr(class)).and_then(|c| c.call1(args)) {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// `ScenarioError(message, key, value)`.
pub fn scenario_error(
    py: Python<'_>,
    message: String,
    key: Option<String>,
    value: Option<Py<PyAny>>,
) -> PyErr {
    raise(py, "ScenarioError", (message, key, value))
}

/// A scenario error; its `.value` is the text of the value where the error has one.
pub fn scenario(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let value = match e {
        ScenarioError::Invalid { value, .. } => Some(PyString::new(py, value).into_any().unbind()),
        _ => None,
    };
    scenario_error(py, e.to_string(), e.key().map(str::to_string), value)
}

/// A study that cannot start: its scenario, or a varied key that takes no number.
pub fn study(py: Python<'_>, e: &StudyError) -> PyErr {
    match e {
        StudyError::Scenario(e) => scenario(py, e),
        StudyError::NotNumeric { key, .. } => scenario_error(py, e.to_string(), Some(key.clone()), None),
    }
}

/// `SimulationError(message, time, guard)`.
pub fn simulation(py: Python<'_>, e: &SimError) -> PyErr {
    let guard = match e {
        SimError::Chattering { guard, .. } => Some(*guard),
        _ => None,
    };
    let t = e.time();
    raise(py, "SimulationError", (e.to_string(), t, guard))
}

/// `SimulationError(message)`: a failure with no simulated time of its own (no orbit found).
pub fn simulation_message(py: Python<'_>, message: String) -> PyErr {
    raise(py, "SimulationError", (message, None::<f64>, None::<&str>))
}

/// A multibody error: a parameter (a scenario error) or a failed simulation.
pub fn multibody(py: Python<'_>, e: &MultibodyError) -> PyErr {
    match e {
        MultibodyError::Param(p) => scenario(py, &ScenarioError::from(p.clone())),
        MultibodyError::NonFinite { t } => raise(
            py,
            "SimulationError",
            (format!("multibody simulation failed: {e}"), Some(*t), None::<&str>),
        ),
        MultibodyError::Budget(e) => simulation(py, e),
    }
}

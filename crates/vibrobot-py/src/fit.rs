//! `fit`: the scenario values that best explain a measured trace or reported points, as
//! `vibrobot fit` finds them ([`vibrobot_study::fit::fit`]): the fields of `fit.json`, the
//! fitted scenario, and the model's trace at the fit.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vibrobot_core::Budget;
use vibrobot_study::fit::{self, points, FitError, FitProblem, Trace};

use crate::convert::json;
use crate::errors;
use crate::interrupt::watched_or_raise;
use crate::scenario::PyScenario;

/// A fit that cannot start or failed at every start.
fn fit_error(py: Python<'_>, e: &FitError) -> PyErr {
    match e {
        FitError::Scenario(e) => errors::scenario(py, e),
        FitError::Failed(_) => errors::simulation_message(py, e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The fit to `trace` (CSV text) or `points` (TOML or CSV text, by `origin`'s extension),
/// `origin` naming the data in messages. Returns `fit.json` as a dict, the fitted scenario
/// (`fitted.toml`) and, for a trace, the model's columns at the fit (`t` and each fitted
/// column).
#[pyfunction]
#[pyo3(name = "fit", signature = (scenario, vary, trace, points, origin, starts, seed))]
#[allow(clippy::too_many_arguments)]
pub fn fitted<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    vary: Vec<(String, f64, f64)>,
    trace: Option<String>,
    points: Option<String>,
    origin: String,
    starts: usize,
    seed: u64,
) -> PyResult<(Bound<'py, PyAny>, PyScenario, Option<Bound<'py, PyDict>>)> {
    let bounds = crate::optimize::bounds(py, vary)?;
    let base = scenario.inner.clone();
    let problem = match (trace, points) {
        (Some(text), None) => {
            Trace::parse(&text, &origin).and_then(|t| FitProblem::new(base, bounds, t, &origin))
        }
        (None, Some(text)) => {
            points::parse(&text, &origin).and_then(|p| FitProblem::points(base, bounds, p, &origin))
        }
        _ => {
            return Err(PyValueError::new_err(
                "give data= (a measured trace) or points= (reported points), not both",
            ))
        }
    }
    .map_err(|e| fit_error(py, &e))?;
    let (problem, f) = watched_or_raise(py, |cancel| {
        let problem = problem.within(Budget { cancel: Some(cancel.clone()), ..Budget::default() });
        let f = fit::fit(&problem, starts, seed);
        (problem.within(Budget::default()), f)
    })?;
    let f = f.map_err(|e| fit_error(py, &e))?;
    let fields = json(py, &fit::fit_json(&problem, &f))?;
    let scenario = problem.scenario(&f.x).map_err(|e| errors::scenario(py, &e))?;
    let prediction = match &problem.data {
        fit::Data::Trace(trace) => {
            let model = py.detach(|| problem.predict_trace(trace, &f.x));
            let model = model.map_err(|e| errors::simulation_message(py, e.to_string()))?;
            let d = PyDict::new(py);
            d.set_item("t", PyArray1::from_slice(py, &trace.t))?;
            for (c, m) in trace.columns.iter().zip(model) {
                d.set_item(c.name, PyArray1::from_vec(py, m))?;
            }
            Some(d)
        }
        fit::Data::Points(_) => None,
    };
    Ok((fields, PyScenario { inner: scenario }, prediction))
}

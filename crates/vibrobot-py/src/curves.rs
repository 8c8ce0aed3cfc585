//! `doubling_curves`: the period-doubling curves in the plane of two keys, as
//! `vibrobot continue --vary A=.. --vary B=.. --follow period-doubling` finds them
//! ([`vibrobot_study::continuation::two_parameter::doubling_curves`]): each curve's points as
//! arrays, and the one-parameter branch they started from.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vibrobot_core::Budget;
use vibrobot_scenario::{keys, Model};
use vibrobot_study::continuation::two_parameter::{doubling_curves, CurveOptions, CurvePoint, DoublingCurve};
use vibrobot_study::continuation::ContinuationOptions;

use crate::continuation::{branch, continuation_error};
use crate::errors;
use crate::interrupt::watched_or_raise;
use crate::scenario::PyScenario;

/// A curve by column: `parameters` (points x 2, the two keys' values), `section` (points x
/// components), `critical_re`, `critical_im` (the multiplier nearest -1), `critical_distance`
/// (its distance from -1), `test_function`, `multiplier_re`, `multiplier_im` (points x
/// multipliers), `events` and `labels` (text, `;`-joined as in `curves.csv`), and the
/// curve's `name`, `multiple`, `ends` (`parameters`, `reason`, `edge` of each half's end) and
/// `periods_simulated`.
fn curve<'py>(py: Python<'py>, c: &DoublingCurve, width: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = c.points.len();
    let matrix = |f: &dyn Fn(&CurvePoint) -> Vec<f64>, w: usize| {
        let flat: Vec<f64> = c.points.iter().flat_map(f).collect();
        PyArray1::from_vec(py, flat).reshape([n, w])
    };
    let column = |f: &dyn Fn(&CurvePoint) -> f64| PyArray1::from_iter(py, c.points.iter().map(f));
    d.set_item("name", &c.name)?;
    d.set_item("multiple", c.multiple)?;
    let ends = c
        .ends
        .iter()
        .map(|e| {
            let end = PyDict::new(py);
            end.set_item("parameters", (e.parameters[0], e.parameters[1]))?;
            end.set_item("reason", &e.reason)?;
            end.set_item("edge", e.edge)?;
            Ok(end)
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("ends", ends)?;
    d.set_item("periods_simulated", c.periods_simulated)?;
    d.set_item("parameters", matrix(&|p| p.parameters.to_vec(), 2)?)?;
    d.set_item("section", matrix(&|p| p.relative.clone(), width)?)?;
    d.set_item("critical_re", column(&|p| p.critical.0))?;
    d.set_item("critical_im", column(&|p| p.critical.1))?;
    d.set_item("critical_distance", column(&|p| (p.critical.0 + 1.0).hypot(p.critical.1)))?;
    d.set_item("test_function", column(&|p| p.test))?;
    let m = c.points.first().map_or(width, |p| p.multipliers.len());
    d.set_item("multiplier_re", matrix(&|p| p.multipliers.iter().map(|z| z.0).collect(), m)?)?;
    d.set_item("multiplier_im", matrix(&|p| p.multipliers.iter().map(|z| z.1).collect(), m)?)?;
    let joined = |names: Vec<&str>| names.join(";");
    let events = c.points.iter().map(|p| joined(p.events.iter().map(|e| e.name()).collect()));
    d.set_item("events", events.collect::<Vec<_>>())?;
    let labels = c.points.iter().map(|p| joined(p.labels.iter().map(|l| l.name()).collect()));
    d.set_item("labels", labels.collect::<Vec<_>>())?;
    Ok(d)
}

/// The curves in the box `first x second` (each `(key, start, stop)`), with the names of the
/// section's components, the value of the second key where they start, the branch in the
/// first key there (a dict as `continuation` gives), the curves, and the doublings where no
/// curve started.
#[pyfunction]
#[pyo3(name = "doubling_curves", signature = (scenario, first, second, multiple, max_step))]
#[allow(clippy::type_complexity)]
pub fn curves<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    first: (String, f64, f64),
    second: (String, f64, f64),
    multiple: Option<usize>,
    max_step: f64,
) -> PyResult<(Vec<&'static str>, f64, Bound<'py, PyDict>, Vec<Bound<'py, PyDict>>, Vec<String>)> {
    for key in [&first.0, &second.0] {
        if keys::find(key).is_none() {
            let e = format!("vary {key}: no such key (see vibrobot.keys())");
            return Err(errors::scenario_error(py, e, Some(key.clone()), None));
        }
    }
    let defaults = CurveOptions::new(&first.0, (first.1, first.2), &second.0, (second.1, second.2));
    let opts = CurveOptions {
        first: ContinuationOptions { multiple, ..defaults.first.clone() },
        max_step,
        ..defaults
    }
    .checked()
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let s = &scenario.inner;
    let (model, _) = Model::from_scenario(s).map_err(|e| errors::scenario(py, &e))?;
    let found = watched_or_raise(py, |cancel| {
        let budget = Budget { cancel: Some(cancel.clone()), ..Budget::default() };
        doubling_curves(
            s,
            &CurveOptions { first: ContinuationOptions { budget, ..opts.first.clone() }, ..opts },
        )
    })?;
    let found = found.map_err(|e| continuation_error(py, e))?;
    let names = model.relative_names();
    let start = branch(py, &found.branch, names.len())?;
    let out = found.curves.iter().map(|c| curve(py, c, names.len())).collect::<PyResult<Vec<_>>>()?;
    Ok((names.to_vec(), found.second_start, start, out, found.failures))
}

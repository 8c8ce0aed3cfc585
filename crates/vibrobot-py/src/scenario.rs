//! `vibrobot.Scenario`: a validated scenario (the typed values of `vibrobot-scenario`), from
//! a file, TOML text or a dict, with typed overrides.

use std::path::PathBuf;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use vibrobot_scenario::{keys, Scenario};

use crate::convert::{py_value, toml_value, value};
use crate::errors;

/// A scenario: which robot, its parameters, the integrator and output settings.
#[pyclass(name = "Scenario", module = "vibrobot", frozen, eq)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyScenario {
    pub inner: Scenario,
}

/// A scenario error whose `.value` is the Python value given at its key, where there is one.
fn with_given(
    py: Python<'_>,
    e: &vibrobot_scenario::ScenarioError,
    given: &[(String, Bound<'_, PyAny>)],
) -> PyErr {
    match e.key().and_then(|k| given.iter().find(|(p, _)| p == k)) {
        Some((k, v)) => errors::scenario_error(py, e.to_string(), Some(k.clone()), Some(v.clone().unbind())),
        None => errors::scenario(py, e),
    }
}

/// The `set=` argument of `load`: None, one `key=value` string, or a sequence of them.
fn overrides(set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set else { return Ok(Vec::new()) };
    if let Ok(one) = set.cast::<PyString>() {
        return Ok(vec![one.extract()?]);
    }
    let type_error = || {
        let given = set.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
        PyTypeError::new_err(format!(
            "set = {given}: must be a \"section.key=value\" string or a list of them"
        ))
    };
    let mut out = Vec::new();
    for item in set.try_iter().map_err(|_| type_error())? {
        out.push(item?.extract::<String>().map_err(|_| type_error())?);
    }
    Ok(out)
}

/// A scenario error of `load`: where it is about a key given in `set`, it names that
/// override and its `.value` is the value's text as given there.
fn set_error(py: Python<'_>, e: &vibrobot_scenario::ScenarioError, sets: &[String]) -> PyErr {
    let given = e
        .key()
        .and_then(|k| sets.iter().filter_map(|s| s.split_once('=')).rev().find(|(p, _)| p.trim() == k));
    match (e, given) {
        (vibrobot_scenario::ScenarioError::Field { key, message, .. }, Some((path, value))) => {
            let value = value.trim();
            errors::scenario_error(
                py,
                format!("set {}={value}: {message}", path.trim()),
                Some(key.clone()),
                Some(PyString::new(py, value).into_any().unbind()),
            )
        }
        (_, Some((_, value))) => errors::scenario_error(
            py,
            e.to_string(),
            e.key().map(str::to_string),
            Some(PyString::new(py, value.trim()).into_any().unbind()),
        ),
        (_, None) => errors::scenario(py, e),
    }
}

/// Every `(path, value)` of a dict, nested sections flattened to `section.key`.
fn flatten<'py>(
    prefix: &str,
    d: &Bound<'py, PyDict>,
    out: &mut Vec<(String, Bound<'py, PyAny>)>,
) -> PyResult<()> {
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let path = if prefix.is_empty() { name } else { format!("{prefix}.{name}") };
        match v.cast::<PyDict>() {
            Ok(sub) => flatten(&path, sub, out)?,
            Err(_) => out.push((path, v)),
        }
    }
    Ok(())
}

#[pymethods]
impl PyScenario {
    /// Reads a scenario file (TOML); `set` holds `section.key=value` overrides as on the
    /// command line (`--set`): one string or a list of them.
    #[staticmethod]
    #[pyo3(signature = (path, set=None))]
    fn load(py: Python<'_>, path: PathBuf, set: Option<&Bound<'_, PyAny>>) -> PyResult<PyScenario> {
        let sets = overrides(set)?;
        Scenario::load(&path, &sets).map(|inner| PyScenario { inner }).map_err(|e| set_error(py, &e, &sets))
    }

    /// Parses scenario text (TOML).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<PyScenario> {
        Scenario::parse(text, "scenario text", &[])
            .map(|inner| PyScenario { inner })
            .map_err(|e| errors::scenario(py, &e))
    }

    /// A scenario from a dict: sections as in the file (`{"robot": {"kind": "solenoid"}}`),
    /// or dotted keys (`{"robot.kind": "solenoid", "excitation.frequency_hz": 9}`), or both.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<PyScenario> {
        let mut given = Vec::new();
        flatten("", d, &mut given)?;
        let mut table = toml::Table::new();
        for (path, v) in &given {
            let (section, key) = path.split_once('.').unwrap_or((path, ""));
            let entry = table.entry(section).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            match (entry, key) {
                (toml::Value::Table(sec), key) if !key.is_empty() => {
                    sec.insert(key.to_string(), toml_value(path, v)?);
                }
                (entry, _) => *entry = toml_value(path, v)?,
            }
        }
        Scenario::from_table(table, "scenario dict", &[])
            .map(|inner| PyScenario { inner })
            .map_err(|e| with_given(py, &e, &given))
    }

    /// A copy with overrides: `s.with_({"excitation.frequency_hz": 9})` or
    /// `s.with_(**{"excitation.frequency_hz": 9})`. Values are typed as given (no text
    /// round trip) and checked against their keys; all are applied, then what involves
    /// several keys is checked once (their order does not matter).
    #[pyo3(signature = (overrides=None, /, **kwargs))]
    fn with_(
        &self,
        py: Python<'_>,
        overrides: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyScenario> {
        let mut given = Vec::new();
        for d in overrides.into_iter().chain(kwargs) {
            for (k, v) in d.iter() {
                given.push((k.extract::<String>()?, v));
            }
        }
        let typed = given
            .iter()
            .map(|(path, v)| Ok((path.as_str(), value(path, v)?)))
            .collect::<PyResult<Vec<_>>>()?;
        let mut inner = self.inner.clone();
        inner.set_all(typed).map_err(|e| with_given(py, &e, &given))?;
        Ok(PyScenario { inner })
    }

    /// The scenario as TOML: `robot.kind` and every key given, by section.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Every key given, by dotted path, with `robot.kind` first.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item(keys::KIND.path, self.inner.kind())?;
        for (path, v) in self.inner.values.iter() {
            d.set_item(path, py_value(py, v)?)?;
        }
        Ok(d)
    }

    /// `robot.kind`: the robot model.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Whether `robot.model` is `"multibody"`.
    #[getter]
    fn is_multibody(&self) -> bool {
        self.inner.is_multibody()
    }

    /// `simulation.t_end_s`, s.
    #[getter]
    fn t_end_s(&self) -> f64 {
        self.inner.t_end()
    }

    /// Runs the scenario from rest over `[0, simulation.t_end_s]`, or from its `initial.*` state
    /// over `[initial.t_s, initial.t_s + simulation.t_end_s]` (see `vibrobot.RunResult`),
    /// sampled at `output.sample_hz`, or at the times `t_eval` (s, increasing) where given.
    #[pyo3(signature = (*, t_eval=None))]
    fn run<'py>(&self, py: Python<'py>, t_eval: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        crate::run::run(py, &self.inner, t_eval)
    }

    fn __repr__(&self) -> String {
        format!("<vibrobot.Scenario {}, {} keys given>", self.inner.kind(), self.inner.values.iter().count())
    }

    /// Pickles as TOML text (for multiprocessing and Dask workers).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let text = slf.get().inner.to_toml();
        Ok((slf.get_type().getattr("from_toml")?, PyTuple::new(py, [text])?))
    }
}

/// Every scenario key: a list of dicts with `path`, `unit`, `default`, `valid` and `meaning`
/// (the table of `vibrobot keys`).
#[pyfunction]
#[pyo3(name = "keys")]
pub fn key_table(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    keys::all()
        .iter()
        .map(|k| {
            let d = PyDict::new(py);
            d.set_item("path", k.path)?;
            d.set_item("unit", k.unit)?;
            d.set_item("default", k.default_text())?;
            d.set_item("valid", k.domain.describe())?;
            d.set_item("meaning", k.meaning)?;
            Ok(d)
        })
        .collect()
}

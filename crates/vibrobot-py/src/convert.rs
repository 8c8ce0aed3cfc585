//! Conversions at the boundary: Python values to scenario values (typed [`Value`]s for
//! overrides, TOML values for a scenario given as a dict), and JSON to Python objects.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use serde_json::Value as Json;
use vibrobot_core::spec::Value;

use crate::errors::scenario_error;

/// What a scenario value is when it is none of the accepted types.
const EXPECTED: &str = "must be a number, a whole number, True/False or text";

/// A whole number, a float, or neither (numpy scalars count: `__index__`, `__float__`).
enum Number {
    Whole(i64),
    Real(f64),
}

fn number(v: &Bound<'_, PyAny>) -> Option<Number> {
    if v.is_instance_of::<PyFloat>() {
        return v.extract::<f64>().ok().map(Number::Real);
    }
    if let Ok(i) = v.extract::<i64>() {
        return Some(Number::Whole(i));
    }
    if v.is_instance_of::<PyInt>() {
        return None; // out of range of i64
    }
    v.extract::<f64>().ok().map(Number::Real)
}

fn bad(py: Python<'_>, path: &str, v: &Bound<'_, PyAny>) -> PyErr {
    let text = v.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
    scenario_error(
        py,
        format!("{path} = {text}: {EXPECTED}"),
        Some(path.to_string()),
        Some(v.clone().unbind()),
    )
}

/// The typed value of a Python value for key `path` (checked against the key later).
pub fn value(path: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    let py = v.py();
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Flag(b.is_true()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::Text(s.extract::<String>()?));
    }
    match number(v) {
        Some(Number::Whole(i)) if i >= 0 => Ok(Value::Count(i as u64)),
        Some(Number::Whole(i)) => Ok(Value::Real(i as f64)),
        Some(Number::Real(x)) => Ok(Value::Real(x)),
        None => Err(bad(py, path, v)),
    }
}

/// The TOML value of a Python value at `path` of a scenario dict (a dict is a table).
pub fn toml_value(path: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let py = v.py();
    if let Ok(d) = v.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, item) in d.iter() {
            let name: String = k.extract()?;
            table.insert(name.clone(), toml_value(&format!("{path}.{name}"), &item)?);
        }
        return Ok(toml::Value::Table(table));
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?));
    }
    match number(v) {
        Some(Number::Whole(i)) => Ok(toml::Value::Integer(i)),
        Some(Number::Real(x)) => Ok(toml::Value::Float(x)),
        None => Err(bad(py, path, v)),
    }
}

/// A scenario value as a Python object.
pub fn py_value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Real(x) => x.into_pyobject(py)?.into_any(),
        Value::Count(n) => n.into_pyobject(py)?.into_any(),
        Value::Flag(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Word(w) => w.into_pyobject(py)?.into_any(),
        Value::Text(t) => t.into_pyobject(py)?.into_any(),
    })
}

/// A JSON value as the Python object `json.loads` would give.
pub fn json<'py>(py: Python<'py>, v: &Json) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Json::Null => py.None().into_bound(py),
        Json::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Json::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Json::String(s) => s.into_pyobject(py)?.into_any(),
        Json::Array(items) => {
            PyList::new(py, items.iter().map(|i| json(py, i)).collect::<PyResult<Vec<_>>>()?)?.into_any()
        }
        Json::Object(m) => {
            let d = PyDict::new(py);
            for (k, item) in m {
                d.set_item(k, json(py, item)?)?;
            }
            d.into_any()
        }
    })
}

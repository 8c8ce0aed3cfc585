//! A request's scenario: its object of key paths turned into a checked [`Scenario`], within
//! the server's [`Limits`] (run length, samples, steps, output size). The server's bounds are
//! checked on the values as sent, before the scenario's own validation, so that a value beyond
//! them is answered with the bound ("at most 30 s") rather than with what it would imply.

use serde_json::{json, Map, Value as JsonValue};
use vibrobot_core::spec::{DefaultValue, Key, Value};
use vibrobot_scenario::scenario::NUMBER_BYTES;
use vibrobot_scenario::{keys, Scenario};

use crate::errors::ApiError;
use crate::Limits;

/// The size of a run: what its cost and its answer grow with.
#[derive(Debug, Clone, Copy)]
pub struct RunSize {
    pub t_end: f64,
    pub sample_hz: f64,
    pub max_step: Option<f64>,
    pub max_steps: u64,
}

impl RunSize {
    /// The size of a checked scenario.
    pub fn of(s: &Scenario) -> Self {
        RunSize {
            t_end: s.t_end(),
            sample_hz: s.sample_hz(),
            max_step: s.values.real_opt(&keys::MAX_STEP),
            max_steps: s.values.count(&keys::MAX_STEPS),
        }
    }

    /// The size that the request's values give, where they are numbers (the others are left
    /// to the scenario's validation, which names their type).
    fn requested(values: &Map<String, JsonValue>) -> Option<Self> {
        let number = |k: &Key| match values.get(k.path) {
            None => match k.default {
                DefaultValue::Real(x) => Some(x),
                DefaultValue::Count(n) => Some(n as f64),
                _ => None,
            },
            Some(v) => v.as_f64(),
        };
        let max_step = match values.get(keys::MAX_STEP.path) {
            None => None,
            Some(v) => Some(v.as_f64()?),
        };
        let max_steps = number(&keys::MAX_STEPS)?;
        Some(RunSize {
            t_end: number(&keys::T_END)?,
            sample_hz: number(&keys::SAMPLE_HZ)?,
            max_step,
            max_steps: if max_steps >= u64::MAX as f64 { u64::MAX } else { max_steps as u64 },
        })
    }

    /// Samples of the run: `t = k / sample_hz <= t_end`.
    pub fn samples(&self) -> f64 {
        (self.t_end * self.sample_hz).floor() + 1.0
    }

    /// Refuses a run beyond `limits`, naming the key to change.
    pub fn check(&self, limits: &Limits) -> Result<(), ApiError> {
        let RunSize { t_end, sample_hz, max_step, max_steps } = *self;
        let t_key = keys::T_END.path;
        if !(t_end > 0.0 && sample_hz > 0.0) {
            return Ok(()); // the scenario's validation refuses these, naming the range
        }
        if t_end > limits.max_t_end_s {
            let m = format!("{t_key} = {t_end}: must be at most {} s on the page", limits.max_t_end_s);
            return Err(ApiError::bad(t_key, json!(t_end), m));
        }
        let samples = self.samples();
        if samples < 2.0 {
            let m = format!(
                "{t_key} = {t_end}: at {} = {sample_hz} Hz the run has one sample; make it at least \
                 {} s, or raise {}",
                keys::SAMPLE_HZ.path,
                1.0 / sample_hz,
                keys::SAMPLE_HZ.path
            );
            return Err(ApiError::bad(t_key, json!(t_end), m));
        }
        if samples > limits.max_samples as f64 {
            let hz_key = keys::SAMPLE_HZ.path;
            let m = format!(
                "{hz_key} = {sample_hz}: must be at most {} Hz for {t_key} = {t_end} s (the page \
                 keeps at most {} samples of a run)",
                ((limits.max_samples - 1) as f64 / t_end).floor(),
                limits.max_samples
            );
            return Err(ApiError::bad(hz_key, json!(sample_hz), m));
        }
        if max_steps > limits.max_steps {
            let k = keys::MAX_STEPS.path;
            let m = format!("{k} = {max_steps}: must be at most {} on the page", limits.max_steps);
            return Err(ApiError::bad(k, json!(max_steps), m));
        }
        if let Some(h) = max_step {
            let least = t_end / limits.max_steps.min(max_steps) as f64;
            if h > 0.0 && h < least {
                let k = keys::MAX_STEP.path;
                let m = format!(
                    "{k} = {h}: must be at least {least:e} s for {t_key} = {t_end} s (at most {} steps \
                     a run)",
                    limits.max_steps.min(max_steps)
                );
                return Err(ApiError::bad(k, json!(h), m));
            }
        }
        Ok(())
    }

    /// Refuses a run whose time series (`columns` numbers a row) would exceed the page's
    /// output size.
    pub fn check_output(&self, columns: usize, limits: &Limits) -> Result<(), ApiError> {
        let bytes = self.samples() * (columns as u64 * NUMBER_BYTES) as f64;
        if bytes <= limits.max_bytes as f64 {
            return Ok(());
        }
        let k = keys::SAMPLE_HZ.path;
        let m = format!(
            "{k} = {}: {} samples of {columns} numbers could take {bytes:.0} bytes; the page sends at \
             most {} bytes: lower {k} or shorten {}",
            self.sample_hz,
            self.samples(),
            limits.max_bytes,
            keys::T_END.path
        );
        Err(ApiError::bad(k, json!(self.sample_hz), m))
    }
}

/// The checked scenario of a request's `values`, within `limits`.
pub fn scenario_of(values: &Map<String, JsonValue>, limits: &Limits) -> Result<Scenario, ApiError> {
    if let Some(size) = RunSize::requested(values) {
        size.check(limits)?;
    }
    let mut table = toml::Table::new();
    for (path, v) in values {
        let Some((section, name)) = path.split_once('.') else {
            return Err(ApiError::bad(
                path,
                v.clone(),
                format!("{path} = {v}: not a key (keys are section.name)"),
            ));
        };
        let value = match v {
            JsonValue::Bool(b) => toml::Value::Boolean(*b),
            JsonValue::String(t) => toml::Value::String(t.clone()),
            JsonValue::Number(n) => match n.as_i64() {
                Some(i) => toml::Value::Integer(i),
                None => toml::Value::Float(n.as_f64().expect("a JSON number is an f64")),
            },
            other => {
                return Err(ApiError::bad(
                    path,
                    other.clone(),
                    format!("{path} = {other}: expected a number, a string or a boolean"),
                ))
            }
        };
        let entry = table.entry(section).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(t) = entry {
            t.insert(name.to_string(), value);
        }
    }
    let s = Scenario::from_table(table, "request", &[])
        .map_err(|e| ApiError::scenario(e, |k| values.get(k).cloned()))?;
    if s.is_multibody() {
        let k = keys::MODEL.path;
        return Err(ApiError::bad(
            k,
            json!("multibody"),
            format!("{k} = multibody: the page runs the lumped model only"),
        ));
    }
    if let Some(Value::Count(n)) = s.values.given(&keys::MAX_BYTES) {
        if *n > limits.max_bytes {
            let k = keys::MAX_BYTES.path;
            let m = format!("{k} = {n}: the page writes at most {} bytes", limits.max_bytes);
            return Err(ApiError::bad(k, json!(n), m));
        }
    }
    RunSize::of(&s).check(limits)?;
    Ok(s)
}

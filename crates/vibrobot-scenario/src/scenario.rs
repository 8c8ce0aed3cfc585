//! The scenario file: typed values for the keys of [`crate::keys`], with strict validation.
//!
//! Every key is optional except `robot.kind`; [`crate::keys::all`] lists them with unit,
//! default and valid range (the guide's key page is that table). Unknown keys are
//! rejected, values are checked for type, finiteness and range, and every message names the
//! key and the value. `--set section.key=value` overrides any key before validation (text is
//! read at this edge only); studies set typed values with [`Scenario::set`].

use std::fmt;
use std::path::Path;

use thiserror::Error;
use vibrobot_core::error::ParamError;
use vibrobot_core::registry::{self, ModelSpec};
use vibrobot_core::spec::{Domain, Key, Value, Values};
use vibrobot_core::{Method, Options, RecordOptions};

use crate::keys::{self, KIND, SECTIONS};

/// A validated scenario: the model it runs and the value of every key given.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The model of `robot.kind`.
    pub model: &'static ModelSpec,
    /// Every key given, except `robot.kind` (checked against its domain).
    pub values: Values,
}

impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        self.kind() == other.kind() && self.values == other.values
    }
}

/// Most bytes one number takes in `timeseries.csv`, with its separator: a sign, 17
/// significant digits, a point and a three-digit exponent (`-1.2345678901234567e-100`) and
/// a comma or newline.
pub const NUMBER_BYTES: u64 = 25;

/// What went wrong with a scenario.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("cannot read scenario file {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The operating system's error.
        message: String,
    },
    /// The text is not TOML.
    #[error("{origin}: TOML syntax error: {message}")]
    Syntax {
        /// Where the text came from (a file name, `the page`, ...).
        origin: String,
        /// The parser's error.
        message: String,
    },
    /// A key is unknown or of the wrong type.
    #[error("{origin}: {key}: {message}")]
    Field {
        /// Where the text came from.
        origin: String,
        /// The key's path.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// A value is out of its key's range, or breaks a rule between keys.
    #[error("{key} = {value}: {expected}")]
    Invalid {
        /// The key's path.
        key: String,
        /// The value, as given.
        value: String,
        /// What the key takes.
        expected: String,
    },
    /// An override `KEY=VALUE` is malformed.
    #[error("--set {arg}: {message}")]
    Override {
        /// The override, as given.
        arg: String,
        /// What is wrong.
        message: String,
    },
}

impl ScenarioError {
    /// The error of `key = value`, which must be `expected`.
    pub fn invalid(key: &str, value: impl fmt::Display, expected: impl Into<String>) -> Self {
        ScenarioError::Invalid { key: key.to_string(), value: value.to_string(), expected: expected.into() }
    }

    /// The key the error is about, where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Field { key, .. } | ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

impl From<ParamError> for ScenarioError {
    fn from(e: ParamError) -> Self {
        ScenarioError::Invalid {
            key: e.key.to_string(),
            value: e.value,
            expected: format!("must be {}", e.expected),
        }
    }
}

/// `unknown field `name`, expected one of ...` for a key or section that does not exist.
fn unknown(name: &str, known: &[&str]) -> String {
    let list: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
    format!("unknown field `{name}`, expected one of {}", list.join(", "))
}

/// A TOML value in the words of a type error (`string "heavy"`).
fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("string {s:?}"),
        toml::Value::Integer(i) => format!("integer `{i}`"),
        toml::Value::Float(f) => format!("floating point `{f}`"),
        toml::Value::Boolean(b) => format!("boolean `{b}`"),
        toml::Value::Datetime(d) => format!("datetime `{d}`"),
        toml::Value::Array(_) => "sequence".into(),
        toml::Value::Table(_) => "map".into(),
    }
}

/// The typed value of `key` in a TOML value, or the message of a type error.
fn typed(key: &Key, v: &toml::Value) -> Result<Value, String> {
    match (key.domain, v) {
        (Domain::Real(_), toml::Value::Float(f)) => Ok(Value::Real(*f)),
        (Domain::Real(_), toml::Value::Integer(i)) => Ok(Value::Real(*i as f64)),
        (Domain::Count { .. }, toml::Value::Integer(i)) if *i >= 0 => Ok(Value::Count(*i as u64)),
        (Domain::Count { .. }, toml::Value::Integer(i)) => {
            Err(format!("invalid value: integer `{i}`, expected u64"))
        }
        (Domain::Flag, toml::Value::Boolean(b)) => Ok(Value::Flag(*b)),
        (Domain::Text, toml::Value::String(t)) => Ok(Value::Text(t.clone())),
        (Domain::Choice(words), toml::Value::String(w)) => match words.iter().find(|c| *c == w) {
            Some(c) => Ok(Value::Word(c)),
            None => {
                let list: Vec<String> = words.iter().map(|c| format!("`{c}`")).collect();
                Err(format!("unknown variant `{w}`, expected one of {}", list.join(", ")))
            }
        },
        (domain, other) => {
            let expected = match domain {
                Domain::Real(_) => "f64",
                Domain::Count { .. } => "u64",
                Domain::Flag => "a boolean",
                Domain::Choice(_) => "a word",
                Domain::Text => "a string",
            };
            Err(format!("invalid type: {}, expected {expected}", describe(other)))
        }
    }
}

/// Applies `section.key=value` to a parsed TOML table. The value is read as a TOML value
/// (`9`, `1e-6`, `nan`, `"text"`), or as a bare string when it is not one (`dopri5`).
fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), ScenarioError> {
    let fail = |message: String| ScenarioError::Override { arg: arg.to_string(), message };
    let (path, raw) = arg.split_once('=').ok_or_else(|| fail("expected key.path=value".into()))?;
    let path = path.trim();
    if keys::find(path).is_none() {
        let section = path.split('.').next().unwrap_or("");
        let known = keys::names_in(section);
        return Err(fail(if known.is_empty() {
            format!("no such key `{path}` (sections: {}; see `vibrobot keys`)", SECTIONS.join(", "))
        } else {
            format!("no such key `{path}` (keys of [{section}]: {})", known.join(", "))
        }));
    }
    let (section, key) = path.split_once('.').expect("keys are section.key");
    let raw = raw.trim();
    let value = match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").expect("parsed key v"),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let entry = table.entry(section).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let toml::Value::Table(sec) = entry else {
        return Err(fail(format!("`{section}` in the scenario is not a table")));
    };
    sec.insert(key.to_string(), value);
    Ok(())
}

impl Scenario {
    /// Reads a scenario file and applies `--set` overrides.
    pub fn load(path: &Path, sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::from_table(read_table(path)?, &path.display().to_string(), sets)
    }

    /// Parses scenario text (`origin` names it in messages) and applies `--set` overrides.
    pub fn parse(text: &str, origin: &str, sets: &[String]) -> Result<Scenario, ScenarioError> {
        Scenario::from_table(parse_table(text, origin)?, origin, sets)
    }

    /// Builds a scenario from a parsed TOML table and applies `--set` overrides.
    pub fn from_table(
        mut table: toml::Table,
        origin: &str,
        sets: &[String],
    ) -> Result<Scenario, ScenarioError> {
        for s in sets {
            apply_override(&mut table, s)?;
        }
        let field = |key: &str, message: String| ScenarioError::Field {
            origin: origin.to_string(),
            key: key.to_string(),
            message,
        };
        let mut kind = None;
        let mut values = Values::new();
        for (section, content) in &table {
            if !SECTIONS.contains(&section.as_str()) {
                return Err(field(section, unknown(section, &SECTIONS)));
            }
            let toml::Value::Table(entries) = content else {
                return Err(field(section, format!("invalid type: {}, expected a table", describe(content))));
            };
            for (name, v) in entries {
                let path = format!("{section}.{name}");
                let key =
                    keys::find(&path).ok_or_else(|| field(&path, unknown(name, &keys::names_in(section))))?;
                let value = typed(key, v).map_err(|m| field(&path, m))?;
                if key.path == KIND.path {
                    kind = Some(value);
                } else {
                    values.set(key, value)?;
                }
            }
        }
        let kind = match kind {
            Some(Value::Word(k)) => k,
            _ if table.contains_key("robot") => return Err(field("robot", "missing field `kind`".into())),
            _ => return Err(field("(top level)", "missing field `robot`".into())),
        };
        let model = registry::model(kind).expect("robot.kind's choices are the registered models");
        let scenario = Scenario { model, values };
        scenario.check()?;
        Ok(scenario)
    }

    /// Sets `path` to a typed value (checked against its key), as a study does for a point.
    pub fn set(&mut self, path: &str, value: Value) -> Result<(), ScenarioError> {
        self.set_all([(path, value)])
    }

    /// Sets several keys at once: each value is checked against its key, then what involves
    /// several keys is checked once, on the result. So the order of the values does not
    /// matter (`t_end_s` raised and `sample_hz` lowered together pass either way round). On
    /// an error the scenario is left as it was.
    pub fn set_all<'a>(
        &mut self,
        values: impl IntoIterator<Item = (&'a str, Value)>,
    ) -> Result<(), ScenarioError> {
        let mut next = self.clone();
        let mut given = Vec::new();
        for (path, value) in values {
            let key = keys::find(path)
                .ok_or_else(|| ScenarioError::invalid(path, &value, "is not a scenario key"))?;
            if key.path == KIND.path {
                return Err(ScenarioError::invalid(
                    path,
                    &value,
                    "cannot be varied (choose the scenario instead)",
                ));
            }
            next.values.set(key, value)?;
            given.push(key.path);
        }
        next.check_blaming(&given)?;
        *self = next;
        Ok(())
    }

    /// `robot.kind`.
    pub fn kind(&self) -> &'static str {
        self.model.kind
    }

    /// Whether the scenario asks for the multibody model.
    pub fn is_multibody(&self) -> bool {
        self.values.word(&keys::MODEL) == "multibody"
    }

    /// Checks what involves several keys (the checks of single keys are their domains').
    fn check(&self) -> Result<(), ScenarioError> {
        self.check_blaming(&[])
    }

    /// [`Scenario::check`], naming in its error the key of those just set (`given`) that the
    /// check involves: a `simulation.t_end_s` set alone is blamed for too many samples, not
    /// the `output.sample_hz` the user did not touch.
    fn check_blaming(&self, given: &[&str]) -> Result<(), ScenarioError> {
        let samples = self.t_end() * self.sample_hz();
        if samples > 5e7 {
            let blame_t_end = given.contains(&keys::T_END.path) && !given.contains(&keys::SAMPLE_HZ.path);
            return Err(if blame_t_end {
                ScenarioError::invalid(
                    keys::T_END.path,
                    self.t_end(),
                    format!(
                        "gives {samples:.3e} samples at output.sample_hz = {}; at most 5e7 are written",
                        self.sample_hz()
                    ),
                )
            } else {
                ScenarioError::invalid(
                    keys::SAMPLE_HZ.path,
                    self.sample_hz(),
                    format!(
                        "gives {samples:.3e} samples over t_end_s = {}; at most 5e7 are written",
                        self.t_end()
                    ),
                )
            });
        }
        Ok(())
    }

    /// `simulation.t_end_s`, s.
    pub fn t_end(&self) -> f64 {
        self.values.real(&keys::T_END)
    }

    /// `initial.t_s`, s: the time at the start of the run.
    pub fn t_start(&self) -> f64 {
        self.values.real(&vibrobot_core::initial::T0)
    }

    /// `output.sample_hz`, Hz.
    pub fn sample_hz(&self) -> f64 {
        self.values.real(&keys::SAMPLE_HZ)
    }

    /// `output.max_bytes`.
    pub fn max_bytes(&self) -> u64 {
        self.values.count(&keys::MAX_BYTES)
    }

    /// `output.title`, if given.
    pub fn title(&self) -> Option<&str> {
        match self.values.given(&keys::TITLE) {
            Some(Value::Text(t)) => Some(t),
            _ => None,
        }
    }

    /// Rows of `timeseries.csv`: the samples `t = k / sample_hz <= t_end_s`.
    pub fn timeseries_rows(&self) -> u64 {
        (self.t_end() * self.sample_hz()).floor() as u64 + 1
    }

    /// Refuses a run whose `timeseries.csv`, `columns` numbers a row, could exceed
    /// `output.max_bytes`. A number takes at most [`NUMBER_BYTES`] bytes with its separator.
    pub fn check_output_size(&self, columns: usize) -> Result<(), ScenarioError> {
        let rows = self.timeseries_rows();
        let bytes = rows.saturating_mul(columns as u64 * NUMBER_BYTES);
        if bytes <= self.max_bytes() {
            return Ok(());
        }
        Err(ScenarioError::invalid(
            keys::MAX_BYTES.path,
            self.max_bytes(),
            format!(
                "timeseries.csv could take {bytes} bytes ({:.3} GB: {rows} rows of {columns} numbers, \
                 simulation.t_end_s = {} at output.sample_hz = {}); shorten simulation.t_end_s, \
                 lower output.sample_hz or raise output.max_bytes",
                bytes as f64 / 1e9,
                self.t_end(),
                self.sample_hz()
            ),
        ))
    }

    /// `excitation.frequency_hz`, Hz.
    pub fn frequency_hz(&self) -> f64 {
        self.values.real(&vibrobot_core::spec::FREQUENCY)
    }

    /// Integrator options of this scenario.
    pub fn options(&self) -> Options {
        let v = &self.values;
        Options {
            method: match v.word(&keys::METHOD) {
                "dopri5" => Method::Dopri5,
                "exact" => Method::Exact,
                "auto" => Method::Auto,
                _ => Method::Dop853,
            },
            rtol: v.real(&keys::RTOL),
            atol: v.real(&keys::ATOL),
            max_step: v.real_opt(&keys::MAX_STEP),
            max_steps: v.count(&keys::MAX_STEPS),
            guard_samples: v.count(&keys::GUARD_SAMPLES) as usize,
            ..Options::default()
        }
    }

    /// What a run records: samples and events kept.
    pub fn record_options(&self) -> RecordOptions {
        RecordOptions { sample_hz: self.sample_hz(), keep_samples: true, keep_events: true }
    }

    /// The scenario as TOML (as resolved after overrides): `robot.kind` and every key
    /// given, by section in the order of the key table.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        for section in SECTIONS {
            let mut lines = Vec::new();
            if section == "robot" {
                lines.push(format!("kind = {}", toml::Value::String(self.kind().into())));
            }
            for key in keys::all().iter().filter(|k| k.path.split('.').next() == Some(section)) {
                let Some(v) = self.values.given(key) else { continue };
                let v = match v {
                    Value::Real(x) => toml::Value::Float(*x),
                    Value::Count(n) => toml::Value::Integer(*n as i64),
                    Value::Flag(b) => toml::Value::Boolean(*b),
                    Value::Word(w) => toml::Value::String(w.to_string()),
                    Value::Text(t) => toml::Value::String(t.clone()),
                };
                lines.push(format!("{} = {v}", &key.path[section.len() + 1..]));
            }
            if !lines.is_empty() {
                if !out.is_empty() {
                    out.push('\n');
                }
                out += &format!("[{section}]\n{}\n", lines.join("\n"));
            }
        }
        out
    }
}

/// Reads a scenario file as a TOML table, without validating it (for grids of scenarios).
pub fn read_table(path: &Path) -> Result<toml::Table, ScenarioError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ScenarioError::Read { path: path.display().to_string(), message: e.to_string() })?;
    parse_table(&text, &path.display().to_string())
}

/// Parses scenario text as a TOML table.
pub fn parse_table(text: &str, origin: &str) -> Result<toml::Table, ScenarioError> {
    text.parse().map_err(|e: toml::de::Error| ScenarioError::Syntax {
        origin: origin.to_string(),
        message: e.message().trim().replace('\n', "; ") + &line_of(text, e.span()),
    })
}

/// ` (line L: <text>)` for a byte span of `text`, to point at a syntax error.
fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else { return String::new() };
    let start = span.start.min(text.len());
    let line_no = text[..start].matches('\n').count() + 1;
    let line = text.lines().nth(line_no - 1).unwrap_or("").trim();
    format!(" (line {line_no}: `{line}`)")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_keys_scenario() -> String {
        r#"
[robot]
kind = "solenoid"
model = "lumped"
body = "point"
pitch_inertia_kg_m2 = 0.0024
m1 = 1.05
m2 = 0.1
r = 0.028
k1 = 22.0
c1 = 0.0
k2 = 1000.0
c2 = 0.0
contact_law = "linear"
contact_exponent = 1.5
contact_damping_s_m = 0.0
contact_restitution = 0.8
contact_impact_speed_m_s = 3.2
delta0 = 0.009
body_inertia = "paper"
rolling_resistance_n = 0.0
rolling_damping_n_s_m = 0.0
[ground]
law = "clutch"
mu_s = 0.3
mu_k = 0.25
mu_s_back = 0.3
mu_k_back = 0.25
incline_deg = 0.0
g = 9.81
flight = false
[excitation]
frequency_hz = 6.0
phase_rad = 0.0
waveform = "harmonic"
amplitude_n = 3.979
duty = 0.5
source = "force"
[coil]
voltage_v = 12.0
resistance_ohm = 40.0
l_inf_h = 0.03
l0_h = 0.2
a_m = 0.0015
gap0_m = 0.01
[motor]
stall_torque_nm = 0.6
no_load_speed_rad_s = 55.0
rotor_inertia_kg_m2 = 5e-4
bearing_damping_nm_s = 0.0
start_speed_rad_s = 0.0
[initial]
t_s = 0.0
x1_m = 0.0
v1_m_s = 0.0
x2_m = 0.0
v2_m_s = 0.0
i_a = 0.0
phi_rad = 0.0
omega_rad_s = 0.0
y_m = 0.0
vy_m_s = 0.0
pitch_rad = 0.0
pitch_rate_rad_s = 0.0
spin_front_rad_s = 0.0
spin_rear_rad_s = 0.0
[simulation]
t_end_s = 1.0
method = "dop853"
rtol = 1e-9
atol = 1e-12
max_step_s = 0.01
max_steps = 1000
guard_samples = 4
graze_speed_m_s = 1e-8
[output]
sample_hz = 2000
title = "x"
max_bytes = 1000000
[multibody]
wheel_radius_m = 0.02
wheel_mass_kg = 0.02
wheelbase_m = 0.12
track_m = 0.1
exciter_height_m = 0.03
friction = 0.9
time_step_s = 1e-4
solver_iterations = 4
rotor = "full"
"#
        .to_string()
    }

    #[test]
    fn keys_table_matches_the_structs() {
        let s = Scenario::parse(&all_keys_scenario(), "t", &[]).unwrap();
        let table: toml::Table = s.to_toml().parse().unwrap();
        let mut found = Vec::new();
        for (sec, v) in &table {
            for k in v.as_table().unwrap().keys() {
                found.push(format!("{sec}.{k}"));
            }
        }
        found.sort();
        let mut documented: Vec<String> = keys::all().iter().map(|k| k.path.to_string()).collect();
        documented.sort();
        assert_eq!(found, documented);
    }

    #[test]
    fn overrides_take_toml_values_and_bare_strings() {
        let sets = vec![
            "excitation.frequency_hz=9".to_string(),
            "simulation.method=dopri5".to_string(),
            "output.title=\"Nine Hz\"".to_string(),
        ];
        let s = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "t", &sets).unwrap();
        assert_eq!(s.frequency_hz(), 9.0);
        assert_eq!(s.options().method, Method::Dopri5);
        assert_eq!(s.title(), Some("Nine Hz"));
    }

    #[test]
    fn keys_set_together_are_checked_together() {
        let base = Scenario::parse("[robot]\nkind = \"centrifugal\"\n", "t", &[]).unwrap();
        let (t_end, rate) =
            ((keys::T_END.path, Value::Real(30000.0)), (keys::SAMPLE_HZ.path, Value::Real(1.0)));
        let mut a = base.clone();
        a.set_all([t_end.clone(), rate.clone()]).unwrap();
        let mut b = base.clone();
        b.set_all([rate, t_end.clone()]).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.t_end(), 30000.0);

        // Alone, the raised time span is blamed, with its own value, and nothing is set.
        let mut c = base.clone();
        let e = c.set_all([t_end]).unwrap_err();
        assert_eq!(e.key(), Some(keys::T_END.path));
        assert!(e.to_string().starts_with("simulation.t_end_s = 30000: gives 6.000e7 samples"), "{e}");
        assert_eq!(c, base);
    }
}

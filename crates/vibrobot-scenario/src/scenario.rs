//! The scenario file: plain data that maps one-to-one to TOML, with strict validation.
//!
//! Every key is optional except `robot.kind`; [`KEYS`] lists them all with unit, default and
//! valid range (the README's scenario reference is this table). Unknown keys are rejected,
//! values are checked for type, finiteness and range, and every message names the key and
//! the value. `--set section.key=value` overrides any key before validation.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use vibrobot_core::{Method, Options, RecordOptions};

/// Which robot model a scenario runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Centrifugal,
    Solenoid,
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Centrifugal => "centrifugal",
            Kind::Solenoid => "solenoid",
        })
    }
}

/// Lumped equations or the multibody model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKey {
    Lumped,
    Multibody,
}

/// How the multibody rotor acts on the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RotorKey {
    Full,
    HorizontalForce,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BodyInertiaKey {
    Paper,
    Physical,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WaveformKey {
    Harmonic,
    Square,
    Pulse,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MethodKey {
    Dop853,
    Dopri5,
}

/// `[robot]`: which model, and its physical parameters.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    pub kind: Kind,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<ModelKey>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta0: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_inertia: Option<BodyInertiaKey>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rolling_resistance_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rolling_damping_n_s_m: Option<f64>,
}

/// `[excitation]`: the driving force.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationSection {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_rad: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waveform: Option<WaveformKey>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duty: Option<f64>,
}

/// `[simulation]`: time span and integrator.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_end_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodKey>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_step_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub guard_samples: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub graze_speed_m_s: Option<f64>,
}

/// `[multibody]`: geometry and numerics of the multibody model (`robot.model = "multibody"`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MultibodySection {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_radius_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheel_mass_kg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wheelbase_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exciter_height_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_step_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver_iterations: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<RotorKey>,
}

/// `[output]`: what a run writes.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_bytes: Option<u64>,
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub robot: RobotSection,
    #[serde(default)]
    pub excitation: ExcitationSection,
    #[serde(default)]
    pub simulation: SimulationSection,
    #[serde(default)]
    pub output: OutputSection,
    #[serde(default)]
    pub multibody: MultibodySection,
}

/// Most bytes one number takes in `timeseries.csv`, with its separator: a sign, 17
/// significant digits, a point and a three-digit exponent (`-1.2345678901234567e-100`) and
/// a comma or newline.
pub const NUMBER_BYTES: u64 = 25;

/// One documented scenario key.
pub struct KeyDoc {
    pub path: &'static str,
    pub unit: &'static str,
    pub default: &'static str,
    pub range: &'static str,
    pub meaning: &'static str,
}

macro_rules! key {
    ($path:literal, $unit:literal, $default:literal, $range:literal, $meaning:literal) => {
        KeyDoc { path: $path, unit: $unit, default: $default, range: $range, meaning: $meaning }
    };
}

/// Every key of a scenario file.
pub const KEYS: &[KeyDoc] = &[
    key!("robot.kind", "-", "(required)", "centrifugal, solenoid", "which robot model to run"),
    key!(
        "robot.model",
        "-",
        "lumped",
        "lumped, multibody",
        "the paper's lumped equations, or the 3-D multibody model (vibrobot run and compare only)"
    ),
    key!("robot.m1", "kg", "1.05", "> 0", "body mass"),
    key!("robot.m2", "kg", "0.1", "> 0", "rotor unbalanced mass (centrifugal) or plunger mass (solenoid)"),
    key!(
        "robot.r",
        "m",
        "0.028",
        "> 0",
        "rotor eccentricity (centrifugal); solenoid: sets the default amplitude m2 r w^2"
    ),
    key!("robot.k1", "N/m", "22", ">= 0", "plunger return spring (solenoid)"),
    key!("robot.c1", "N s/m", "0", ">= 0", "plunger damping parallel to k1 (solenoid; not in the paper)"),
    key!("robot.k2", "N/m", "1000", "> 0", "rubber buffer stiffness (solenoid)"),
    key!("robot.c2", "N s/m", "0", ">= 0", "buffer damping, Kelvin-Voigt (solenoid; not in the paper)"),
    key!("robot.delta0", "m", "0.009", ">= 0", "impact gap between plunger and buffer at rest (solenoid)"),
    key!(
        "robot.body_inertia",
        "-",
        "paper",
        "paper, physical",
        "body inertia of eq. (1): paper = m1 + m2 as printed, physical = m1 (solenoid)"
    ),
    key!(
        "robot.rolling_resistance_n",
        "N",
        "0",
        ">= 0",
        "Coulomb rolling resistance F_r against forward motion (not in the paper)"
    ),
    key!(
        "robot.rolling_damping_n_s_m",
        "N s/m",
        "0",
        ">= 0",
        "viscous rolling resistance c_r v1 against forward motion (not in the paper)"
    ),
    key!("excitation.frequency_hz", "Hz", "6", "> 0", "excitation (rotor or solenoid) frequency f"),
    key!(
        "excitation.phase_rad",
        "rad",
        "0",
        "[-1e6, 1e6]",
        "phase phi0 of the force at t = 0 (taken modulo 2 pi)"
    ),
    key!(
        "excitation.waveform",
        "-",
        "harmonic",
        "harmonic, square, pulse",
        "solenoid force shape; the centrifugal force is always harmonic"
    ),
    key!(
        "excitation.amplitude_n",
        "N",
        "m2 r (2 pi f)^2",
        "> 0",
        "solenoid force amplitude F0 (centrifugal: always m2 r w^2, not settable)"
    ),
    key!("excitation.duty", "-", "0.5", "(0, 1]", "fraction of the period at +F0 (square, pulse)"),
    key!("simulation.t_end_s", "s", "1", "> 0", "simulated time, from rest at t = 0"),
    key!("simulation.method", "-", "dop853", "dop853, dopri5", "Runge-Kutta pair"),
    key!(
        "simulation.rtol",
        "-",
        "1e-9",
        "[2.2e-15, 0.1]",
        "relative tolerance (at least 10 machine epsilons)"
    ),
    key!("simulation.atol", "m, m/s", "1e-12", "> 0", "absolute tolerance"),
    key!("simulation.max_step_s", "s", "T/4", "> 0", "largest step (default: a quarter excitation period)"),
    key!("simulation.max_steps", "-", "10000000", ">= 1", "hard cap on steps; exceeding it is an error"),
    key!(
        "simulation.guard_samples",
        "-",
        "4",
        "0 to 64",
        "interior points per step where guards are checked"
    ),
    key!(
        "simulation.graze_speed_m_s",
        "m/s",
        "1e-8",
        ">= 0",
        "clutch touches whose backward speed would stay below this are grazes"
    ),
    key!("output.sample_hz", "Hz", "2000", "> 0", "rate of the uniform samples in timeseries.csv"),
    key!("output.title", "-", "(from kind and f)", "any text", "figure title"),
    key!(
        "output.max_bytes",
        "bytes",
        "1000000000",
        ">= 1",
        "largest timeseries.csv a lumped run may write; a run that could exceed it is refused before it starts"
    ),
    key!("multibody.wheel_radius_m", "m", "0.02", "> 0", "wheel radius"),
    key!("multibody.wheel_mass_kg", "kg", "0.02", "> 0", "mass of one wheel (a solid sphere)"),
    key!("multibody.wheelbase_m", "m", "0.12", "> 0", "distance between front and rear axles"),
    key!("multibody.track_m", "m", "0.10", "> 0", "distance between left and right wheels"),
    key!(
        "multibody.exciter_height_m",
        "m",
        "0.03",
        "finite",
        "rotor axle / plunger line above the frame's centre"
    ),
    key!("multibody.friction", "-", "0.9", "> 0", "wheel-ground friction coefficient"),
    key!("multibody.time_step_s", "s", "1e-4", "(0, 0.01]", "time step of the physics engine"),
    key!("multibody.solver_iterations", "-", "4", ">= 1", "constraint solver iterations per step"),
    key!(
        "multibody.rotor",
        "-",
        "full",
        "full, horizontal_force",
        "rotor bearing force with its vertical component, or the horizontal one only"
    ),
];

/// What went wrong with a scenario.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    #[error("cannot read scenario file {path}: {message}")]
    Read { path: String, message: String },
    #[error("{origin}: TOML syntax error: {message}")]
    Syntax { origin: String, message: String },
    #[error("{origin}: {key}: {message}")]
    Field { origin: String, key: String, message: String },
    #[error("{key} = {value}: {expected}")]
    Invalid { key: String, value: String, expected: String },
    #[error("--set {arg}: {message}")]
    Override { arg: String, message: String },
}

impl ScenarioError {
    pub fn invalid(key: &str, value: impl fmt::Display, expected: impl Into<String>) -> Self {
        ScenarioError::Invalid { key: key.to_string(), value: value.to_string(), expected: expected.into() }
    }
}

fn keys_of(section: &str) -> Vec<&'static str> {
    KEYS.iter().filter_map(|k| k.path.strip_prefix(section)?.strip_prefix('.')).collect()
}

/// Applies `section.key=value` to a parsed TOML table. The value is read as a TOML value
/// (`9`, `1e-6`, `nan`, `"text"`), or as a bare string when it is not one (`dopri5`).
fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), ScenarioError> {
    let fail = |message: String| ScenarioError::Override { arg: arg.to_string(), message };
    let (path, raw) = arg.split_once('=').ok_or_else(|| fail("expected key.path=value".into()))?;
    let path = path.trim();
    if !KEYS.iter().any(|k| k.path == path) {
        let section = path.split('.').next().unwrap_or("");
        let known = keys_of(section);
        return Err(fail(if known.is_empty() {
            format!(
                "no such key `{path}` (sections: robot, excitation, simulation, output, multibody; see `vibrobot keys`)"
            )
        } else {
            format!("no such key `{path}` (keys of [{section}]: {})", known.join(", "))
        }));
    }
    let (section, key) = path.split_once('.').expect("KEYS entries are section.key");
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
        let scenario: Scenario =
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                let key = e.path().to_string();
                let message = e.inner().message().to_string();
                let key = if key == "." { "(top level)".to_string() } else { key };
                ScenarioError::Field { origin: origin.to_string(), key, message }
            })?;
        scenario.check()?;
        Ok(scenario)
    }

    /// Whether the scenario asks for the multibody model.
    pub fn is_multibody(&self) -> bool {
        self.robot.model == Some(ModelKey::Multibody)
    }

    /// Checks the keys that are not model parameters (those are checked by the models).
    fn check(&self) -> Result<(), ScenarioError> {
        let sim = &self.simulation;
        let positive = |key: &str, v: Option<f64>| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(ScenarioError::invalid(key, x, "must be a finite number > 0"))
            }
            _ => Ok(()),
        };
        positive("simulation.t_end_s", sim.t_end_s)?;
        positive("simulation.atol", sim.atol)?;
        positive("simulation.max_step_s", sim.max_step_s)?;
        positive("output.sample_hz", self.output.sample_hz)?;
        if let Some(r) = sim.rtol {
            if !(r.is_finite() && r > 0.0 && r <= 0.1) {
                return Err(ScenarioError::invalid("simulation.rtol", r, "must be in (0, 0.1]"));
            }
            if r < vibrobot_core::driver::MIN_RTOL {
                return Err(ScenarioError::invalid(
                    "simulation.rtol",
                    r,
                    "must be at least 2.2e-15 (10 machine epsilons): below that f64 cannot deliver \
                     the accuracy and the error estimate is round-off",
                ));
            }
        }
        if sim.max_steps == Some(0) {
            return Err(ScenarioError::invalid("simulation.max_steps", 0, "must be at least 1"));
        }
        if self.output.max_bytes == Some(0) {
            return Err(ScenarioError::invalid("output.max_bytes", 0, "must be at least 1"));
        }
        if let Some(g) = sim.guard_samples {
            if g > 64 {
                return Err(ScenarioError::invalid("simulation.guard_samples", g, "must be at most 64"));
            }
        }
        let samples = self.t_end() * self.sample_hz();
        if samples > 5e7 {
            return Err(ScenarioError::invalid(
                "output.sample_hz",
                self.sample_hz(),
                format!(
                    "gives {samples:.3e} samples over t_end_s = {}; at most 5e7 are written",
                    self.t_end()
                ),
            ));
        }
        Ok(())
    }

    pub fn t_end(&self) -> f64 {
        self.simulation.t_end_s.unwrap_or(1.0)
    }

    pub fn sample_hz(&self) -> f64 {
        self.output.sample_hz.unwrap_or(2000.0)
    }

    pub fn max_bytes(&self) -> u64 {
        self.output.max_bytes.unwrap_or(1_000_000_000)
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
            "output.max_bytes",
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

    pub fn frequency_hz(&self) -> f64 {
        self.excitation.frequency_hz.unwrap_or(6.0)
    }

    /// Integrator options of this scenario.
    pub fn options(&self) -> Options {
        let s = &self.simulation;
        let d = Options::default();
        Options {
            method: match s.method.unwrap_or(MethodKey::Dop853) {
                MethodKey::Dop853 => Method::Dop853,
                MethodKey::Dopri5 => Method::Dopri5,
            },
            rtol: s.rtol.unwrap_or(d.rtol),
            atol: s.atol.unwrap_or(d.atol),
            max_step: s.max_step_s,
            max_steps: s.max_steps.unwrap_or(d.max_steps),
            guard_samples: s.guard_samples.map_or(d.guard_samples, |g| g as usize),
            ..d
        }
    }

    /// What a run records: samples and events kept.
    pub fn record_options(&self) -> RecordOptions {
        RecordOptions { sample_hz: self.sample_hz(), keep_samples: true, keep_events: true }
    }

    /// The scenario as TOML (as resolved after overrides).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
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
m1 = 1.05
m2 = 0.1
r = 0.028
k1 = 22.0
c1 = 0.0
k2 = 1000.0
c2 = 0.0
delta0 = 0.009
body_inertia = "paper"
rolling_resistance_n = 0.0
rolling_damping_n_s_m = 0.0
[excitation]
frequency_hz = 6.0
phase_rad = 0.0
waveform = "harmonic"
amplitude_n = 3.979
duty = 0.5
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
        let mut documented: Vec<String> = KEYS.iter().map(|k| k.path.to_string()).collect();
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
        assert_eq!(s.output.title.as_deref(), Some("Nine Hz"));
    }
}

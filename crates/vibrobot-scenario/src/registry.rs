//! The model registry: what each `robot.kind` builds, from which keys.
//!
//! A new model registers here: a [`Kind`] variant, a [`Model`] variant (and its line in
//! `each_model!`), a builder arm that maps scenario keys to its parameters, and its
//! `parameters()` for `summary.json`. Keys that belong to another kind are accepted (one file
//! may carry both robots' values) and reported as ignored.

use serde_json::{json, Value};
use vibrobot_core::analysis::{run_into, Sink};
use vibrobot_core::error::ParamError;
use vibrobot_core::excitation::Waveform;
use vibrobot_core::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use vibrobot_core::models::solenoid::{BodyInertia, SolenoidParams, SolenoidRobot};
use vibrobot_core::models::Robot;
use vibrobot_core::steady::{steady_state, stroboscope, SteadyOptions, SteadyState};
use vibrobot_core::{run, Run, SimError};

use crate::scenario::{BodyInertiaKey, Kind, Scenario, ScenarioError, WaveformKey};

/// A built model, ready to run.
#[derive(Debug, Clone)]
pub enum Model {
    Centrifugal(CentrifugalRobot),
    Solenoid(SolenoidRobot),
}

/// Runs `$body` with `$m` bound to the robot inside any [`Model`].
macro_rules! each_model {
    ($model:expr, $m:ident => $body:expr) => {
        match $model {
            Model::Centrifugal($m) => $body,
            Model::Solenoid($m) => $body,
        }
    };
}

/// Scenario key of a model parameter named `param` by `vibrobot-core`.
fn key_of(param: &str) -> String {
    match param {
        "frequency_hz" | "phase_rad" | "amplitude_n" | "duty" => format!("excitation.{param}"),
        "graze_speed" => "simulation.graze_speed_m_s".to_string(),
        "resistance_n" => "robot.rolling_resistance_n".to_string(),
        "damping_n_s_m" => "robot.rolling_damping_n_s_m".to_string(),
        _ => format!("robot.{param}"),
    }
}

fn param_error(e: ParamError) -> ScenarioError {
    ScenarioError::invalid(&key_of(e.param), e.value, format!("must be {}", e.expected))
}

impl Model {
    /// Builds the model of `s`; also returns notes on keys that do not apply to its kind.
    pub fn from_scenario(s: &Scenario) -> Result<(Model, Vec<String>), ScenarioError> {
        if s.is_multibody() {
            return Err(ScenarioError::invalid(
                "robot.model",
                "multibody",
                "runs in `vibrobot run` and `vibrobot compare` only; this command needs the lumped model",
            ));
        }
        Model::lumped_counterpart(s)
    }

    /// The lumped model of `s`, whatever `robot.model` says (the multibody model takes its
    /// physical parameters from it).
    pub fn lumped_counterpart(s: &Scenario) -> Result<(Model, Vec<String>), ScenarioError> {
        let r = &s.robot;
        let e = &s.excitation;
        let mut notes = Vec::new();
        let mut ignore = |key: &str, given: bool, why: &str| {
            if given {
                notes.push(format!("{key} is ignored: {why}"));
            }
        };
        let graze = s.simulation.graze_speed_m_s.unwrap_or(1e-8);
        let frequency_hz = s.frequency_hz();
        let phase_rad = e.phase_rad.unwrap_or(0.0);
        let resistance_n = r.rolling_resistance_n.unwrap_or(0.0);
        let damping_n_s_m = r.rolling_damping_n_s_m.unwrap_or(0.0);
        let model = match r.kind {
            Kind::Centrifugal => {
                let only_solenoid = "it applies to the solenoid robot only";
                ignore("robot.k1", r.k1.is_some(), only_solenoid);
                ignore("robot.c1", r.c1.is_some(), only_solenoid);
                ignore("robot.k2", r.k2.is_some(), only_solenoid);
                ignore("robot.c2", r.c2.is_some(), only_solenoid);
                ignore("robot.delta0", r.delta0.is_some(), only_solenoid);
                ignore("robot.body_inertia", r.body_inertia.is_some(), only_solenoid);
                ignore(
                    "excitation.amplitude_n",
                    e.amplitude_n.is_some(),
                    "the centrifugal force amplitude is m2 r w^2",
                );
                ignore("excitation.duty", e.duty.is_some(), "the centrifugal force is harmonic");
                if let Some(w) = e.waveform.filter(|w| *w != WaveformKey::Harmonic) {
                    return Err(ScenarioError::invalid(
                        "excitation.waveform",
                        format!("{w:?}").to_lowercase(),
                        "must be harmonic for the centrifugal robot (an unbalanced rotor's force is)",
                    ));
                }
                let d = CentrifugalParams::default();
                let p = CentrifugalParams {
                    m1: r.m1.unwrap_or(d.m1),
                    m2: r.m2.unwrap_or(d.m2),
                    r: r.r.unwrap_or(d.r),
                    frequency_hz,
                    phase_rad,
                    resistance_n,
                    damping_n_s_m,
                    graze_speed: graze,
                };
                Model::Centrifugal(CentrifugalRobot::new(p).map_err(param_error)?)
            }
            Kind::Solenoid => {
                let d = SolenoidParams::default();
                let m2 = r.m2.unwrap_or(d.m2);
                let waveform = match e.waveform.unwrap_or(WaveformKey::Harmonic) {
                    WaveformKey::Harmonic => {
                        ignore("excitation.duty", e.duty.is_some(), "the waveform is harmonic");
                        Waveform::Harmonic
                    }
                    WaveformKey::Square => Waveform::Square { duty: e.duty.unwrap_or(0.5) },
                    WaveformKey::Pulse => Waveform::Pulse { duty: e.duty.unwrap_or(0.5) },
                };
                let w = std::f64::consts::TAU * frequency_hz;
                let amplitude_n = match e.amplitude_n {
                    Some(a) => {
                        ignore("robot.r", r.r.is_some(), "excitation.amplitude_n is given");
                        a
                    }
                    // The paper: "equal to that of the centrifugal force of the unbalanced rotor".
                    None => m2 * r.r.unwrap_or(0.028) * w * w,
                };
                let p = SolenoidParams {
                    m1: r.m1.unwrap_or(d.m1),
                    m2,
                    k1: r.k1.unwrap_or(d.k1),
                    c1: r.c1.unwrap_or(d.c1),
                    k2: r.k2.unwrap_or(d.k2),
                    c2: r.c2.unwrap_or(d.c2),
                    delta0: r.delta0.unwrap_or(d.delta0),
                    body_inertia: match r.body_inertia.unwrap_or(BodyInertiaKey::Paper) {
                        BodyInertiaKey::Paper => BodyInertia::Paper,
                        BodyInertiaKey::Physical => BodyInertia::Physical,
                    },
                    amplitude_n,
                    frequency_hz,
                    phase_rad,
                    waveform,
                    resistance_n,
                    damping_n_s_m,
                    graze_speed: graze,
                };
                Model::Solenoid(SolenoidRobot::new(p).map_err(param_error)?)
            }
        };
        Ok((model, notes))
    }

    pub fn kind(&self) -> &'static str {
        fn kind_of<R: Robot>(_: &R) -> &'static str {
            R::KIND
        }
        each_model!(self, m => kind_of(m))
    }

    /// Runs the scenario's time span.
    pub fn run(&self, s: &Scenario) -> Result<Run, SimError> {
        let (t_end, opts, rec) = (s.t_end(), s.options(), s.record_options());
        each_model!(self, m => run(m, t_end, &opts, &rec))
    }

    /// Runs the scenario's time span, handing samples and events to `sink` as they come (see
    /// [`run_into`]).
    pub fn run_into(&self, s: &Scenario, sink: &mut dyn Sink) -> Result<Run, SimError> {
        let (t_end, opts, hz) = (s.t_end(), s.options(), s.sample_hz());
        each_model!(self, m => run_into(m, t_end, &opts, hz, sink))
    }

    /// Names of the state components.
    pub fn state_names(&self) -> &'static [&'static str] {
        each_model!(self, m => m.state_names())
    }

    /// Steady-state search from `y0` (at rest when `None`), with the scenario's integrator.
    pub fn steady(
        &self,
        s: &Scenario,
        sopts: &SteadyOptions,
        y0: Option<&[f64]>,
        keep_strobe: bool,
    ) -> Result<SteadyState, SimError> {
        let opts = s.options();
        each_model!(self, m => steady_state(m, y0, &opts, sopts, keep_strobe))
    }

    /// Stroboscopic samples after `skip` periods (see [`stroboscope`]).
    pub fn stroboscope(
        &self,
        s: &Scenario,
        y0: Option<&[f64]>,
        skip: usize,
        count: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError> {
        let opts = s.options();
        each_model!(self, m => stroboscope(m, y0, &opts, skip, count))
    }

    /// Names of the stroboscopic (relative) state components.
    pub fn relative_names(&self) -> &'static [&'static str] {
        each_model!(self, m => m.relative_names())
    }

    /// Closed-form steady mean speed, where the model has one (the ideal centrifugal robot).
    pub fn reference_mean_speed(&self) -> Option<f64> {
        match self {
            Model::Centrifugal(m) => m.ideal_mean_speed(),
            Model::Solenoid(_) => None,
        }
    }

    /// Resolved physical parameters, with units in the names, for `summary.json`.
    pub fn parameters(&self) -> Value {
        match self {
            Model::Centrifugal(m) => {
                let p = &m.params;
                json!({
                    "m1_kg": p.m1, "m2_kg": p.m2, "r_m": p.r, "frequency_hz": p.frequency_hz,
                    "phase_rad": p.phase_rad, "total_mass_kg": m.total_mass,
                    "rolling_resistance_n": p.resistance_n, "rolling_damping_n_s_m": p.damping_n_s_m,
                    "force_amplitude_n": m.excitation().amplitude, "waveform": "harmonic",
                })
            }
            Model::Solenoid(m) => {
                let p = &m.params;
                let duty = match p.waveform {
                    Waveform::Harmonic => Value::Null,
                    Waveform::Square { duty } | Waveform::Pulse { duty } => json!(duty),
                };
                json!({
                    "m1_kg": p.m1, "m2_kg": p.m2, "k1_n_m": p.k1, "c1_n_s_m": p.c1, "k2_n_m": p.k2, "c2_n_s_m": p.c2,
                    "rolling_resistance_n": p.resistance_n, "rolling_damping_n_s_m": p.damping_n_s_m,
                    "delta0_m": p.delta0,
                    "body_inertia": match p.body_inertia { BodyInertia::Paper => "paper", BodyInertia::Physical => "physical" },
                    "body_mass_kg": m.body_mass, "frequency_hz": p.frequency_hz, "phase_rad": p.phase_rad,
                    "force_amplitude_n": p.amplitude_n, "waveform": p.waveform.name(), "duty": duty,
                })
            }
        }
    }
}

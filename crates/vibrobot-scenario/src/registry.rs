//! Building and running the model of a scenario, through the core registry
//! ([`vibrobot_core::registry::MODELS`]): `robot.kind` names the [`ModelSpec`], which builds
//! the model from the scenario's typed values. Keys that another model reads are accepted (one
//! file may carry both robots' values) and reported as ignored.

use serde_json::{json, Value as Json};
use vibrobot_core::analysis::Sink;
use vibrobot_core::models::Counterpart;
use vibrobot_core::orbit::{MapEval, Orbit, OrbitError, OrbitOptions};
use vibrobot_core::registry::{LumpedModel, ModelSpec, MODELS};
use vibrobot_core::sensitivity::{Parameter, ParameterSensitivity, SampledSensitivity};
use vibrobot_core::spec::Value;
use vibrobot_core::steady::{SteadyOptions, SteadyState};
use vibrobot_core::{Budget, Options, Run, SimError};

use crate::keys;
use crate::scenario::{Scenario, ScenarioError};

/// The models of a scenario with one numeric key moved to `value +- h`,
/// `h = 1e-6 max(|value|, 1e-3)`: the members whose differences give `df/dp` and the guards'
/// and jumps' `d/dp` of a parameter sensitivity.
pub struct Neighbours {
    pub plus: Model,
    pub minus: Model,
    pub h: f64,
}

impl Neighbours {
    pub fn of(s: &Scenario, key: &str, value: f64) -> Result<Neighbours, ScenarioError> {
        let h = 1e-6 * value.abs().max(1e-3);
        let at = |v: f64| -> Result<Model, ScenarioError> {
            let mut t = s.clone();
            t.set(key, Value::Real(v))?;
            Ok(Model::from_scenario(&t)?.0)
        };
        Ok(Neighbours { plus: at(value + h)?, minus: at(value - h)?, h })
    }

    /// The families of `near` as the core's parameters.
    fn parameters(near: &[Neighbours]) -> Vec<Parameter<'_, dyn LumpedModel>> {
        near.iter().map(|n| Parameter { plus: &*n.plus.inner, minus: &*n.minus.inner, h: n.h }).collect()
    }
}

/// A built model, ready to run.
#[derive(Debug)]
pub struct Model {
    pub spec: &'static ModelSpec,
    inner: Box<dyn LumpedModel>,
}

/// The JSON of a parameter value.
pub fn json_of(v: &Option<Value>) -> Json {
    match v {
        None => Json::Null,
        Some(Value::Real(x)) => json!(x),
        Some(Value::Count(n)) => json!(n),
        Some(Value::Flag(b)) => json!(b),
        Some(Value::Word(w)) => json!(w),
        Some(Value::Text(t)) => json!(t),
    }
}

/// About how many points of the cumulative energy account a run keeps for its figure.
const ENERGY_SAMPLES: f64 = 2000.0;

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
        let spec = s.model;
        let built = (spec.build)(&s.values)?;
        let mut notes = Vec::new();
        for (path, _) in s.values.iter() {
            let key = keys::find(path).expect("given keys are known");
            if keys::is_own(key) || spec.reads(path) {
                continue;
            }
            let readers: Vec<&str> = MODELS.iter().filter(|m| m.reads(path)).map(|m| m.kind).collect();
            notes.push(format!("{path} is ignored: it applies to the {} robot only", readers.join(" and ")));
        }
        notes.extend(built.notes);
        Ok((Model { spec, inner: built.model }, notes))
    }

    pub fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// Runs the scenario's time span.
    pub fn run(&self, s: &Scenario) -> Result<Run, SimError> {
        self.inner.run(s.t_end(), &s.options(), &s.record_options())
    }

    /// Runs the scenario's time span, handing samples and events to `sink` as they come; the
    /// energy account is kept about 2000 times over the run (for the energy figure).
    pub fn run_into(&self, s: &Scenario, sink: &mut dyn Sink) -> Result<Run, SimError> {
        self.run_into_with_budget(s, &Budget::default(), sink)
    }

    /// [`Self::run_into`] bounded by `budget` (a cancellation flag, a deadline): the run
    /// stops with [`SimError::Cancelled`] or [`SimError::OutOfTime`] within one step.
    pub fn run_into_with_budget(
        &self,
        s: &Scenario,
        budget: &Budget,
        sink: &mut dyn Sink,
    ) -> Result<Run, SimError> {
        let energy_hz = (s.t_end() > 0.0).then(|| ENERGY_SAMPLES / s.t_end());
        let opts = Options { budget: budget.clone(), ..s.options() };
        self.inner.run_into(s.t_end(), &opts, s.sample_hz(), energy_hz, sink)
    }

    /// Names of the state components.
    pub fn state_names(&self) -> &'static [&'static str] {
        self.inner.state_names()
    }

    /// Steady-state search from `y0` (at rest when `None`), with the scenario's integrator.
    pub fn steady(
        &self,
        s: &Scenario,
        sopts: &SteadyOptions,
        y0: Option<&[f64]>,
        keep_strobe: bool,
    ) -> Result<SteadyState, SimError> {
        self.inner.steady(y0, &s.options(), sopts, keep_strobe)
    }

    /// Stroboscopic samples after `skip` periods.
    pub fn stroboscope(
        &self,
        s: &Scenario,
        y0: Option<&[f64]>,
        skip: usize,
        count: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError> {
        self.inner.stroboscope(y0, &s.options(), skip, count)
    }

    /// The periodic orbit near the full state `guess`, with the scenario's integrator.
    pub fn orbit(&self, s: &Scenario, guess: &[f64], oopts: &OrbitOptions) -> Result<Orbit, OrbitError> {
        self.inner.orbit(guess, &s.options(), oopts)
    }

    /// The period-`multiple` stroboscopic map at `rel`, with its Jacobian.
    pub fn map_eval(&self, s: &Scenario, rel: &[f64], multiple: usize) -> Result<MapEval, SimError> {
        self.inner.map_eval(rel, multiple, &s.options())
    }

    /// [`Self::map_eval`] with `dP/dp` for each parameter of `near` (`self` is the model at
    /// their values), from one run carrying `S` and every parameter.
    pub fn map_eval_with_parameters(
        &self,
        s: &Scenario,
        near: &[Neighbours],
        rel: &[f64],
        multiple: usize,
    ) -> Result<MapEval, SimError> {
        self.inner.map_eval_with_parameters(&Neighbours::parameters(near), rel, multiple, &s.options())
    }

    /// The sensitivities of the scenario's run from rest to the parameters of `near` (`self`
    /// is the model at their values), from one run without `S`: [`ParameterSensitivity`].
    pub fn parameter_sensitivity(
        &self,
        s: &Scenario,
        near: &[Neighbours],
    ) -> Result<ParameterSensitivity, SimError> {
        self.inner.parameter_sensitivity(&Neighbours::parameters(near), s.t_end(), &s.options())
    }

    /// [`Self::parameter_sensitivity`] sampled at `times` (increasing, from 0): [`SampledSensitivity`].
    pub fn parameter_sensitivity_at(
        &self,
        s: &Scenario,
        near: &[Neighbours],
        times: &[f64],
    ) -> Result<SampledSensitivity, SimError> {
        self.inner.parameter_sensitivity_at(&Neighbours::parameters(near), times, &s.options())
    }

    /// The period-`multiple` stroboscopic map at `rel`.
    pub fn map(&self, s: &Scenario, rel: &[f64], multiple: usize) -> Result<Vec<f64>, SimError> {
        self.inner.map(rel, multiple, &s.options())
    }

    /// `count + 1` evenly spaced states of the run from `y0` over `[0, t_end]`.
    pub fn trace(
        &self,
        s: &Scenario,
        y0: &[f64],
        t_end: f64,
        count: usize,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), SimError> {
        self.inner.trace(y0, t_end, &s.options(), count)
    }

    /// Excitation period, s.
    pub fn period(&self) -> f64 {
        self.inner.period()
    }

    /// The stroboscopic (relative) state of a full state.
    pub fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        self.inner.relative_state(y)
    }

    /// Names of the stroboscopic (relative) state components.
    pub fn relative_names(&self) -> &'static [&'static str] {
        self.inner.relative_names()
    }

    /// Closed-form steady mean speed, where the model has one (the ideal centrifugal robot).
    pub fn reference_mean_speed(&self) -> Option<f64> {
        self.inner.reference_mean_speed()
    }

    /// Default figure title.
    pub fn title(&self) -> String {
        self.inner.title()
    }

    /// What a multibody model of the same robot takes over.
    pub fn counterpart(&self) -> Option<Counterpart> {
        self.inner.counterpart()
    }

    /// Resolved physical parameters, with units in the names, for `summary.json`.
    pub fn parameters(&self) -> Json {
        Json::Object(self.inner.parameters().iter().map(|(k, v)| (k.to_string(), json_of(v))).collect())
    }
}

//! Building and running the model of a scenario, through the core registry
//! ([`vibrobot_core::registry::MODELS`]): `robot.kind` names the [`ModelSpec`], which builds
//! the model from the scenario's typed values. Keys that another model reads are accepted (one
//! file may carry both robots' values) and reported as ignored.

use serde_json::{json, Value as Json};
use vibrobot_core::analysis::Sink;
use vibrobot_core::model::Model as CoreModel;
use vibrobot_core::registry::{self, ModelSpec, MODELS};
use vibrobot_core::sensitivity::Parameter;
use vibrobot_core::spec::Value;
use vibrobot_core::{Budget, Options, Run, SimError};

use crate::keys;
use crate::scenario::{Scenario, ScenarioError};

/// The models of a scenario with one numeric key moved to `value +- h`,
/// `h = 1e-6 max(|value|, 1e-3)`: the members whose differences give `df/dp` and the guards'
/// and jumps' `d/dp` of a parameter sensitivity.
pub struct Neighbours {
    /// The model at `value + h`.
    pub plus: Model,
    /// The model at `value - h`.
    pub minus: Model,
    /// The step `h`, in the key's unit.
    pub h: f64,
}

impl Neighbours {
    /// The neighbours of scenario `s` in `key` about `value`.
    pub fn of(s: &Scenario, key: &str, value: f64) -> Result<Neighbours, ScenarioError> {
        let h = 1e-6 * value.abs().max(1e-3);
        let at = |v: f64| -> Result<Model, ScenarioError> {
            let mut t = s.clone();
            t.set(key, Value::Real(v))?;
            Ok(Model::from_scenario(&t)?.0)
        };
        Ok(Neighbours { plus: at(value + h)?, minus: at(value - h)?, h })
    }

    /// The families of `near` as the core's parameters (for [`CoreModel::map_eval_with_parameters`]
    /// and the parameter sensitivities).
    pub fn parameters(near: &[Neighbours]) -> Vec<Parameter<'_, CoreModel>> {
        near.iter().map(|n| Parameter { plus: &n.plus.model, minus: &n.minus.model, h: n.h }).collect()
    }
}

/// A built model of a scenario, and the specification it was built from.
#[derive(Debug)]
pub struct Model {
    /// The registry entry the model was built from.
    pub spec: &'static ModelSpec,
    model: CoreModel,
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
        let built = registry::build(spec, &s.values)?;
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
        Ok((Model { spec, model: built.model }, notes))
    }

    /// Runs the scenario's time span from its start (the `initial.*` keys, else at rest at
    /// `t = 0`) with its integrator and output settings.
    pub fn run_scenario(&self, s: &Scenario) -> Result<Run, SimError> {
        self.model.run(s.t_end(), &s.options(), &s.record_options())
    }

    /// Runs the scenario's time span, handing samples and events to `sink` as they come; the
    /// energy account is kept about 2000 times over the run (for the energy figure).
    pub fn run_scenario_into(&self, s: &Scenario, sink: &mut dyn Sink) -> Result<Run, SimError> {
        self.run_scenario_into_with_budget(s, &Budget::default(), sink)
    }

    /// [`Self::run_scenario_into`] bounded by `budget` (a cancellation flag, a deadline): the
    /// run stops with [`SimError::Cancelled`] or [`SimError::OutOfTime`] within one step.
    pub fn run_scenario_into_with_budget(
        &self,
        s: &Scenario,
        budget: &Budget,
        sink: &mut dyn Sink,
    ) -> Result<Run, SimError> {
        let energy_hz = (s.t_end() > 0.0).then(|| ENERGY_SAMPLES / s.t_end());
        let opts = Options { budget: budget.clone(), ..s.options() };
        self.model.run_into(s.t_end(), &opts, s.sample_hz(), energy_hz, sink)
    }

    /// Resolved physical parameters, with units in the names, as the JSON of `summary.json`.
    pub fn parameters_json(&self) -> Json {
        Json::Object(self.model.parameters().iter().map(|(k, v)| (k.to_string(), json_of(v))).collect())
    }
}

/// The built model: every analysis of [`vibrobot_core::Model`] (`steady`, `orbit`, `map_eval`,
/// ...), with the scenario's integrator options passed as `&s.options()`.
impl std::ops::Deref for Model {
    type Target = CoreModel;
    fn deref(&self) -> &CoreModel {
        &self.model
    }
}

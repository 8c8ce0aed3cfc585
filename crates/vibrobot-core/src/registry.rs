//! The model registry: a list of model specifications.
//!
//! A [`ModelSpec`] says everything the rest of vibrobot needs to know of a model: its kind
//! name (`robot.kind`), the keys it reads ([`crate::spec::Key`], with unit, default, range
//! and meaning), and how it is built from typed values. Each model declares its spec in its own
//! file; [`MODELS`] lists them. The scenario layer derives the key table, unknown-key
//! rejection and the notes on keys another model reads from this list, and the studies run
//! any built model through [`LumpedModel`], so a new model is one file plus its registration
//! in [`crate::models`] (its `mod` line and its entry in [`MODELS`]).

use std::any::Any;
use std::fmt::Debug;

use crate::analysis::{run, run_into, RecordOptions, Run, Sink};
use crate::driver::{Options};
use crate::error::{ParamError, SimError};
pub use crate::models::MODELS;
use crate::models::{Counterpart, Robot};
use crate::orbit::{
    map, map_eval, map_eval_with_parameters, periodic_orbit, trace, MapEval, Orbit, OrbitError, OrbitOptions,
};
use crate::sensitivity::{
    parameter_sensitivity, parameter_sensitivity_at, Parameter, ParameterSensitivity, SampledSensitivity,
};
use crate::spec::{Key, Value, Values};
use crate::steady::{steady_state, stroboscope, SteadyOptions, SteadyState};

/// The model registered as `kind`.
pub fn model(kind: &str) -> Option<&'static ModelSpec> {
    MODELS.iter().copied().find(|m| m.kind == kind)
}

/// A model's specification.
pub struct ModelSpec {
    /// `robot.kind` of the model.
    pub kind: &'static str,
    /// The keys the model reads.
    pub keys: &'static [&'static Key],
    /// Builds the model from checked values (absent keys at their defaults); checks the
    /// model's own cross-key rules.
    pub build: fn(&Values) -> Result<Built, ParamError>,
}

impl std::fmt::Debug for ModelSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelSpec").field("kind", &self.kind).finish_non_exhaustive()
    }
}

impl ModelSpec {
    /// Whether the model reads `key`.
    pub fn reads(&self, path: &str) -> bool {
        self.keys.iter().any(|k| k.path == path)
    }
}

/// A built model, and notes on given keys it does not use.
pub struct Built {
    pub model: Box<dyn LumpedModel>,
    pub notes: Vec<String>,
}

impl Built {
    pub fn new(model: impl LumpedModel + 'static) -> Built {
        Built { model: Box::new(model), notes: Vec::new() }
    }
}

/// What the studies and the command line do with a built model, whatever its equations.
pub trait LumpedModel: Debug + Send + Sync {
    /// `robot.kind` of the model.
    fn kind(&self) -> &'static str;
    /// Names of the state components (time-series columns after `t`).
    fn state_names(&self) -> &'static [&'static str];
    /// Names of the stroboscopic (relative) state components.
    fn relative_names(&self) -> &'static [&'static str];
    /// The stroboscopic (relative) state of a full state.
    fn relative_state(&self, y: &[f64]) -> Vec<f64>;
    /// Excitation period, s.
    fn period(&self) -> f64;
    /// Default figure title.
    fn title(&self) -> String;
    /// Resolved parameters with units in their names (`summary.json`).
    fn parameters(&self) -> Vec<(&'static str, Option<Value>)>;
    /// Closed-form steady mean speed, where the model has one.
    fn reference_mean_speed(&self) -> Option<f64>;
    /// What a multibody model of the same robot takes over.
    fn counterpart(&self) -> Option<Counterpart>;
    /// Runs from rest over `[0, t_end]` (see [`run`]).
    fn run(&self, t_end: f64, opts: &Options, rec: &RecordOptions) -> Result<Run, SimError>;
    /// Runs from rest, streaming samples and events into `sink` (see [`run_into`]).
    fn run_into(
        &self,
        t_end: f64,
        opts: &Options,
        sample_hz: f64,
        energy_hz: Option<f64>,
        sink: &mut dyn Sink,
    ) -> Result<Run, SimError>;
    /// Steady-state search (see [`steady_state`]).
    fn steady(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        sopts: &SteadyOptions,
        keep_strobe: bool,
    ) -> Result<SteadyState, SimError>;
    /// Stroboscopic samples (see [`stroboscope`]).
    fn stroboscope(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        skip: usize,
        count: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError>;
    /// The period-`multiple` stroboscopic map at relative state `rel` with its Jacobian (see
    /// [`map_eval`]).
    fn map_eval(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<MapEval, SimError>;
    /// [`Self::map_eval`] with `dP/dp` of each parameter of `params` (its members at `p +- h`,
    /// built models of this one's type; see [`map_eval_with_parameters`]).
    fn map_eval_with_parameters(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        rel: &[f64],
        multiple: usize,
        opts: &Options,
    ) -> Result<MapEval, SimError>;
    /// The sensitivities of the run from rest over `[0, t_end]` to the parameters `params`
    /// (as in [`Self::map_eval_with_parameters`]), in one run (see [`parameter_sensitivity`]).
    fn parameter_sensitivity(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        t_end: f64,
        opts: &Options,
    ) -> Result<ParameterSensitivity, SimError>;
    /// [`Self::parameter_sensitivity`] sampled at `times` (see [`parameter_sensitivity_at`]).
    fn parameter_sensitivity_at(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        times: &[f64],
        opts: &Options,
    ) -> Result<SampledSensitivity, SimError>;
    /// The model as [`Any`], to find the members of a parameter family as its own type.
    fn as_any(&self) -> &dyn Any;
    /// The map alone (see [`map`]).
    fn map(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<Vec<f64>, SimError>;
    /// The periodic orbit near `guess` (see [`periodic_orbit`]).
    fn orbit(&self, guess: &[f64], opts: &Options, oopts: &OrbitOptions) -> Result<Orbit, OrbitError>;
    /// Evenly spaced states of the run from `y0` (see [`trace`]).
    fn trace(
        &self,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
        count: usize,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), SimError>;
}

impl<R: Robot + Debug + Send + 'static> LumpedModel for R {
    fn kind(&self) -> &'static str {
        R::KIND
    }
    fn state_names(&self) -> &'static [&'static str] {
        crate::hybrid::HybridSystem::state_names(self)
    }
    fn relative_names(&self) -> &'static [&'static str] {
        Robot::relative_names(self)
    }
    fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        Robot::relative_state(self, y)
    }
    fn period(&self) -> f64 {
        self.excitation().period()
    }
    fn title(&self) -> String {
        Robot::title(self)
    }
    fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        Robot::parameters(self)
    }
    fn reference_mean_speed(&self) -> Option<f64> {
        Robot::reference_mean_speed(self)
    }
    fn counterpart(&self) -> Option<Counterpart> {
        Robot::counterpart(self)
    }
    fn run(&self, t_end: f64, opts: &Options, rec: &RecordOptions) -> Result<Run, SimError> {
        run(self, t_end, opts, rec)
    }
    fn run_into(
        &self,
        t_end: f64,
        opts: &Options,
        sample_hz: f64,
        energy_hz: Option<f64>,
        sink: &mut dyn Sink,
    ) -> Result<Run, SimError> {
        run_into(self, t_end, opts, sample_hz, energy_hz, sink)
    }
    fn steady(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        sopts: &SteadyOptions,
        keep_strobe: bool,
    ) -> Result<SteadyState, SimError> {
        steady_state(self, y0, opts, sopts, keep_strobe)
    }
    fn stroboscope(
        &self,
        y0: Option<&[f64]>,
        opts: &Options,
        skip: usize,
        count: usize,
    ) -> Result<(Vec<Vec<f64>>, Vec<f64>), SimError> {
        stroboscope(self, y0, opts, skip, count)
    }
    fn map_eval(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<MapEval, SimError> {
        map_eval(self, rel, multiple, opts)
    }
    fn map_eval_with_parameters(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        rel: &[f64],
        multiple: usize,
        opts: &Options,
    ) -> Result<MapEval, SimError> {
        map_eval_with_parameters(self, families::<R>(params)?, rel, multiple, opts)
    }
    fn parameter_sensitivity(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        t_end: f64,
        opts: &Options,
    ) -> Result<ParameterSensitivity, SimError> {
        parameter_sensitivity(self, families::<R>(params)?, 0.0, &self.rest_state(), t_end, opts)
    }
    fn parameter_sensitivity_at(
        &self,
        params: &[Parameter<'_, dyn LumpedModel>],
        times: &[f64],
        opts: &Options,
    ) -> Result<SampledSensitivity, SimError> {
        parameter_sensitivity_at(self, families::<R>(params)?, 0.0, &self.rest_state(), times, opts)
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn map(&self, rel: &[f64], multiple: usize, opts: &Options) -> Result<Vec<f64>, SimError> {
        map(self, rel, multiple, opts)
    }
    fn orbit(&self, guess: &[f64], opts: &Options, oopts: &OrbitOptions) -> Result<Orbit, OrbitError> {
        periodic_orbit(self, guess, opts, oopts)
    }
    fn trace(
        &self,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
        count: usize,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), SimError> {
        trace(self, y0, t_end, opts, count)
    }
}

/// The families `params` as families of models of type `R` (an error names a member that is
/// another model, or an `h` that is not > 0).
fn families<'a, R: Robot + 'static>(
    params: &[Parameter<'a, dyn LumpedModel>],
) -> Result<Vec<Parameter<'a, R>>, SimError> {
    let member = |m: &'a dyn LumpedModel| {
        m.as_any().downcast_ref::<R>().ok_or_else(|| SimError::InvalidOption {
            option: "parameter",
            value: format!("a member of kind {} ({m:?})", m.kind()),
            expected: "members built from the same scenario as the model (the same model type)",
        })
    };
    params
        .iter()
        .map(|p| {
            let (plus, minus) = (member(p.plus)?, member(p.minus)?);
            if !(p.h > 0.0 && p.h.is_finite()) {
                return Err(SimError::InvalidOption {
                    option: "parameter.h",
                    value: p.h.to_string(),
                    expected: "a finite number > 0",
                });
            }
            Ok(Parameter { plus, minus, h: p.h })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_builds_from_defaults_and_names_its_kind() {
        for spec in MODELS {
            let built = (spec.build)(&Values::new()).unwrap();
            assert_eq!(built.model.kind(), spec.kind);
            assert!(built.notes.is_empty());
            assert_eq!(&built.model.state_names()[..2], &["x1", "v1"]);
        }
        assert!(model("solenoid").is_some() && model("tank").is_none());
    }

    #[test]
    fn a_parameter_family_of_another_model_is_named() {
        let build = |kind| (model(kind).unwrap().build)(&Values::new()).unwrap().model;
        let (solenoid, centrifugal) = (build("solenoid"), build("centrifugal"));
        let rel = solenoid.relative_state(&[0.0; 4]);
        let other = Parameter { plus: &*centrifugal, minus: &*solenoid, h: 1e-6 };
        let err = solenoid.map_eval_with_parameters(&[other], &rel, 1, &Options::default()).unwrap_err();
        assert!(
            matches!(&err, SimError::InvalidOption { option: "parameter", value, .. } if value.contains("centrifugal")),
            "{err}"
        );
        let zero = Parameter { plus: &*solenoid, minus: &*solenoid, h: 0.0 };
        let err = solenoid.parameter_sensitivity(&[zero], 0.1, &Options::default()).unwrap_err();
        assert!(
            matches!(&err, SimError::InvalidOption { option: "parameter.h", value, .. } if value == "0"),
            "{err}"
        );
    }

    #[test]
    fn no_key_is_declared_twice_with_different_specs() {
        for a in MODELS.iter().flat_map(|m| m.keys) {
            for b in MODELS.iter().flat_map(|m| m.keys) {
                assert!(a.path != b.path || a == b, "{} declared twice", a.path);
            }
        }
    }
}

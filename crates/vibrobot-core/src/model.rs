//! The model interface: what a lumped robot implements, once, and how it is registered.
//!
//! A robot is a [`HybridSystem`] (its modes, right-hand sides, guards and jumps) and a
//! [`Robot`] (its excitation, ground, rest state, stroboscopic state, energies and the
//! parameters it reports). Its file declares a [`ModelSpec`]: the `robot.kind` it answers to,
//! the scenario keys it reads and the function that builds it from checked values into a
//! [`Model`], the type-erased robot that the studies, the command line, Python and the page
//! hold. Every analysis is written once over `R: Robot` and reaches a [`Model`] through the
//! registry's dispatch ([`crate::registry`]), in its own file: this module knows no robot and
//! no analysis.

use std::any::Any;
use std::fmt::Debug;

use crate::error::ParamError;
use crate::excitation::Excitation;
use crate::ground::Ground;
use crate::hybrid::HybridSystem;
use crate::initial::{Start, StateFlaw};
use crate::power::{Power, Stored};
use crate::spec::{Key, Value, Values};

/// A lumped robot model: a hybrid system whose state starts with `x1, v1`.
pub trait Robot: HybridSystem + Debug + Send + Sync + 'static {
    /// Scenario `kind` of this model.
    const KIND: &'static str;
    /// The periodic excitation (its period sets averaging windows and step bounds).
    fn excitation(&self) -> &Excitation;
    /// State at rest at `t = 0`.
    fn rest_state(&self) -> Vec<f64>;
    /// The ground the robot stands on (its normal load, lift-off and flight).
    fn ground(&self) -> &Ground;
    /// Names of [`Self::relative_state`]'s components.
    fn relative_names(&self) -> &'static [&'static str];
    /// The components of `y` that repeat in a periodic motion (all but the drifting
    /// positions): the stroboscopic map works on these.
    fn relative_state(&self, y: &[f64]) -> Vec<f64>;
    /// Default figure title (`Centrifugal robot, f = 6 Hz`).
    fn title(&self) -> String;
    /// The resolved parameters, with units in the names, for `summary.json` (`None`: null).
    fn parameters(&self) -> Vec<(&'static str, Option<Value>)>;
    /// Closed-form steady mean speed, m/s, where the model has one.
    fn reference_mean_speed(&self) -> Option<f64> {
        None
    }
    /// Stored energies at `(t, y)`: kinetic, elastic, magnetic, gravitational
    /// (see [`crate::energy`]).
    fn stored_energy(&self, t: f64, y: &[f64]) -> Stored;
    /// The normal load `W` at `(t, y)` in `mode`, N: the ground's closed form in time unless
    /// the robot's ground says it depends on the state ([`Ground::load_from_state`]).
    fn normal_load(&self, _mode: &Self::Mode, t: f64, _y: &[f64]) -> f64 {
        self.ground().load.at(t)
    }
    /// The actuator's power and each dissipation rate in `mode` at `(t, y)`.
    fn power(&self, mode: &Self::Mode, t: f64, y: &[f64]) -> Power;
    /// Losses over one step in `mode` from `y0` to `y1` that are a difference of a function of
    /// the state, booked exactly rather than by quadrature of a rate in [`Self::power`] (whose
    /// rate in that mode then leaves them out): added to `losses`, J, by [`crate::energy::Loss`].
    fn step_losses(&self, _mode: &Self::Mode, _y0: &[f64], _y1: &[f64], _losses: &mut Power) {}
    /// The actuator's work in a jump at `t` from `before` to `after`, J: an impulse that a
    /// kinematic drive supplies to keep its prescribed motion (a finite force or torque
    /// supplies none, the default).
    fn impulsive_work(&self, _t: f64, _before: &[f64], _after: &[f64]) -> f64 {
        0.0
    }
    /// Whether `y` at `t` can start a run, beyond its components being finite: the component
    /// at fault and what it must be where the equations do not cover it (a height below the
    /// floor, a current against the diode). Checked for the `initial.*` keys
    /// ([`crate::initial`]); the default takes every finite state.
    fn check_start(&self, _t: f64, _y: &[f64]) -> Result<(), StateFlaw> {
        Ok(())
    }
}

/// A model's specification: one entry of [`crate::registry::MODELS`].
pub struct ModelSpec {
    /// `robot.kind` of the model.
    pub kind: &'static str,
    /// The keys the model reads.
    pub keys: &'static [&'static Key],
    /// Builds the model from checked values (absent keys at their defaults); checks the
    /// model's own cross-key rules. The `initial.*` keys are read by
    /// [`crate::registry::build`], which calls this.
    pub build: fn(&Values) -> Result<Built, ParamError>,
}

impl Debug for ModelSpec {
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
#[derive(Debug)]
pub struct Built {
    /// The model.
    pub model: Model,
    /// Notes on given keys the model does not read.
    pub notes: Vec<String>,
}

impl Built {
    /// `robot`, with no notes.
    pub fn new(robot: impl Robot) -> Built {
        Built { model: Model::new(robot), notes: Vec::new() }
    }
}

/// A built robot of any kind. The analyses add their methods to it in their own files
/// (`run` in [`crate::analysis`], `steady` in [`crate::steady`], `orbit` in [`crate::orbit`],
/// ...); [`crate::registry`] adds the robot's own properties. Its `Debug` is the robot's.
///
/// It also holds where its runs start: at rest at `t = 0` unless [`Model::starting_at`] (the
/// `initial.*` keys, [`crate::registry::build`]) says otherwise.
pub struct Model {
    robot: Box<dyn Erased>,
    start: Option<Start>,
}

impl Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.robot.fmt(f)
    }
}

/// What a [`Model`] keeps of its robot's type: its kind, and the robot as [`Any`].
trait Erased: Debug + Send + Sync {
    fn kind(&self) -> &'static str;
    fn as_any(&self) -> &dyn Any;
}

impl<R: Robot> Erased for R {
    fn kind(&self) -> &'static str {
        R::KIND
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl Model {
    /// `robot`, type-erased.
    pub fn new(robot: impl Robot) -> Model {
        Model { robot: Box::new(robot), start: None }
    }

    /// The model with its runs starting at `start` (`None`: at rest at `t = 0`); the state is
    /// the caller's to check ([`Start::of`] does).
    pub fn starting_at(self, start: Option<Start>) -> Model {
        Model { start, ..self }
    }

    /// Where the model's runs start, if not at rest at `t = 0`.
    pub fn given_start(&self) -> Option<&Start> {
        self.start.as_ref()
    }

    /// `robot.kind` of the model.
    pub fn kind(&self) -> &'static str {
        self.robot.kind()
    }

    /// The robot, if it is of type `R`.
    pub fn downcast<R: Robot>(&self) -> Option<&R> {
        self.robot.as_any().downcast_ref::<R>()
    }
}

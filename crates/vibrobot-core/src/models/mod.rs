//! The robot models. Each is one file; [`Robot`] is what the rest of vibrobot needs of one.
//!
//! A new model: add its file here, implement [`crate::hybrid::HybridSystem`] and [`Robot`],
//! declare its keys and its [`ModelSpec`] in that file, and register it below: its `mod`
//! line and its entry in [`MODELS`].

pub mod centrifugal;
pub mod solenoid;

/// Every lumped model, in the order the docs list them.
pub static MODELS: &[&ModelSpec] = &[&centrifugal::SPEC, &solenoid::SPEC];

use crate::energy::{Power, Stored};
use crate::excitation::Excitation;
use crate::ground::Ground;
use crate::hybrid::HybridSystem;
use crate::registry::ModelSpec;
use crate::spec::Value;

/// The parameters of a lumped model that a multibody model of the same robot takes over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Counterpart {
    Centrifugal(centrifugal::CentrifugalParams),
    Solenoid(solenoid::SolenoidParams),
}

/// A lumped robot model: a hybrid system whose state starts with `x1, v1`.
pub trait Robot: HybridSystem + Sync {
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
    /// What a multibody model of the same robot takes over, where one exists.
    fn counterpart(&self) -> Option<Counterpart> {
        None
    }
}

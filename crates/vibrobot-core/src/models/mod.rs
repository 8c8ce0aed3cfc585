//! The robot models. Each is one file; [`Robot`] is what the rest of vibrobot needs of one.
//!
//! A new model: add its file here, implement [`crate::hybrid::HybridSystem`] and [`Robot`],
//! and register its scenario kind in `vibrobot-scenario`'s `registry.rs`.

pub mod centrifugal;
pub mod solenoid;

use crate::excitation::Excitation;
use crate::hybrid::HybridSystem;

/// A lumped robot model: a hybrid system whose state starts with `x1, v1`.
pub trait Robot: HybridSystem + Sync {
    /// Scenario `kind` of this model.
    const KIND: &'static str;
    /// The periodic excitation (its period sets averaging windows and step bounds).
    fn excitation(&self) -> &Excitation;
    /// State at rest at `t = 0`.
    fn rest_state(&self) -> Vec<f64>;
    /// Names of [`Self::relative_state`]'s components.
    fn relative_names(&self) -> &'static [&'static str];
    /// The components of `y` that repeat in a periodic motion (all but the drifting
    /// positions): the stroboscopic map works on these.
    fn relative_state(&self, y: &[f64]) -> Vec<f64>;
}

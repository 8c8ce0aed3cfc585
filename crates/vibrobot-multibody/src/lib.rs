//! # vibrobot-multibody
//!
//! The paper's robots as 3-D multibody systems on the rapier physics engine (the open
//! counterpart of the paper's SolidWorks Motion study): a frame on four wheels with
//! overrunning clutches, wheel–ground contact with friction, gravity, and either an
//! unbalanced rotor turning at constant speed about a horizontal axle or a solenoid plunger on
//! a prismatic joint with its return spring and one-sided buffer. It shows what the 1-D models
//! cannot: the rotor's vertical force, varying wheel loads, lift-off, wheel inertia.
//!
//! - [`params`]: geometry, inertias and the exciter;
//! - [`robot`]: the rapier world, the one-way clutches, the exciter forces, measurements;
//! - [`run`]: a run recorded as the lumped runs are, plus loads, slips and airborne time;
//! - [`scenario`]: the multibody model of a scenario file, and its `summary.json`;
//! - [`animation`]: an animated SVG side view.

#![warn(missing_docs)]

pub mod animation;
pub mod params;
pub mod robot;
pub mod run;
pub mod scenario;

pub use params::{Exciter, MultibodyError, MultibodyParams, RotorModel, GRAVITY};
pub use run::{simulate, simulate_within, MultibodyRun};

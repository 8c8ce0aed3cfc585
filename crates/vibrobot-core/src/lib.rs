//! # vibrobot-core
//!
//! Physics and numerics of vibration-driven robots, with no file I/O.
//!
//! The layers, bottom up:
//! - [`tableau`]: Butcher tableaux of DOPRI5 and DOP853, as data;
//! - [`stepper`]: one Runge–Kutta step, its error norm and its dense output;
//! - [`hybrid`]: what a hybrid system (modes, guards, jumps, breakpoints) provides;
//! - [`driver`]: step-size control, event location on the dense output, mode transitions,
//!   and the [`driver::Segment`] through which observers see each step;
//! - [`exact`]: the closed-form flow of models linear within each mode, with certified event
//!   location, feeding the same observers;
//! - [`ground`] (the laws [`ground::clutch`] and [`ground::coulomb`]), [`excitation`]: the
//!   pieces the robots share;
//! - [`spec`]: every parameter key with its unit, default, range and meaning;
//! - [`models`]: the paper's two robots, one file each;
//! - [`registry`]: the list of model specifications, and the interface of a built model;
//! - [`analysis`]: running a model and summarising its motion;
//! - [`energy`]: the energy balance of a run (input work, losses, stored energy);
//! - [`steady`]: transient length, steady mean speed and periodicity (stroboscopic map);
//! - [`sensitivity`], [`orbit`]: sensitivities through events, periodic orbits and their
//!   Floquet multipliers;
//! - [`reference`]: closed-form solutions used as oracles.

pub mod analysis;
pub mod driver;
pub mod energy;
pub mod error;
pub mod events;
pub mod exact;
pub mod excitation;
pub mod ground;
pub mod hybrid;
pub mod model;
pub mod models;
pub mod orbit;
pub mod power;
pub mod reference;
pub mod registry;
pub mod sensitivity;
pub mod spec;
pub mod steady;
pub mod stepper;
pub mod tableau;

/// The paper's ground law, where it always was.
pub use ground::clutch;

pub use analysis::{run, GroundSummary, RecordOptions, Run, Summary, Trajectory};
pub use driver::{simulate, Budget, Driver, Event, Observer, Options, Segment, Stats, StopReason};
pub use error::{ParamError, SimError};
pub use stepper::Method;

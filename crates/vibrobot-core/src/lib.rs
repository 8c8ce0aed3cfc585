//! # vibrobot-core
//!
//! Physics and numerics of vibration-driven robots, with no file I/O.
//!
//! The layers, bottom up; a module imports only from its own layer or those below:
//! 1. **The engine**, which knows no robot: [`tableau`] (Butcher tableaux of DOPRI5 and
//!    DOP853, as data), [`stepper`] (one Runge–Kutta step, its error norm and dense output),
//!    [`error`], [`events`] (event labels and their classes), [`hybrid`] (what a hybrid
//!    system provides: modes, guards, jumps, breakpoints), [`driver`] (step-size control,
//!    event location, mode transitions; [`simulate`], the step-at-a-time [`Driver`], the
//!    [`Budget`] that cancels a run), [`exact`] (the closed-form flow of models linear
//!    within each mode, with certified event location, feeding the same observers),
//!    [`sensitivity`] (variational equations through events).
//! 2. **The pieces robots share**: [`spec`] (every parameter key with its unit, default, range
//!    and meaning), [`chassis`] (the wheeled frame's keys, which the multibody model reads
//!    too), [`excitation`], [`ground`] (the laws [`ground::clutch`] and
//!    [`ground::coulomb`], lift-off and flight), [`power`] (the energy terms a model reports).
//! 3. **The model interface**, [`model`]: what a robot implements ([`model::Robot`]), its
//!    registration ([`model::ModelSpec`]) and the built, type-erased [`Model`]; [`initial`],
//!    where a run starts (the `initial.*` keys).
//! 4. **The models**, [`models`]: the paper's two robots, one folder each with their drives.
//! 5. **The registry**, [`registry`]: the list of model specifications and the one place that
//!    knows every robot type (`with_robot!`).
//! 6. **The analyses**, written once over every model, each adding its [`Model`] methods in its
//!    own file: [`analysis`] (a run and its summary, its extrema by [`extrema`]), [`energy`] (the energy balance),
//!    [`steady`] (transient, steady mean speed, periodicity), [`orbit`] (periodic orbits and
//!    their Floquet multipliers); and [`reference`](mod@reference), closed-form solutions used
//!    as oracles.
//!
//! ```
//! use vibrobot_core::{registry, spec::Values, Options, RecordOptions};
//!
//! // The paper's centrifugal robot at its defaults (6 Hz), one simulated second.
//! let model = (registry::model("centrifugal").unwrap().build)(&Values::new()).unwrap().model;
//! let record = RecordOptions { sample_hz: 1000.0, keep_samples: true, keep_events: true };
//! let run = model.run(1.0, &Options::default(), &record).unwrap();
//! assert_eq!(run.trajectory.t.len(), 1001);
//! assert!(run.summary.final_displacement_m > 0.0, "the clutch lets it move forward only");
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod chassis;
pub mod driver;
pub mod energy;
pub mod error;
pub mod events;
pub mod exact;
pub mod excitation;
pub mod extrema;
pub mod ground;
pub mod hybrid;
pub mod initial;
pub mod model;
pub mod models;
pub mod orbit;
pub mod power;
pub mod reference;
pub mod registry;
pub mod sensitivity;
pub mod solve;
pub mod spec;
pub mod steady;
pub mod stepper;
pub mod tableau;

/// The paper's ground law, where it always was.
pub use ground::clutch;

pub use analysis::{run, GroundSummary, RecordOptions, Run, Summary, Trajectory};
pub use driver::{Budget, Driver, Event, Observer, Options, Segment, Stats, StopReason};
pub use error::{ParamError, SimError};
pub use model::Model;
pub use solve::simulate;
pub use stepper::Method;

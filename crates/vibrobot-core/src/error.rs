//! Errors: a parameter outside its range ([`ParamError`]) and a run that cannot go on
//! ([`SimError`]). The engine's own failures (step size, step budget, chattering, overflow,
//! cancellation) are variants of [`SimError`]; a model's failure (a state its equations do not
//! cover, such as dry friction on a floor that carries no load) is [`SimError::Model`], with
//! the model's own words for it, so that the engine names no robot.

use std::fmt;

use thiserror::Error;

/// A parameter outside its valid range: the scenario key, the value and what it must be.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{key} = {value}: must be {expected}")]
pub struct ParamError {
    /// The scenario key (`robot.m1`, `excitation.frequency_hz`, ...).
    pub key: &'static str,
    /// The value, as given.
    pub value: String,
    /// The valid range, in words (`a finite number > 0`).
    pub expected: String,
}

impl ParamError {
    /// The error of `key = value`, which must be `expected`.
    pub fn new(key: &'static str, value: &dyn fmt::Display, expected: impl Into<String>) -> Self {
        ParamError { key, value: value.to_string(), expected: expected.into() }
    }
}

/// A state a model's equations do not cover, reported by the model (its event kind or
/// admissibility check): what happened, in words that name the way out.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelFault {
    /// Short name of the fault (`lift_off`, `magnetic_gap_closed`).
    pub name: &'static str,
    /// The quantity whose limit was reached, where there is one (lift-off: the normal load,
    /// N).
    pub value: Option<f64>,
    /// The whole message.
    pub message: String,
}

/// Why a run failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// The step size fell below its floor.
    #[error("step size {h:e} s too small at t = {t} s (tolerances too tight, or a singularity)")]
    StepSizeTooSmall {
        /// Time, s.
        t: f64,
        /// The step size, s.
        h: f64,
    },
    /// The step limit was reached.
    #[error("step limit of {max_steps} steps reached at t = {t} s (raise simulation.max_steps)")]
    TooManySteps {
        /// Time, s.
        t: f64,
        /// The limit.
        max_steps: u64,
    },
    /// Events of one guard too close together (Zeno behaviour).
    #[error(
        "chattering at t = {t} s: {events} events of guard `{guard}` within {window:e} s of each \
         other (Zeno behaviour; the model has no regularisation for it)"
    )]
    Chattering {
        /// Time, s.
        t: f64,
        /// The guard that keeps firing.
        guard: &'static str,
        /// Events of it in the window.
        events: u32,
        /// The window, s.
        window: f64,
    },
    /// A state component became NaN or infinite.
    #[error("state became non-finite at t = {t} s")]
    NonFinite {
        /// Time, s.
        t: f64,
    },
    /// A component or rate beyond what the error norm can represent.
    #[error(
        "{what} reached {value:e} at t = {t} s, beyond what the integrator can represent (|value| > \
         1e150): a parameter is implausibly large (a force amplitude, a stiffness) or a mass \
         implausibly small"
    )]
    Overflow {
        /// Time, s.
        t: f64,
        /// The component or rate, by name.
        what: String,
        /// Its value.
        value: f64,
    },
    /// An integrator option out of its range.
    #[error("invalid option: {option} = {value}: must be {expected}")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// Its value, as given.
        value: String,
        /// What it takes.
        expected: &'static str,
    },
    /// A solver the model cannot use: `option = value` is not available with `reason` (the
    /// scenario setting that rules it out, in words).
    #[error("{option} = {value}: not available with {reason}")]
    Unsupported {
        /// The option (`simulation.method`).
        option: &'static str,
        /// Its value (`exact`).
        value: &'static str,
        /// The setting that rules it out, in words.
        reason: String,
    },
    /// The exact solver could not decide a guard on a step.
    #[error(
        "the exact solver could not certify guard `{guard}` on the step from t = {t} s (its \
         bounds failed to exclude or isolate a crossing; use simulation.method = dop853)"
    )]
    Uncertified {
        /// Start of the step, s.
        t: f64,
        /// The guard.
        guard: &'static str,
    },
    /// The budget's cancel flag was set.
    #[error("run cancelled at t = {t} s")]
    Cancelled {
        /// Time reached, s.
        t: f64,
    },
    /// The budget's deadline passed.
    #[error("run stopped at t = {t} s: its wall-clock budget is spent")]
    OutOfTime {
        /// Time reached, s.
        t: f64,
    },
    /// The model cannot go on (a fault of the robot, not of the integrator).
    #[error("{}", fault.message)]
    Model {
        /// Time, s.
        t: f64,
        /// What happened.
        fault: ModelFault,
    },
}

impl SimError {
    /// The model's fault `name` at `t`, with `message` (which should name `t` and the way out).
    pub fn model(t: f64, name: &'static str, value: Option<f64>, message: String) -> SimError {
        SimError::Model { t, fault: ModelFault { name, value, message } }
    }

    /// The simulated time at which the run failed, where there is one.
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::StepSizeTooSmall { t, .. }
            | SimError::TooManySteps { t, .. }
            | SimError::Chattering { t, .. }
            | SimError::NonFinite { t }
            | SimError::Overflow { t, .. }
            | SimError::Cancelled { t }
            | SimError::OutOfTime { t }
            | SimError::Uncertified { t, .. }
            | SimError::Model { t, .. } => Some(*t),
            SimError::InvalidOption { .. } | SimError::Unsupported { .. } => None,
        }
    }
}

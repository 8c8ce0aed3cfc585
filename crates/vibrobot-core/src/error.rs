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
    #[error("step size {h:e} s too small at t = {t} s (tolerances too tight, or a singularity)")]
    StepSizeTooSmall { t: f64, h: f64 },
    #[error("step limit of {max_steps} steps reached at t = {t} s (raise simulation.max_steps)")]
    TooManySteps { t: f64, max_steps: u64 },
    #[error(
        "chattering at t = {t} s: {events} events of guard `{guard}` within {window:e} s of each \
         other (Zeno behaviour; the model has no regularisation for it)"
    )]
    Chattering { t: f64, guard: &'static str, events: u32, window: f64 },
    #[error("state became non-finite at t = {t} s")]
    NonFinite { t: f64 },
    #[error(
        "{what} reached {value:e} at t = {t} s, beyond what the integrator can represent (|value| > \
         1e150): a parameter is implausibly large (a force amplitude, a stiffness) or a mass \
         implausibly small"
    )]
    Overflow { t: f64, what: String, value: f64 },
    #[error("invalid option: {option} = {value}: must be {expected}")]
    InvalidOption { option: &'static str, value: String, expected: &'static str },
    /// A solver the model cannot use: `option = value` is not available with `reason` (the
    /// scenario setting that rules it out, in words).
    #[error("{option} = {value}: not available with {reason}")]
    Unsupported { option: &'static str, value: &'static str, reason: String },
    #[error(
        "the exact solver could not certify guard `{guard}` on the step from t = {t} s (its \
         bounds failed to exclude or isolate a crossing; use simulation.method = dop853)"
    )]
    Uncertified { t: f64, guard: &'static str },
    #[error("run cancelled at t = {t} s")]
    Cancelled { t: f64 },
    #[error("run stopped at t = {t} s: its wall-clock budget is spent")]
    OutOfTime { t: f64 },
    #[error("{}", fault.message)]
    Model { t: f64, fault: ModelFault },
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

//! Errors of model construction.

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
    pub fn new(key: &'static str, value: &dyn fmt::Display, expected: impl Into<String>) -> Self {
        ParamError { key, value: value.to_string(), expected: expected.into() }
    }
}

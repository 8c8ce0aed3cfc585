//! Errors of model construction.

use thiserror::Error;

/// A model parameter outside its valid range.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{param} = {value}: must be {expected}")]
pub struct ParamError {
    /// Parameter name as in the scenario file (`m1`, `frequency_hz`, ...).
    pub param: &'static str,
    pub value: f64,
    /// The valid range, in words.
    pub expected: &'static str,
}

/// Checks `value` (which must be finite) against `ok`.
pub fn check(param: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<(), ParamError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError { param, value, expected })
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(param: &'static str, value: f64) -> Result<(), ParamError> {
    check(param, value, value > 0.0, "a finite number > 0")
}

/// Checks that `value` is finite and not negative.
pub fn non_negative(param: &'static str, value: f64) -> Result<(), ParamError> {
    check(param, value, value >= 0.0, "a finite number >= 0")
}

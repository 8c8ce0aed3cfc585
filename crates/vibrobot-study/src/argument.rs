//! The arguments of a study as a user writes them (a grid's ranges, the bounds of an
//! optimisation or a fit, its objective and constraints, a shard of a sweep) and what is wrong
//! with one. The library's messages name an argument by what it is (``range
//! `excitation.frequency_hz=1:2:0`: N = 0 points; ...``); a front end names it by the argument
//! it came from, its own way (`--vary excitation.frequency_hz=1:2:0: ...`), from the error's
//! parts ([`ArgumentError::what`], its text and its flaw).

use thiserror::Error;
use vibrobot_scenario::ScenarioError;

/// What an argument is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Argument {
    /// A grid's range or list of values of one key (`key=START:STOP:N`, `key=a,b,c`).
    Range,
    /// The bounds of a varied key (`KEY=LO:HI`).
    Bounds,
    /// What an optimisation maximises or minimises (`max:FIELD`).
    Objective,
    /// A limit on a field (`FIELD<=V`).
    Constraint,
    /// A part of a sweep's grid (`I/N`).
    Shard,
}

impl Argument {
    /// The argument's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Argument::Range => "range",
            Argument::Bounds => "bounds",
            Argument::Objective => "objective",
            Argument::Constraint => "constraint",
            Argument::Shard => "shard",
        }
    }
}

/// An argument that cannot be read: what it is, its text as given and what is wrong with it.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("{} `{text}`: {flaw}", what.name())]
pub struct ArgumentError {
    /// What the argument is.
    pub what: Argument,
    /// The argument as given.
    pub text: String,
    /// What is wrong with it.
    pub flaw: Flaw,
}

impl ArgumentError {
    pub(crate) fn new(what: Argument, text: &str, flaw: Flaw) -> Self {
        ArgumentError { what, text: text.to_string(), flaw }
    }
}

/// What is wrong with an argument.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum Flaw {
    /// Not of the argument's form (the forms it takes).
    #[error("expected {0}")]
    Syntax(&'static str),
    /// A key that is not a scenario key (the name as given).
    #[error("no such key `{0}` (see `vibrobot keys`)")]
    UnknownKey(String),
    /// A varied key that takes neither a real number nor a count.
    #[error("`{key}` cannot be varied: it does not take a number (it takes {takes})")]
    NotNumeric {
        /// The key's path.
        key: String,
        /// What it takes, e.g. `one of …`.
        takes: String,
    },
    /// A value that is not a finite number (the text as given).
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A key given twice (the key).
    #[error("`{0}` is varied twice")]
    Duplicate(String),
    /// A range's point count `N` that is not a whole number of at least 1 (the text as given).
    #[error("N = {0} points; N must be a whole number of at least 1")]
    Count(String),
    /// A logarithmic range with an end at or below 0.
    #[error("a log scale needs START and STOP > 0 (got {start} and {stop})")]
    LogRange {
        /// The range's start.
        start: f64,
        /// The range's end.
        stop: f64,
    },
    /// Bounds with `LO >= HI`.
    #[error("the bounds are inverted or empty (LO = {lo} must be below HI = {hi})")]
    Inverted {
        /// The lower bound given.
        lo: f64,
        /// The upper bound given.
        hi: f64,
    },
    /// A bound the key's own range refuses.
    #[error(transparent)]
    OutOfRange(ScenarioError),
    /// An objective's or constraint's field that is no numeric column of `sweep.csv`.
    #[error("no field `{field}`; the numeric fields are {known}")]
    UnknownField {
        /// The field as given.
        field: String,
        /// The numeric fields, comma-separated.
        known: String,
    },
    /// A shard `I/N` with `I >= N` (or `N = 0`).
    #[error("shard index {index} must be below the shard count {count}")]
    ShardIndex {
        /// `I`.
        index: usize,
        /// `N`.
        count: usize,
    },
}

/// An error that may be about one argument: a front end names that argument its own way.
pub trait AboutArgument {
    /// The argument the error is about (`None`: it is about none).
    fn argument(&self) -> Option<&ArgumentError>;
}

impl AboutArgument for ArgumentError {
    fn argument(&self) -> Option<&ArgumentError> {
        Some(self)
    }
}

//! The study library's errors about an argument ([`vibrobot_study::ArgumentError`]) or a
//! setting ([`OptionError`]) in the command line's words: named by the flag they came from,
//! with the value as given (`--vary excitation.frequency_hz=1:2:0: N = 0 points; ...`,
//! `--state-tol 0: must be a finite number > 0`).

use vibrobot_study::{AboutArgument, Argument, OptionError};

/// The flag that gives an argument.
fn flag(what: Argument) -> &'static str {
    match what {
        Argument::Range | Argument::Bounds => "--vary",
        Argument::Objective => "--objective",
        Argument::Constraint => "--constraint",
        Argument::Shard => "--shard",
    }
}

/// `e` for the command line: an error about an argument names its flag.
pub fn flagged<E: AboutArgument + std::error::Error + Send + Sync + 'static>(e: E) -> anyhow::Error {
    match e.argument() {
        Some(a) => anyhow::anyhow!("{} {}: {}", flag(a.what), a.text, a.flaw),
        None => e.into(),
    }
}

/// A setting out of its range, named by its flag.
pub fn setting(e: OptionError) -> anyhow::Error {
    anyhow::anyhow!("--{} {}: must be {}", e.name.replace('_', "-"), e.value, e.expected)
}

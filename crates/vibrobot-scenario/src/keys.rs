//! Every scenario key: the scenario's own (which model, integrator, output, multibody
//! geometry), the keys of every registered model ([`vibrobot_core::registry::MODELS`]) and
//! the initial state's ([`vibrobot_core::initial`]: one key per state component of any model;
//! a key whose component the built model does not have is an error, not a note).
//!
//! [`all`] is the one list the key table (`vibrobot keys`, the guide's key page), unknown-key
//! rejection and `--set`/`--vary` checks read.

use std::sync::LazyLock;

use vibrobot_core::driver::MIN_RTOL;
use vibrobot_core::initial;
use vibrobot_core::registry::MODELS;
use vibrobot_core::spec::{DefaultValue, Domain, Key, Range};

/// The sections of a scenario file, in the order the table lists them.
pub const SECTIONS: [&str; 9] =
    ["robot", "ground", "excitation", "coil", "motor", "initial", "simulation", "output", "multibody"];

static KINDS: LazyLock<Vec<&'static str>> = LazyLock::new(|| MODELS.iter().map(|m| m.kind).collect());

/// `robot.kind`: one of the registered models.
pub static KIND: LazyLock<Key> = LazyLock::new(|| Key {
    path: "robot.kind",
    unit: "-",
    default: DefaultValue::Required,
    domain: Domain::Choice(&KINDS),
    meaning: "which robot model to run",
});

const fn key(
    path: &'static str,
    unit: &'static str,
    default: DefaultValue,
    domain: Domain,
    meaning: &'static str,
) -> Key {
    Key { path, unit, default, domain, meaning }
}
const fn real(
    path: &'static str,
    unit: &'static str,
    default: DefaultValue,
    range: Range,
    meaning: &'static str,
) -> Key {
    key(path, unit, default, Domain::Real(range), meaning)
}
const COUNT_FROM_1: Domain = Domain::Count { min: 1, max: u64::MAX };

/// Key `robot.model`.
pub const MODEL: Key = key(
    "robot.model",
    "-",
    DefaultValue::Word("lumped"),
    Domain::Choice(&["lumped", "multibody"]),
    "the paper's lumped equations, or the 3-D multibody model (vibrobot run and compare only)",
);
/// Key `simulation.t_end_s`.
pub const T_END: Key = real(
    "simulation.t_end_s",
    "s",
    DefaultValue::Real(1.0),
    Range::Positive,
    "simulated time, from the start at initial.t_s (default 0; at rest unless initial.* keys say otherwise)",
);
/// Key `simulation.method`.
pub const METHOD: Key = key(
    "simulation.method",
    "-",
    DefaultValue::Word("dop853"),
    Domain::Choice(&["dop853", "dopri5", "exact", "auto"]),
    "Runge-Kutta pair; exact: closed-form flows and certified events (models linear within each mode); auto: exact where it applies, dop853 elsewhere (summary.json's integrator.method says which ran)",
);
/// Key `simulation.rtol`.
pub const RTOL: Key = real(
    "simulation.rtol",
    "-",
    DefaultValue::Real(1e-9),
    Range::Interval { lo: MIN_RTOL, lo_open: false, hi: 0.1, hi_open: false },
    "relative tolerance (at least 10 machine epsilons)",
);
/// Key `simulation.atol`.
pub const ATOL: Key =
    real("simulation.atol", "m, m/s", DefaultValue::Real(1e-12), Range::Positive, "absolute tolerance");
/// Key `simulation.max_step_s`.
pub const MAX_STEP: Key = real(
    "simulation.max_step_s",
    "s",
    DefaultValue::Derived("T/4"),
    Range::Positive,
    "largest step (default: a quarter excitation period)",
);
/// Key `simulation.max_steps`.
pub const MAX_STEPS: Key = key(
    "simulation.max_steps",
    "-",
    DefaultValue::Count(10_000_000),
    COUNT_FROM_1,
    "hard cap on steps; exceeding it is an error",
);
/// Key `simulation.guard_samples`.
pub const GUARD_SAMPLES: Key = key(
    "simulation.guard_samples",
    "-",
    DefaultValue::Count(4),
    Domain::Count { min: 0, max: 64 },
    "interior points per step where guards are checked",
);
/// Key `output.sample_hz`.
pub const SAMPLE_HZ: Key = real(
    "output.sample_hz",
    "Hz",
    DefaultValue::Real(2000.0),
    Range::Positive,
    "rate of the uniform samples in timeseries.csv",
);
/// Key `output.title`.
pub const TITLE: Key =
    key("output.title", "-", DefaultValue::Derived("(from kind and f)"), Domain::Text, "figure title");
/// Key `output.max_bytes`.
pub const MAX_BYTES: Key = key(
    "output.max_bytes",
    "bytes",
    DefaultValue::Count(1_000_000_000),
    COUNT_FROM_1,
    "largest timeseries.csv a lumped run may write; a run that could exceed it is refused before it starts",
);

// The multibody model's chassis and numerics (`robot.model = "multibody"`); the chassis is the
// core's, which the centrifugal robot's planar body reads too.
pub use vibrobot_core::chassis::{EXCITER_HEIGHT, FRICTION, TRACK, WHEELBASE, WHEEL_MASS, WHEEL_RADIUS};
/// Key `multibody.time_step_s`.
pub const TIME_STEP: Key = real(
    "multibody.time_step_s",
    "s",
    DefaultValue::Real(1e-4),
    Range::Interval { lo: 0.0, lo_open: true, hi: 0.01, hi_open: false },
    "time step of the physics engine",
);
/// Key `multibody.solver_iterations`.
pub const SOLVER_ITERATIONS: Key = key(
    "multibody.solver_iterations",
    "-",
    DefaultValue::Count(4),
    COUNT_FROM_1,
    "constraint solver iterations per step",
);
/// Key `multibody.rotor`.
pub const ROTOR: Key = key(
    "multibody.rotor",
    "-",
    DefaultValue::Word("full"),
    Domain::Choice(&["full", "horizontal_force"]),
    "rotor bearing force with its vertical component, or the horizontal one only",
);

/// The scenario's own keys (not read by the models).
const OWN: [&Key; 20] = [
    &MODEL,
    &T_END,
    &METHOD,
    &RTOL,
    &ATOL,
    &MAX_STEP,
    &MAX_STEPS,
    &GUARD_SAMPLES,
    &SAMPLE_HZ,
    &TITLE,
    &MAX_BYTES,
    &WHEEL_RADIUS,
    &WHEEL_MASS,
    &WHEELBASE,
    &TRACK,
    &EXCITER_HEIGHT,
    &FRICTION,
    &TIME_STEP,
    &SOLVER_ITERATIONS,
    &ROTOR,
];

/// The multibody model's keys.
pub const MULTIBODY: [&Key; 9] = [
    &WHEEL_RADIUS,
    &WHEEL_MASS,
    &WHEELBASE,
    &TRACK,
    &EXCITER_HEIGHT,
    &FRICTION,
    &TIME_STEP,
    &SOLVER_ITERATIONS,
    &ROTOR,
];

static ALL: LazyLock<Vec<&'static Key>> = LazyLock::new(|| {
    let mut keys: Vec<&'static Key> = vec![&*KIND];
    let models = MODELS.iter().flat_map(|m| m.keys.iter().copied());
    for k in OWN.into_iter().chain(models).chain(initial::KEYS) {
        if !keys.iter().any(|o| o.path == k.path) {
            keys.push(k);
        }
    }
    // By section, in the order of first appearance within it: the scenario's own keys, then
    // the models' in registry order.
    let section =
        |k: &Key| SECTIONS.iter().position(|s| k.path.split('.').next() == Some(s)).unwrap_or(SECTIONS.len());
    keys.sort_by_key(|k| section(k));
    keys
});

/// Every key, by section.
pub fn all() -> &'static [&'static Key] {
    &ALL
}

/// The key at `path`.
pub fn find(path: &str) -> Option<&'static Key> {
    all().iter().copied().find(|k| k.path == path)
}

/// The names of the keys of `section`.
pub fn names_in(section: &str) -> Vec<&'static str> {
    all().iter().filter_map(|k| k.path.strip_prefix(section)?.strip_prefix('.')).collect()
}

/// Whether `key` is the scenario's own (read whatever the model; the `initial.*` keys are
/// checked against the state of the model built).
pub fn is_own(key: &Key) -> bool {
    key.path == KIND.path || OWN.iter().chain(&initial::KEYS).any(|k| k.path == key.path)
}

/// The key table as Markdown (`vibrobot keys`, and the guide's `docs/src/reference/keys.md`).
pub fn table() -> String {
    let mut out = String::from("| key | unit | default | valid range | meaning |\n|---|---|---|---|---|\n");
    for k in all() {
        out += &format!(
            "| `{}` | {} | {} | {} | {} |\n",
            k.path,
            k.unit,
            k.default_text(),
            k.domain.describe(),
            k.meaning
        );
    }
    out
}

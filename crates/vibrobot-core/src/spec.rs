//! Parameters as data: every key a model reads, with its unit, default, valid range and
//! meaning, in one place.
//!
//! A [`Key`] is the single source of truth for one scenario key (`robot.m1`): the scenario
//! layer derives its key table, unknown-key rejection and type checks from the keys, the models
//! validate against them, and studies set them as typed [`Value`]s. A model lists the keys it
//! reads in its [`crate::registry::ModelSpec`]; keys shared by several models (`robot.m1`,
//! `excitation.frequency_hz`, ...) are declared once, below.

use std::collections::BTreeMap;
use std::fmt;

use crate::error::ParamError;

/// A typed parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A real number.
    Real(f64),
    /// A whole number.
    Count(u64),
    /// `true` or `false`.
    Flag(bool),
    /// One of a key's choices.
    Word(&'static str),
    /// Free text.
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Count(n) => write!(f, "{n}"),
            Value::Flag(b) => write!(f, "{b}"),
            Value::Word(w) => f.write_str(w),
            Value::Text(t) => f.write_str(t),
        }
    }
}

/// The valid values of a real key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// Any finite number.
    Finite,
    /// `> 0`.
    Positive,
    /// `>= 0`.
    NonNegative,
    /// An interval; `open` ends exclude the bound.
    Interval {
        /// Lower bound.
        lo: f64,
        /// Whether the lower bound is excluded.
        lo_open: bool,
        /// Upper bound.
        hi: f64,
        /// Whether the upper bound is excluded.
        hi_open: bool,
    },
}

/// What kind of value a key takes, and which values are valid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Domain {
    /// A real number in the range.
    Real(Range),
    /// A whole number in `min ..= max`.
    Count {
        /// The smallest valid number.
        min: u64,
        /// The largest valid number.
        max: u64,
    },
    /// `true` or `false`.
    Flag,
    /// One word of a fixed list.
    Choice(&'static [&'static str]),
    /// Free text.
    Text,
}

/// A key's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DefaultValue {
    /// A real number.
    Real(f64),
    /// A whole number.
    Count(u64),
    /// `true` or `false`.
    Flag(bool),
    /// One of the key's choices.
    Word(&'static str),
    /// Computed from other keys (the text says how), or absent.
    Derived(&'static str),
    /// The key must be given.
    Required,
}

/// One scenario key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Key {
    /// `section.name`, as in the scenario file.
    pub path: &'static str,
    /// Its unit (`-`: none).
    pub unit: &'static str,
    /// Its value where absent.
    pub default: DefaultValue,
    /// What it takes.
    pub domain: Domain,
    /// One line.
    pub meaning: &'static str,
}

/// Short names of the keys figures plot, with the paper's symbols; [`Key::label`] falls back
/// on the first clause of a key's meaning for the others.
const SHORT_NAMES: &[(&str, &str)] = &[
    ("robot.m1", "body mass m₁"),
    ("robot.m2", "rotor or plunger mass m₂"),
    ("robot.r", "eccentricity r"),
    ("robot.k1", "return spring k₁"),
    ("robot.c1", "plunger damping c₁"),
    ("robot.k2", "buffer stiffness k₂"),
    ("robot.c2", "buffer damping c₂"),
    ("robot.delta0", "gap δ₀"),
    ("robot.rolling_resistance_n", "rolling resistance F_r"),
    ("robot.rolling_damping_n_s_m", "rolling damping c_r"),
    ("robot.contact_exponent", "Hunt–Crossley exponent n"),
    ("robot.contact_damping_s_m", "Hunt–Crossley damping λ"),
    ("excitation.frequency_hz", "frequency f"),
    ("excitation.amplitude_n", "force amplitude F₀"),
    ("excitation.duty", "duty cycle"),
    ("excitation.phase_rad", "phase φ₀"),
    ("ground.incline_deg", "incline α"),
    ("ground.mu_s", "static friction μ_s"),
    ("ground.mu_k", "kinetic friction μ_k"),
    ("ground.mu_s_back", "static friction backwards μ_s,back"),
    ("ground.mu_k_back", "kinetic friction backwards μ_k,back"),
    ("coil.voltage_v", "coil voltage U₀"),
    ("coil.resistance_ohm", "coil resistance R"),
    ("motor.stall_torque_nm", "stall torque T_s"),
    ("motor.no_load_speed_rad_s", "no-load speed Ω₀"),
    ("simulation.t_end_s", "simulated time"),
];

/// A number as the docs print it: plain strictly between 1e-4 and 1e6, scientific elsewhere.
fn doc_number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (a > 1e-4 && a < 1e6) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl Key {
    /// The key as an axis names it, in the figures' style `name, unit` (`gap δ₀, m`; no unit
    /// for a dimensionless key).
    pub fn label(&self) -> String {
        let name = SHORT_NAMES.iter().find(|(path, _)| *path == self.path).map_or_else(
            || {
                let clause = self.meaning.split([';', '(', ',']).next().unwrap_or(self.meaning).trim();
                if clause.is_empty() {
                    self.path.to_string()
                } else {
                    clause.to_string()
                }
            },
            |(_, name)| name.to_string(),
        );
        match self.unit {
            "-" | "" => name,
            unit => format!("{name}, {}", unit.replace("^2", "²")),
        }
    }
}

impl Range {
    /// The range in words, as the key table prints it (`> 0`, `(0, 1]`).
    pub fn describe(&self) -> String {
        match *self {
            Range::Finite => "finite".into(),
            Range::Positive => "> 0".into(),
            Range::NonNegative => ">= 0".into(),
            Range::Interval { lo, lo_open, hi, hi_open } => format!(
                "{}{}, {}{}",
                if lo_open { '(' } else { '[' },
                doc_number(lo),
                doc_number(hi),
                if hi_open { ')' } else { ']' }
            ),
        }
    }

    /// Whether `v` lies in the range (NaN and infinities never do).
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && match *self {
                Range::Finite => true,
                Range::Positive => v > 0.0,
                Range::NonNegative => v >= 0.0,
                Range::Interval { lo, lo_open, hi, hi_open } => {
                    (if lo_open { v > lo } else { v >= lo }) && (if hi_open { v < hi } else { v <= hi })
                }
            }
    }

    /// What a value must be, for error messages (`a finite number > 0`, `in (0, 1]`).
    pub fn expected(&self) -> String {
        match self {
            Range::Finite => "a finite number".into(),
            Range::Positive => "a finite number > 0".into(),
            Range::NonNegative => "a finite number >= 0".into(),
            Range::Interval { .. } => format!("in {}", self.describe()),
        }
    }
}

impl Domain {
    /// The valid values in words, as the key table prints them.
    pub fn describe(&self) -> String {
        match self {
            Domain::Real(r) => r.describe(),
            Domain::Count { min, max: u64::MAX } => format!(">= {min}"),
            Domain::Count { min, max } => format!("{min} to {max}"),
            Domain::Flag => "true, false".into(),
            Domain::Choice(words) => words.join(", "),
            Domain::Text => "any text".into(),
        }
    }
}

impl Key {
    /// The default as the key table prints it.
    pub fn default_text(&self) -> String {
        match self.default {
            DefaultValue::Real(v) => doc_number(v),
            DefaultValue::Count(n) => n.to_string(),
            DefaultValue::Flag(b) => b.to_string(),
            DefaultValue::Word(w) => w.into(),
            DefaultValue::Derived(text) => text.into(),
            DefaultValue::Required => "(required)".into(),
        }
    }

    /// The default as a value, where it is one.
    pub fn default_value(&self) -> Option<Value> {
        match self.default {
            DefaultValue::Real(v) => Some(Value::Real(v)),
            DefaultValue::Count(n) => Some(Value::Count(n)),
            DefaultValue::Flag(b) => Some(Value::Flag(b)),
            DefaultValue::Word(w) => Some(Value::Word(w)),
            DefaultValue::Derived(_) | DefaultValue::Required => None,
        }
    }

    /// Checks `value` against the key's domain: the value as stored (a choice's word resolved
    /// to its `'static` spelling), or what it must be.
    pub fn check(&'static self, value: Value) -> Result<Value, ParamError> {
        let bad = |v: &dyn fmt::Display, expected: String| Err(ParamError::new(self.path, v, expected));
        match (self.domain, value) {
            (Domain::Real(r), Value::Real(v)) => {
                if r.contains(v) {
                    Ok(Value::Real(v))
                } else {
                    bad(&v, r.expected())
                }
            }
            (Domain::Real(_), Value::Count(n)) => self.check(Value::Real(n as f64)),
            (Domain::Count { min, max }, Value::Count(n)) => {
                if n < min {
                    bad(&n, format!("at least {min}"))
                } else if n > max {
                    bad(&n, format!("at most {max}"))
                } else {
                    Ok(Value::Count(n))
                }
            }
            (Domain::Flag, Value::Flag(b)) => Ok(Value::Flag(b)),
            (Domain::Choice(words), Value::Word(w)) => match words.iter().find(|c| **c == w) {
                Some(c) => Ok(Value::Word(c)),
                None => bad(&w, format!("one of {}", words.join(", "))),
            },
            (Domain::Choice(words), Value::Text(t)) => match words.iter().find(|c| **c == t) {
                Some(c) => Ok(Value::Word(c)),
                None => bad(&t, format!("one of {}", words.join(", "))),
            },
            (Domain::Text, Value::Text(t)) => Ok(Value::Text(t)),
            (domain, other) => bad(&other, format!("{} ({})", domain.type_name(), domain.describe())),
        }
    }
}

impl Domain {
    /// The kind of value, in words.
    pub fn type_name(&self) -> &'static str {
        match self {
            Domain::Real(_) => "a number",
            Domain::Count { .. } => "a whole number",
            Domain::Flag => "true or false",
            Domain::Choice(_) => "a word",
            Domain::Text => "text",
        }
    }
}

/// The values given for a model, by key; absent keys take their defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Values {
    given: BTreeMap<&'static str, Value>,
}

impl Values {
    /// No values: every key at its default.
    pub fn new() -> Values {
        Values::default()
    }

    /// Sets `key` to `value` after checking it against the key's domain.
    pub fn set(&mut self, key: &'static Key, value: Value) -> Result<(), ParamError> {
        let value = key.check(value)?;
        self.given.insert(key.path, value);
        Ok(())
    }

    /// The value given for `key`, if any.
    pub fn given(&self, key: &Key) -> Option<&Value> {
        self.given.get(key.path)
    }

    /// Whether `key` was given.
    pub fn has(&self, key: &Key) -> bool {
        self.given.contains_key(key.path)
    }

    /// Every given value, in key order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &Value)> {
        self.given.iter().map(|(k, v)| (*k, v))
    }

    /// A real key's value: given, else its default (`None`: derived and not given).
    pub fn real_opt(&self, key: &Key) -> Option<f64> {
        match self.given(key).cloned().or_else(|| key.default_value()) {
            Some(Value::Real(v)) => Some(v),
            Some(Value::Count(n)) => Some(n as f64),
            _ => None,
        }
    }

    /// A real key's value, given or default.
    ///
    /// # Panics
    /// If the key is not real or has no default and was not given (a model's wiring error).
    pub fn real(&self, key: &Key) -> f64 {
        self.real_opt(key).unwrap_or_else(|| panic!("{} has no value", key.path))
    }

    /// A count key's value, given or default.
    pub fn count(&self, key: &Key) -> u64 {
        match self.given(key).cloned().or_else(|| key.default_value()) {
            Some(Value::Count(n)) => n,
            _ => panic!("{} is not a count", key.path),
        }
    }

    /// A choice key's word, given or default.
    pub fn word(&self, key: &Key) -> &'static str {
        match self.given(key).cloned().or_else(|| key.default_value()) {
            Some(Value::Word(w)) => w,
            _ => panic!("{} is not a choice", key.path),
        }
    }

    /// A flag key's value, given or default.
    pub fn flag(&self, key: &Key) -> bool {
        match self.given(key).cloned().or_else(|| key.default_value()) {
            Some(Value::Flag(b)) => b,
            _ => panic!("{} is not a flag", key.path),
        }
    }
}

/// Checks a real value against `key`'s range (for models built from plain parameter structs).
pub fn check_real(key: &'static Key, v: f64) -> Result<(), ParamError> {
    key.check(Value::Real(v)).map(|_| ())
}

/// A real key that has no default but must be given when `condition` holds (in words, for
/// the message).
pub fn required(v: &Values, key: &'static Key, condition: &str) -> Result<f64, ParamError> {
    v.real_opt(key).ok_or_else(|| ParamError::new(key.path, &"(missing)", format!("given when {condition}")))
}

/// `real_key!(NAME, "section.key", "unit", default, range, "meaning")`: a documented constant
/// of a real key.
macro_rules! real_key {
    ($name:ident, $path:literal, $unit:literal, $default:expr, $range:expr, $meaning:literal) => {
        #[doc = concat!("Key `", $path, "` (", $unit, "): ", $meaning, ".")]
        pub const $name: Key = Key {
            path: $path,
            unit: $unit,
            default: $default,
            domain: Domain::Real($range),
            meaning: $meaning,
        };
    };
}
pub(crate) use real_key;

// Keys shared by the robot models.
real_key!(M1, "robot.m1", "kg", DefaultValue::Real(1.05), Range::Positive, "body mass");
real_key!(
    M2,
    "robot.m2",
    "kg",
    DefaultValue::Real(0.1),
    Range::Positive,
    "rotor unbalanced mass (centrifugal) or plunger mass (solenoid)"
);
real_key!(
    R,
    "robot.r",
    "m",
    DefaultValue::Real(0.028),
    Range::Positive,
    "rotor eccentricity (centrifugal); solenoid: sets the default amplitude m2 r w^2"
);
real_key!(
    ROLLING_RESISTANCE,
    "robot.rolling_resistance_n",
    "N",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "Coulomb rolling resistance F_r against forward motion (not in the paper)"
);
real_key!(
    ROLLING_DAMPING,
    "robot.rolling_damping_n_s_m",
    "N s/m",
    DefaultValue::Real(0.0),
    Range::NonNegative,
    "viscous rolling resistance c_r v1 against forward motion (not in the paper)"
);
real_key!(
    FREQUENCY,
    "excitation.frequency_hz",
    "Hz",
    DefaultValue::Real(6.0),
    Range::Positive,
    "excitation (rotor or solenoid) frequency f"
);
/// Largest accepted `|phi0|`, rad. Beyond it an f64 cannot carry a phase usefully: the
/// reduction in [`crate::excitation::reduced_phase`] is off by `k (2 pi - TAU)`, `TAU` the f64 nearest `2 pi`, and `ulp(phi0)`
/// grows; at `1e6` rad both stay below `1.2e-10` rad. (At `1e17` rad, one ulp is 16 rad.)
pub const MAX_PHASE_RAD: f64 = 1e6;

real_key!(
    PHASE,
    "excitation.phase_rad",
    "rad",
    DefaultValue::Real(0.0),
    Range::Interval { lo: -MAX_PHASE_RAD, lo_open: false, hi: MAX_PHASE_RAD, hi_open: false },
    "phase phi0 of the force at t = 0 (taken modulo 2 pi)"
);
/// Key `robot.body`.
pub const BODY: Key = Key {
    path: "robot.body",
    unit: "-",
    default: DefaultValue::Word("point"),
    domain: Domain::Choice(&["point", "planar"]),
    meaning: "the lumped body: the paper's point mass, or a pitching planar frame on two axles with wheels (centrifugal robot at constant speed on the clutch law)",
};
real_key!(
    GRAZE_SPEED,
    "simulation.graze_speed_m_s",
    "m/s",
    DefaultValue::Real(1e-8),
    Range::NonNegative,
    "clutch touches whose backward speed would stay below this are grazes"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_read_and_check_as_documented() {
        assert_eq!(Range::Positive.describe(), "> 0");
        let duty = Range::Interval { lo: 0.0, lo_open: true, hi: 1.0, hi_open: false };
        assert_eq!(duty.describe(), "(0, 1]");
        assert!(duty.contains(1.0) && !duty.contains(0.0) && !duty.contains(f64::NAN));
        assert_eq!(duty.expected(), "in (0, 1]");
        let rtol = Range::Interval { lo: 2.2e-15, lo_open: false, hi: 0.1, hi_open: false };
        assert_eq!(rtol.describe(), "[2.2e-15, 0.1]");
        assert_eq!(Domain::Count { min: 1, max: u64::MAX }.describe(), ">= 1");
        assert_eq!(M1.default_text(), "1.05");
        assert_eq!(GRAZE_SPEED.default_text(), "1e-8");
    }

    #[test]
    fn labels_name_the_quantity_and_its_unit() {
        assert_eq!(FREQUENCY.label(), "frequency f, Hz");
        assert_eq!(M1.label(), "body mass m₁, kg");
        assert_eq!(ROLLING_DAMPING.label(), "rolling damping c_r, N s/m");
        // Without a short name: the first clause of the meaning.
        let key = Key {
            path: "test.length_m",
            unit: "kg m^2",
            default: DefaultValue::Required,
            domain: Domain::Real(Range::Finite),
            meaning: "a length (in a test); more",
        };
        assert_eq!(key.label(), "a length, kg m²");
    }

    #[test]
    fn values_are_checked_and_default() {
        let mut v = Values::new();
        assert_eq!(v.real(&M1), 1.05);
        let err = v.set(&M1, Value::Real(-1.0)).unwrap_err();
        assert_eq!(err.to_string(), "robot.m1 = -1: must be a finite number > 0");
        v.set(&M1, Value::Count(2)).unwrap();
        assert_eq!(v.real(&M1), 2.0);
        let err = v.set(&M1, Value::Text("heavy".into())).unwrap_err();
        assert_eq!(err.to_string(), "robot.m1 = heavy: must be a number (> 0)");
    }
}

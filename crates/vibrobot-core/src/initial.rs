//! The initial state of a run: the `initial.*` keys, one per state component of every model,
//! and the start time `initial.t_s`.
//!
//! A run starts at `(t0, y0)`: by default at rest ([`crate::model::Robot::rest_state`]) at
//! `t0 = 0`. Each `initial.*` key given replaces one component of the rest state (the others
//! keep their rest values), and `initial.t_s` the start time. The excitation is a function of
//! the absolute time (`F(t) = F0 cos(w t + phi0)`, its square and pulse waves, the coil's
//! voltage, the rotor angle `w t + phi0` of the constant-speed rotor), so a run that starts at
//! `t0` sees the forcing a run from `t = 0` sees at `t0`: a run continued from the final state
//! and time of another (`summary.json`'s `final_state_keys`) is that run's continuation. The
//! DC-motor's rotor angle `phi` is a state component: its default is `excitation.phase_rad`,
//! the angle at `t = 0`, and `initial.phi_rad` is the angle at `t0`.
//!
//! The checks: every value finite (the keys' ranges); a key whose component is not in the
//! state of the model built (`initial.i_a` without `excitation.source = "coil"`, `initial.y_m`
//! without `ground.flight`) is an error; and each robot refuses what its equations do not
//! cover ([`crate::model::Robot::check_start`]): a height below the floor, a coil current below
//! zero (the diode), a closed magnetic gap. A state inside the buffer contact is allowed for
//! both buffer laws (they are compliant laws without a thickness: any penetration has its
//! force), as is a state at which the clutch holds or not: the mode at `t0` follows from the
//! state by the model's `initial_mode` rule, as it does at rest.

use std::f64::consts::FRAC_PI_2;

use crate::error::ParamError;
use crate::model::Robot;
use crate::spec::{real_key, DefaultValue, Domain, Key, Range, Values};

/// Latest accepted start time, s: at `1e6` s one ulp of a time is `1.2e-10` s, still far
/// below any step or event tolerance (beyond, the clock itself would coarsen the run).
pub const MAX_START_S: f64 = 1e6;

real_key!(
    T0,
    "initial.t_s",
    "s",
    DefaultValue::Real(0.0),
    Range::Interval { lo: 0.0, lo_open: false, hi: MAX_START_S, hi_open: false },
    "time at the start of the run; the run covers [t0, t0 + simulation.t_end_s] and the excitation is that of a run from t = 0 at those times"
);
real_key!(
    X1,
    "initial.x1_m",
    "m",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "body displacement x1 at t0"
);
real_key!(
    V1,
    "initial.v1_m_s",
    "m/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "body speed v1 at t0 (the clutch holds or rolls as the state says)"
);
real_key!(
    X2,
    "initial.x2_m",
    "m",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "solenoid: plunger displacement x2 at t0 (in the buffer where x2 - x1 > robot.delta0: allowed)"
);
real_key!(
    V2,
    "initial.v2_m_s",
    "m/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "solenoid: plunger speed v2 at t0"
);
real_key!(
    I,
    "initial.i_a",
    "A",
    DefaultValue::Derived("rest: 0"),
    Range::NonNegative,
    "coil current i at t0 (excitation.source = coil; the diode keeps it >= 0; the magnetic gap coil.gap0_m + x2 - x1 must be open)"
);
real_key!(
    PHI,
    "initial.phi_rad",
    "rad",
    DefaultValue::Derived("excitation.phase_rad"),
    Range::Finite,
    "DC motor: rotor angle phi at t0 (excitation.source = motor)"
);
real_key!(
    OMEGA,
    "initial.omega_rad_s",
    "rad/s",
    DefaultValue::Derived("motor.start_speed_rad_s"),
    Range::Finite,
    "DC motor: rotor speed at t0 (excitation.source = motor)"
);
real_key!(
    Y,
    "initial.y_m",
    "m",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "height above the floor at t0 (ground.flight = true, >= 0; planar body: the centre of mass from its height at rest, both wheels on or above the floor)"
);
real_key!(
    VY,
    "initial.vy_m_s",
    "m/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "vertical speed at t0 (ground.flight = true, or the planar body)"
);
real_key!(
    PITCH,
    "initial.pitch_rad",
    "rad",
    DefaultValue::Derived("rest: 0"),
    Range::Interval { lo: -FRAC_PI_2, lo_open: true, hi: FRAC_PI_2, hi_open: true },
    "planar body: pitch at t0, nose up > 0"
);
real_key!(
    PITCH_RATE,
    "initial.pitch_rate_rad_s",
    "rad/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "planar body: pitch rate at t0"
);
real_key!(
    SPIN_FRONT,
    "initial.spin_front_rad_s",
    "rad/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "planar body: front wheels' spin at t0, forward > 0"
);
real_key!(
    SPIN_REAR,
    "initial.spin_rear_rad_s",
    "rad/s",
    DefaultValue::Derived("rest: 0"),
    Range::Finite,
    "planar body: rear wheels' spin at t0, forward > 0"
);

/// The key of each state component name of every model (the names of
/// [`crate::hybrid::HybridSystem::state_names`]).
pub const STATE_KEYS: [(&str, &Key); 13] = [
    ("x1", &X1),
    ("v1", &V1),
    ("x2", &X2),
    ("v2", &V2),
    ("i", &I),
    ("phi", &PHI),
    ("omega", &OMEGA),
    ("y", &Y),
    ("vy", &VY),
    ("pitch", &PITCH),
    ("pitch_rate", &PITCH_RATE),
    ("spin_front", &SPIN_FRONT),
    ("spin_rear", &SPIN_REAR),
];

/// Every `initial.*` key: the start time, then the state components.
pub static KEYS: [&Key; 14] =
    [&T0, &X1, &V1, &X2, &V2, &I, &PHI, &OMEGA, &Y, &VY, &PITCH, &PITCH_RATE, &SPIN_FRONT, &SPIN_REAR];

/// The `initial.*` key of the state component `name`.
///
/// # Panics
/// If a model names a component that has no key here (a test checks every model's names).
pub fn key_of(name: &str) -> &'static Key {
    STATE_KEYS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, k)| *k)
        .unwrap_or_else(|| panic!("state component {name} has no initial.* key"))
}

/// Where a run starts: the time and the state.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// Start time `t0`, s.
    pub t: f64,
    /// State at `t0`.
    pub y: Vec<f64>,
}

impl Start {
    /// At rest at `t = 0`.
    pub fn rest<R: Robot>(robot: &R) -> Start {
        Start { t: 0.0, y: robot.rest_state() }
    }

    /// The start of `v`'s `initial.*` keys for `robot` (`None`: none given, the run starts at
    /// rest at `t = 0`); an error names a key whose component `robot` does not have, or a
    /// state its equations do not cover ([`Robot::check_start`]).
    pub fn of<R: Robot>(robot: &R, v: &Values) -> Result<Option<Start>, ParamError> {
        let names = robot.state_names();
        let given: Vec<(&'static str, f64)> = v
            .iter()
            .filter(|(path, _)| path.starts_with("initial."))
            .map(|(p, _)| (p, v.real(key(p))))
            .collect();
        if given.is_empty() {
            return Ok(None);
        }
        for &(path, value) in &given {
            if path != T0.path && !names.iter().any(|n| key_of(n).path == path) {
                let own: Vec<&str> = names.iter().map(|n| key_of(n).path).collect();
                return Err(ParamError::new(
                    path,
                    &value,
                    format!(
                        "a component of this model's state ({} robot: {}, and {})",
                        R::KIND,
                        own.join(", "),
                        T0.path
                    ),
                ));
            }
        }
        let mut y = robot.rest_state();
        for (yi, name) in y.iter_mut().zip(names) {
            if let Some(x) = v.real_opt(key_of(name)) {
                *yi = x;
            }
        }
        let t = v.real(&T0);
        robot.check_start(t, &y).map_err(|flaw| {
            let key = key_of(names[flaw.index]);
            ParamError::new(key.path, &y[flaw.index], flaw.expected)
        })?;
        Ok(Some(Start { t, y }))
    }

    /// The `initial.*` keys and values that start a run here: `initial.t_s` and one key per
    /// component of `names` (the state's), e.g. a run's final time and state, to continue it.
    pub fn keys(&self, names: &[&str]) -> Vec<(&'static str, f64)> {
        let state = names.iter().zip(&self.y).map(|(n, v)| (key_of(n).path, *v));
        std::iter::once((T0.path, self.t)).chain(state).collect()
    }
}

/// The `initial.*` key at `path`.
fn key(path: &str) -> &'static Key {
    KEYS.iter().copied().find(|k| k.path == path).expect("a given initial.* path is a key")
}

/// What makes a state unfit to start a run: the component at fault and what it must be.
#[derive(Debug, Clone, PartialEq)]
pub struct StateFlaw {
    /// The index of the component in the state.
    pub index: usize,
    /// What it must be, in words (`>= 0 (above the floor)`).
    pub expected: String,
}

/// A height at index `index` that must not be below the floor (`y >= 0`).
pub fn above_floor(y: &[f64], index: usize) -> Result<(), StateFlaw> {
    if y[index] >= 0.0 {
        Ok(())
    } else {
        Err(StateFlaw { index, expected: ">= 0 (the height above the floor in flight)".into() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keys_are_named_after_their_components_with_units() {
        for (name, key) in STATE_KEYS {
            let unit = key.unit.replace('/', "_").to_lowercase();
            assert_eq!(key.path, format!("initial.{name}_{unit}"));
            assert_eq!(key_of(name), key);
        }
        assert!(KEYS.iter().all(|k| k.path.starts_with("initial.")));
        assert_eq!(KEYS.len(), STATE_KEYS.len() + 1);
    }
}

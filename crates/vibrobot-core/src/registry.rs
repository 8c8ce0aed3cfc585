//! The model registry: the list of model specifications, and the one place that knows every
//! robot type.
//!
//! [`MODELS`] lists the [`ModelSpec`]s (the scenario layer derives the key table, unknown-key
//! rejection and the notes on keys another model reads from it). `with_robot!` turns a
//! [`Model`] back into its concrete robot, so that an analysis written once over `R: Robot`
//! serves every model: each analysis module adds its [`Model`] methods with one line of it
//! (`with_robot!(self, r => steady_state(r, ...))`). A new robot is its folder under
//! [`crate::models`], its spec in [`MODELS`] (a new `robot.kind`) and its line in
//! `with_robot!`.

use crate::error::ParamError;
use crate::initial::Start;
use crate::model::Robot;
pub use crate::model::{Built, Model, ModelSpec};
use crate::models::centrifugal::planar::PlanarRobot;
use crate::models::centrifugal::{CentrifugalParams, CentrifugalRobot};
use crate::models::solenoid::{ContactLaw, SolenoidParams, SolenoidRobot};
use crate::models::{centrifugal, solenoid};
use crate::spec::{Value, Values};

/// Every lumped model, in the order the docs list them.
pub static MODELS: &[&ModelSpec] = &[&centrifugal::SPEC, &solenoid::SPEC];

/// The model registered as `kind`.
pub fn model(kind: &str) -> Option<&'static ModelSpec> {
    MODELS.iter().copied().find(|m| m.kind == kind)
}

/// `with_robot!(model, r => expr)`: `expr` with `r` the concrete robot of `model` (a
/// `&Model`), for every robot type.
macro_rules! with_robot {
    ($model:expr, $r:ident => $body:expr) => {{
        let model: &$crate::model::Model = $model;
        if let Some($r) = model.downcast::<$crate::models::centrifugal::CentrifugalRobot>() {
            $body
        } else if let Some($r) = model.downcast::<$crate::models::centrifugal::motor::MotorRobot>() {
            $body
        } else if let Some($r) = model.downcast::<$crate::models::centrifugal::planar::PlanarRobot>() {
            $body
        } else if let Some($r) = model.downcast::<$crate::models::solenoid::SolenoidRobot>() {
            $body
        } else if let Some($r) = model.downcast::<$crate::models::solenoid::coil::CoilSolenoidRobot>() {
            $body
        } else {
            unreachable!("{} is a robot missing from with_robot!", model.kind())
        }
    }};
}
pub(crate) use with_robot;

/// Builds `spec`'s model from `v` ([`ModelSpec::build`]) with its runs starting where the
/// `initial.*` keys of `v` say ([`Start::of`]: at rest at `t = 0` when none is given).
pub fn build(spec: &ModelSpec, v: &Values) -> Result<Built, ParamError> {
    let built = (spec.build)(v)?;
    let start = with_robot!(&built.model, r => Start::of(r, v))?;
    Ok(Built { model: built.model.starting_at(start), notes: built.notes })
}

/// The parameters of a lumped model that a multibody model of the same robot takes over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Counterpart {
    /// The centrifugal robot's.
    Centrifugal(CentrifugalParams),
    /// The solenoid robot's.
    Solenoid(SolenoidParams),
}

/// The robot's own properties.
impl Model {
    /// Names of the state components (time-series columns after `t`).
    pub fn state_names(&self) -> &'static [&'static str] {
        with_robot!(self, r => crate::hybrid::HybridSystem::state_names(r))
    }

    /// Names of the stroboscopic (relative) state components.
    pub fn relative_names(&self) -> &'static [&'static str] {
        with_robot!(self, r => r.relative_names())
    }

    /// The stroboscopic (relative) state of a full state.
    pub fn relative_state(&self, y: &[f64]) -> Vec<f64> {
        with_robot!(self, r => r.relative_state(y))
    }

    /// State at rest at `t = 0`.
    pub fn rest_state(&self) -> Vec<f64> {
        with_robot!(self, r => r.rest_state())
    }

    /// Where the model's runs start: the `initial.*` keys' time and state, else at rest at
    /// `t = 0`.
    pub fn start(&self) -> Start {
        self.given_start().cloned().unwrap_or_else(|| with_robot!(self, r => Start::rest(r)))
    }

    /// Excitation period, s.
    pub fn period(&self) -> f64 {
        with_robot!(self, r => r.excitation().period())
    }

    /// Default figure title.
    pub fn title(&self) -> String {
        with_robot!(self, r => r.title())
    }

    /// Resolved parameters with units in their names (`summary.json`).
    pub fn parameters(&self) -> Vec<(&'static str, Option<Value>)> {
        with_robot!(self, r => r.parameters())
    }

    /// Closed-form steady mean speed, where the model has one.
    pub fn reference_mean_speed(&self) -> Option<f64> {
        with_robot!(self, r => r.reference_mean_speed())
    }

    /// What a multibody model of the same robot takes over: the centrifugal robot at constant
    /// speed (on either body), the force-driven solenoid robot on the linear buffer (the
    /// multibody model has no Hunt–Crossley buffer).
    pub fn counterpart(&self) -> Option<Counterpart> {
        if let Some(r) = self.downcast::<CentrifugalRobot>() {
            return Some(Counterpart::Centrifugal(r.params));
        }
        if let Some(r) = self.downcast::<PlanarRobot>() {
            return Some(Counterpart::Centrifugal(r.params.centrifugal));
        }
        let r = self.downcast::<SolenoidRobot>()?;
        (r.params.contact_law == ContactLaw::Linear).then_some(Counterpart::Solenoid(r.params))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::Options;
    use crate::error::SimError;
    use crate::sensitivity::Parameter;

    #[test]
    fn every_model_builds_from_defaults_and_names_its_kind() {
        for spec in MODELS {
            let built = (spec.build)(&Values::new()).unwrap();
            assert_eq!(built.model.kind(), spec.kind);
            assert!(built.notes.is_empty());
            assert_eq!(&built.model.state_names()[..2], &["x1", "v1"]);
        }
        assert!(model("solenoid").is_some() && model("tank").is_none());
    }

    /// Every robot type a spec builds (each drive and body of each kind) is in `with_robot!`.
    #[test]
    fn every_drive_of_every_model_dispatches() {
        use crate::excitation::SOURCE;
        use crate::models::centrifugal::motor::{NO_LOAD_SPEED, ROTOR_INERTIA, STALL_TORQUE};
        use crate::models::solenoid::coil::{A, GAP0, L0, L_INF, RESISTANCE, VOLTAGE};
        use crate::spec::{Key, Value};
        let motor: &[(&'static Key, f64)] =
            &[(&STALL_TORQUE, 0.6), (&NO_LOAD_SPEED, 55.0), (&ROTOR_INERTIA, 5e-4)];
        let coil: &[(&'static Key, f64)] =
            &[(&VOLTAGE, 12.0), (&RESISTANCE, 40.0), (&L_INF, 0.03), (&L0, 0.2), (&A, 0.0015), (&GAP0, 0.01)];
        let cases = [
            ("centrifugal", "force", &[][..], "point"),
            ("centrifugal", "motor", motor, "point"),
            ("centrifugal", "force", &[], "planar"),
            ("solenoid", "force", &[], "point"),
            ("solenoid", "coil", coil, "point"),
        ];
        let mut types = std::collections::BTreeSet::new();
        for (kind, source, reals, body) in cases {
            let mut v = Values::new();
            v.set(&SOURCE, Value::Word(source)).unwrap();
            v.set(&crate::spec::BODY, Value::Word(body)).unwrap();
            for (key, x) in reals {
                v.set(key, Value::Real(*x)).unwrap();
            }
            let b = (model(kind).unwrap().build)(&v).map_err(|e| e.to_string()).unwrap();
            assert_eq!(b.model.state_names()[0], "x1", "{kind} with {source}");
            // Every component has its initial.* key, in the air too (a panic otherwise).
            v.set(&crate::ground::FLIGHT, Value::Flag(true)).unwrap();
            let flying = (model(kind).unwrap().build)(&v).map_err(|e| e.to_string()).unwrap().model;
            for name in b.model.state_names().iter().chain(flying.state_names()) {
                crate::initial::key_of(name);
            }
            types.insert(format!("{:?}", b.model).split([' ', '{', '(']).next().unwrap().to_string());
        }
        assert_eq!(types.len(), 5, "five robot types: {types:?}");
    }

    #[test]
    fn a_parameter_family_of_another_model_is_named() {
        let build = |kind| (model(kind).unwrap().build)(&Values::new()).unwrap().model;
        let (solenoid, centrifugal) = (build("solenoid"), build("centrifugal"));
        let rel = solenoid.relative_state(&[0.0; 4]);
        let other = Parameter { plus: &centrifugal, minus: &solenoid, h: 1e-6 };
        let err = solenoid.map_eval_with_parameters(&[other], &rel, 1, &Options::default()).unwrap_err();
        assert!(
            matches!(&err, SimError::InvalidOption { option: "parameter", value, .. } if value.contains("centrifugal")),
            "{err}"
        );
        let zero = Parameter { plus: &solenoid, minus: &solenoid, h: 0.0 };
        let err = solenoid.parameter_sensitivity(&[zero], 0.1, &Options::default()).unwrap_err();
        assert!(
            matches!(&err, SimError::InvalidOption { option: "parameter.h", value, .. } if value == "0"),
            "{err}"
        );
    }

    #[test]
    fn no_key_is_declared_twice_with_different_specs() {
        for a in MODELS.iter().flat_map(|m| m.keys) {
            for b in MODELS.iter().flat_map(|m| m.keys) {
                assert!(a.path != b.path || a == b, "{} declared twice", a.path);
            }
        }
    }
}

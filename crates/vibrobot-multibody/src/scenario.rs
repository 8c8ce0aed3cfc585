//! The multibody model of a scenario: the physics of its lumped counterpart, the
//! `[multibody]` keys, and what a run's `summary.json` says.

use serde_json::{json, Value as Json};
use vibrobot_core::models::centrifugal::planar::PITCH_INERTIA;
use vibrobot_core::models::solenoid::BODY_INERTIA;
use vibrobot_core::registry::Counterpart;
use vibrobot_core::spec::{BODY, ROLLING_DAMPING, ROLLING_RESISTANCE};
use vibrobot_scenario::keys::{MULTIBODY, ROTOR};
use vibrobot_scenario::output::motion_json;
use vibrobot_scenario::{Model, Scenario, ScenarioError};

use crate::params::{Exciter, MultibodyParams, RotorModel};
use crate::run::MultibodyRun;

/// The multibody parameters of `s`: the physics of its lumped model, the `[multibody]` keys,
/// and notes on what the multibody model does not use.
pub fn params(s: &Scenario) -> Result<(MultibodyParams, Vec<String>), ScenarioError> {
    let (lumped, mut notes) = Model::lumped_counterpart(s)?;
    if let Some((path, value)) = s.values.iter().find(|(path, _)| path.starts_with("initial.")) {
        return Err(ScenarioError::invalid(
            path,
            value,
            "applies to the lumped model only (the multibody model starts at rest at t = 0)",
        ));
    }
    // The lumped model's notes on the geometry keys are its own: the multibody model reads them.
    notes.retain(|n| !MULTIBODY.iter().any(|k| n.starts_with(&format!("{} is ignored", k.path))));
    let v = &s.values;
    for key in [&BODY, &PITCH_INERTIA].into_iter().filter(|k| v.has(k)) {
        notes.push(format!("{} is ignored by the multibody model (its frame is a box of mass m1)", key.path));
    }
    if v.has(&ROLLING_RESISTANCE) || v.has(&ROLLING_DAMPING) {
        notes.push(format!(
            "{} and {} are ignored by the multibody model",
            ROLLING_RESISTANCE.path, ROLLING_DAMPING.path
        ));
    }
    let (exciter, f, phase) = match lumped.counterpart() {
        Some(Counterpart::Centrifugal(p)) => {
            let rotor = match v.word(&ROTOR) {
                "horizontal_force" => RotorModel::HorizontalForce,
                _ => RotorModel::Full,
            };
            (Exciter::Centrifugal { m2: p.m2, r: p.r, rotor }, p.frequency_hz, p.phase_rad)
        }
        Some(Counterpart::Solenoid(p)) => {
            if v.has(&BODY_INERTIA) {
                notes.push(format!(
                    "{} is ignored: the multibody plunger is a body of its own",
                    BODY_INERTIA.path
                ));
            }
            (Exciter::solenoid(&p), p.frequency_hz, p.phase_rad)
        }
        None => {
            return Err(ScenarioError::invalid(
                "robot.model",
                "multibody",
                format!("has no {} robot", s.kind()),
            ))
        }
    };
    let mut p = MultibodyParams::with_geometry(exciter, f, v);
    p.phase_rad = phase;
    p.validate().map_err(|e| match e {
        crate::MultibodyError::Param(e) => e.into(),
        other => ScenarioError::invalid("multibody", "?", other.to_string()),
    })?;
    Ok((p, notes))
}

/// `summary.json` of a multibody run.
pub fn summary_json(p: &MultibodyParams, s: &Scenario, mb: &MultibodyRun) -> Json {
    let mut m = motion_json(&mb.run);
    m.insert("robot".into(), json!(s.kind()));
    m.insert("model".into(), json!("multibody"));
    m.insert(
        "parameters".into(),
        json!({
            "m1_kg": p.m1, "m2_kg": p.m2(), "frequency_hz": p.frequency_hz, "phase_rad": p.phase_rad,
            "wheel_radius_m": p.wheel_radius_m, "wheel_mass_kg": p.wheel_mass_kg, "wheelbase_m": p.wheelbase_m,
            "track_m": p.track_m, "exciter_height_m": p.exciter_height_m, "friction": p.friction,
            "exciter": format!("{:?}", p.exciter),
        }),
    );
    m.insert("airborne_fraction".into(), json!(mb.airborne_fraction));
    m.insert("max_backward_slip_rad".into(), json!(mb.max_backward_slip_rad));
    m.insert("wheel_inertia_factor".into(), json!(p.wheel_inertia_factor()));
    m.insert(
        "integrator".into(),
        json!({"engine": "rapier3d-f64 0.36", "time_step_s": p.time_step_s, "steps": mb.steps}),
    );
    Json::Object(m)
}

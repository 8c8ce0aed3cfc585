//! The server's bounds on what a request computes: steps, step size, samples of runs and
//! sweeps, keys the model reads; and the TOML of a run holds the user's keys only.

use crate::common::{call_json, refused, shipped, with};
use axum::http::StatusCode;
use serde_json::{json, Value};
use vibrobot_serve::Limits;

async fn refused_at(uri: &str, body: Value, key: &str) -> Value {
    let (status, out) = refused(Limits::default(), uri, "application/json", body.to_string()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{out}");
    assert_eq!(out["key"], key, "{out}");
    out
}

#[tokio::test]
async fn steps_and_step_size_are_bounded() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let out = refused_at(
        "/api/run",
        with(values.clone(), "simulation.max_steps", json!(1e18 as u64)),
        "simulation.max_steps",
    )
    .await;
    assert!(out["error"].as_str().unwrap().contains("at most 10000000"), "{out}");
    // 3 s in steps of 1e-9 s would be 3e9 steps.
    let out =
        refused_at("/api/run", with(values, "simulation.max_step_s", json!(1e-9)), "simulation.max_step_s")
            .await;
    assert!(out["error"].as_str().unwrap().contains("at least 3e-7"), "{out}");
}

#[tokio::test]
async fn a_sweep_is_bounded_in_samples_per_point_and_in_all() {
    let mut values = shipped("fig8_centrifugal_6hz_3s").await;
    values.insert("simulation.t_end_s".into(), json!(30.0));
    let sweep = |v: &serde_json::Map<String, Value>, points: u64| json!({ "scenario": v, "key": "excitation.frequency_hz", "from": 3.0, "to": 9.0, "points": points });
    let mut dense = values.clone();
    dense.insert("output.sample_hz".into(), json!(1.6e6));
    refused_at("/api/sweep", sweep(&dense, 2), "output.sample_hz").await;
    // 200 points of 60 001 samples.
    let out = refused_at("/api/sweep", sweep(&values, 200), "points").await;
    assert!(out["error"].as_str().unwrap().contains("at most 2000000"), "{out}");
}

#[tokio::test]
async fn a_sweep_key_the_model_does_not_read_is_refused() {
    let motor = shipped("centrifugal_motor_12v_gearmotor").await;
    let body =
        json!({ "scenario": motor, "key": "excitation.frequency_hz", "from": 3.0, "to": 9.0, "points": 3 });
    let out = refused_at("/api/sweep", body, "key").await;
    assert!(out["error"].as_str().unwrap().contains("excitation.frequency_hz"), "{out}");
}

#[tokio::test]
async fn the_keys_a_model_does_not_read_follow_its_source_and_law() {
    let unread = |out: &Value| -> Vec<String> {
        out["unread"].as_array().unwrap().iter().map(|k| k.as_str().unwrap().to_string()).collect()
    };
    let (status, out) =
        call_json("POST", "/api/keys", Some(json!({ "scenario": shipped("fig7_solenoid_6hz_3s").await })))
            .await;
    assert_eq!(status, StatusCode::OK, "{out}");
    let fig7 = unread(&out);
    for k in ["coil.voltage_v", "coil.gap0_m", "ground.mu_s", "robot.contact_exponent", "excitation.duty"] {
        assert!(fig7.contains(&k.to_string()), "{k} is not read by fig7: {fig7:?}");
    }
    for k in ["robot.m1", "excitation.frequency_hz", "excitation.amplitude_n", "robot.delta0"] {
        assert!(!fig7.contains(&k.to_string()), "{k} is read by fig7: {fig7:?}");
    }
    let (_, out) = call_json(
        "POST",
        "/api/keys",
        Some(json!({ "scenario": shipped("centrifugal_motor_12v_gearmotor").await })),
    )
    .await;
    let motor = unread(&out);
    assert!(motor.contains(&"excitation.frequency_hz".to_string()), "{motor:?}");
    assert!(!motor.contains(&"motor.stall_torque_nm".to_string()), "{motor:?}");
    // Under the coil the coil's keys are read; the clutch reads no friction coefficient,
    // derived ones (`mu_k_back = mu_k`) included.
    let mut coil = shipped("fig7_solenoid_6hz_3s").await;
    coil.insert("excitation.source".into(), json!("coil"));
    let (_, out) = call_json("POST", "/api/keys", Some(json!({ "scenario": coil }))).await;
    let coil = unread(&out);
    for k in ["ground.mu_s", "ground.mu_k", "ground.mu_s_back", "ground.mu_k_back"] {
        assert!(coil.contains(&k.to_string()), "{k} is not read on the clutch: {coil:?}");
    }
    assert!(!coil.iter().any(|k| k.starts_with("coil.")), "{coil:?}");
    // A run answers them too.
    let (_, run) =
        call_json("POST", "/api/run", Some(json!({ "scenario": shipped("fig7_solenoid_6hz_3s").await })))
            .await;
    assert_eq!(unread(&run), fig7);
}

#[tokio::test]
async fn the_toml_of_a_run_holds_only_the_keys_given() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) = call_json("POST", "/api/run", Some(json!({ "scenario": values }))).await;
    assert_eq!(status, StatusCode::OK);
    let toml = out["toml"].as_str().unwrap();
    assert!(!toml.contains("max_bytes"), "{toml}");
    assert_eq!(
        toml,
        vibrobot_scenario::Scenario::parse(
            include_str!("../../../../scenarios/fig7_solenoid_6hz_3s.toml"),
            "fig7",
            &[]
        )
        .unwrap()
        .to_toml()
    );
}

//! Every refusal and failure of the API is JSON `{"error", "key", "value"}` with its status.

use crate::common::{call_raw, refused, shipped, with};
use axum::http::StatusCode;
use serde_json::{json, Value};
use vibrobot_serve::Limits;

const JSON: &str = "application/json";

async fn run_refused(body: Value) -> (StatusCode, Value) {
    refused(Limits::default(), "/api/run", JSON, body.to_string()).await
}

async fn sweep_refused(body: Value) -> (StatusCode, Value) {
    refused(Limits::default(), "/api/sweep", JSON, body.to_string()).await
}

#[tokio::test]
async fn malformed_bodies_get_json_with_their_status() {
    let (status, out) = refused(Limits::default(), "/api/run", "text/plain", "{}".into()).await;
    assert_eq!(status, StatusCode::UNSUPPORTED_MEDIA_TYPE, "{out}");
    assert!(out["error"].as_str().unwrap().contains("text/plain"), "{out}");
    let (status, out) = refused(Limits::default(), "/api/run", JSON, "{\"scenario\": ".into()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{out}");
    let (status, _) = refused(Limits::default(), "/api/run", JSON, "[1, 2]".into()).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let small = Limits { max_body_bytes: 100, ..Limits::default() };
    let (status, out) =
        refused(small, "/api/run", JSON, format!("{{\"scenario\": \"{}\"}}", "x".repeat(200))).await;
    assert_eq!(status, StatusCode::PAYLOAD_TOO_LARGE, "{out}");
    let (status, out) = run_refused(json!({ "scenario": 3 })).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!((&out["key"], &out["value"]), (&json!("scenario"), &json!(3)));
}

#[tokio::test]
async fn an_unknown_route_or_method_gets_json() {
    for (method, uri, want) in
        [("GET", "/api/nope", StatusCode::NOT_FOUND), ("GET", "/api/run", StatusCode::METHOD_NOT_ALLOWED)]
    {
        let (status, bytes) = call_raw(Limits::default(), method, uri, JSON, String::new()).await;
        assert_eq!(status, want, "{method} {uri}");
        let out: Value = serde_json::from_slice(&bytes).expect("a JSON body");
        assert!(out["error"].as_str().unwrap().contains(uri), "{out}");
    }
}

#[tokio::test]
async fn an_unknown_top_level_field_is_refused() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) = run_refused(json!({ "scenario": values, "speed": 2 })).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{out}");
    assert_eq!((&out["key"], &out["value"]), (&json!("speed"), &json!(2)));
}

#[tokio::test]
async fn a_scenario_error_names_the_key_and_the_value_sent() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) = run_refused(with(values.clone(), "robot.m1", json!(-1.5))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!((&out["key"], &out["value"]), (&json!("robot.m1"), &json!(-1.5)));
    let (_, out) = run_refused(with(values.clone(), "robot.m1", json!("heavy"))).await;
    assert_eq!((&out["key"], &out["value"]), (&json!("robot.m1"), &json!("heavy")));
    // A required key not given: named, with no value.
    let (_, out) = run_refused(with(values, "excitation.source", json!("coil"))).await;
    assert_eq!((&out["key"], &out["value"]), (&json!("coil.voltage_v"), &json!(null)), "{out}");
}

/// A run length beyond the page's bound is answered with the bound (not with the samples it
/// would give); one too short for two samples is refused.
#[tokio::test]
async fn run_lengths_beyond_the_pages_bound_or_of_one_sample_are_refused() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    for (t_end, says) in [(1e308, "at most 30 s"), (0.0001, "one sample")] {
        let (status, out) = run_refused(with(values.clone(), "simulation.t_end_s", json!(t_end))).await;
        assert_eq!(status, StatusCode::BAD_REQUEST);
        assert_eq!((&out["key"], &out["value"]), (&json!("simulation.t_end_s"), &json!(t_end)), "{out}");
        assert!(out["error"].as_str().unwrap().contains(says), "{out}");
    }
}

#[tokio::test]
async fn a_failed_simulation_is_unprocessable() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) = run_refused(with(values, "simulation.max_steps", json!(10))).await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{out}");
    assert_eq!(out["key"], "simulation.max_steps", "{out}");
}

#[tokio::test]
async fn bad_sweep_fields_name_the_field() {
    let values = shipped("fig8_centrifugal_6hz_3s").await;
    let sweep = |points: Value, from: f64, to: f64| json!({ "scenario": values.clone(), "key": "excitation.frequency_hz", "from": from, "to": to, "points": points });
    for points in [json!(2.5), json!(-1), json!("ten")] {
        let (status, out) = sweep_refused(sweep(points.clone(), 3.0, 9.0)).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{out}");
        assert_eq!((&out["key"], &out["value"]), (&json!("points"), &points));
    }
    let (status, out) = sweep_refused(sweep(json!(10), 5.0, 5.0)).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(out["error"].as_str().unwrap().contains("nothing to sweep"), "{out}");
    let (status, out) = sweep_refused(sweep(json!(10), -1.0, 5.0)).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "a negative frequency: {out}");
    assert_eq!((&out["key"], &out["value"]), (&json!("from"), &json!(-1.0)));
}

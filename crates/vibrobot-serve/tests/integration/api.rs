//! The server's API, through its router (no socket) and, for concurrency and cancellation,
//! over a real loopback socket.

use crate::common::{call, call_json, http, shipped, spawn_server, with};
use axum::body::Body;
use axum::http::{Request, StatusCode};
use serde_json::{json, Value};
use tower::ServiceExt;
use vibrobot_core::Budget;
use vibrobot_scenario::Scenario;
use vibrobot_serve::{router, Limits};
use vibrobot_study::sweep::steady_point;
use vibrobot_study::StudyOptions;

#[tokio::test]
async fn the_page_and_its_files_are_served() {
    // Every file the page refers to.
    let page = include_str!("../../web/index.html");
    let mut files = vec![("/", "text/html")];
    for (attr, mime) in [("src=\"", "text/javascript"), ("href=\"", "text/css")] {
        for part in page.split(attr).skip(1) {
            files.push((part.split('"').next().unwrap(), mime));
        }
    }
    assert!(files.len() >= 6, "{files:?}");
    for (uri, mime) in files {
        let req = Request::builder().uri(uri).body(Body::empty()).unwrap();
        let resp = router(Limits::default()).oneshot(req).await.unwrap();
        assert_eq!(resp.status(), StatusCode::OK, "{uri}");
        assert!(resp.headers()["content-type"].to_str().unwrap().starts_with(mime), "{uri}");
    }
    let (status, _) = call("GET", "/../Cargo.toml", None).await;
    assert_eq!(status, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn models_list_every_registered_key_with_its_range() {
    let (status, models) = call_json("GET", "/api/models", None).await;
    assert_eq!(status, StatusCode::OK);
    for spec in vibrobot_core::registry::MODELS {
        let m = models.as_array().unwrap().iter().find(|m| m["kind"] == spec.kind).unwrap();
        let paths: Vec<&str> =
            m["keys"].as_array().unwrap().iter().map(|k| k["path"].as_str().unwrap()).collect();
        for k in spec.keys {
            assert!(paths.contains(&k.path), "{} lacks {}", spec.kind, k.path);
        }
    }
    let sol = models.as_array().unwrap().iter().find(|m| m["kind"] == "solenoid").unwrap();
    let f = sol["keys"].as_array().unwrap().iter().find(|k| k["path"] == "excitation.frequency_hz").unwrap();
    assert_eq!(f["unit"], "Hz");
    assert_eq!(f["domain"]["type"], "real");
    assert_eq!(f["domain"]["lo"], 0.0);
    assert_eq!(f["domain"]["lo_open"], true);
}

#[tokio::test]
async fn every_shipped_lumped_scenario_is_listed() {
    let (_, list) = call_json("GET", "/api/scenarios", None).await;
    let names: Vec<&str> = list.as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    for want in ["fig7_solenoid_6hz_3s", "fig8_centrifugal_6hz_3s", "solenoid_coil_12v"] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
}

#[tokio::test]
async fn a_run_answers_the_same_as_the_library_and_its_toml_runs_again() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) = call_json("POST", "/api/run", Some(json!({ "scenario": values }))).await;
    assert_eq!(status, StatusCode::OK, "{out}");
    // 3 s at 2000 Hz: 6001 samples of t, every state, a1.
    assert_eq!(out["series"]["t"].as_array().unwrap().len(), 6001);
    assert_eq!(out["states"], json!(["x1", "v1", "x2", "v2"]));
    assert!(!out["events"].as_array().unwrap().is_empty());
    let text = include_str!("../../../../scenarios/fig7_solenoid_6hz_3s.toml");
    let s = Scenario::parse(text, "fig7", &[]).unwrap();
    let (model, _) = vibrobot_scenario::Model::from_scenario(&s).unwrap();
    let lib = model.run_scenario(&s).unwrap();
    assert_eq!(out["summary"]["steady_mean_speed_m_s"], json!(lib.summary.steady_mean_speed_m_s));
    assert_eq!(out["summary"]["final_displacement_m"], json!(lib.summary.final_displacement_m));
    // The TOML download is a scenario `vibrobot run` accepts, with the same values.
    let again = Scenario::parse(out["toml"].as_str().unwrap(), "download", &[]).unwrap();
    assert_eq!(again.values.real(&vibrobot_scenario::keys::T_END), 3.0);
    assert_eq!(again.kind(), "solenoid");
}

#[tokio::test]
async fn the_frequency_changes_the_speed() {
    let values = shipped("fig8_centrifugal_6hz_3s").await;
    let speed = |v: &Value| v["summary"]["steady_mean_speed_m_s"].as_f64().unwrap();
    let (_, six) =
        call_json("POST", "/api/run", Some(with(values.clone(), "excitation.frequency_hz", json!(6.0))))
            .await;
    let (_, nine) =
        call_json("POST", "/api/run", Some(with(values, "excitation.frequency_hz", json!(9.0)))).await;
    assert_ne!(speed(&six), speed(&nine));
}

#[tokio::test]
async fn a_value_out_of_range_is_refused_naming_the_key_and_the_value() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) =
        call_json("POST", "/api/run", Some(with(values.clone(), "robot.m1", json!(-1.0)))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(out["key"], "robot.m1");
    assert!(out["error"].as_str().unwrap().contains("-1"), "{out}");
    let (status, out) =
        call_json("POST", "/api/run", Some(with(values.clone(), "robot.nope", json!(1.0)))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert!(out["error"].as_str().unwrap().contains("nope"), "{out}");
    let (status, out) = call_json("POST", "/api/run", Some(with(values, "robot.m1", json!([1])))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(out["key"], "robot.m1");
}

#[tokio::test]
async fn run_length_and_output_size_are_bounded() {
    let values = shipped("fig7_solenoid_6hz_3s").await;
    let (status, out) =
        call_json("POST", "/api/run", Some(with(values.clone(), "simulation.t_end_s", json!(31.0)))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(out["key"], "simulation.t_end_s");
    assert!(out["error"].as_str().unwrap().contains("31"), "{out}");
    let (status, out) =
        call_json("POST", "/api/run", Some(with(values.clone(), "output.max_bytes", json!(1u64 << 40))))
            .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(out["key"], "output.max_bytes");
    // 30 s at 1 MHz would be 3e7 rows of 6 numbers: refused before it runs, with the rate
    // the page allows.
    let mut big = values;
    big.insert("simulation.t_end_s".into(), json!(30.0));
    let (status, out) = call_json("POST", "/api/run", Some(with(big, "output.sample_hz", json!(1e6)))).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{out}");
    assert_eq!(out["key"], "output.sample_hz", "{out}");
    assert!(out["error"].as_str().unwrap().contains("at most 3333 Hz"), "{out}");
}

/// The sweep is `vibrobot sweep`'s: each point the steady state of the study crate, which for
/// this periodic motion is the speed a single run gives over the last half of its time.
#[tokio::test]
async fn a_sweep_gives_one_speed_per_point_as_the_study_and_single_runs_do() {
    let values = shipped("fig8_centrifugal_6hz_3s").await;
    let mut req = json!({ "scenario": values.clone(), "key": "excitation.frequency_hz", "from": 3.0, "to": 9.0, "points": 4 });
    let (status, out) = call_json("POST", "/api/sweep", Some(req.clone())).await;
    assert_eq!(status, StatusCode::OK, "{out}");
    let points = out["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(points[1]["x"], 5.0);
    let (_, five) =
        call_json("POST", "/api/run", Some(with(values, "excitation.frequency_hz", json!(5.0)))).await;
    let s = Scenario::parse(five["toml"].as_str().unwrap(), "5 Hz", &[]).unwrap();
    let steady = steady_point(&s, &StudyOptions::default(), &Budget::default()).unwrap().steady;
    assert_eq!(points[1]["steady_mean_speed_m_s"], steady.steady_mean_speed_m_s);
    let run = five["summary"]["steady_mean_speed_m_s"].as_f64().unwrap();
    assert!((run - steady.steady_mean_speed_m_s).abs() <= 1e-9 * run, "{run} against {steady:?}");
    req["points"] = json!(201);
    let (status, out) = call_json("POST", "/api/sweep", Some(req.clone())).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(out["key"], "points");
    req["points"] = json!(3);
    req["key"] = json!("robot.delta0");
    let (status, out) = call_json("POST", "/api/sweep", Some(req)).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "the centrifugal robot has no gap: {out}");
    assert_eq!(out["key"], "key");
}

#[tokio::test]
async fn the_csv_is_the_runs_timeseries() {
    let values = shipped("fig6_centrifugal_6hz_1s").await;
    let (status, body) = call("POST", "/api/csv", Some(json!({ "scenario": values }))).await;
    assert_eq!(status, StatusCode::OK);
    let text = String::from_utf8(body).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "t,x1,v1,a1");
    assert_eq!(lines.count(), 2001);
}

/// Eight requests at once over a socket, at different frequencies, each answered as if alone.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn concurrent_requests_get_their_own_answers() {
    let addr = spawn_server(Limits::default()).await;
    let values = shipped("fig8_centrifugal_6hz_3s").await;
    let post = |f: f64| {
        let body = with(values.clone(), "excitation.frequency_hz", json!(f)).to_string();
        tokio::spawn(async move {
            let (status, body) = http(addr, "/api/run", &[], &body).await;
            assert_eq!(status, 200, "{body}");
            body
        })
    };
    let freqs: Vec<f64> = (0..8).map(|i| 3.0 + i as f64).collect();
    let tasks: Vec<_> = freqs.iter().map(|f| post(*f)).collect();
    for (f, task) in freqs.iter().zip(tasks) {
        let together: Value = serde_json::from_str(&task.await.unwrap()).unwrap();
        let (_, alone) =
            call_json("POST", "/api/run", Some(with(values.clone(), "excitation.frequency_hz", json!(f))))
                .await;
        assert_eq!(together["summary"], alone["summary"], "f = {f}");
    }
}

//! `vibrobot optimize` and `vibrobot fit` from the command line: the files they write, the
//! fitted scenario that `vibrobot run` accepts, and errors that name the bad argument.

use crate::common::{ok, scenario, vibrobot};
use std::fs;

#[test]
fn optimize_writes_optimum_history_and_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("opt");
    let sc = scenario("solenoid_damped.toml");
    let o = out.to_str().unwrap();
    ok(&[
        "optimize",
        &sc,
        "--vary",
        "excitation.frequency_hz=3:6",
        "--objective",
        "max:steady_mean_speed_m_s",
        "--constraint",
        "max_accel_m_s2<=40",
        "--evaluations",
        "16",
        "--landscape",
        "5",
        "--out",
        o,
    ]);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("optimum.json")).unwrap()).unwrap();
    // The search's 16 and the polish's.
    let polished = json["polish"]["evaluations"].as_u64().unwrap();
    assert!(polished > 0, "{json}");
    assert_eq!(json["evaluations"], 16 + polished);
    assert!(json["polish"]["gradient"]["excitation.frequency_hz"].as_f64().is_some(), "{json}");
    assert!(json["best"]["excitation.frequency_hz"].as_f64().is_some(), "{json}");
    assert!(json["constraints"][0]["value"].as_f64().unwrap() <= 40.0);
    let history = fs::read_to_string(out.join("history.csv")).unwrap();
    assert!(history.starts_with(
        "evaluation,stage,restart,generation,excitation.frequency_hz,objective,max_accel_m_s2<=40,"
    ));
    assert_eq!(history.lines().count() as u64, 17 + polished);
    assert_eq!(history.lines().filter(|l| l.contains(",polish,")).count() as u64, polished);
    for f in ["convergence.png", "convergence.svg", "convergence-gap.png", "landscape.png", "landscape.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = vibrobot(&[
        "optimize",
        &sc,
        "--vary",
        "excitation.frequency_hz=6:3",
        "--objective",
        "max:steady_mean_speed_m_s",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr)
        .contains("--vary excitation.frequency_hz=6:3: the bounds are inverted"));
}

#[test]
fn fit_writes_parameters_a_runnable_scenario_and_an_overlay() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("solenoid_damped.toml");
    let run = tmp.path().join("run");
    ok(&[
        "run",
        &sc,
        "--set",
        "simulation.t_end_s=1",
        "--set",
        "output.sample_hz=100",
        "--out",
        run.to_str().unwrap(),
    ]);
    let trace = run.join("timeseries.csv");
    let out = tmp.path().join("fit");
    ok(&[
        "fit",
        &sc,
        "--data",
        trace.to_str().unwrap(),
        "--vary",
        "robot.c1=0.1:2",
        "--set",
        "robot.c1=1",
        "--set",
        "output.sample_hz=100",
        "--starts",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let c1 = json["parameters"][0]["value"].as_f64().unwrap();
    assert!((c1 - 0.5).abs() < 1e-6, "{json}");
    assert_eq!(json["columns"], serde_json::json!(["x1", "v1", "a1", "x2"]));
    assert!(out.join("fit.png").exists() && out.join("fit.svg").exists());
    ok(&[
        "run",
        out.join("fitted.toml").to_str().unwrap(),
        "--out",
        tmp.path().join("again").to_str().unwrap(),
    ]);
    let nan = tmp.path().join("nan.csv");
    fs::write(&nan, "t,x1\n0,0\n0.1,nan\n").unwrap();
    let bad = vibrobot(&["fit", &sc, "--data", nan.to_str().unwrap(), "--vary", "robot.c1=0.1:2"]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("row 2, column x1: `nan` is not a finite number"));
}

#[test]
fn fit_to_points_writes_each_point_and_names_a_bad_file() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("fig6_centrifugal_6hz_1s.toml");
    // The 1-s displacements of the printed scenario at 3 and 9 Hz (vibrobot reproduce:
    // 0.0369 and 0.1286 m) and its 6-Hz steady mean speed m2 r w / (m1 + m2) = 0.0918 m/s.
    let points = tmp.path().join("points.csv");
    fs::write(
        &points,
        "quantity,t_s,frequency_hz,value,tolerance,source\n\
         x1,1,3,0.0369,0.001,run at 3 Hz\n\
         x1,1,9,0.1286,0.001,run at 9 Hz\n\
         steady_mean_speed,,6,0.0918,0.001,closed form\n",
    )
    .unwrap();
    let out = tmp.path().join("fit");
    ok(&[
        "fit",
        &sc,
        "--points",
        points.to_str().unwrap(),
        "--vary",
        "robot.r=0.01:0.05",
        "--set",
        "robot.r=0.02",
        "--starts",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    let r = json["parameters"][0]["value"].as_f64().unwrap();
    assert!((r - 0.028).abs() < 2e-4, "{json}");
    assert_eq!(json["points"][2]["quantity"], "steady mean speed, 6 Hz");
    assert!(json["points"][0]["normalised_residual"].as_f64().unwrap().abs() < 1.0, "{json}");
    assert_eq!(json["dof"], 2);
    assert!(out.join("fit.png").exists() && out.join("fit.svg").exists());
    ok(&[
        "run",
        out.join("fitted.toml").to_str().unwrap(),
        "--out",
        tmp.path().join("again").to_str().unwrap(),
    ]);
    let bad = tmp.path().join("bad.csv");
    fs::write(&bad, "quantity,t_s,value,tolerance\nx1,1,0.03,0.001\nx1,2,0.05,0\n").unwrap();
    let refused = vibrobot(&["fit", &sc, "--points", bad.to_str().unwrap(), "--vary", "robot.r=0.01:0.05"]);
    assert!(!refused.status.success());
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.contains("bad.csv: row 2, tolerance = 0: must be > 0"), "{stderr}");
    let both = vibrobot(&[
        "fit",
        &sc,
        "--points",
        bad.to_str().unwrap(),
        "--data",
        bad.to_str().unwrap(),
        "--vary",
        "robot.r=0.01:0.05",
    ]);
    assert!(!both.status.success());
}

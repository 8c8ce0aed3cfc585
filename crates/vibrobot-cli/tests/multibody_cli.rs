//! `vibrobot run` with the multibody model, and `vibrobot compare`.
#![cfg(feature = "multibody")]

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

fn vibrobot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibrobot")).args(args).output().unwrap()
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name).to_string_lossy().into_owned()
}

#[test]
fn multibody_run_writes_the_lumped_files_and_more() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mb");
    let sc = scenario("fig7_solenoid_6hz_3s.toml");
    let o = vibrobot(&[
        "run",
        &sc,
        "--set",
        "robot.model=multibody",
        "--set",
        "simulation.t_end_s=0.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("robot.body_inertia is ignored"));
    let ts = fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(ts.starts_with(
        "t,x1,v1,a1,x2,v2,height,pitch,load_fl,load_fr,load_rl,load_rr,slip_fl,slip_fr,slip_rl,slip_rr\n"
    ));
    assert_eq!(ts.lines().count(), 1 + 1001, "2000 Hz samples over 0.5 s");
    let s: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["model"], "multibody");
    assert!(s["airborne_fraction"].as_f64().unwrap() >= 0.0);
    assert!(s["max_backward_slip_rad"].as_f64().unwrap() < 2e-5);
    for f in ["figure.png", "figure.svg", "animation.svg", "events.csv", "scenario.toml"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn compare_writes_table_figures_and_animations() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let o = vibrobot(&["compare", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = fs::read_to_string(out.join("compare.md")).unwrap();
    for case in ["centrifugal_3hz", "centrifugal_6hz", "centrifugal_9hz", "solenoid_6hz"] {
        assert_eq!(md.matches(&format!("| {case} |")).count(), 2, "{case}: lumped and multibody rows");
        assert!(
            out.join(format!("{case}.png")).exists() && out.join(format!("{case}_animation.svg")).exists()
        );
    }
    assert!(md.contains("## Why they differ"));
}

#[test]
fn multibody_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let sc = scenario("fig8_centrifugal_6hz_3s.toml");
    let cases: [(&[&str], &str); 5] = [
        (
            &["run", &sc, "--set", "robot.model=multibody", "--set", "multibody.time_step_s=0"],
            "multibody.time_step_s = 0: must be in (0, 0.01]",
        ),
        (&["run", &sc, "--set", "multibody.rotor=sideways"], "multibody.rotor: unknown variant `sideways`"),
        (
            &["steady", &sc, "--set", "robot.model=multibody"],
            "robot.model = multibody: runs in `vibrobot run` and `vibrobot compare` only",
        ),
        (&["compare", &sc, "--set", "robot.m1=-1"], "robot.m1 = -1: must be a finite number > 0"),
        (
            &["compare", &sc, "--set", "multibody.friction=0"],
            "multibody.friction = 0: must be a finite number > 0",
        ),
    ];
    for (args, message) in cases {
        let mut all = args.to_vec();
        all.extend(["--out", out.to_str().unwrap()]);
        let o = vibrobot(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(message), "{args:?}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn compare_one_scenario_above_lift_off() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("one");
    let sc = scenario("fig8_centrifugal_6hz_3s.toml");
    let o = vibrobot(&[
        "compare",
        &sc,
        "--set",
        "excitation.frequency_hz=12",
        "--set",
        "simulation.t_end_s=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = fs::read_to_string(out.join("compare.md")).unwrap();
    let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| fig8_centrifugal_6hz_3s |")).collect();
    assert_eq!(rows.len(), 2, "{md}");
    for r in &rows {
        assert_eq!(r.split('|').count(), 10, "eight columns: {r}");
        assert_eq!(r.split('|').nth(3).unwrap().trim(), "1", "duration column: {r}");
    }
    // 12 Hz is above the 10.4-Hz lift-off: the explanation says so, the table shows it.
    assert!(md.contains("at 12 Hz it hops"), "{md}");
    assert!(!rows[1].contains("airborne 0.0 %"), "{}", rows[1]);
    assert!(!md.contains("**Solenoid.**"), "no solenoid case, no solenoid paragraph");
    assert!(out.join("fig8_centrifugal_6hz_3s.png").exists());
}

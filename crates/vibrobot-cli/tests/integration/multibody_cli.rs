//! `vibrobot run` with the multibody model, and `vibrobot compare`.
#![cfg(feature = "multibody")]

use crate::common::{scenario, vibrobot};
use std::fs;
use std::path::Path;
use std::process::{Command, Output};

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
fn the_multibody_model_refuses_an_initial_state() {
    let sc = scenario("fig7_solenoid_6hz_3s.toml");
    let o = vibrobot(&["run", &sc, "--set", "robot.model=multibody", "--set", "initial.v1_m_s=0.1"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("initial.v1_m_s = 0.1: applies to the lumped model only"), "{err}");
}

#[test]
fn compare_writes_table_figures_and_animations() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cmp");
    let o = vibrobot(&["compare", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = fs::read_to_string(out.join("compare.md")).unwrap();
    for case in ["centrifugal_3hz", "centrifugal_6hz", "centrifugal_9hz", "solenoid_6hz"] {
        // None of the paper's cases lifts off: no row of the lumped robot with flight. The
        // centrifugal robot runs on the planar body too; the solenoid robot has none.
        let planar = case.starts_with("centrifugal");
        assert_eq!(
            md.matches(&format!("| {case} | lumped, planar |")).count(),
            usize::from(planar),
            "{case}"
        );
        assert_eq!(md.matches(&format!("| {case} |")).count(), 2 + usize::from(planar), "{case}: rows");
        assert!(!md.contains(&format!("| {case} | lumped, flight |")), "{case}");
        assert!(
            out.join(format!("{case}.png")).exists() && out.join(format!("{case}_animation.svg")).exists()
        );
    }
    assert!(md.contains("## Why they differ") && !md.contains("**Flight.**"));
    assert!(md.contains("## Across lift-off") && out.join("lift_off.png").exists());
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
    let models: Vec<&str> = rows.iter().map(|r| r.split('|').nth(2).unwrap().trim()).collect();
    // 12 Hz is above the 10.1-Hz lumped lift-off: the lumped robot with flight joins the table.
    assert_eq!(
        models,
        ["lumped", "lumped, flight", "lumped, planar", "multibody", "multibody, axle at centre"],
        "{md}"
    );
    for r in &rows {
        assert_eq!(r.split('|').count(), 11, "nine columns: {r}");
        assert_eq!(r.split('|').nth(3).unwrap().trim(), "1", "duration column: {r}");
    }
    let x: Vec<f64> = rows.iter().map(|r| r.split('|').nth(4).unwrap().trim().parse().unwrap()).collect();
    let gap = |a: f64, b: f64| (a / b - 1.0).abs();
    // The lumped robot with flight against the multibody one: measured -24.9 % (1 s; -28.8 %
    // over 3 s). Flight does not close the gap: the rotor force 30 mm above the frame's centre
    // pitches the multibody frame.
    assert!(gap(x[1], x[3]) > 0.2, "{md}");
    // With the axle at the centre (no pitching moment) the gap is 8.7 % (1 s; 5.3 % over 3 s),
    // below the 9.7 % by which the wheels' inertia alone separates the two on the floor
    // (`1 / 0.9113 - 1`): without pitching the hopping robot is no farther off than a rolling one.
    assert!(gap(x[1], x[4]) < 0.097, "{md}");
    // The planar body pitches and carries the wheels: +2.3 % (1 s; -2.4 % over 3 s).
    assert!(gap(x[2], x[3]) < 0.05, "{md}");
    assert!(md.contains("at 12 Hz it hops"), "{md}");
    assert!(rows[1].contains("airborne 52.4 %"), "{}", rows[1]);
    assert!(rows[2].contains("airborne 37.0 %"), "{}", rows[2]);
    assert!(!rows[3].contains("airborne 0.0 %"), "{}", rows[3]);
    assert!(!md.contains("**Solenoid.**"), "no solenoid case, no solenoid paragraph");
    assert!(out.join("fig8_centrifugal_6hz_3s.png").exists());
    // The sweep across lift-off: 9 to 14 Hz by 0.5 Hz, the figure beside it.
    let sweep: Vec<&str> = md
        .split("## Across lift-off")
        .nth(1)
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("| 1") || l.starts_with("| 9"))
        .collect();
    assert_eq!(sweep.len(), 11, "{md}");
    assert!(sweep[0].starts_with("| 9 |") && sweep[10].starts_with("| 14 |"), "{md}");
    assert!(out.join("lift_off.png").exists() && out.join("lift_off.svg").exists());
}

/// Whether `text` prints a number that rounds to zero with a minus sign (`-0.0000`, `-0.0 %`).
fn has_negative_zero(text: &str) -> bool {
    text.match_indices("-0.").any(|(i, _)| {
        let rest = &text[i + 3..];
        let zeros = rest.len() - rest.trim_start_matches('0').len();
        zeros > 0 && !rest[zeros..].starts_with(|c: char| c.is_ascii_digit())
    })
}

#[test]
fn negative_zero_is_recognised() {
    assert!(has_negative_zero("| -0.0000 … 0.2754 |") && has_negative_zero("(-0.0 %)"));
    assert!(!has_negative_zero("-0.0020 … 0.25") && !has_negative_zero("t-05, 1e-0.5"));
}

/// `script` runs a command under a pseudo-terminal, where a progress bar is drawn.
fn under_a_terminal(cwd: &Path, command: &str) -> Option<Output> {
    Command::new("script")
        .args(["-qec", command, "/dev/null"])
        .current_dir(cwd)
        .stdin(std::process::Stdio::null())
        .output()
        .ok()
}

#[test]
fn compare_of_a_file_with_overrides_shows_progress_and_its_own_folder() {
    let cwd = tempfile::tempdir().unwrap();
    let sc = scenario("fig6_centrifugal_9hz_1s.toml");
    let command = format!("{} compare {sc} --set excitation.phase_rad=0", env!("CARGO_BIN_EXE_vibrobot"));
    let Some(o) = under_a_terminal(cwd.path(), &command) else {
        eprintln!("no `script` on this machine: the progress bar is not checked");
        return;
    };
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{shown}");
    assert!(shown.contains("/68 runs  fig6_centrifugal_9hz_1s"), "no progress bar: {shown}");
    let dir = cwd.path().join("out/fig6_centrifugal_9hz_1s-compare+excitation.phase_rad=0");
    let md = fs::read_to_string(dir.join("compare.md")).unwrap();
    // The lumped robot's least speed is a round-off below zero.
    assert!(!has_negative_zero(&md), "{md}");
    assert!(!cwd.path().join("out/compare").exists(), "the paper cases' folder is not touched");
}

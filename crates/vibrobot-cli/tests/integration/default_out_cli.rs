//! Default output directories: a run with `--set` overrides never replaces the scenario
//! file's own output directory.

use crate::common::scenario;
use std::fs;
use std::path::Path;
use std::process::{Command, Output};

fn vibrobot(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibrobot")).current_dir(cwd).args(args).output().unwrap()
}

fn ok(cwd: &Path, args: &[&str]) -> String {
    let o = vibrobot(cwd, args);
    assert!(o.status.success(), "vibrobot {args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn frequency(summary: &Path) -> f64 {
    let s: serde_json::Value = serde_json::from_str(&fs::read_to_string(summary).unwrap()).unwrap();
    s["parameters"]["frequency_hz"].as_f64().unwrap()
}

#[test]
fn a_run_with_overrides_keeps_the_files_own_output() {
    let cwd = tempfile::tempdir().unwrap();
    let sc = scenario("fig6_centrifugal_3hz_1s.toml");
    ok(cwd.path(), &["run", &sc]);
    let own = cwd.path().join("out/fig6_centrifugal_3hz_1s");
    let printed = ok(cwd.path(), &["run", &sc, "--set", "excitation.frequency_hz=4"]);
    let other = cwd.path().join("out/fig6_centrifugal_3hz_1s+excitation.frequency_hz=4");
    assert!(printed.contains("wrote out/fig6_centrifugal_3hz_1s+excitation.frequency_hz=4"), "{printed}");
    assert_eq!(frequency(&own.join("summary.json")), 3.0, "the file's own run is kept");
    assert_eq!(frequency(&other.join("summary.json")), 4.0);
    // Two overrides name the directory in the order given.
    ok(cwd.path(), &["run", &sc, "--set", "excitation.frequency_hz=5", "--set", "simulation.t_end_s=0.5"]);
    assert!(cwd
        .path()
        .join("out/fig6_centrifugal_3hz_1s+excitation.frequency_hz=5+simulation.t_end_s=0.5")
        .is_dir());
    assert_eq!(frequency(&own.join("summary.json")), 3.0);
    assert_eq!(frequency(&other.join("summary.json")), 4.0);
}

#[test]
fn every_study_names_its_default_directory_after_the_overrides() {
    let cwd = tempfile::tempdir().unwrap();
    let c = scenario("fig6_centrifugal_3hz_1s.toml");
    let sol = scenario("solenoid_damped.toml");
    let points = scenario("points/paper_centrifugal.toml");
    // An override each run accepts (the centrifugal orbit needs two seconds to be periodic).
    let set = |dir: &str| {
        if dir.starts_with("solenoid") {
            "excitation.phase_rad=0"
        } else {
            "simulation.t_end_s=2"
        }
    };
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["steady", &c], "fig6_centrifugal_3hz_1s-steady"),
        (vec!["orbit", &c], "fig6_centrifugal_3hz_1s-orbit"),
        (vec!["sweep", &c, "--vary", "excitation.frequency_hz=3,4"], "fig6_centrifugal_3hz_1s-sweep"),
        (
            vec![
                "bifurcation",
                &sol,
                "--vary",
                "excitation.frequency_hz=4,5",
                "--skip",
                "2",
                "--samples",
                "2",
            ],
            "solenoid_damped-bifurcation",
        ),
        (vec!["continue", &sol, "--vary", "excitation.frequency_hz=4:4.2"], "solenoid_damped-continue"),
        (
            vec![
                "optimize",
                &c,
                "--vary",
                "excitation.frequency_hz=2:4",
                "--objective",
                "max:steady_mean_speed_m_s",
                "--evaluations",
                "12",
                "--polish",
                "0",
                "--landscape",
                "0",
            ],
            "fig6_centrifugal_3hz_1s-optimize",
        ),
        (
            vec!["fit", &c, "--points", &points, "--vary", "robot.r=0.01:0.04", "--starts", "1"],
            "fig6_centrifugal_3hz_1s-fit",
        ),
    ];
    for (args, dir) in cases {
        let with_set: Vec<&str> = args.iter().copied().chain(["--set", set(dir)]).collect();
        let printed = ok(cwd.path(), &with_set);
        let expected = format!("out/{dir}+{}", set(dir));
        assert!(cwd.path().join(&expected).is_dir(), "{args:?}: no {expected}; printed {printed}");
        assert!(!cwd.path().join("out").join(dir).exists(), "{args:?} wrote the file's own directory");
    }
}

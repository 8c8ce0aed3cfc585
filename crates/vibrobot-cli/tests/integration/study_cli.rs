//! `vibrobot steady`, `sweep`, `sweep merge` and `bifurcation` from the command line.

use crate::common::{ok, p, scenario, vibrobot};
use std::fs;
use std::path::PathBuf;
use std::process::Command;

#[test]
fn sweep_writes_table_manifest_and_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let sc = scenario("fig6_centrifugal_6hz_1s.toml");
    ok(&[
        "sweep",
        &sc,
        "--vary",
        "excitation.frequency_hz=2:20:10",
        "--set",
        "simulation.t_end_s=5",
        "--out",
        p(&out),
    ]);
    let text = fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 11);
    assert!(
        lines[0].starts_with("point,excitation.frequency_hz,steady_mean_speed_m_s,reference_mean_speed_m_s,")
    );
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        let (v, r): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        assert!((v - r).abs() / r < 1e-6, "{l}");
        assert_eq!(f[8], "period-1");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["points"], 10);
    assert_eq!(manifest["scenario_hash"].as_str().unwrap().len(), 64);
    assert!(out.join("sweep.png").exists() && out.join("sweep.svg").exists());
    // One thread or two: the same bytes.
    let one = tmp.path().join("one");
    ok(&[
        "sweep",
        &sc,
        "--vary",
        "excitation.frequency_hz=2:20:10",
        "--set",
        "simulation.t_end_s=5",
        "--threads",
        "1",
        "--out",
        p(&one),
    ]);
    assert_eq!(fs::read(one.join("sweep.csv")).unwrap(), text.as_bytes());
}

#[test]
fn shards_merge_into_the_unsharded_table() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("solenoid_damped.toml");
    let grid = [
        "--vary",
        "excitation.frequency_hz=4:10:5",
        "--vary",
        "robot.delta0=0.006,0.012",
        "--set",
        "simulation.t_end_s=15",
    ];
    let whole = tmp.path().join("whole");
    let mut args = vec!["sweep", &sc];
    args.extend(grid);
    ok(&[&args[..], &["--out", p(&whole)]].concat());
    let parts = tmp.path().join("parts");
    for i in 0..3 {
        let shard = format!("{i}/3");
        ok(&[&args[..], &["--shard", &shard, "--out", p(&parts)]].concat());
    }
    assert!(parts.join("part-0002-of-0003.json").exists());
    let merged = tmp.path().join("merged");
    ok(&["sweep", "merge", p(&parts), "--out", p(&merged)]);
    assert_eq!(fs::read(merged.join("sweep.csv")).unwrap(), fs::read(whole.join("sweep.csv")).unwrap());
    assert!(merged.join("sweep.png").exists(), "2-D map drawn");
    // A missing shard is refused, and nothing is written.
    fs::remove_file(parts.join("part-0001-of-0003.csv")).unwrap();
    let bad = tmp.path().join("bad");
    let out = vibrobot(&["sweep", "merge", p(&parts), "--out", p(&bad)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 1 of 3 is missing"));
    assert!(!bad.exists());
}

#[test]
fn steady_and_bifurcation_commands() {
    let tmp = tempfile::tempdir().unwrap();
    let st = tmp.path().join("st");
    let out = ok(&["steady", &scenario("solenoid_damped.toml"), "--out", p(&st)]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("period-2"));
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(st.join("steady.json")).unwrap()).unwrap();
    assert_eq!(json["periodicity"], "period-2");
    assert!(fs::read_to_string(st.join("strobe.csv")).unwrap().starts_with("t,v1,d,v2\n"));
    let bif = tmp.path().join("bif");
    ok(&[
        "bifurcation",
        &scenario("solenoid_damped.toml"),
        "--vary",
        "excitation.frequency_hz=5:7:3",
        "--skip",
        "100",
        "--samples",
        "8",
        "--continue",
        "--out",
        p(&bif),
    ]);
    let csv = fs::read_to_string(bif.join("bifurcation.csv")).unwrap();
    assert!(csv.starts_with("excitation.frequency_hz,sample,v1,d,v2,error\n"));
    assert_eq!(csv.lines().count(), 1 + 3 * 8);
    assert!(bif.join("bifurcation.png").exists() && bif.join("bifurcation.svg").exists());
}

fn rejects(args: &[&str], message: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir: PathBuf = tmp.path().join("out");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", p(&out_dir)]);
    let out = vibrobot(&all);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted {args:?}");
    assert!(err.contains(message), "{args:?}\n expected: {message}\n got: {err}");
    assert!(!out_dir.exists(), "{args:?} left output behind");
}

#[test]
fn bad_sweep_input_is_rejected() {
    let sc = scenario("fig6_centrifugal_6hz_1s.toml");
    let sc = sc.as_str();
    rejects(
        &["sweep", sc, "--vary", "excitation.frequency_hz=1:2:0"],
        "N = 0 points; N must be a whole number of at least 1",
    );
    rejects(
        &["sweep", sc, "--vary", "excitation.frequency_hz=0:2:5", "--log"],
        "a log scale needs START and STOP > 0 (got 0 and 2)",
    );
    rejects(&["sweep", sc, "--vary", "robot.mass=1:2:3"], "no such key `robot.mass`");
    rejects(&["sweep", sc, "--vary", "robot.m1=1:heavy:3"], "`heavy` is not a number");
    rejects(
        &["sweep", sc, "--vary", "robot.kind=1:2:3"],
        "robot.kind cannot be varied: it does not take a number",
    );
    rejects(
        &["sweep", sc, "--vary", "robot.m1=1:2:3", "--shard", "4/4"],
        "--shard 4/4: shard index 4 must be below the shard count 4",
    );
    rejects(&["sweep", sc, "--vary", "robot.m1=1:2:3", "--shard", "x"], "--shard x: expected I/N");
    rejects(&["sweep", sc], "needs at least one --vary");
    rejects(&["sweep", "missing.toml", "--vary", "robot.m1=1:2:3"], "cannot read scenario file missing.toml");
    rejects(&["sweep", "merge", "nowhere"], "cannot read nowhere.json");
    rejects(
        &["bifurcation", sc, "--vary", "excitation.frequency_hz=1:2:3", "--samples", "0"],
        "--samples 0: must be at least 1",
    );
}

/// An interrupted sweep writes the rows it finished. The signal comes after a wait that doubles
/// until at least one row had finished (on a busy machine the first row may take seconds), so
/// the test does not depend on the machine's speed.
#[test]
fn ctrl_c_keeps_the_finished_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("fig6_centrifugal_6hz_1s.toml");
    for (attempt, wait_ms) in [1500u64, 3000, 6000, 12000, 24000].into_iter().enumerate() {
        let out = tmp.path().join(format!("partial{attempt}"));
        let child = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
            .args([
                "sweep",
                &sc,
                "--vary",
                "excitation.frequency_hz=1:20:20000",
                "--set",
                "simulation.t_end_s=10",
                "--full",
            ])
            .args(["--out", p(&out)])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        let killed = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        let result = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&result.stderr);
        assert!(!result.status.success(), "an interrupted sweep exits non-zero");
        assert!(err.contains("interrupted after"), "{err}");
        let text = fs::read_to_string(out.join("sweep.csv")).unwrap();
        let rows = text.lines().count() - 1;
        assert!(rows < 20000, "{rows} rows: the sweep was not interrupted");
        let manifest: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
        assert_eq!(manifest["interrupted"], true);
        assert_eq!(manifest["rows"], rows);
        if rows > 0 {
            return;
        }
    }
    panic!("no row finished before any of the interrupts (the last after 24 s)");
}

#[test]
fn orbit_finds_the_period_three_orbit_and_its_multipliers() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("orbit");
    let sc = scenario("solenoid_damped.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
        .args(["orbit", &sc, "--set", "excitation.frequency_hz=10", "--set", "simulation.t_end_s=200"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("orbit.json")).unwrap()).unwrap();
    assert_eq!(j["period_multiple"], 3);
    assert_eq!(j["stability"], "stable");
    assert!((j["mean_speed_m_s"].as_f64().unwrap() - 0.0837004).abs() < 1e-7);
    let m0 = j["multipliers"][0]["modulus"].as_f64().unwrap();
    assert!((m0 - 0.730).abs() < 5e-4, "{m0}");
    assert!(out.join("orbit.png").exists() && out.join("orbit-phase.svg").exists());
    // A motion that is not periodic within the time limit needs --multiple.
    let bad = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
        .args(["orbit", &sc, "--set", "excitation.frequency_hz=10.5", "--set", "simulation.t_end_s=5"])
        .args(["--out", tmp.path().join("no").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("give --multiple n"));
}

/// `--shooting multiple` finds the 10 Hz period-3 orbit from the run's section states, and
/// with `--guess initial` the unstable period-1 orbit at 9 Hz seen as period 3 from a state
/// 10 % off it (no run first); a bad value names its flag.
#[test]
fn orbit_by_multiple_shooting_from_the_attractor_and_from_the_initial_state() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("solenoid_damped.toml");
    let run = |name: &str, args: &[&str]| {
        let out = tmp.path().join(name);
        let o = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
            .args(["orbit", &sc])
            .args(args)
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        (o, out)
    };
    let json = |out: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("orbit.json")).unwrap()).unwrap()
    };
    let at_10 = ["--set", "excitation.frequency_hz=10", "--set", "simulation.t_end_s=200", "--multiple", "3"];
    let (o, out) = run("multiple", &[&at_10[..], &["--shooting", "multiple"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Newton iterations of multiple shooting"));
    let j = json(&out);
    assert_eq!(j["shooting"], "multiple");
    assert_eq!(j["stability"], "stable");
    assert!((j["mean_speed_m_s"].as_f64().unwrap() - 0.0837004).abs() < 1e-7);
    let (o, out) = run("single", &at_10);
    assert!(o.status.success());
    assert_eq!(json(&out)["shooting"], "single");
    // The period-1 orbit at 9 Hz is (x1, v1, x2, v2) = (-0.0051346, 0.0771125, 0.0051346,
    // -0.0471653), multiplier -4.99; the start is each component 10 % off.
    let initial = [
        "--set",
        "excitation.frequency_hz=9",
        "--set",
        "initial.x1_m=-0.0056480",
        "--set",
        "initial.v1_m_s=0.069401",
        "--set",
        "initial.x2_m=0.0056480",
        "--set",
        "initial.v2_m_s=-0.042449",
    ];
    let (o, out) = run(
        "initial",
        &[&initial[..], &["--guess", "initial", "--multiple", "3", "--shooting", "multiple"]].concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j = json(&out);
    assert_eq!(j["stability"], "unstable");
    assert!(j["simulated_steady_mean_speed_m_s"].is_null());
    assert!((j["section_relative_state"]["v1"].as_f64().unwrap() - 0.0771125).abs() < 1e-6, "{j}");
    let m0 = j["multipliers"][0]["modulus"].as_f64().unwrap();
    assert!((m0 - 4.9868f64.powi(3)).abs() < 0.1, "{m0}");
    for (flag, value, words) in [
        ("--shooting", "double", "--shooting double: expected single or multiple"),
        ("--guess", "rest", "--guess rest: expected attractor or initial"),
    ] {
        let (o, _) = run("bad", &[flag, value]);
        assert!(!o.status.success());
        assert!(String::from_utf8_lossy(&o.stderr).contains(words), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn continue_follows_the_branch_and_labels_the_period_doubling() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("branch");
    let sc = scenario("solenoid_damped.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
        .args(["continue", &sc, "--vary", "excitation.frequency_hz=5.6:6", "--max-step", "0.05"])
        .args(["--set", "simulation.t_end_s=200", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    assert!(csv.starts_with("branch,excitation.frequency_hz,mean_speed_m_s,section_v1,section_d,section_v2,"));
    let doublings: Vec<&str> = csv.lines().filter(|l| l.ends_with(",period_doubling")).collect();
    // The period-1 branch's doubling, and the period-2 branch switched onto there, which
    // starts at the located doubling.
    assert_eq!(doublings.len(), 2, "{csv}");
    assert!(doublings[0].starts_with("period-1,"), "{}", doublings[0]);
    assert!(doublings[1].starts_with("period-2 from 5.83"), "{}", doublings[1]);
    assert!(csv.contains(",stable,") && csv.contains(",unstable,"));
    assert!(out.join("branch.png").exists());
    let bad = Command::new(env!("CARGO_BIN_EXE_vibrobot"))
        .args([
            "continue",
            &sc,
            "--vary",
            "excitation.frequency_hz=5.6",
            "--out",
            tmp.path().join("x").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("expected KEY=START:STOP"));
}

#[test]
fn continue_follows_period_doublings_in_two_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("curves");
    let sc = scenario("solenoid_damped.toml");
    let (f, gap) = ("excitation.frequency_hz=2:12", "robot.delta0=0.006:0.012");
    let o = ok(&["continue", &sc, "--vary", f, "--vary", gap, "--follow", "period-doubling"]
        .into_iter()
        .chain(["--underlay", "4", "--out", p(&out)])
        .collect::<Vec<_>>());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("2 period-doubling curve(s) from the period-1 branch"), "{text}");
    let csv = fs::read_to_string(out.join("curves.csv")).unwrap();
    assert!(csv.starts_with(
        "curve,excitation.frequency_hz,robot.delta0,section_v1,section_d,section_v2,multiplier_re,multiplier_im,\
         multiplier_distance,test_function,events,label\n"
    ));
    let at_gap: Vec<f64> = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some("0.009"))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(at_gap.len(), 2, "each curve starts at the scenario's gap: {csv}");
    assert!((at_gap[0] - 5.8306).abs() < 1e-4 && (at_gap[1] - 11.1858).abs() < 1e-4, "{at_gap:?}");
    assert!(out.join("curves.png").exists() && out.join("curves.svg").exists());
    // Bad input names the flag and value, and writes nothing.
    for (args, says) in [
        (
            vec!["--vary", f, "--vary", gap],
            "--vary: 2 ranges given; one, or two with --follow period-doubling",
        ),
        (
            vec!["--vary", f, "--follow", "period-doubling"],
            "--follow period-doubling: needs two --vary ranges",
        ),
        (vec!["--vary", f, "--vary", gap, "--follow", "folds"], "--follow folds: expected period-doubling"),
        (vec!["--vary", f, "--vary", "robot.delta0=0.01:0.01", "--follow", "period-doubling"], "is empty"),
        (
            vec!["--vary", f, "--vary", "robot.nope=1:2", "--follow", "period-doubling"],
            "no such key `robot.nope`",
        ),
        (
            vec!["--vary", f, "--vary", gap, "--follow", "period-doubling", "--max-step", "2"],
            "--max-step 2: must be",
        ),
    ] {
        let bad_out = tmp.path().join("bad");
        let o = vibrobot(&[&["continue", &sc][..], &args, &["--out", p(&bad_out)]].concat());
        assert!(!o.status.success());
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(says),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!bad_out.exists(), "{args:?} wrote {}", bad_out.display());
    }
}

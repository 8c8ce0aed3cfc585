//! The `vibrobot` binary on the shipped scenarios and on bad input.

use std::fs;
use std::path::Path;

use crate::common::{bin, ok, scenario_path};
use serde_json::Value;

struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn read_csv(path: &Path) -> Csv {
    let text = fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    Csv { header, rows }
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn every_shipped_scenario_runs_and_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let mut names: Vec<String> = fs::read_dir(scenario_path(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 7);
    for name in names {
        let out = tmp.path().join(&name);
        ok(&["run", scenario_path(&name).to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let s = summary(&out);
        let t_end = s["t_end_s"].as_f64().unwrap();
        let ts = read_csv(&out.join("timeseries.csv"));
        let solenoid = s["robot"] == "solenoid";
        let mut expect: Vec<&str> =
            if solenoid { vec!["t", "x1", "v1", "a1", "x2", "v2"] } else { vec!["t", "x1", "v1", "a1"] };
        // A coil adds its current, a motor the rotor's angle and speed, flight the height.
        let source = s["parameters"]["source"].as_str().unwrap_or("force");
        match source {
            "coil" => expect.push("i"),
            "motor" => expect.extend(["phi", "omega"]),
            _ => {}
        }
        let planar = s["parameters"]["body"] == "planar";
        if planar {
            expect.extend(["y", "vy", "pitch", "pitch_rate", "spin_front", "spin_rear"]);
        } else if s["parameters"]["flight"] == true {
            expect.extend(["y", "vy"]);
        }
        assert_eq!(ts.header, expect, "{name}");
        // Uniform samples at 2000 Hz from 0 to t_end inclusive.
        assert_eq!(ts.rows.len(), (t_end * 2000.0).round() as usize + 1, "{name}");
        let col = |c: usize| ts.rows.iter().map(move |r| r[c].parse::<f64>().unwrap());
        // The planar frame's centre can move back as it pitches; its clutches keep each wheel's
        // spin relative to the frame, `spin + pitch_rate`, from turning backward.
        if planar {
            let relative = |c| col(c).zip(col(7)).map(|(w, pitch_rate)| w + pitch_rate);
            assert!(relative(8).chain(relative(9)).all(|w| w >= -1e-12), "{name}: clutch invariant");
        } else if s["parameters"]["ground_law"] == "clutch" {
            assert!(col(2).all(|v| v >= -1e-15), "{name}: clutch invariant on every sample");
        } else {
            assert!(col(2).any(|v| v < 0.0), "{name}: dry friction lets the body slide back");
        }
        let x_last = col(1).next_back().unwrap();
        let x_end = s["final_displacement_m"].as_f64().unwrap();
        assert!((x_last - x_end).abs() < 1e-12, "{name}: last sample is the final state");
        let mean = s["mean_speed_m_s"].as_f64().unwrap();
        assert!((mean - x_end / t_end).abs() < 1e-15);
        for key in
            ["steady_mean_speed_m_s", "min_speed_m_s", "max_speed_m_s", "min_accel_m_s2", "max_accel_m_s2"]
        {
            assert!(s[key].is_f64(), "{name}: summary has {key}");
        }
        assert!(s["integrator"]["accepted_steps"].as_u64().unwrap() > 0);
        let ev = read_csv(&out.join("events.csv"));
        assert_eq!(&ev.header[..3], ["t", "kind", "guard"]);
        let counted: u64 = s["events"].as_object().unwrap().values().map(|v| v.as_u64().unwrap()).sum();
        assert_eq!(ev.rows.len() as u64, counted, "{name}: events.csv holds every counted event");
        for f in ["figure.png", "figure.svg", "energy.png", "energy.svg", "scenario.toml"] {
            assert!(out.join(f).metadata().unwrap().len() > 100, "{name}: {f}");
        }
        assert!(s["energy"]["relative_residual"].as_f64().unwrap() < 1e-7, "{name}: energy balance");
        // The closed form is the prescribed-speed rotor's on the flat under the clutch law (a
        // motor's speed is a state).
        let paper_ground = s["parameters"]["ground_law"] == "clutch" && s["parameters"]["incline_deg"] == 0.0;
        if !solenoid && !planar && source == "force" && paper_ground {
            let p = &s["parameters"];
            let (m1, m2, r, f) = (
                p["m1_kg"].as_f64().unwrap(),
                p["m2_kg"].as_f64().unwrap(),
                p["r_m"].as_f64().unwrap(),
                p["frequency_hz"].as_f64().unwrap(),
            );
            let exact = vibrobot_core::reference::centrifugal(m1, m2, r, f, t_end).0;
            assert!((x_end - exact).abs() / exact < 1e-7, "{name}: {x_end} vs closed form {exact}");
        }
    }
}

#[test]
fn set_overrides_a_value_and_output_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario_path("fig6_centrifugal_6hz_1s.toml");
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    for d in [&a, &b] {
        ok(&[
            "run",
            sc.to_str().unwrap(),
            "--set",
            "excitation.frequency_hz=9",
            "--out",
            d.to_str().unwrap(),
        ]);
    }
    assert_eq!(summary(&a)["parameters"]["frequency_hz"], 9.0);
    for f in ["timeseries.csv", "events.csv", "summary.json"] {
        assert_eq!(fs::read(a.join(f)).unwrap(), fs::read(b.join(f)).unwrap(), "{f} differs between runs");
    }
    // The resolved scenario written beside the data reproduces the run.
    let c = tmp.path().join("c");
    ok(&["run", a.join("scenario.toml").to_str().unwrap(), "--out", c.to_str().unwrap()]);
    assert_eq!(fs::read(a.join("timeseries.csv")).unwrap(), fs::read(c.join("timeseries.csv")).unwrap());
}

#[test]
fn reproduce_writes_figures_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("repro");
    ok(&["reproduce", "--out", out.to_str().unwrap()]);
    for f in ["fig5_solenoid", "fig6_centrifugal", "fig7_solenoid", "fig8_centrifugal", "speed_vs_frequency"]
    {
        assert!(out.join(format!("{f}.png")).exists() && out.join(format!("{f}.svg")).exists(), "{f}");
    }
    let report = fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| Fig. | quantity | paper's words | paper, SI | vibrobot |"));
    // The closed-form values appear in the table: 6 Hz acceleration +-m2 r w^2 / (m1 + m2).
    assert!(report.contains("-3.460 … 3.460 m/s²"), "{report}");
    assert!(report.contains("## Notes"));
    let fig6 = summary(&out.join("fig6_centrifugal_9hz_1s"));
    assert_eq!(fig6["parameters"]["frequency_hz"], 9.0);
    // The calibrated section comes after the printed-parameter report, which never mentions it.
    let (printed, calibrated) = report.split_once("\n## Calibrated").expect("a calibrated section");
    assert!(printed.contains("## Notes") && !printed.contains("alibrat"), "{printed}");
    assert!(calibrated.contains("### Centrifugal robot") && calibrated.contains("### Solenoid robot"));
    assert!(calibrated.contains("| `robot.r` | 0.028 | 0.001 … 0.05 |"), "{calibrated}");
    // No r, rolling damping or rolling resistance gives the ideal clutch a positive minimum speed.
    assert!(
        calibrated
            .contains("**No value in range reproduces:** points 6 (v1 min over 0.5–1 s, 6 Hz, best 10.00"),
        "{calibrated}"
    );
    for robot in ["centrifugal", "solenoid"] {
        let dir = out.join(format!("calibrated_{robot}"));
        for f in ["fit.json", "fitted.toml", "fit.png", "fit.svg"] {
            assert!(dir.join(f).exists(), "{robot}: {f}");
        }
    }
}

#[test]
fn keys_lists_every_key() {
    let out = ok(&["keys"]);
    let text = String::from_utf8(out.stdout).unwrap();
    for k in ["robot.kind", "robot.delta0", "excitation.duty", "simulation.rtol", "output.sample_hz"] {
        assert!(text.contains(&format!("`{k}`")), "{k}");
    }
}

/// Output into a pipe whose reader has gone ends the program by SIGPIPE, as it ends `cat`, not
/// by a panic in `print!`.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_program_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = bin().arg("keys").stdout(writer).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(13), "SIGPIPE: {:?}", out.status);
}

#[test]
fn help_shows_examples() {
    let out = ok(&["run", "--help"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Examples:") && text.contains("--set excitation.frequency_hz=9"));
}

/// Runs `vibrobot run` on bad input: must fail, say `message`, and leave `--out` untouched.
fn rejects(file: Option<&str>, sets: &[&str], message: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let path = match file {
        Some(text) => {
            let p = tmp.path().join("bad.toml");
            fs::write(&p, text).unwrap();
            p
        }
        None => tmp.path().join("missing.toml"),
    };
    let out_dir = tmp.path().join("out");
    let mut args = vec!["run".to_string(), path.to_string_lossy().into_owned()];
    for s in sets {
        args.push("--set".into());
        args.push(s.to_string());
    }
    args.push("--out".into());
    args.push(out_dir.to_string_lossy().into_owned());
    let out = bin().args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "accepted: {args:?}");
    assert!(stderr.contains(message), "for {args:?}\n expected: {message}\n got: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one clear message: {stderr}");
    assert!(!out_dir.exists(), "no output directory after an error");
    let leftovers: Vec<_> = fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(leftovers.len() <= 1, "nothing half-written: {leftovers:?}");
}

const OK: &str = "[robot]\nkind = \"centrifugal\"\n";

#[test]
fn bad_input_is_rejected_with_a_clear_message() {
    rejects(None, &[], "cannot read scenario file");
    rejects(Some("[robot\nkind = \"centrifugal\"\n"), &[], "TOML syntax error: invalid table header");
    rejects(Some("[robot]\nkind = \"centrifugal\"\nmass = 2\n"), &[], "robot.mass: unknown field `mass`");
    rejects(Some("[robot]\nkind = \"centrifugal\"\n[extra]\n"), &[], "extra: unknown field `extra`");
    rejects(
        Some("[robot]\nkind = \"centrifugal\"\nm1 = \"heavy\"\n"),
        &[],
        "robot.m1: invalid type: string \"heavy\", expected f64",
    );
    rejects(Some("[robot]\nkind = \"tank\"\n"), &[], "robot.kind: unknown variant `tank`");
    rejects(Some("[robot]\nm1 = 1.0\n"), &[], "robot: missing field `kind`");
    rejects(
        Some("[robot]\nkind = \"centrifugal\"\nm1 = -1.0\n"),
        &[],
        "robot.m1 = -1: must be a finite number > 0",
    );
    rejects(
        Some("[robot]\nkind = \"solenoid\"\nm2 = 0.0\n"),
        &[],
        "robot.m2 = 0: must be a finite number > 0",
    );
    rejects(
        Some("[robot]\nkind = \"centrifugal\"\nr = nan\n"),
        &[],
        "robot.r = NaN: must be a finite number > 0",
    );
    rejects(Some(OK), &["robot.m1=inf"], "robot.m1 = inf: must be a finite number > 0");
    rejects(
        Some(OK),
        &["excitation.frequency_hz=0"],
        "excitation.frequency_hz = 0: must be a finite number > 0",
    );
    rejects(
        Some(OK),
        &["excitation.frequency_hz=-6"],
        "excitation.frequency_hz = -6: must be a finite number > 0",
    );
    rejects(Some(OK), &["simulation.t_end_s=0"], "simulation.t_end_s = 0: must be a finite number > 0");
    rejects(Some(OK), &["simulation.t_end_s=-1"], "simulation.t_end_s = -1: must be a finite number > 0");
    rejects(Some(OK), &["simulation.rtol=0"], "simulation.rtol = 0: must be in [2.2e-15, 0.1]");
    rejects(Some(OK), &["simulation.method=rk4"], "simulation.method: unknown variant `rk4`");
    rejects(
        Some(OK),
        &["simulation.rtol=1e-16"],
        "simulation.rtol = 0.0000000000000001: must be in [2.2e-15, 0.1]",
    );
    rejects(
        Some(OK),
        &["excitation.phase_rad=1e17"],
        "excitation.phase_rad = 100000000000000000: must be in [-1e6, 1e6]",
    );
    rejects(
        Some("[robot]\nkind = \"solenoid\"\n"),
        &["excitation.amplitude_n=1e300"],
        "the rate of v1 reached 8.695652173913043e299 at t = 0 s, beyond what the integrator can represent",
    );
    let sol = "[robot]\nkind = \"solenoid\"\n[excitation]\nwaveform = \"square\"\n";
    rejects(Some(sol), &["excitation.duty=0"], "excitation.duty = 0: must be in (0, 1]");
    rejects(Some(sol), &["excitation.duty=1.5"], "excitation.duty = 1.5: must be in (0, 1]");
    rejects(
        Some(OK),
        &["excitation.waveform=square"],
        "excitation.waveform = square: must be harmonic for the centrifugal robot",
    );
    rejects(Some(OK), &["robot.mass=2"], "--set robot.mass=2: no such key `robot.mass`");
    rejects(Some(OK), &["frequency=2"], "--set frequency=2: no such key `frequency`");
    rejects(Some(OK), &["excitation.frequency_hz"], "--set excitation.frequency_hz: expected key.path=value");
    rejects(
        Some(OK),
        &["excitation.frequency_hz=fast"],
        "excitation.frequency_hz: invalid type: string \"fast\", expected f64",
    );
}

#[test]
fn a_failed_run_leaves_an_existing_output_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("keep");
    let sc = scenario_path("fig6_centrifugal_3hz_1s.toml");
    ok(&["run", sc.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let before = fs::read(out.join("summary.json")).unwrap();
    let bad = bin()
        .args(["run", sc.to_str().unwrap(), "--set", "robot.m1=-2", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert_eq!(fs::read(out.join("summary.json")).unwrap(), before);
}

#[test]
fn step_limit_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario_path("fig7_solenoid_6hz_3s.toml");
    let out = bin()
        .args(["run", sc.to_str().unwrap(), "--set", "simulation.max_steps=50", "--out"])
        .arg(tmp.path().join("x"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("simulation failed: step limit of 50 steps reached at t = "), "{err}");
    assert!(!tmp.path().join("x").exists());
}

/// The guide's key page (written by `docs/keys.sh`) is the registry's table as it stands.
#[test]
fn guide_key_reference_is_current() {
    let page = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/src/reference/keys.md");
    let page = fs::read_to_string(page).unwrap();
    let keys = String::from_utf8(ok(&["keys"]).stdout).unwrap();
    assert!(
        page.ends_with(&keys),
        "docs/src/reference/keys.md differs from `vibrobot keys`: run docs/keys.sh"
    );
}

/// `timeseries.csv`, streamed while the run is computed, holds the rows of a run that kept its
/// samples, formatted here in the file's schema: `t,x1,v1,a1`, then the other components.
#[test]
fn streamed_timeseries_equals_the_kept_samples() {
    use vibrobot_scenario::output::Num;
    use vibrobot_scenario::{Model, Scenario};
    let tmp = tempfile::tempdir().unwrap();
    for name in ["fig7_solenoid_6hz_3s.toml", "fig6_centrifugal_9hz_1s.toml"] {
        let out = tmp.path().join(name);
        ok(&["run", scenario_path(name).to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let s = Scenario::load(&scenario_path(name), &[]).unwrap();
        let tr = Model::from_scenario(&s).unwrap().0.run_scenario(&s).unwrap().trajectory;
        let mut expected =
            ["t", "x1", "v1", "a1"].iter().chain(&tr.names[2..]).copied().collect::<Vec<_>>().join(",");
        for k in 0..tr.len() {
            let row =
                [tr.t[k], tr.y[0][k], tr.y[1][k], tr.a1[k]].into_iter().chain(tr.y[2..].iter().map(|c| c[k]));
            expected += "\n";
            expected += &row.map(|v| Num(v).to_string()).collect::<Vec<_>>().join(",");
        }
        expected += "\n";
        assert_eq!(fs::read_to_string(out.join("timeseries.csv")).unwrap(), expected, "{name}");
    }
}

#[test]
fn output_size_limit_refuses_before_anything_is_written() {
    // 1 s at 2000 Hz: 2001 rows of 4 numbers of at most 25 bytes = 200100 bytes.
    rejects(
        Some(OK),
        &["output.max_bytes=200099"],
        "output.max_bytes = 200099: timeseries.csv could take 200100 bytes (0.000 GB: 2001 rows of 4 numbers, \
         simulation.t_end_s = 1 at output.sample_hz = 2000); shorten simulation.t_end_s, lower \
         output.sample_hz or raise output.max_bytes",
    );
    rejects(
        Some(OK),
        &["simulation.t_end_s=5000", "output.sample_hz=4000"],
        "output.max_bytes = 1000000000: timeseries.csv could take 2000000100 bytes (2.000 GB: 20000001 rows",
    );
    rejects(Some(OK), &["output.max_bytes=0"], "output.max_bytes = 0: must be at least 1");
    rejects(
        Some(OK),
        &["output.max_bytes=-5"],
        "output.max_bytes: invalid value: integer `-5`, expected u64",
    );
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fits");
    let sc = scenario_path("fig6_centrifugal_6hz_1s.toml");
    ok(&["run", sc.to_str().unwrap(), "--set", "output.max_bytes=200100", "--out", out.to_str().unwrap()]);
    assert!(fs::metadata(out.join("timeseries.csv")).unwrap().len() <= 200100);
}

/// Peak resident memory (VmHWM) of `vibrobot run`, read from /proc while it runs, MB.
#[cfg(target_os = "linux")]
fn peak_rss_mb(args: &[&str]) -> f64 {
    let mut child = bin().args(args).stdout(std::process::Stdio::null()).spawn().unwrap();
    let status_path = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    loop {
        if let Ok(status) = fs::read_to_string(&status_path) {
            let hwm = status.lines().find_map(|l| l.strip_prefix("VmHWM:"));
            if let Some(kb) = hwm.and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok()) {
                peak_kb = peak_kb.max(kb);
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "vibrobot {args:?} failed");
            return peak_kb as f64 / 1024.0;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// Memory does not grow with the run length: 40 times the samples, the same peak.
#[cfg(target_os = "linux")]
#[test]
fn memory_is_flat_in_the_run_length() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario_path("fig8_centrifugal_6hz_3s.toml");
    let peak = |t_end: &str| {
        let out = tmp.path().join(t_end);
        let t = format!("simulation.t_end_s={t_end}");
        peak_rss_mb(&[
            "run",
            sc.to_str().unwrap(),
            "--set",
            &t,
            "--set",
            "output.sample_hz=400",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let (short, long) = (peak("50"), peak("2000"));
    // The kept samples of the long run alone would take 800001 x 4 x 8 bytes = 25.6 MB.
    assert!(long - short < 6.0, "peak RSS {short:.1} MB for 50 s, {long:.1} MB for 2000 s");
}

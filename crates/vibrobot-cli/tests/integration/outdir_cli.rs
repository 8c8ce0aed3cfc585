//! Output directories from the command line: what `--out` may replace, and what a killed run leaves.

use crate::common::{bin, ok, p, scenario, vibrobot};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Writes the two shards of a three-point sweep into `parts`.
fn write_parts(parts: &Path) {
    let sc = scenario("fig6_centrifugal_3hz_1s.toml");
    for shard in ["0/2", "1/2"] {
        ok(&["sweep", &sc, "--vary", "excitation.frequency_hz=3,4,5", "--shard", shard, "--out", p(parts)]);
    }
}

/// Every command that writes an output directory, into `out`; `sweep merge` merges `parts`.
fn writers(out: &Path, parts: &Path) -> Vec<Vec<String>> {
    let sc = scenario("fig6_centrifugal_3hz_1s.toml");
    let solenoid = scenario("solenoid_damped.toml");
    let mut cmds = vec![
        vec!["run".into(), sc.clone()],
        vec!["steady".into(), sc.clone()],
        vec!["sweep".into(), sc.clone(), "--vary".into(), "excitation.frequency_hz=3,4".into()],
        vec![
            "bifurcation".into(),
            solenoid,
            "--vary".into(),
            "excitation.frequency_hz=4,5".into(),
            "--skip".into(),
            "2".into(),
            "--samples".into(),
            "2".into(),
        ],
        vec!["reproduce".into()],
        vec!["sweep".into(), "merge".into(), p(parts).into()],
    ];
    if cfg!(feature = "multibody") {
        cmds.push(vec!["compare".into(), sc]);
    }
    for c in &mut cmds {
        c.extend(["--out".into(), p(out).into()]);
    }
    cmds
}

#[test]
fn a_file_at_out_is_refused_and_kept_byte_for_byte() {
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("f");
    fs::write(&f, "data\n").unwrap();
    let parts = tempfile::tempdir().unwrap();
    write_parts(parts.path());
    for args in writers(&f, parts.path()) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = vibrobot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(&format!("{} exists and is a file", f.display())), "{args:?}: {err}");
        assert_eq!(fs::read(&f).unwrap(), b"data\n", "{args:?}");
        assert_eq!(names(tmp.path()), ["f"], "{args:?}: nothing renamed or created");
    }
}

#[test]
fn a_users_directory_is_refused_and_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let mine = tmp.path().join("mine");
    fs::create_dir(&mine).unwrap();
    fs::write(mine.join("thesis.tex"), "chapter 1").unwrap();
    let parts = tempfile::tempdir().unwrap();
    write_parts(parts.path());
    for args in writers(&mine, parts.path()) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = vibrobot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains("is a directory without vibrobot's marker"), "{args:?}: {err}");
        assert_eq!(names(&mine), ["thesis.tex"], "{args:?}");
        assert_eq!(fs::read(mine.join("thesis.tex")).unwrap(), b"chapter 1");
        assert_eq!(names(tmp.path()), ["mine"], "{args:?}: nothing renamed or created");
    }
}

#[test]
fn a_vibrobot_directory_is_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let sc = scenario("fig6_centrifugal_3hz_1s.toml");
    for f in ["3", "4"] {
        let set = format!("excitation.frequency_hz={f}");
        ok(&["run", &sc, "--set", &set, "--out", p(&out)]);
        assert!(out.join(".vibrobot").is_file());
        let toml = fs::read_to_string(out.join("scenario.toml")).unwrap();
        assert!(toml.contains(&format!("frequency_hz = {f}")), "{toml}");
    }
    assert_eq!(names(tmp.path()), ["run"]);
}

#[test]
fn shards_share_a_directory_and_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario("fig6_centrifugal_3hz_1s.toml");
    let parts = tmp.path().join("parts");
    write_parts(&parts);
    // An existing shard directory accepts a shard again.
    ok(&["sweep", &sc, "--vary", "excitation.frequency_hz=3,4,5", "--shard", "1/2", "--out", p(&parts)]);
    let merged = tmp.path().join("merged");
    for _ in 0..2 {
        ok(&["sweep", "merge", p(&parts), "--out", p(&merged)]);
    }
    assert_eq!(fs::read_to_string(merged.join("sweep.csv")).unwrap().lines().count(), 4);
    // The part directory is not an output directory: a merge may not replace it.
    let o = vibrobot(&["sweep", "merge", p(&parts), "--out", p(&parts)]);
    assert!(!o.status.success());
    assert_eq!(names(&parts).len(), 4, "the part files are kept");
}

/// A run long enough to catch while it writes its files.
fn spawn_long_run(out: &Path) -> Child {
    bin()
        .args(["run", &scenario("fig6_centrifugal_6hz_1s.toml"), "--set", "simulation.t_end_s=200"])
        .args(["--out", p(out)])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits until `path` exists.
fn wait_for(path: &Path) {
    let started = Instant::now();
    while fs::symlink_metadata(path).is_err() {
        assert!(started.elapsed() < Duration::from_secs(60), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Waits until `child` has created its temporary directory `.NAME.tmp-PID` next to `out`.
fn temp_dir_of(child: &Child, out: &Path) -> PathBuf {
    let name = out.file_name().unwrap().to_string_lossy();
    let tmp = out.with_file_name(format!(".{name}.tmp-{}", child.id()));
    wait_for(&tmp);
    tmp
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap();
    assert!(ok.success());
}

#[test]
fn a_run_stopped_by_sigterm_or_sigint_leaves_no_temporary_directory() {
    for sig in ["-TERM", "-INT"] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("long");
        let mut child = spawn_long_run(&out);
        let dir = temp_dir_of(&child, &out);
        signal(&child, sig);
        let status = child.wait().unwrap();
        assert!(!dir.exists(), "{sig}: {} left behind", dir.display());
        assert_eq!(status.code(), Some(130), "{sig}");
        assert!(names(tmp.path()).is_empty(), "{sig}: {:?}", names(tmp.path()));
    }
}

#[test]
fn stale_temporaries_are_removed_by_the_next_run_unless_their_process_lives() {
    let tmp = tempfile::tempdir().unwrap();
    // A run killed outright (SIGKILL) cannot clean up.
    let killed_out = tmp.path().join("killed");
    let mut killed = spawn_long_run(&killed_out);
    let stale = temp_dir_of(&killed, &killed_out);
    wait_for(&stale.join(".vibrobot"));
    signal(&killed, "-KILL");
    killed.wait().unwrap();
    assert!(stale.exists());
    // One still running keeps its directory while another run writes into the same parent.
    let live_out = tmp.path().join("live");
    let mut live = spawn_long_run(&live_out);
    let busy = temp_dir_of(&live, &live_out);
    // A lookalike of the user's, without the marker.
    let lookalike = tmp.path().join(".data.tmp-999999999");
    fs::create_dir(&lookalike).unwrap();
    ok(&["run", &scenario("fig6_centrifugal_3hz_1s.toml"), "--out", p(&tmp.path().join("next"))]);
    assert!(!stale.exists(), "the dead run's {} is removed", stale.display());
    assert!(busy.exists(), "the live run's {} is kept", busy.display());
    assert!(lookalike.exists());
    signal(&live, "-KILL");
    live.wait().unwrap();
}

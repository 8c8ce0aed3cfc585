//! What the commands print: numbers to the digits that mean something (never `-0`), the end of
//! a continued branch in words, one line where no browser opens, and each subcommand's own
//! `--help` examples.

use crate::common::{bin, scenario, stdout};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::Stdio;

fn out(dir: &Path, name: &str) -> String {
    dir.join(name).to_string_lossy().into_owned()
}

#[test]
fn a_round_off_minimum_prints_as_zero() {
    // The 9-Hz robot's least speed is a round-off below zero (-1e-17 m/s or so).
    let tmp = tempfile::tempdir().unwrap();
    let printed = stdout(&["run", &scenario("fig6_centrifugal_9hz_1s.toml"), "--out", &out(tmp.path(), "r")]);
    assert!(printed.contains("speed 0 .. 0.275367 m/s"), "{printed}");
    assert!(!printed.contains("-0.0"), "{printed}");
}

#[test]
fn the_end_of_a_branch_is_said_in_words() {
    let tmp = tempfile::tempdir().unwrap();
    let printed = stdout(&[
        "continue",
        &scenario("solenoid_damped.toml"),
        "--vary",
        "excitation.frequency_hz=2:12",
        "--out",
        &out(tmp.path(), "c"),
    ]);
    assert!(!printed.contains("stopped:") && !printed.contains("failed at"), "{printed}");
    let end = printed.lines().find(|l| l.contains("branch ends at")).expect("a branch ends early");
    assert!(
        end.starts_with(
            "  branch ends at excitation.frequency_hz = 6.7937 Hz: the corrector did not converge"
        ),
        "{end}"
    );
}

#[test]
fn optimize_and_fit_print_meaningful_digits_with_units() {
    let tmp = tempfile::tempdir().unwrap();
    let c = scenario("fig6_centrifugal_3hz_1s.toml");
    let search = "--vary excitation.frequency_hz=2:4 --objective max:steady_mean_speed_m_s --evaluations 24";
    let o = out(tmp.path(), "o");
    let args: Vec<&str> =
        ["optimize", &c].into_iter().chain(search.split(' ')).chain(["--out", &o]).collect();
    let printed = stdout(&args);
    let first = printed.lines().next().unwrap();
    // Six significant digits, with units (full precision stays in optimum.json).
    assert!(first.starts_with("steady_mean_speed_m_s = 0.0"), "{first}");
    assert!(first.contains(" m/s at excitation.frequency_hz = ") && first.contains(" Hz ("), "{first}");
    let digits = |s: &str| s.chars().filter(|c| c.is_ascii_digit()).count();
    let words: Vec<&str> = first.split_whitespace().collect();
    for w in words.windows(2).filter(|w| w[0] == "=") {
        assert!(digits(w[1]) <= 8, "{} in {first}", w[1]);
    }
    let printed = stdout(&[
        "fit",
        &c,
        "--points",
        &scenario("points/paper_centrifugal.toml"),
        "--vary",
        "robot.r=0.001:0.05",
        "--vary",
        "robot.rolling_resistance_n=0:1",
        "--starts",
        "1",
        "--out",
        &out(tmp.path(), "f"),
    ]);
    let r = printed.lines().find(|l| l.starts_with("robot.r = ")).unwrap();
    assert!(r.ends_with(" m") && r.contains(" ± ") && r.len() < 40, "{r}");
    let at_bound = printed.lines().find(|l| l.starts_with("robot.rolling_resistance_n = ")).unwrap();
    assert_eq!(at_bound, "robot.rolling_resistance_n = 0 N, at its bound (0 .. 1 N): no standard error");
    let point = printed.lines().next().unwrap();
    assert!(point.starts_with("x1 at 1 s, 3 Hz: reported 0.0140 ± 0.0014 m, model "), "{point}");
    let norm = printed.lines().find(|l| l.starts_with("residual norm")).unwrap();
    assert!(digits(norm.split_whitespace().nth(2).unwrap()) <= 4, "{norm}");
}

/// A fake `xdg-open` in its own directory that fails as it does on a machine without a browser:
/// several lines on stderr, a non-zero status.
fn failing_xdg_open(dir: &Path) {
    let script = dir.join("xdg-open");
    let lines: String = (1..=7).map(|k| format!("echo 'xdg-open: no method available {k}' >&2\n")).collect();
    std::fs::write(&script, format!("#!/bin/sh\n{lines}exit 3\n")).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn serve_open_without_a_browser_says_so_in_one_line() {
    let bin_dir = tempfile::tempdir().unwrap();
    failing_xdg_open(bin_dir.path());
    let path = format!("{}:{}", bin_dir.path().display(), std::env::var("PATH").unwrap_or_default());
    let mut child = bin()
        .args(["serve", "--open", "--port", "0"])
        .env("PATH", path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    stdout.read_line(&mut first).unwrap();
    let url = first.split_whitespace().nth(2).expect("the address").to_string();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).unwrap();
    assert_eq!(line, format!("no browser could be opened: open {url} yourself\n"));
    assert_eq!(rest, "", "only that line");
}

#[test]
fn each_subcommand_shows_its_own_examples() {
    let top = stdout(&["--help"]);
    assert!(top.lines().count() < 45, "a short overview:\n{top}");
    let subcommands = [
        "run",
        "reproduce",
        "orbit",
        "continue",
        "steady",
        "sweep",
        "bifurcation",
        "optimize",
        "fit",
        "serve",
    ];
    for sub in subcommands {
        let help = stdout(&[sub, "--help"]);
        let examples = help.split("Examples:").nth(1).unwrap_or_else(|| panic!("{sub}: no examples"));
        let lines: Vec<&str> = examples.lines().filter(|l| l.trim_start().starts_with("vibrobot ")).collect();
        assert!(!lines.is_empty(), "{sub}");
        for l in &lines {
            let own = l.trim_start().starts_with(&format!("vibrobot {sub}"))
                || (sub == "fit" && l.contains("vibrobot run"));
            assert!(own, "{sub} --help shows another command's example: {l}");
        }
    }
}

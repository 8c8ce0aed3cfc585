//! Helpers of the command-line tests: the debug binary, the shipped scenarios.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `vibrobot` binary that cargo built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vibrobot"))
}

/// `vibrobot args…`, run to its end.
pub fn vibrobot(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// `vibrobot args…`, which must succeed (its stderr shown if not).
pub fn ok(args: &[&str]) -> Output {
    let out = vibrobot(args);
    assert!(out.status.success(), "vibrobot {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The standard output of `vibrobot args…`, which must succeed.
pub fn stdout(args: &[&str]) -> String {
    String::from_utf8(ok(args).stdout).unwrap()
}

/// The shipped scenario file `name` (the folder itself for an empty name).
pub fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name)
}

/// The shipped scenario file `name`, as an argument.
pub fn scenario(name: &str) -> String {
    scenario_path(name).to_string_lossy().into_owned()
}

/// A path as an argument.
pub fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

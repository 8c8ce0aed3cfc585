//! Embeds the shipped scenarios (`scenarios/*.toml` of the workspace): the server reads no
//! file at run time.

use std::fmt::Write;
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let dir = manifest.join("../../scenarios").canonicalize().expect("the workspace's scenarios/ exists");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("scenarios/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut code = String::from(
        "/// The shipped scenarios: file stem and text.\npub static SCENARIOS: &[(&str, &str)] = &[\n",
    );
    for f in &files {
        let stem = f.file_stem().expect("a file name").to_string_lossy();
        writeln!(code, "    ({stem:?}, include_str!({:?})),", f.display().to_string())
            .expect("writing to a String");
    }
    code += "];\n";
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("scenarios.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}

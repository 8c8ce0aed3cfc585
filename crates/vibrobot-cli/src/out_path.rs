//! Default output directories: named after the scenario file, the study and the `--set`
//! overrides, so that a run with other overrides never replaces the file's own output.

use std::path::{Path, PathBuf};

/// The longest directory name made of overrides; beyond it the overrides are summarised by
/// their count and a hash (file systems allow 255 bytes).
const MAX_NAME: usize = 160;

/// `out/<stem>[-<study>][+KEY=VALUE...]` of the scenario file `scenario` with overrides `sets`.
pub fn default_out(scenario: &Path, study: Option<&str>, sets: &[String]) -> PathBuf {
    let stem = scenario.file_stem().map_or("run".into(), |s| s.to_string_lossy().into_owned());
    let mut name = match study {
        Some(study) => format!("{stem}-{study}"),
        None => stem,
    };
    let overrides: String = sets.iter().map(|s| format!("+{}", safe(s))).collect();
    if overrides.len() <= MAX_NAME {
        name += &overrides;
    } else {
        name += &format!("+{}-overrides-{:016x}", sets.len(), fnv1a(sets.join("\n").as_bytes()));
    }
    Path::new("out").join(name)
}

/// `set` (`KEY=VALUE`) with spaces removed and every character that is not a letter, a digit
/// or one of `.,=-_` replaced by `_`, so that it names one directory on every file system.
fn safe(set: &str) -> String {
    set.chars()
        .filter(|c| !c.is_whitespace())
        .map(|c| if c.is_ascii_alphanumeric() || ".,=-_".contains(c) { c } else { '_' })
        .collect()
}

/// 64-bit FNV-1a: a stable hash (the same name on every run and platform).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sets(s: &[&str]) -> Vec<String> {
        s.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn the_overrides_name_the_directory() {
        let file = Path::new("scenarios/fig8_centrifugal_6hz_3s.toml");
        assert_eq!(default_out(file, None, &[]), Path::new("out/fig8_centrifugal_6hz_3s"));
        assert_eq!(
            default_out(file, None, &sets(&["excitation.frequency_hz=9"])),
            Path::new("out/fig8_centrifugal_6hz_3s+excitation.frequency_hz=9")
        );
        assert_eq!(
            default_out(file, Some("orbit"), &sets(&["excitation.frequency_hz = 9", "output.title=a/b"])),
            Path::new("out/fig8_centrifugal_6hz_3s-orbit+excitation.frequency_hz=9+output.title=a_b")
        );
    }

    #[test]
    fn many_overrides_are_summarised_by_a_stable_hash() {
        let many: Vec<String> = (0..20).map(|k| format!("robot.m1={k}.5")).collect();
        let a = default_out(Path::new("x.toml"), Some("sweep"), &many);
        let name = a.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with("x-sweep+20-overrides-") && name.len() < 60, "{name}");
        assert_eq!(a, default_out(Path::new("x.toml"), Some("sweep"), &many));
        let mut other = many.clone();
        other[3] = "robot.m1=7".into();
        assert_ne!(a, default_out(Path::new("x.toml"), Some("sweep"), &other));
    }
}

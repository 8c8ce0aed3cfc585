//! An output directory that appears whole or not at all, and replaces only its own kind.
//!
//! Files are written into a hidden sibling `.NAME.tmp-PID`; [`OutDir::commit`] renames it to
//! its final name. Dropping an uncommitted `OutDir` removes the temporary directory, so a
//! failed run leaves nothing half-written.
//!
//! Every directory vibrobot writes holds a marker file [`MARKER`] (`.vibrobot`). An existing
//! target is replaced only if it is a directory holding that marker: a file, a symbolic link
//! or a directory without the marker is refused before anything is touched, so a user's data
//! is never renamed or deleted.
//!
//! A process stopped by a signal removes its temporary directories through
//! [`exit_discarding_unfinished`]. One that could not (`SIGKILL`, a power cut) leaves them
//! behind; the next [`OutDir::create`] into the same parent removes every `.NAME.tmp-PID` (and
//! `.NAME.old-PID`, the previous output during a replacement) whose marker names this machine
//! and a process that no longer exists (no `/proc/PID`). Directories without that marker,
//! those of live processes and those written on another machine sharing the file system are
//! left alone.

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::Duration;

use thiserror::Error;

/// Name of the marker file in every directory vibrobot writes.
pub const MARKER: &str = ".vibrobot";

/// First line of the marker; the rest is `key = value` lines (`version`, `pid`, `host`).
const MARKER_HEAD: &str =
    "vibrobot output directory: vibrobot replaces it when an output path names it; delete this file to protect it";

/// Errors of output directories.
#[derive(Debug, Error)]
pub enum OutDirError {
    /// The output path ends in `..` or is a root.
    #[error("output path {path} has no final component")]
    NoName {
        /// The output path as given.
        path: String,
    },
    /// The output path exists and is not a directory vibrobot wrote.
    #[error(
        "{path} exists and is {what}; vibrobot replaces only directories it wrote (they hold a `.vibrobot` \
         file): choose another output path, or move {path} away yourself"
    )]
    NotOurs {
        /// The output path as given.
        path: String,
        /// What it is instead (`a file`, `a directory without the marker`, ...).
        what: &'static str,
    },
    /// A file-system operation failed.
    #[error("{action} {path}")]
    Io {
        /// What was being done (`creating`, `renaming`, ...).
        action: &'static str,
        /// The path it was done to.
        path: String,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
}

fn io_error(action: &'static str, path: &Path) -> impl FnOnce(io::Error) -> OutDirError {
    let path = path.display().to_string();
    move |source| OutDirError::Io { action, path, source }
}

/// Temporary directories of this process not yet committed or dropped.
static UNFINISHED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn unfinished() -> MutexGuard<'static, Vec<PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// An output directory being written: a temporary sibling until [`OutDir::commit`] renames it
/// to its target, removed if dropped uncommitted.
pub struct OutDir {
    target: PathBuf,
    parent: PathBuf,
    name: String,
    tmp: PathBuf,
    committed: bool,
}

impl OutDir {
    /// Prepares a temporary directory next to `target`; refuses a `target` that exists and
    /// is not a vibrobot output directory, before creating or removing anything.
    pub fn create(target: &Path) -> Result<OutDir, OutDirError> {
        let name = target
            .file_name()
            .ok_or_else(|| OutDirError::NoName { path: target.display().to_string() })?
            .to_string_lossy()
            .into_owned();
        replaceable(target)?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(io_error("creating", &parent))?;
        remove_stale(&parent);
        let pid = std::process::id();
        let tmp = parent.join(format!(".{name}.tmp-{pid}"));
        if fs::symlink_metadata(&tmp).is_ok() {
            // Left by an earlier process that had this PID.
            if !is_marked(&tmp) {
                return Err(OutDirError::NotOurs {
                    path: tmp.display().to_string(),
                    what: "not a temporary directory of vibrobot (no `.vibrobot` file)",
                });
            }
            fs::remove_dir_all(&tmp).map_err(io_error("removing", &tmp))?;
        }
        {
            let mut live = unfinished();
            fs::create_dir(&tmp).map_err(io_error("creating", &tmp))?;
            live.push(tmp.clone());
        }
        let dir = OutDir { target: target.to_path_buf(), parent, name, tmp, committed: false };
        fs::write(dir.path(MARKER), marker_text(pid)).map_err(io_error("writing", &dir.path(MARKER)))?;
        Ok(dir)
    }

    /// The (temporary) directory to write into.
    pub fn root(&self) -> &Path {
        &self.tmp
    }

    /// Path of a file inside the (temporary) directory.
    pub fn path(&self, file: &str) -> PathBuf {
        self.tmp.join(file)
    }

    /// Moves the finished directory into place (replacing an older vibrobot directory of
    /// that name) and returns its final path.
    pub fn commit(mut self) -> Result<PathBuf, OutDirError> {
        // A signal arriving meanwhile waits until the directory has its final name.
        let mut live = unfinished();
        let moved = self.move_into_place();
        if moved.is_ok() {
            live.retain(|p| p != &self.tmp);
            self.committed = true;
        }
        drop(live);
        moved.map(|()| self.target.clone())
    }

    fn move_into_place(&self) -> Result<(), OutDirError> {
        let moving = io_error("moving into place", &self.target);
        if !replaceable(&self.target)? {
            return fs::rename(&self.tmp, &self.target).map_err(moving);
        }
        let old = self.parent.join(format!(".{}.old-{}", self.name, std::process::id()));
        fs::rename(&self.target, &old).map_err(io_error("moving aside", &self.target))?;
        if let Err(e) = fs::rename(&self.tmp, &self.target) {
            let _ = fs::rename(&old, &self.target);
            return Err(moving(e));
        }
        // Should this fail, `old` is a stale directory of this process: a later run removes it.
        let _ = fs::remove_dir_all(&old);
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
            unfinished().retain(|p| p != &self.tmp);
        }
    }
}

/// Removes the temporary directories of every uncommitted [`OutDir`] of this process, then
/// exits with `code`. For a signal handler: no `OutDir` is created or committed meanwhile.
pub fn exit_discarding_unfinished(code: i32) -> ! {
    let live = unfinished();
    for tmp in live.iter() {
        remove_persistently(tmp);
    }
    std::process::exit(code)
}

/// Removes `dir`, again if a thread still writing into it recreates it (a few times).
fn remove_persistently(dir: &Path) {
    for _ in 0..5 {
        let _ = fs::remove_dir_all(dir);
        std::thread::sleep(Duration::from_millis(20));
        if fs::symlink_metadata(dir).is_err() {
            return;
        }
    }
}

/// Whether `target` exists as a vibrobot output directory; an error if it exists as anything else.
fn replaceable(target: &Path) -> Result<bool, OutDirError> {
    let meta = match fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(io_error("inspecting", target)(e)),
    };
    let what = if meta.file_type().is_symlink() {
        "a symbolic link"
    } else if meta.is_file() {
        "a file"
    } else if !meta.is_dir() {
        "neither a file nor a directory"
    } else if !is_marked(target) {
        "a directory without vibrobot's marker"
    } else {
        return Ok(true);
    };
    Err(OutDirError::NotOurs { path: target.display().to_string(), what })
}

/// This machine and PID namespace: the boot id and the namespace of `/proc/self/ns/pid`.
/// `None` where there is no `/proc` to tell whether a process lives.
fn host() -> Option<String> {
    let boot = fs::read_to_string("/proc/sys/kernel/random/boot_id").ok()?;
    let ns = fs::read_link("/proc/self/ns/pid").ok()?;
    Some(format!("{} {}", boot.trim(), ns.display()))
}

fn marker_text(pid: u32) -> String {
    let host = host().unwrap_or_else(|| "unknown".into());
    format!("{MARKER_HEAD}\nversion = {}\npid = {pid}\nhost = {host}\n", env!("CARGO_PKG_VERSION"))
}

/// The marker of `dir`, if it holds one (a regular file that starts with [`MARKER_HEAD`]).
fn read_marker(dir: &Path) -> Option<String> {
    let path = dir.join(MARKER);
    if !fs::symlink_metadata(&path).ok()?.is_file() {
        return None;
    }
    let mut text = String::new();
    fs::File::open(&path).ok()?.take(4096).read_to_string(&mut text).ok()?;
    text.starts_with(MARKER_HEAD).then_some(text)
}

fn is_marked(dir: &Path) -> bool {
    read_marker(dir).is_some()
}

/// The PID in a temporary name `.NAME.tmp-PID` or `.NAME.old-PID`.
fn temp_pid(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let (stem, pid) = rest.rsplit_once(".tmp-").or_else(|| rest.rsplit_once(".old-"))?;
    let digits = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
    if stem.is_empty() || !digits {
        return None;
    }
    pid.parse().ok()
}

/// Removes the temporary directories in `parent` that vibrobot processes on this machine
/// left behind and that no live process owns.
fn remove_stale(parent: &Path) {
    let Some(host) = host() else { return };
    let Ok(entries) = fs::read_dir(parent) else { return };
    let own = std::process::id();
    for entry in entries.flatten() {
        let Some(pid) = entry.file_name().to_str().and_then(temp_pid) else { continue };
        let path = entry.path();
        let is_dir = fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir());
        if pid == own || !is_dir || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let Some(marker) = read_marker(&path) else { continue };
        let ours = marker.lines().any(|l| l == format!("pid = {pid}"))
            && marker.lines().any(|l| l == format!("host = {host}"));
        if ours {
            let _ = fs::remove_dir_all(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// The PID of a process that has exited.
    fn dead_pid() -> u32 {
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        assert!(!Path::new(&format!("/proc/{pid}")).exists());
        pid
    }

    /// A temporary directory as process `pid` would have left it, with a data file.
    fn left_behind(parent: &Path, name: &str, marker: Option<String>) -> PathBuf {
        let dir = parent.join(name);
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("timeseries.csv"), "t\n0\n").unwrap();
        if let Some(m) = marker {
            fs::write(dir.join(MARKER), m).unwrap();
        }
        dir
    }

    #[test]
    fn appears_only_on_commit_and_replaces_old() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("run");
        {
            let d = OutDir::create(&target).unwrap();
            fs::write(d.path("a.txt"), "x").unwrap();
            assert!(!target.exists());
        }
        assert!(!target.exists(), "dropped without commit leaves nothing");
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 0);
        let d = OutDir::create(&target).unwrap();
        fs::write(d.path("a.txt"), "1").unwrap();
        d.commit().unwrap();
        assert!(is_marked(&target), "a committed directory carries the marker");
        let d = OutDir::create(&target).unwrap();
        fs::write(d.path("b.txt"), "2").unwrap();
        d.commit().unwrap();
        assert!(!target.join("a.txt").exists() && target.join("b.txt").exists());
        assert_eq!(names(root.path()), ["run"]);
        assert!(unfinished().iter().all(|p| !p.starts_with(root.path())), "nothing left registered");
    }

    #[test]
    fn a_file_a_link_or_an_unmarked_directory_is_refused_and_kept() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("f");
        fs::write(&file, "data\n").unwrap();
        let user = root.path().join("mine");
        fs::create_dir(&user).unwrap();
        fs::write(user.join("notes.txt"), "keep me").unwrap();
        let link = root.path().join("link");
        std::os::unix::fs::symlink(&user, &link).unwrap();
        for (path, what) in [
            (&file, "is a file"),
            (&user, "is a directory without vibrobot's marker"),
            (&link, "is a symbolic link"),
        ] {
            let err = OutDir::create(path).err().expect("refused").to_string();
            assert!(err.contains(&format!("{} exists and {what}", path.display())), "{err}");
        }
        assert_eq!(fs::read(&file).unwrap(), b"data\n");
        assert_eq!(fs::read(user.join("notes.txt")).unwrap(), b"keep me");
        assert_eq!(names(&user), ["notes.txt"]);
        assert_eq!(names(root.path()), ["f", "link", "mine"], "nothing created or renamed");
    }

    #[test]
    fn a_target_that_appears_during_the_run_is_refused_at_commit() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("run");
        let d = OutDir::create(&target).unwrap();
        fs::write(&target, "written meanwhile").unwrap();
        let err = d.commit().expect_err("refused").to_string();
        assert!(err.contains("exists and is a file"), "{err}");
        assert_eq!(fs::read(&target).unwrap(), b"written meanwhile");
        assert_eq!(names(root.path()), ["run"], "the temporary directory is gone");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed_and_others_kept() {
        let root = tempfile::tempdir().unwrap();
        let dead = dead_pid();
        let live = std::process::id(); // this test process
        let mut sleeper = std::process::Command::new("sleep").arg("30").spawn().unwrap();
        let other_live = sleeper.id();
        let p = root.path();
        let stale_tmp = left_behind(p, &format!(".run.tmp-{dead}"), Some(marker_text(dead)));
        let stale_old = left_behind(p, &format!(".other.old-{dead}"), Some(marker_text(dead)));
        let keep = [
            // The user's lookalike: no marker.
            left_behind(p, &format!(".data.tmp-{dead}"), None),
            // A marker from another machine sharing the file system.
            left_behind(
                p,
                &format!(".far.tmp-{dead}"),
                Some(marker_text(dead).replace(&host().unwrap(), "another-machine")),
            ),
            // A marker naming another process than the directory name.
            left_behind(p, &format!(".moved.tmp-{dead}"), Some(marker_text(other_live))),
            // Live processes.
            left_behind(p, &format!(".mine.tmp-{live}"), Some(marker_text(live))),
            left_behind(p, &format!(".busy.tmp-{other_live}"), Some(marker_text(other_live))),
            // Not vibrobot's pattern.
            left_behind(p, &format!("run.tmp-{dead}"), Some(marker_text(dead))),
            left_behind(p, &format!(".run.tmp-{dead}x"), Some(marker_text(dead))),
        ];
        fs::write(p.join(format!(".file.tmp-{dead}")), "a file").unwrap();
        let d = OutDir::create(&p.join("run")).unwrap();
        assert!(!stale_tmp.exists() && !stale_old.exists(), "stale directories removed");
        for k in &keep {
            assert!(k.join("timeseries.csv").exists(), "{} kept", k.display());
        }
        assert!(p.join(format!(".file.tmp-{dead}")).is_file());
        d.commit().unwrap();
        sleeper.kill().unwrap();
        sleeper.wait().unwrap();
    }

    #[test]
    fn temporary_names_are_recognised() {
        assert_eq!(temp_pid(".run.tmp-123"), Some(123));
        assert_eq!(temp_pid(".a.b.old-7"), Some(7));
        for name in ["run.tmp-1", ".tmp-1", ".run.tmp-", ".run.tmp-1a", ".run.tmp--1", ".run.new-1"] {
            assert_eq!(temp_pid(name), None, "{name}");
        }
    }
}

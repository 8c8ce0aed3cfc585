//! An output directory that appears whole or not at all.
//!
//! Files are written into a hidden sibling `.NAME.tmp-PID`; [`OutDir::commit`] renames it to
//! its final name (replacing an older directory of that name). Dropping an uncommitted
//! `OutDir` removes the temporary directory, so a failed run leaves nothing half-written.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

pub struct OutDir {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl OutDir {
    /// Prepares a temporary directory next to `target`.
    pub fn create(target: &Path) -> io::Result<OutDir> {
        let name = target
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "output path has no final component"))?
            .to_string_lossy()
            .into_owned();
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent)?;
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir(&tmp)?;
        Ok(OutDir { target: target.to_path_buf(), tmp, committed: false })
    }

    /// The (temporary) directory to write into.
    pub fn root(&self) -> &Path {
        &self.tmp
    }

    /// Path of a file inside the (temporary) directory.
    pub fn path(&self, file: &str) -> PathBuf {
        self.tmp.join(file)
    }

    /// Moves the finished directory into place and returns its final path.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        if self.target.exists() {
            let old = self.tmp.with_extension("old");
            fs::rename(&self.target, &old)?;
            fs::rename(&self.tmp, &self.target)?;
            fs::remove_dir_all(&old)?;
        } else {
            fs::rename(&self.tmp, &self.target)?;
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let d = OutDir::create(&target).unwrap();
        fs::write(d.path("b.txt"), "2").unwrap();
        d.commit().unwrap();
        assert!(!target.join("a.txt").exists() && target.join("b.txt").exists());
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }
}

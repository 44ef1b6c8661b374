//! Where a run's files go, and how they arrive there: everything is
//! written into a staging directory beside the target, which is swapped in
//! with one rename. An interrupted run never leaves a mix of old and new
//! files, and never touches the previous results.

use super::outputs;
use std::path::{Path, PathBuf};

/// The paths of one run's outputs.
#[derive(Clone, Debug)]
pub struct RunLayout {
    /// The results directory (e.g. results/nightly-quick).
    pub target: PathBuf,
    /// Where this run writes before the swap.
    pub staging: PathBuf,
}

/// File names inside a results directory, from the registry of output
/// files ([`super::outputs`]).
pub const SUMMARY: &str = outputs::SUMMARY.name;
pub const TIMING: &str = outputs::TIMING.name;
pub const REFERENCES: &str = outputs::REFERENCES.name;
pub const TRIAL_ERRORS: &str = outputs::TRIAL_ERRORS.name;
pub const TRIALS: &str = outputs::TRIALS.name;
pub const COVERAGE: &str = outputs::COVERAGE.name;
pub const STOPRULE: &str = outputs::STOPRULE.name;
pub const CANONICAL: &str = outputs::CANONICAL.name;
pub const CANONICAL_TIMING: &str = outputs::CANONICAL_TIMING.name;
pub const COMPARE: &str = outputs::COMPARE.name;
pub const COMPARE_MD: &str = outputs::COMPARE_MD.name;
pub const PROPOSALS_MD: &str = outputs::PROPOSALS_MD.name;
pub const MANIFEST: &str = outputs::MANIFEST.name;
pub const STABILITY: &str = outputs::STABILITY.name;
pub const REPORT_HTML: &str = outputs::REPORT_HTML.name;
pub const REPORT_MD: &str = outputs::REPORT_MD.name;

impl RunLayout {
    /// The layout for `target`, with a staging directory named after this
    /// process.
    pub fn new(target: &Path) -> RunLayout {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        let parent = target.parent().map(Path::to_path_buf).unwrap_or_default();
        RunLayout {
            target: target.to_path_buf(),
            staging: parent.join(format!(".{name}.staging-{}", std::process::id())),
        }
    }

    /// A file in the staging directory.
    pub fn staged(&self, file: &str) -> PathBuf {
        self.staging.join(file)
    }

    /// Creates the staging directory, removing staging directories that
    /// runs killed earlier left behind.
    pub fn prepare(&self) -> std::io::Result<()> {
        let parent = self
            .staging
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        std::fs::create_dir_all(if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            &parent
        })?;
        let name = self
            .target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.staging-");
        if let Ok(entries) = std::fs::read_dir(if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            &parent
        }) {
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(&prefix) {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
        std::fs::create_dir_all(&self.staging)
    }

    /// Swaps the staging directory in for the target in one rename, then
    /// removes the old results.
    pub fn commit(&self) -> std::io::Result<()> {
        sync_dir(&self.staging)?;
        if self.target.exists() {
            if exchange(&self.staging, &self.target).is_ok() {
                // The staging path now holds the previous results.
                return std::fs::remove_dir_all(&self.staging);
            }
            // No atomic exchange on this filesystem: move the old results
            // aside first; a crash between the renames leaves them there.
            let old = self.staging.with_extension("old");
            std::fs::rename(&self.target, &old)?;
            std::fs::rename(&self.staging, &self.target)?;
            return std::fs::remove_dir_all(&old);
        }
        std::fs::rename(&self.staging, &self.target)
    }

    /// Removes the staging directory (after a failure).
    pub fn abandon(&self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// Flushes a directory's entries to disk.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    std::fs::File::open(dir)?.sync_all()
}

/// Atomically exchanges two paths (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let ca = CString::new(a.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    let cb = CString::new(b.as_os_str().as_bytes()).map_err(std::io::Error::other)?;
    // SAFETY: both paths are valid NUL-terminated strings that outlive the
    // call; renameat2 does not keep them.
    let rc = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::other("no atomic exchange on this platform"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_the_old_results_whole() {
        let root = std::env::temp_dir().join(format!("mb-layout-{}", std::process::id()));
        let target = root.join("exp");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("old.csv"), "old").unwrap();
        let l = RunLayout::new(&target);
        l.prepare().unwrap();
        std::fs::write(l.staged("new.csv"), "new").unwrap();
        l.commit().unwrap();
        assert!(target.join("new.csv").exists());
        assert!(!target.join("old.csv").exists());
        assert!(!l.staging.exists());
        std::fs::remove_dir_all(&root).unwrap();
    }
}

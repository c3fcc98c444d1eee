//! A run's output folder, written whole or not at all: the files go into a
//! hidden folder beside the target, which replaces the target when the
//! run ends, finished or failed. A reader of the target sees the last
//! run's files or this run's, never a mix; a killed run leaves its hidden
//! folder and the earlier result untouched.

use super::Failure;
use std::path::{Path, PathBuf};

/// The file every run folder holds; a folder without it is not replaced.
pub const SUMMARY: &str = "summary.json";

/// A run folder being written.
pub struct RunFolder {
    target: PathBuf,
    partial: PathBuf,
}

/// `.NAME.SUFFIX-PID` beside `target`.
fn beside(target: &Path, suffix: &str) -> Result<PathBuf, Failure> {
    let name = target
        .file_name()
        .ok_or_else(|| Failure::Usage(format!("`{}` is not a folder name", target.display())))?;
    let mut hidden = std::ffi::OsString::from(".");
    hidden.push(name);
    hidden.push(format!(".{suffix}-{}", std::process::id()));
    Ok(target.with_file_name(hidden))
}

impl RunFolder {
    /// Starts writing a run that will replace `target`. A `target` that
    /// exists must be an earlier run's folder (it holds `summary.json`),
    /// so that a mistyped `-o` never deletes other files.
    pub fn create(target: &Path) -> Result<RunFolder, Failure> {
        if target.exists() && !target.join(SUMMARY).is_file() {
            return Err(Failure::Usage(format!(
                "{} exists and is not a run folder (it has no {SUMMARY}): choose another -o",
                target.display()
            )));
        }
        let partial = beside(target, "partial")?;
        if partial.exists() {
            std::fs::remove_dir_all(&partial)
                .map_err(|e| Failure::Model(format!("cannot clear {}: {e}", partial.display())))?;
        }
        std::fs::create_dir_all(&partial)
            .map_err(|e| Failure::Model(format!("cannot create {}: {e}", partial.display())))?;
        Ok(RunFolder {
            target: target.to_owned(),
            partial,
        })
    }

    /// Where a file of the run is written until [`RunFolder::finish`].
    pub fn file(&self, name: &str) -> PathBuf {
        self.partial.join(name)
    }

    /// Puts the run in place of the target: the earlier run is moved aside,
    /// the new one renamed in, the earlier one deleted.
    pub fn finish(self) -> Result<PathBuf, Failure> {
        let fail = |e: std::io::Error| Failure::Model(format!("cannot put the run in {}: {e}", self.target.display()));
        let old = beside(&self.target, "old")?;
        let replaced = self.target.exists();
        if replaced {
            std::fs::rename(&self.target, &old).map_err(fail)?;
        }
        std::fs::rename(&self.partial, &self.target).map_err(fail)?;
        if replaced {
            std::fs::remove_dir_all(&old).map_err(fail)?;
        }
        Ok(self.target)
    }
}

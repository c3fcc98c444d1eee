//! The shipped parameter files and designs (`knee-models/data`), carried
//! inside the program so that a `knee` installed or copied anywhere finds
//! them; `--data DIR` reads another folder in their place.
//!
//! A shipped file is named as if it lay in the folder `<embedded>`
//! (`<embedded>/simulation/extension.toml`), the same path as under
//! `data/`, and so is every message about it; with `--data DIR` such a
//! name means `DIR/simulation/extension.toml`, and messages name that.

use std::io::{Error, ErrorKind};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

include!(concat!(env!("OUT_DIR"), "/shipped_data.rs"));

/// The folder name the carried files are known by.
pub const EMBEDDED: &str = "<embedded>";

static FOLDER: OnceLock<PathBuf> = OnceLock::new();

/// The shipped files' folder: [`EMBEDDED`], which [`resolve`] maps to
/// `--data`'s folder when one was given.
pub fn root() -> PathBuf {
    PathBuf::from(EMBEDDED)
}

/// Reads the shipped files from the folder `dir` instead of the carried
/// ones, for the rest of the program (the command line's `--data`).
pub fn use_folder(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!("--data {}: not a folder", dir.display()));
    }
    FOLDER
        .set(dir.to_path_buf())
        .map_err(|earlier| format!("the data folder is already {}", earlier.display()))
}

/// `path` with a leading [`EMBEDDED`] replaced by `--data`'s folder, if
/// one was given.
pub fn resolve(path: &Path) -> PathBuf {
    match (path.strip_prefix(EMBEDDED), FOLDER.get()) {
        (Ok(relative), Some(folder)) => folder.join(relative),
        _ => path.to_path_buf(),
    }
}

/// `path` as messages name it: resolved to `--data`'s folder, if one was
/// given, so that a message names the file that was read.
pub fn shown(path: &Path) -> String {
    resolve(path).display().to_string()
}

/// The carried file's path under `data/` (`simulation/extension.toml`)
/// when `path`, resolved, is one of the carried files' names.
fn carried(path: &Path) -> Option<String> {
    let relative = resolve(path).strip_prefix(EMBEDDED).ok()?.to_path_buf();
    let parts: Option<Vec<&str>> = relative.components().map(|c| c.as_os_str().to_str()).collect();
    Some(parts?.join("/"))
}

/// Whether `path` names a carried file (not `--data`'s), whose text cannot
/// be rewritten.
pub fn is_carried(path: &Path) -> bool {
    carried(path).is_some()
}

/// The largest parameter or geometry file read (16 MiB): the shipped ones
/// are under 20 kB, so a larger one is not one of these files.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The text of the file at `path`: a carried one or one on disk, no
/// larger than a parameter file may be.
pub fn read_to_string(path: impl AsRef<Path>) -> std::io::Result<String> {
    let path = path.as_ref();
    match carried(path) {
        Some(key) => FILES
            .iter()
            .find(|(name, _)| *name == key)
            .map(|(_, text)| (*text).to_owned())
            .ok_or_else(|| Error::new(ErrorKind::NotFound, "no such file among the shipped data")),
        None => crate::read_limit::read_text_at_most(&resolve(path), MAX_FILE_BYTES),
    }
}

/// Whether `path` is a carried file or a file on disk.
pub fn exists(path: impl AsRef<Path>) -> bool {
    let path = path.as_ref();
    match carried(path) {
        Some(key) => FILES.iter().any(|(name, _)| *name == key),
        None => resolve(path).is_file(),
    }
}

/// The stems of the `.toml` files directly in `folder`, sorted.
pub fn toml_stems(folder: &Path) -> Vec<String> {
    let mut stems: Vec<String> = match carried(folder) {
        Some(key) => FILES
            .iter()
            .filter_map(|(name, _)| name.strip_prefix(&key)?.strip_prefix('/')?.strip_suffix(".toml"))
            .filter(|stem| !stem.contains('/'))
            .map(str::to_owned)
            .collect(),
        None => std::fs::read_dir(resolve(folder))
            .into_iter()
            .flatten()
            .filter_map(|e| {
                let path = e.ok()?.path();
                let toml = path.extension().is_some_and(|x| x == "toml");
                toml.then(|| path.file_stem()?.to_str().map(str::to_owned))?
            })
            .collect(),
    };
    stems.sort();
    stems
}

//! Replacing a file without ever leaving half of one: shared by the `kane`
//! command and the tools built on the runtime, whose outputs a full disk or
//! a kill must not cut short.

use std::io::Write;
use std::path::Path;

/// Writes `text` to a new file beside `path`, then renames it over `path`:
/// a reader sees the old file or the new one, never a part.
pub fn replace_file(path: &Path, text: &str) -> std::io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"))?;
    let mut temp_name = std::ffi::OsString::from(".");
    temp_name.push(name);
    temp_name.push(format!(".{}.tmp", std::process::id()));
    let temp = path.with_file_name(temp_name);
    let written = std::fs::File::create(&temp).and_then(|mut f| {
        f.write_all(text.as_bytes())?;
        f.sync_all()
    });
    match written.and_then(|()| std::fs::rename(&temp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            // The old file is untouched; the partial new one is not left behind.
            let _ = std::fs::remove_file(&temp);
            Err(e)
        }
    }
}

//! Reading a source file from disk: regular files only, at most
//! [`MAX_FILE_BYTES`], and not necessarily valid UTF-8.

use crate::limits::MAX_FILE_BYTES;
use std::io::{self, Read};
use std::path::Path;

/// A file's text, and where it stops being UTF-8 if it does (the text is
/// then decoded lossily and the offset is where the first bad byte was).
pub struct Text {
    /// The text.
    pub text: String,
    /// The byte offset of the first byte that is not UTF-8.
    pub invalid_at: Option<usize>,
}

/// Reads `path`, refusing what is not a regular file (`/dev/zero`, a
/// FIFO that would block) and what is larger than [`MAX_FILE_BYTES`].
pub fn read(path: &Path) -> io::Result<Text> {
    // Checked before opening: opening a FIFO waits for a writer.
    if !std::fs::metadata(path)?.is_file() {
        return Err(io::Error::new(io::ErrorKind::InvalidInput, "not a regular file"));
    }
    let mut bytes = Vec::new();
    // Bounded even if the file grows after the check.
    std::fs::File::open(path)?
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("larger than the limit of {} MiB", MAX_FILE_BYTES >> 20),
        ));
    }
    Ok(match String::from_utf8(bytes) {
        Ok(text) => Text { text, invalid_at: None },
        Err(e) => Text {
            invalid_at: Some(e.utf8_error().valid_up_to()),
            text: String::from_utf8_lossy(e.as_bytes()).into_owned(),
        },
    })
}

//! Reading a file the user named, no more than a limit: a path such as
//! `/dev/zero` or a stray multi-gigabyte file otherwise reads until memory
//! runs out.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// The bytes of `path`, refused with [`io::ErrorKind::FileTooLarge`] past
/// `limit` bytes. A regular file is measured before it is read; anything
/// else (a device, a pipe) is read up to one byte past the limit.
pub fn read_at_most(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let file = File::open(path)?;
    let meta = file.metadata()?;
    let too_large = |what: String| io::Error::new(io::ErrorKind::FileTooLarge, what);
    if meta.is_file() && meta.len() > limit {
        return Err(too_large(format!(
            "{} is more than the {} limit",
            size(meta.len()),
            size(limit)
        )));
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(format!(
            "no end after the {} limit (not a regular file)",
            size(limit)
        )));
    }
    Ok(bytes)
}

/// The text of `path`, as [`read_at_most`]; invalid UTF-8 is an
/// [`io::ErrorKind::InvalidData`] error.
pub fn read_text_at_most(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_at_most(path, limit)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

/// `bytes` in MiB, or in bytes below one MiB.
fn size(bytes: u64) -> String {
    const MIB: u64 = 1 << 20;
    if bytes >= MIB {
        format!("{:.0} MiB", bytes as f64 / MIB as f64)
    } else {
        format!("{bytes} bytes")
    }
}

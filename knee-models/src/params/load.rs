//! Reading a TOML parameter file into a checked value.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::error::{Invalid, KeyPath, ParamError, ParamErrorKind, line_col, locate, path_at};

/// A parameter file's rules beyond its shape: signs, ranges, unit axes, names.
pub trait Validate {
    /// Every broken rule, each with the key it is about. Empty when the value is sound.
    fn validate(&self) -> Vec<Invalid>;
}

/// Reads and checks the file at `path`.
pub fn load<T: DeserializeOwned + Validate>(path: impl AsRef<Path>) -> Result<T, ParamError> {
    let path = super::shipped::resolve(path.as_ref());
    parse(&path, &read(&path)?)
}

/// Parses and checks `src` as if it were the file `file` (which is only used in messages).
pub fn parse<T: DeserializeOwned + Validate>(file: impl AsRef<Path>, src: &str) -> Result<T, ParamError> {
    let file = file.as_ref();
    let value: T = parse_shape(file, src)?;
    match value.validate().into_iter().next() {
        Some(first) => Err(locate(file, Some(src), first)),
        None => Ok(value),
    }
}

/// A rule that the file at `path` breaks, found after it loaded (against
/// what the rest of the program knows), located in its text as a load's is.
pub fn invalid_in(path: impl AsRef<Path>, invalid: Invalid) -> ParamError {
    let path = super::shipped::resolve(path.as_ref());
    let src = read(&path).ok();
    locate(&path, src.as_deref(), invalid)
}

/// The text of the file at `path` (a shipped one or one on disk), or an
/// error naming it.
pub(crate) fn read(path: &Path) -> Result<String, ParamError> {
    super::shipped::read_to_string(path).map_err(|e| ParamError {
        file: path.to_owned(),
        key: KeyPath::root(),
        line_col: None,
        kind: ParamErrorKind::Io(e.to_string()),
    })
}

/// `src` read into `T`, its rules not yet checked: for a file (a geometry)
/// whose checks build the value they check rather than list broken rules.
pub(crate) fn parse_shape<T: DeserializeOwned>(file: &Path, src: &str) -> Result<T, ParamError> {
    toml::from_str(src).map_err(|e| from_toml(file, src, &e))
}

fn from_toml(file: &Path, src: &str, e: &toml::de::Error) -> ParamError {
    let message = e.message().trim().to_owned();
    let (mut key, line_col) = match e.span() {
        Some(span) => (path_at(src, span.start), Some(line_col(src, span.start))),
        None => (KeyPath::root(), None),
    };
    // For a missing field the span covers the table that lacks it; name the field too.
    if let Some(field) = message
        .strip_prefix("missing field `")
        .and_then(|r| r.split('`').next())
    {
        key = key.key(field);
    }
    ParamError {
        file: file.to_owned(),
        key,
        line_col,
        kind: ParamErrorKind::Parse(message),
    }
}

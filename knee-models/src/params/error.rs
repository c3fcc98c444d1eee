//! Errors from loading a parameter file: which file, which key, where.

use std::fmt;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A key in a table.
    Key(String),
    /// An index in an array (of tables or values).
    Index(usize),
}

/// A dotted key path such as `ligament[3].stiffness`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The empty path (the whole file).
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path followed by the table key `key`.
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Key(key.to_owned()));
        p
    }

    /// This path followed by the array index `i`.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("(file)");
        }
        for (n, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Key(k) if n == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// What went wrong with a parameter file.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamErrorKind {
    /// The file could not be read.
    Io(String),
    /// TOML syntax or a shape serde refused: a missing key, an unknown key,
    /// a wrong type, an unknown body name.
    Parse(String),
    /// The file parsed but a value breaks a rule (a negative stiffness, a
    /// non-unit axis, an unknown body where a string names one, ...).
    Invalid(String),
}

/// An error in a parameter file, naming the file, the key and (when the
/// TOML source locates it) the line and column.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The file, as given to the loader.
    pub file: PathBuf,
    /// The offending key.
    pub key: KeyPath,
    /// 1-based line and column of the key or value, when known.
    pub line_col: Option<(usize, usize)>,
    /// What is wrong.
    pub kind: ParamErrorKind,
}

impl ParamError {
    /// The message without the location.
    pub fn message(&self) -> &str {
        match &self.kind {
            ParamErrorKind::Io(m) | ParamErrorKind::Parse(m) | ParamErrorKind::Invalid(m) => m,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((l, c)) = self.line_col {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": `{}`: {}", self.key, self.message())
    }
}

impl std::error::Error for ParamError {}

/// A rule broken by a value, before the file and position are attached.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    /// The key whose value is wrong.
    pub key: KeyPath,
    /// Why.
    pub message: String,
}

impl Invalid {
    /// A broken rule at `key`.
    pub fn new(key: KeyPath, message: impl Into<String>) -> Self {
        Self {
            key,
            message: message.into(),
        }
    }
}

/// Converts a byte offset in `src` to a 1-based line and column (in characters).
pub(crate) fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// The source span of the value at `path`, if the source has one.
pub(crate) fn span_of(src: &str, path: &KeyPath) -> Option<std::ops::Range<usize>> {
    let root = DeTable::parse(src).ok()?;
    let mut span = root.span();
    let mut value: Option<&DeValue<'_>> = None;
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    for seg in &path.0 {
        match seg {
            Seg::Key(k) => {
                let t = table.or(match value {
                    Some(DeValue::Table(t)) => Some(t),
                    _ => None,
                })?;
                let (key, v) = t.iter().find(|(key, _)| key.get_ref() == k)?;
                // A table header's value span can be empty; the key is a better anchor then.
                span = if v.span().is_empty() { key.span() } else { v.span() };
                value = Some(v.get_ref());
                table = None;
            }
            Seg::Index(i) => {
                let DeValue::Array(a) = value? else { return None };
                let v = a.get(*i)?;
                span = v.span();
                value = Some(v.get_ref());
            }
        }
    }
    Some(span)
}

/// The deepest key path whose value contains byte `offset`.
pub(crate) fn path_at(src: &str, offset: usize) -> KeyPath {
    fn walk(v: &DeValue<'_>, offset: usize, path: &mut KeyPath) {
        match v {
            DeValue::Table(t) => walk_table(t, offset, path),
            DeValue::Array(a) => {
                for (i, item) in a.iter().enumerate() {
                    if contains(item.span(), offset) || item_table_contains(item.get_ref(), offset) {
                        path.0.push(Seg::Index(i));
                        walk(item.get_ref(), offset, path);
                        return;
                    }
                }
            }
            _ => {}
        }
    }
    fn walk_table(t: &DeTable<'_>, offset: usize, path: &mut KeyPath) {
        for (k, v) in t.iter() {
            if contains(k.span(), offset) || contains(v.span(), offset) || item_table_contains(v.get_ref(), offset) {
                path.0.push(Seg::Key(k.get_ref().to_string()));
                walk(v.get_ref(), offset, path);
                return;
            }
        }
    }
    // Tables from `[header]` sections may carry no span of their own; look inside.
    fn item_table_contains(v: &DeValue<'_>, offset: usize) -> bool {
        match v {
            DeValue::Table(t) => t.iter().any(|(k, v)| {
                contains(k.span(), offset) || contains(v.span(), offset) || item_table_contains(v.get_ref(), offset)
            }),
            DeValue::Array(a) => a
                .iter()
                .any(|i| contains(i.span(), offset) || item_table_contains(i.get_ref(), offset)),
            _ => false,
        }
    }
    fn contains(r: std::ops::Range<usize>, offset: usize) -> bool {
        r.start <= offset && offset < r.end.max(r.start + 1)
    }
    let mut path = KeyPath::root();
    if let Ok(root) = DeTable::parse(src) {
        walk_table(root.get_ref(), offset, &mut path);
    }
    path
}

/// Attaches the file and position to a broken rule; with no source (a value
/// built in memory), the file and key alone.
pub(crate) fn locate(file: &Path, src: Option<&str>, e: Invalid) -> ParamError {
    // A key that is absent from the source (a default was used) is located at its parent.
    let mut probe = e.key.clone();
    let mut at = None;
    while let Some(src) = src
        && at.is_none()
        && !probe.0.is_empty()
    {
        at = span_of(src, &probe).map(|s| line_col(src, s.start));
        probe.0.pop();
    }
    ParamError {
        file: file.to_owned(),
        key: e.key,
        line_col: at,
        kind: ParamErrorKind::Invalid(e.message),
    }
}

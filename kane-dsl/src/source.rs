//! Source files and byte spans.

use std::ops::Range;
use std::path::{Path, PathBuf};

/// Index of a file in a [`SourceMap`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileId(pub u32);

/// A byte range in one file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Span {
    /// The file.
    pub file: FileId,
    /// First byte.
    pub start: u32,
    /// One past the last byte.
    pub end: u32,
}

impl Span {
    /// A span of `range` in `file`.
    pub fn new(file: FileId, range: Range<usize>) -> Span {
        Span {
            file,
            start: range.start as u32,
            end: range.end as u32,
        }
    }

    /// The smallest span covering both (same file assumed; otherwise `self`).
    pub fn to(self, other: Span) -> Span {
        if self.file != other.file {
            return self;
        }
        Span {
            file: self.file,
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// The byte range.
    pub fn range(self) -> Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// One loaded file.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// The path as given (shown in diagnostics).
    pub name: String,
    /// Where it was read from, for resolving relative includes.
    pub path: PathBuf,
    /// The text.
    pub text: String,
    line_starts: Vec<usize>,
}

/// All files of one model.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    files: Vec<SourceFile>,
}

impl SourceMap {
    /// An empty map.
    pub fn new() -> SourceMap {
        SourceMap::default()
    }

    /// Adds a file's text; `name` is what diagnostics print.
    pub fn add(&mut self, name: &str, path: &Path, text: String) -> FileId {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        self.files.push(SourceFile {
            name: name.to_owned(),
            path: path.to_owned(),
            text,
            line_starts,
        });
        FileId(self.files.len() as u32 - 1)
    }

    /// The file.
    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }

    /// All files with their ids.
    pub fn files(&self) -> impl Iterator<Item = (FileId, &SourceFile)> {
        self.files.iter().enumerate().map(|(i, f)| (FileId(i as u32), f))
    }

    /// The file id already given to `path`, if any.
    pub fn find(&self, path: &Path) -> Option<FileId> {
        self.files.iter().position(|f| f.path == path).map(|i| FileId(i as u32))
    }

    /// 1-based line and column (in characters) of a span's start.
    pub fn line_col(&self, span: Span) -> (usize, usize) {
        let f = self.file(span.file);
        let at = (span.start as usize).min(f.text.len());
        let line = f.line_starts.partition_point(|&s| s <= at) - 1;
        let start = f.line_starts[line];
        let col = f.text.get(start..at).map_or(at - start, |s| s.chars().count()) + 1;
        (line + 1, col)
    }

    /// The whole lines holding bytes `lo..hi` of a file, each with its
    /// line break: their byte range and the first one's 1-based number.
    pub fn lines_around(&self, file: FileId, lo: usize, hi: usize) -> (Range<usize>, usize) {
        let f = self.file(file);
        let first = f.line_starts.partition_point(|&s| s <= lo.min(f.text.len())) - 1;
        let after = f.line_starts.partition_point(|&s| s <= hi.min(f.text.len()));
        let end = f.line_starts.get(after).copied().unwrap_or(f.text.len());
        (f.line_starts[first]..end, first + 1)
    }

    /// `FILE:LINE:COL` of a span.
    pub fn locate(&self, span: Span) -> String {
        let (l, c) = self.line_col(span);
        format!("{}:{l}:{c}", self.file(span.file).name)
    }

    /// The source text of a span.
    pub fn slice(&self, span: Span) -> &str {
        self.file(span.file).text.get(span.range()).unwrap_or("")
    }
}

//! Reading a model's files: the root file and, recursively, the files it
//! includes, spliced in place. A UTF-8 byte-order mark at the start of a
//! file is skipped (editors on Windows write one).

use crate::ast::{Stmt, StmtKind};
use crate::diag::Diagnostic;
use crate::limits::MAX_INCLUDE_DEPTH;
use crate::parser::parse;
use crate::read::{Text, read};
use crate::source::{FileId, SourceMap, Span};
use std::path::{Path, PathBuf};

/// The statements of a model and the files they came from.
pub struct Loaded {
    /// Every file read.
    pub sources: SourceMap,
    /// The root file's statements with includes spliced in.
    pub stmts: Vec<Stmt>,
    /// Syntax and include errors.
    pub diagnostics: Vec<Diagnostic>,
}

/// Loads `path` and everything it includes. A file that cannot be read,
/// is not a regular file or is too large is an error; one that is not
/// UTF-8 is loaded with a diagnostic.
pub fn load_file(path: &Path) -> Result<Loaded, std::io::Error> {
    Ok(load(&path.display().to_string(), path, read(path)?))
}

/// Loads a model from text; `path` locates relative includes.
pub fn load_text(name: &str, path: &Path, text: String) -> Loaded {
    load(name, path, Text { text, invalid_at: None })
}

fn load(name: &str, path: &Path, text: Text) -> Loaded {
    let mut loader = Loader {
        sources: SourceMap::new(),
        diagnostics: Vec::new(),
        stack: Vec::new(),
    };
    let stmts = match loader.add(name, &canonical(path), text) {
        Some(root) => loader.file(root),
        None => Vec::new(),
    };
    Loaded {
        sources: loader.sources,
        stmts,
        diagnostics: loader.diagnostics,
    }
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned())
}

struct Loader {
    sources: SourceMap,
    diagnostics: Vec<Diagnostic>,
    /// The chain of includes being read, for cycle detection.
    stack: Vec<(FileId, Span)>,
}

impl Loader {
    /// Adds a file, without its byte-order mark; `None` if it is not UTF-8
    /// (reported at its first bad byte; it is not parsed).
    fn add(&mut self, name: &str, path: &Path, text: Text) -> Option<FileId> {
        let Text { mut text, invalid_at } = text;
        let bom = if text.starts_with('\u{feff}') {
            '\u{feff}'.len_utf8()
        } else {
            0
        };
        text.drain(..bom);
        let id = self.sources.add(name, path, text);
        let Some(at) = invalid_at else {
            return Some(id);
        };
        // The lossy text keeps the valid prefix, so the offset stands.
        let at = at - bom;
        self.diagnostics.push(
            Diagnostic::error("not-utf8", Span::new(id, at..at + 1), "this file is not UTF-8 text")
                .label("the first byte that is not UTF-8")
                .help("save the file as UTF-8"),
        );
        None
    }

    fn file(&mut self, id: FileId) -> Vec<Stmt> {
        let (stmts, diags) = parse(id, &self.sources.file(id).text);
        self.diagnostics.extend(diags);
        let mut out = Vec::new();
        for s in stmts {
            match &s.kind {
                StmtKind::Include(rel, span) => out.extend(self.include(id, rel, *span)),
                _ => out.push(s),
            }
        }
        out
    }

    fn include(&mut self, from: FileId, rel: &str, span: Span) -> Vec<Stmt> {
        let dir = self
            .sources
            .file(from)
            .path
            .parent()
            .map(Path::to_owned)
            .unwrap_or_default();
        let path = canonical(&dir.join(rel));
        if let Some(existing) = self.sources.find(&path) {
            let on_stack = existing == FileId(0) || self.stack.iter().any(|(f, _)| *f == existing);
            if on_stack {
                let chain: Vec<String> = std::iter::once(FileId(0))
                    .chain(self.stack.iter().map(|(f, _)| *f))
                    .chain([existing])
                    .map(|f| self.sources.file(f).name.clone())
                    .collect();
                let mut d = Diagnostic::error("include-cycle", span, format!("`{rel}` includes itself"))
                    .label("this include closes a cycle")
                    .help(format!("the chain is {}", chain.join(" -> ")));
                for (_, s) in &self.stack {
                    d = d.also(*s, "included from here");
                }
                self.diagnostics.push(d);
            }
            // A file already read (a diamond) contributes its statements once.
            return Vec::new();
        }
        if self.stack.len() >= MAX_INCLUDE_DEPTH {
            self.diagnostics.push(
                Diagnostic::error(
                    "include-depth",
                    span,
                    format!("includes nest more than {MAX_INCLUDE_DEPTH} files deep"),
                )
                .label("one file too many"),
            );
            return Vec::new();
        }
        let text = match read(&path) {
            Ok(t) => t,
            Err(e) => {
                // The folder as the user named it, not its absolute path.
                let shown_dir = Path::new(&self.sources.file(from).name)
                    .parent()
                    .map(|p| p.display().to_string())
                    .filter(|p| !p.is_empty())
                    .unwrap_or_else(|| ".".into());
                self.diagnostics.push(
                    Diagnostic::error("include-missing", span, format!("cannot read `{rel}`: {e}"))
                        .label("included here")
                        .help(format!(
                            "paths are relative to the including file's folder, here `{shown_dir}`"
                        )),
                );
                return Vec::new();
            }
        };
        let shown = Path::new(&self.sources.file(from).name)
            .parent()
            .map_or_else(|| PathBuf::from(rel), |p| p.join(rel));
        let Some(id) = self.add(&shown.display().to_string(), &path, text) else {
            return Vec::new();
        };
        self.stack.push((id, span));
        let stmts = self.file(id);
        self.stack.pop();
        stmts
    }
}

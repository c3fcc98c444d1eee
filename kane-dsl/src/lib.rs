//! The `.kane` model language: lexing, parsing with error recovery, name
//! resolution, type and consistency checks, and diagnostics that name
//! `FILE:LINE:COL`, show the line with a caret and hint at the fix.
//!
//! The result is a [`model::Model`]: every name resolved, every expression
//! typed as scalar or vector, loops unrolled and includes spliced in. The
//! crate knows no calculus; `kane-codegen` turns the model into equations.
//!
//! ```
//! let checked = kane_dsl::check_text("pendulum.kane", "
//! model pendulum
//! constant m = 1 [kg], l = 1 [m], g = 9.81 [m/s^2]
//! coordinate q
//! speed u
//! newtonian N
//! frame A = rotate(N, z, q)
//! point P = No - l*A.y
//! particle P mass m
//! gravity = -g*N.y
//! ");
//! assert!(checked.errors().next().is_none());
//! assert_eq!(checked.model.unwrap().coordinates[0].name, "q");
//! ```

pub mod ast;
mod autolev;
mod check;
pub mod diag;
pub mod lexer;
pub mod limits;
mod load;
pub mod model;
pub mod parser;
pub mod read;
pub mod source;
mod suggest;
pub mod units;

pub use diag::{Diagnostic, Severity, render_all};
pub use load::{Loaded, load_file, load_text};
pub use source::{FileId, SourceMap, Span};

use std::path::Path;

/// A model after checking: the model if there were no errors, and every
/// diagnostic (errors and warnings) found.
pub struct Checked {
    /// The files read.
    pub sources: SourceMap,
    /// The model, when there are no errors.
    pub model: Option<model::Model>,
    /// Errors and warnings, errors first.
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    /// The errors.
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.is_error())
    }

    /// Every diagnostic rendered.
    pub fn render(&self) -> String {
        render_all(&self.diagnostics, &self.sources)
    }
}

/// Reads, parses and checks a model file and the files it includes.
pub fn check_file(path: &Path) -> Result<Checked, std::io::Error> {
    Ok(finish(load_file(path)?, path))
}

/// Parses and checks a model given as text; `name` is shown in
/// diagnostics and locates relative includes.
pub fn check_text(name: &str, text: &str) -> Checked {
    finish(load_text(name, Path::new(name), text.to_owned()), Path::new(name))
}

fn finish(loaded: Loaded, path: &Path) -> Checked {
    let stem = path
        .file_stem()
        .map_or("model".into(), |s| s.to_string_lossy().into_owned());
    let Loaded {
        sources,
        stmts,
        mut diagnostics,
    } = loaded;
    let syntax_ok = !diagnostics.iter().any(Diagnostic::is_error);
    let (model, more) = check::check(FileId(0), &stem, &stmts);
    // A file that is not text was not parsed: checking the rest would only
    // report what it lacks.
    let all_read = !diagnostics.iter().any(|d| d.code == "not-utf8");
    // After a syntax error, name errors are often its echo (a definition
    // that failed to parse is then "unknown"), so only real checks of what
    // parsed are kept, and warnings about unused names are dropped.
    diagnostics.extend(more.into_iter().filter(|d| all_read && (syntax_ok || d.is_error())));
    diagnostics.sort_by_key(|d| (!d.is_error(), d.primary.0.file, d.primary.0.start));
    // A loop repeats its body's errors once per iteration; say each once.
    let mut seen = std::collections::HashSet::new();
    diagnostics.retain(|d| seen.insert((d.code, d.primary.0, d.message.clone())));
    if diagnostics.len() > limits::MAX_DIAGNOSTICS {
        let dropped = diagnostics.len() - limits::MAX_DIAGNOSTICS;
        let at = diagnostics[limits::MAX_DIAGNOSTICS].primary.0;
        diagnostics.truncate(limits::MAX_DIAGNOSTICS);
        diagnostics.push(
            Diagnostic::warning(
                "too-many-diagnostics",
                at,
                format!("{dropped} more errors or warnings not shown"),
            )
            .label("the first one not shown")
            .help("fix the errors above and check again"),
        );
    }
    let model = (!diagnostics.iter().any(Diagnostic::is_error)).then_some(model);
    Checked {
        sources,
        model,
        diagnostics,
    }
}

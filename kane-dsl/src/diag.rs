//! Diagnostics: errors and warnings with labelled spans, rendered with
//! `FILE:LINE:COL`, the source line and a caret under the offending span.

use crate::source::{SourceMap, Span};
use ariadne::{Config, IndexType, Label, Report, ReportKind};
use std::fmt::Write as _;

/// How bad.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// The model cannot be used.
    Error,
    /// The model works but something is probably a mistake.
    Warning,
}

/// One finding, with a primary span and optional secondary ones.
#[derive(Clone, Debug)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// A stable short code, such as `unknown-name`, for tests and docs.
    pub code: &'static str,
    /// What is wrong.
    pub message: String,
    /// The primary span and what to say under it.
    pub primary: (Span, String),
    /// Other spans worth showing (the earlier definition of a duplicate).
    pub secondary: Vec<(Span, String)>,
    /// What to do about it.
    pub help: Option<String>,
}

impl Diagnostic {
    /// An error at `span`.
    pub fn error(code: &'static str, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            primary: (span, String::new()),
            secondary: Vec::new(),
            help: None,
        }
    }

    /// A warning at `span`.
    pub fn warning(code: &'static str, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, span, message)
        }
    }

    /// Sets the text under the primary span.
    pub fn label(mut self, text: impl Into<String>) -> Diagnostic {
        self.primary.1 = text.into();
        self
    }

    /// Adds a secondary span.
    pub fn also(mut self, span: Span, text: impl Into<String>) -> Diagnostic {
        self.secondary.push((span, text.into()));
        self
    }

    /// Adds a hint.
    pub fn help(mut self, text: impl Into<String>) -> Diagnostic {
        self.help = Some(text.into());
        self
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Renders without colour: a `FILE:LINE:COL: error[code]: message`
    /// headline (what editors and `grep` look for), then the annotated
    /// source.
    pub fn render(&self, sources: &SourceMap) -> String {
        let (kind, word) = match self.severity {
            Severity::Error => (ReportKind::Error, "error"),
            Severity::Warning => (ReportKind::Warning, "warning"),
        };
        let mut out = format!(
            "{}: {word}[{}]: {}\n",
            sources.locate(self.primary.0),
            self.code,
            self.message
        );
        let name = |s: Span| sources.file(s.file).name.clone();
        let id = |s: Span| (name(s), s.range());
        let mut report = Report::build(kind, id(self.primary.0))
            .with_config(
                Config::default()
                    .with_color(false)
                    .with_index_type(IndexType::Byte),
            )
            .with_code(self.code)
            .with_message(&self.message)
            .with_label(Label::new(id(self.primary.0)).with_message(&self.primary.1));
        for (s, text) in &self.secondary {
            report = report.with_label(Label::new(id(*s)).with_message(text));
        }
        if let Some(h) = &self.help {
            report = report.with_help(h);
        }
        let cache = ariadne::sources(sources.files().map(|(_, f)| (f.name.clone(), f.text.clone())));
        let mut buf = Vec::new();
        if report.finish().write(cache, &mut buf).is_err() {
            // The headline alone still names the place.
            return out;
        }
        let _ = write!(out, "{}", String::from_utf8_lossy(&buf));
        out
    }
}

/// Renders a list of diagnostics, errors first in source order.
pub fn render_all(diags: &[Diagnostic], sources: &SourceMap) -> String {
    diags.iter().map(|d| d.render(sources)).collect()
}

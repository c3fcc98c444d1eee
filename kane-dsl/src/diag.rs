//! Diagnostics: errors and warnings with labelled spans, rendered with
//! `FILE:LINE:COL`, the source line and a caret under the offending span.

use crate::source::{FileId, SourceMap, Span};
use annotate_snippets::{Level, Renderer, Snippet};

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

    /// Renders without colour, in the style of rustc: the headline, then
    /// `--> FILE:LINE:COL`, the source line and a caret under the span,
    /// secondary spans (in the same or other files), and the hint.
    pub fn render(&self, sources: &SourceMap) -> String {
        let level = match self.severity {
            Severity::Error => Level::Error,
            Severity::Warning => Level::Warning,
        };
        let mut spans: Vec<(Span, &str, bool)> = vec![(self.primary.0, self.primary.1.as_str(), true)];
        spans.extend(self.secondary.iter().map(|(s, t)| (*s, t.as_str(), false)));
        // One snippet per file, the primary's first.
        let mut files: Vec<FileId> = Vec::new();
        for (s, _, _) in &spans {
            if !files.contains(&s.file) {
                files.push(s.file);
            }
        }
        let snippets = files.iter().map(|&f| {
            let file = sources.file(f);
            let here = || spans.iter().filter(move |x| x.0.file == f);
            // Only the lines shown are handed to the renderer, which walks
            // all it is given: a whole file per diagnostic would make a
            // file with an error on every line quadratic.
            let lo = here().map(|x| x.0.start as usize).min().unwrap_or(0);
            let hi = here().map(|x| x.0.end as usize).max().unwrap_or(0);
            let (lines, first_line) = sources.lines_around(f, lo, hi);
            // An empty file still shows where: on a blank first line.
            let text = match &file.text[lines.clone()] {
                "" => " ",
                t => t,
            };
            let mut snippet = Snippet::source(text)
                .line_start(first_line)
                .origin(&file.name)
                .fold(true);
            for (s, label, primary) in here() {
                let ann_level = if *primary { level } else { Level::Info };
                snippet = snippet.annotation(ann_level.span(visible(text, lines.start, *s)).label(label));
            }
            snippet
        });
        let mut message = level.title(&self.message).id(self.code).snippets(snippets);
        if let Some(h) = &self.help {
            message = message.footer(Level::Help.title(h));
        }
        format!("{}\n\n", Renderer::plain().render(message))
    }
}

/// A span's byte range made drawable in `text`, the lines from byte
/// `offset` of the file: inside the text, on character boundaries, and at
/// least one character wide (a missing token at the end of the file is
/// drawn under the last character).
fn visible(text: &str, offset: usize, s: Span) -> std::ops::Range<usize> {
    let len = text.len();
    let mut start = (s.start as usize).saturating_sub(offset).min(len);
    let mut end = (s.end as usize).saturating_sub(offset).clamp(start, len);
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    if start == end {
        if end < len {
            end += 1;
        } else {
            start = start.saturating_sub(1);
        }
    }
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    while !text.is_char_boundary(end) {
        end += 1;
    }
    start..end
}

/// Renders a list of diagnostics, errors first in source order.
pub fn render_all(diags: &[Diagnostic], sources: &SourceMap) -> String {
    diags.iter().map(|d| d.render(sources)).collect()
}

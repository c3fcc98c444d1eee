//! The translation's output so far: `.kane` lines with what they define
//! and use (for [`super::order`]), and the warnings.

use super::Located;
use super::lexer::Pos;
use super::order::{Item, render};
use super::target::K;

/// Lines and warnings, added as the file is read.
#[derive(Default)]
pub struct Output {
    /// The lines, by the statement they translate.
    pub items: Vec<Item>,
    /// What was not translated, and notes on what was read by habit.
    pub warnings: Vec<Located>,
}

impl Output {
    /// Adds a line at statement `key` defining and using names; returns
    /// its index, for replacing it later.
    pub fn put(&mut self, key: usize, line: String, defines: Vec<String>, needs: Vec<String>) -> usize {
        self.items.push(Item {
            key,
            lines: vec![line],
            defines,
            needs,
        });
        self.items.len() - 1
    }

    /// Adds a line that defines and uses nothing (a comment).
    pub fn line(&mut self, key: usize, line: String) {
        self.put(key, line, Vec::new(), Vec::new());
    }

    /// Marks statement `key` (`text`) as not translated, for the reason `e`.
    pub fn not_translated(&mut self, key: usize, text: &str, e: Located) {
        self.line(key, format!("# not translated: {text}"));
        self.warn(e.pos, format!("not translated: {}", e.message));
    }

    /// Adds a warning.
    pub fn warn(&mut self, pos: Pos, message: String) {
        self.warnings.push(Located::new(pos, message));
    }

    /// The lines in order after `header`, and the warnings in file order.
    pub fn finish(mut self, header: String) -> (String, Vec<Located>) {
        self.warnings.sort_by_key(|w| w.pos);
        (header + &render(self.items), self.warnings)
    }
}

/// The names `ks` use.
pub fn needs(ks: &[&K]) -> Vec<String> {
    let mut out = Vec::new();
    for k in ks {
        k.names(&mut out);
    }
    out
}

/// `ks` separated by commas.
pub fn list(ks: &[K]) -> String {
    ks.iter().map(K::to_string).collect::<Vec<_>>().join(", ")
}

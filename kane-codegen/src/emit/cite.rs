//! Source citations for generated documentation: which `.kane` lines an
//! item comes from.

use kane_dsl::{SourceMap, Span};

/// `file line 3` or `file lines 3, 7, 12`, grouped by file in order of
/// first appearance; empty if there are no spans.
pub(super) fn cite(map: &SourceMap, spans: impl IntoIterator<Item = Span>) -> String {
    let mut files: Vec<(String, Vec<usize>)> = Vec::new();
    for s in spans {
        let name = map.file(s.file).name.clone();
        let (line, _) = map.line_col(s);
        match files.iter_mut().find(|(f, _)| *f == name) {
            Some((_, lines)) => {
                if !lines.contains(&line) {
                    lines.push(line);
                }
            }
            None => files.push((name, vec![line])),
        }
    }
    files
        .into_iter()
        .map(|(f, mut lines)| {
            lines.sort_unstable();
            let list: Vec<String> = lines.iter().map(usize::to_string).collect();
            let word = if lines.len() == 1 { "line" } else { "lines" };
            format!("`{f}` {word} {}", list.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// ` (from ...)` for a doc sentence, or nothing.
pub(super) fn from(map: &SourceMap, spans: impl IntoIterator<Item = Span>) -> String {
    let c = cite(map, spans);
    if c.is_empty() { c } else { format!(" From {c}.") }
}

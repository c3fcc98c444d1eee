//! Where a generated function's error comes from, as `FILE:LINE:COL`.

use kane_dsl::{SourceMap, Span};

/// `FILE:LINE:COL` of `span`.
pub(super) fn location(map: &SourceMap, span: Span) -> String {
    let (line, col) = map.line_col(span);
    format!("{}:{line}:{col}", map.file(span.file).name)
}

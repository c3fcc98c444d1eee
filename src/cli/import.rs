//! `kane import`: an AUTOLEV file to `.kane`, warnings on stderr.

use super::Failure;
use crate::import::{Located, import as translate, model_name, not_utf8};
use std::io::Write;
use std::path::Path;

/// Translates `file` to `path` (written whole or not at all) or `out`.
pub fn import(file: &Path, path: Option<&Path>, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), Failure> {
    let read =
        kane_dsl::read::read(file).map_err(|e| Failure::Usage(format!("cannot read {}: {e}", file.display())))?;
    let located = |e: Located, err: &mut dyn Write| {
        let _ = writeln!(err, "error: {}:{}: {}", file.display(), e.pos, e.message);
        Failure::Model(String::new())
    };
    if let Some(at) = read.invalid_at {
        return Err(located(not_utf8(&read.text, at), err));
    }
    let stem = file.file_stem().map_or_else(|| "model".into(), |s| s.to_string_lossy());
    let source = file.file_name().map_or_else(|| "model".into(), |s| s.to_string_lossy());
    let t = translate(&model_name(&stem), &source, &read.text).map_err(|e| located(e, err))?;
    for w in &t.warnings {
        let _ = writeln!(err, "warning: {}:{}: {}", file.display(), w.pos, w.message);
    }
    match path {
        Some(p) => kane_runtime::fs::replace_file(p, &t.text)
            .map_err(|e| Failure::Model(format!("cannot write {}: {e}", p.display()))),
        None => out
            .write_all(t.text.as_bytes())
            .map_err(|e| Failure::Model(format!("cannot write the output: {e}"))),
    }
}

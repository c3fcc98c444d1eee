//! Reading, checking and building a model, with diagnostics on stderr.

use super::Failure;
use kane_codegen::model::{Built, build};
use kane_dsl::{Checked, SourceMap, check_file, render_all};
use std::io::Write;
use std::path::Path;

/// Parses and checks `file`, printing every diagnostic.
pub fn checked(file: &Path, err: &mut dyn Write) -> Result<Checked, Failure> {
    let checked = check_file(file).map_err(|e| Failure::Usage(format!("cannot read {}: {e}", file.display())))?;
    let _ = write!(err, "{}", checked.render());
    let n = checked.errors().count();
    if n > 0 {
        let s = if n == 1 { "" } else { "s" };
        return Err(Failure::Model(format!("{}: {n} error{s}", file.display())));
    }
    Ok(checked)
}

/// Checks `file` and forms its equations.
pub fn built(file: &Path, err: &mut dyn Write) -> Result<Built, Failure> {
    built_with_sources(file, err).map(|(b, _)| b)
}

/// [`built`], with the files read (for citing source lines).
pub fn built_with_sources(file: &Path, err: &mut dyn Write) -> Result<(Built, SourceMap), Failure> {
    let checked = checked(file, err)?;
    let model = checked.model.as_ref().expect("a model without errors");
    let built = build(model).map_err(|d| {
        let _ = write!(err, "{}", render_all(&[*d], &checked.sources));
        Failure::Model(String::new())
    })?;
    Ok((built, checked.sources))
}

/// `f`, or, if it is an engine error that a statement of the model causes,
/// that error rendered at the statement (and then already printed).
pub fn located(f: Failure, built: &Built, sources: &SourceMap, err: &mut dyn Write) -> Failure {
    match &f {
        Failure::Engine(e) => match built.locate(e) {
            Some(d) => {
                let _ = write!(err, "{}", render_all(&[d], sources));
                Failure::Model(String::new())
            }
            None => f,
        },
        _ => f,
    }
}

//! The model's names that become Rust identifiers, checked before any code
//! is emitted, so that a name Rust cannot take (`self`, `Self`, `super`,
//! `crate`, `_`, even raw) is reported where it is declared, as
//! `FILE:LINE:COL`, rather than with no place from deep in the emission.

use super::ident;
use crate::Error;
use crate::model::Built;
use kane_dsl::{SourceMap, Span};

/// `FILE:LINE:COL` of `span`.
pub(super) fn location(map: &SourceMap, span: Span) -> String {
    let (line, col) = map.line_col(span);
    format!("{}:{line}:{col}", map.file(span.file).name)
}

/// Fails at the first declaration whose name cannot be a Rust identifier:
/// constants (`Params` fields), coordinates and speeds (`State` fields),
/// external functions (`Host` methods) and their parameters (the methods'
/// arguments).
pub(super) fn check(b: &Built, map: &SourceMap) -> Result<(), Error> {
    let d = &b.declared;
    let constants = d.constants.iter().map(|c| (c.name.as_str(), c.span));
    let states = d.coordinates.iter().chain(&d.speeds).map(|n| (n.name.as_str(), n.span));
    let externals = d
        .externals
        .iter()
        .flat_map(|e| std::iter::once((e.name.as_str(), e.span)).chain(e.params.iter().map(|p| (p.as_str(), e.span))));
    for (name, span) in constants.chain(states).chain(externals) {
        ident(name).map_err(|e| Error::Model(format!("{}: {e}", location(map, span))))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check;
    use crate::model::build;

    fn checked(text: &str) -> Result<(), crate::Error> {
        let c = kane_dsl::check_text("names.kane", text);
        assert_eq!(c.errors().count(), 0, "{}", c.render());
        check(&build(c.model.as_ref().expect("a model")).expect("builds"), &c.sources)
    }

    #[test]
    fn a_name_rust_cannot_take_is_located() {
        let e = checked("newtonian N\ncoordinate q\nspeed u\nconstant self = 1\n")
            .expect_err("`self` is no field name")
            .to_string();
        assert!(
            e.starts_with("names.kane:4:10: `self` cannot be a Rust field name"),
            "{e}"
        );
        let e = checked("newtonian N\ncoordinate q\nspeed super\n")
            .expect_err("nor `super`")
            .to_string();
        assert!(e.starts_with("names.kane:3:"), "{e}");
    }

    #[test]
    fn keywords_become_raw_identifiers() {
        checked("newtonian N\ncoordinate q\nspeed u\nconstant fn = 1, type = 2\n").expect("r#fn, r#type");
    }
}

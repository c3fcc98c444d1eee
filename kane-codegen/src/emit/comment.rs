//! Line comments in generated code. Tokens carry no comments, so a
//! comment travels through `syn` and `prettyplease` as a marker statement,
//! `__kane_comment!("...");`, that [`expand`] turns into `// ...` after
//! formatting.

use proc_macro2::TokenStream;
use quote::quote;

const MARKER: &str = "__kane_comment!(";

/// A statement that becomes the comment `// text`.
pub(super) fn comment(text: &str) -> TokenStream {
    quote!(__kane_comment!(#text);)
}

/// `code` with each marker statement replaced by its comment, at the
/// statement's indentation. `prettyplease` writes a short marker on one
/// line and breaks a long one after `(`, its literal alone on the next.
pub(super) fn expand(code: &str) -> Result<String, String> {
    let mut out = String::with_capacity(code.len());
    let mut lines = code.lines();
    while let Some(line) = lines.next() {
        let body = line.trim_start();
        let Some(rest) = body.strip_prefix(MARKER) else {
            if body.contains(MARKER) {
                return Err(format!(
                    "internal: a comment marker is not a statement of its own: {line}"
                ));
            }
            out.push_str(line);
            out.push('\n');
            continue;
        };
        let literal = match rest.strip_suffix(");") {
            Some(literal) => literal.to_owned(),
            None => {
                let literal = lines.next().unwrap_or_default().trim().trim_end_matches(',').to_owned();
                if lines.next().map(str::trim) != Some(");") {
                    return Err(format!(
                        "internal: a comment marker is cut where it should not be: {line}"
                    ));
                }
                literal
            }
        };
        let text = syn::parse_str::<syn::LitStr>(&literal)
            .map_err(|e| format!("internal: a comment marker does not parse: {e}"))?
            .value();
        out.push_str(&line[..line.len() - body.len()]);
        out.push_str("// ");
        out.push_str(&text);
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_marker_becomes_a_comment_at_its_indentation() {
        let c = comment("M[0,1]: from `a \"b\".kane` line 3");
        let tokens = quote!(
            fn f() -> f64 {
                #c
                1.0
            }
        );
        let file: syn::File = syn::parse2(tokens).expect("parses");
        let code = expand(&prettyplease::unparse(&file)).expect("expands");
        assert_eq!(
            code,
            "fn f() -> f64 {\n    // M[0,1]: from `a \"b\".kane` line 3\n    1.0\n}\n"
        );
    }

    #[test]
    fn a_long_marker_broken_over_lines_becomes_one_comment() {
        let text = format!("f[0]: from `x.kane` lines {}", "1, ".repeat(40));
        let c = comment(&text);
        let file: syn::File = syn::parse2(quote!(fn f() { #c })).expect("parses");
        let formatted = prettyplease::unparse(&file);
        assert!(formatted.lines().count() > 3, "the marker is broken: {formatted}");
        assert_eq!(
            expand(&formatted).expect("expands"),
            format!("fn f() {{\n    // {text}\n}}\n")
        );
    }
}

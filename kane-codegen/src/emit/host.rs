//! The `Host` trait of a generated module: one method per external
//! function, which the host program implements (contact geometry, splines,
//! meshes...).

use super::cite::from;
use super::ident;
use crate::Error;
use crate::cse::{Op, Program};
use crate::expr::ExtFn;
use crate::model::Built;
use kane_dsl::SourceMap;
use proc_macro2::{Ident, TokenStream};
use quote::quote;
use std::collections::{BTreeMap, BTreeSet};

/// A `Host` method, and for a component of a vector function, which one.
pub(super) type Method = (Ident, Option<usize>);

/// Each external function's method.
pub(super) fn methods(b: &Built) -> Result<Vec<(ExtFn, Method)>, Error> {
    let mut out = Vec::new();
    for (decl, fns) in b.declared.externals.iter().zip(&b.externals) {
        let method = ident(&decl.name)?;
        let vector = decl.vector_in.is_some();
        for (k, &f) in fns.iter().enumerate() {
            out.push((f, (method.clone(), vector.then_some(k))));
        }
    }
    Ok(out)
}

/// The partial derivatives each function's programs ask for.
#[derive(Default)]
pub(super) struct Used(BTreeMap<ExtFn, BTreeSet<Vec<u8>>>);

impl Used {
    /// Records the external calls of `prog`.
    pub(super) fn record(&mut self, prog: &Program) {
        for op in &prog.instrs {
            if let Op::Ext { f, partials, .. } = op {
                self.0.entry(*f).or_default().insert(partials.clone());
            }
        }
    }
}

/// `the value`, `∂/∂phi`, `∂²/∂phi∂s`...
fn describe(partials: &[u8], params: &[String]) -> String {
    if partials.is_empty() {
        return "the value".into();
    }
    let n = partials.len();
    let power = |k: usize| match k {
        1 => String::new(),
        2 => "²".into(),
        3 => "³".into(),
        k => format!("^{k}"),
    };
    let mut denom = String::new();
    let mut i = 0;
    while i < n {
        let j = partials[i..].iter().take_while(|&&p| p == partials[i]).count();
        denom.push_str(&format!("∂{}{}", params[partials[i] as usize], power(j)));
        i += j;
    }
    format!("`∂{}/{denom}` (`&{partials:?}`)", power(n))
}

/// The trait, with documentation of each method's arguments, frame, source
/// line and the derivatives the equations need. A model with no external
/// functions gets an empty trait that every type implements, so that the
/// functions' signatures are the same for every model.
pub(super) fn host_trait(b: &Built, used: &Used, map: &SourceMap) -> Result<TokenStream, Error> {
    if b.declared.externals.is_empty() {
        return Ok(quote! {
            /// The functions the host program supplies: none for this model,
            /// so every type is a host (pass `&()`).
            pub trait Host {}
            impl<T: ?Sized> Host for T {}
        });
    }
    let mut items = Vec::new();
    for (decl, fns) in b.declared.externals.iter().zip(&b.externals) {
        let method = ident(&decl.name)?;
        let args: Vec<Ident> = decl.params.iter().map(|p| ident(p)).collect::<Result<_, _>>()?;
        let needed: BTreeSet<&Vec<u8>> = fns.iter().filter_map(|f| used.0.get(f)).flatten().collect();
        let needed: Vec<String> = needed.iter().map(|p| describe(p, &decl.params)).collect();
        let what = match decl.vector_in {
            Some(f) => format!(
                "`{}({})`, a vector given by its components in `{}`",
                decl.name,
                decl.params.join(", "),
                b.declared.frames[f].name
            ),
            None => format!("`{}({})`", decl.name, decl.params.join(", ")),
        };
        let doc = format!(
            "{what}, or the partial derivative named by `partials` (argument indices, sorted; empty for the \
             value).{} The equations ask for: {}.",
            from(map, [decl.span]),
            if needed.is_empty() {
                "nothing".into()
            } else {
                needed.join(", ")
            }
        );
        let ret = if decl.vector_in.is_some() {
            quote!([f64; 3])
        } else {
            quote!(f64)
        };
        items.push(quote! {
            #[doc = #doc]
            fn #method(&self, partials: &[u8], #(#args: f64),*) -> #ret;
        });
    }
    Ok(quote! {
        /// The functions the host program supplies, with their derivatives.
        #[allow(non_snake_case)]
        pub trait Host {
            #(#items)*
        }
    })
}

#[cfg(test)]
mod tests {
    use super::describe;

    #[test]
    fn derivatives_are_named_by_their_arguments() {
        let p = ["phi".to_owned(), "s".to_owned()];
        assert_eq!(describe(&[], &p), "the value");
        assert_eq!(describe(&[0], &p), "`∂/∂phi` (`&[0]`)");
        assert_eq!(describe(&[0, 0, 1], &p), "`∂³/∂phi²∂s` (`&[0, 0, 1]`)");
    }
}

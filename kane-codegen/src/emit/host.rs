//! The `Host` trait of a generated module: one method per external
//! function, which the host program implements (contact geometry, splines,
//! meshes...), returning the function's jet: its value and the partial
//! derivatives the equations use, in a struct generated for that function.
//! One call gives a point's value, gradient and Hessian, so a host computes
//! its geometry once per point instead of once per partial derivative.

use super::cite::from;
use super::ident;
use super::location::location;
use crate::Error;
use crate::cse::{Op, Program};
use crate::expr::ExtFn;
use crate::model::Built;
use kane_dsl::SourceMap;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::{BTreeMap, BTreeSet};

/// An external function's `Host` method, as a call reads it.
#[derive(Clone)]
pub(super) struct Method {
    /// The declaration's index: the components of a vector function share
    /// their method, and so one call.
    pub decl: usize,
    /// The method.
    pub name: Ident,
    /// The jet struct it returns.
    pub jet: Ident,
    /// For a component of a vector function, which one.
    pub component: Option<usize>,
}

/// `tibia_medial_gap` → `TibiaMedialGapJet`.
fn jet_name(name: &str) -> String {
    let mut out = String::new();
    for part in name.split('_') {
        let mut cs = part.chars();
        if let Some(c) = cs.next() {
            out.extend(c.to_uppercase());
            out.push_str(cs.as_str());
        }
    }
    out + "Jet"
}

/// Each external function's method. Two declarations whose jet structs
/// would have the same name (`a_b` and `aB`) are an error at the second.
pub(super) fn methods(b: &Built, map: &SourceMap) -> Result<Vec<(ExtFn, Method)>, Error> {
    let mut out = Vec::new();
    let mut jets: BTreeMap<String, &str> = BTreeMap::new();
    for (decl, (d, fns)) in b.declared.externals.iter().zip(&b.externals).enumerate() {
        let jet = jet_name(&d.name);
        if let Some(other) = jets.insert(jet.clone(), &d.name) {
            return Err(Error::Model(format!(
                "{}: external functions `{other}` and `{}` would share the jet struct `{jet}`; rename one",
                location(map, d.span),
                d.name
            )));
        }
        let method = Method {
            decl,
            name: ident(&d.name)?,
            jet: Ident::new(&jet, Span::call_site()),
            component: None,
        };
        let vector = d.vector_in.is_some();
        for (k, &f) in fns.iter().enumerate() {
            let component = vector.then_some(k);
            out.push((
                f,
                Method {
                    component,
                    ..method.clone()
                },
            ));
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

/// The jet's field holding the derivatives of order `k`.
fn field(k: usize) -> Ident {
    match k {
        0 => format_ident!("value"),
        1 => format_ident!("gradient"),
        2 => format_ident!("hessian"),
        k => format_ident!("d{}", k),
    }
}

/// Where a partial derivative (argument indices, sorted) is in a jet:
/// `value`, `gradient[0]`, `hessian[0][1]`...
fn place(partials: &[u8]) -> TokenStream {
    let f = field(partials.len());
    let at = partials.iter().map(|&p| Literal::usize_unsuffixed(p.into()));
    quote!(#f #([#at])*)
}

/// The generated code's read of `partials` of component `component` (for
/// a vector function) from the jet `jet`.
pub(super) fn read(jet: &Ident, partials: &[u8], component: Option<usize>) -> TokenStream {
    let at = place(partials);
    let c = component.map(Literal::usize_unsuffixed).map(|c| quote!([#c]));
    quote!(#jet.#at #c)
}

/// `value`, `` `gradient[0]` (`∂/∂phi`) ``, `` `hessian[0][1]` (`∂²/∂phi∂s`) ``...
fn describe(partials: &[u8], params: &[String]) -> String {
    let at: String = place(partials).to_string().split_whitespace().collect();
    if partials.is_empty() {
        return format!("`{at}`");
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
    format!("`{at}` (`∂{}/{denom}`)", power(n))
}

/// The documentation of field `k` of a jet of a function of `params`;
/// `frame` names a vector's components.
fn field_doc(k: usize, params: &[String], frame: Option<&str>) -> String {
    let of = format!(
        "of `({})`{}",
        params.join(", "),
        frame.map_or(String::new(), |f| format!(", components in `{f}`"))
    );
    match k {
        0 => format!(
            "The value{}.",
            frame.map_or(String::new(), |f| format!(", components in `{f}`"))
        ),
        1 => format!("`gradient[i]`: the derivative by argument `i` {of}."),
        2 => format!(
            "`hessian[i][j]`: the second derivative by arguments `i` and `j` {of}; symmetric, and the equations read `i ≤ j`."
        ),
        k => format!(
            "`{}[i]...`: the derivative of order {k} by {k} arguments {of}; symmetric, and the equations read indices in increasing order.",
            field(k)
        ),
    }
}

/// The jet structs and the trait, with documentation of each method's
/// arguments, frame, source line and the derivatives the equations read.
/// A model with no external functions gets an empty trait that every type
/// implements, so that the functions' signatures are the same for every
/// model.
pub(super) fn host_trait(b: &Built, used: &Used, map: &SourceMap) -> Result<TokenStream, Error> {
    if b.declared.externals.is_empty() {
        return Ok(quote! {
            /// The functions the host program supplies: none for this model,
            /// so every type is a host (pass `&()`).
            pub trait Host {}
            impl<T: ?Sized> Host for T {}
        });
    }
    let mut jets = Vec::new();
    let mut items = Vec::new();
    for (decl, fns) in b.declared.externals.iter().zip(&b.externals) {
        let method = ident(&decl.name)?;
        let jet = Ident::new(&jet_name(&decl.name), Span::call_site());
        let args: Vec<Ident> = decl.params.iter().map(|p| ident(p)).collect::<Result<_, _>>()?;
        let needed: BTreeSet<&Vec<u8>> = fns.iter().filter_map(|f| used.0.get(f)).flatten().collect();
        let orders: BTreeSet<usize> = needed.iter().map(|p| p.len()).collect();
        let read: Vec<String> = needed.iter().map(|p| describe(p, &decl.params)).collect();
        let frame = decl.vector_in.map(|f| b.declared.frames[f].name.as_str());
        let call = format!("`{}({})`", decl.name, decl.params.join(", "));
        let what = match frame {
            Some(f) => format!("{call}, a vector given by its components in `{f}`"),
            None => call.clone(),
        };
        let arity = Literal::usize_unsuffixed(decl.params.len());
        let fields = orders.iter().map(|&k| {
            let name = field(k);
            let doc = field_doc(k, &decl.params, frame);
            let mut ty = if frame.is_some() { quote!([f64; 3]) } else { quote!(f64) };
            for _ in 0..k {
                ty = quote!([#ty; #arity]);
            }
            quote!(#[doc = #doc] pub #name: #ty,)
        });
        let jet_doc = format!(
            "The jet of {call} at one argument list: its value and the partial derivatives the equations \
             use, as [`Host::{}`] returns it.",
            decl.name
        );
        jets.push(quote! {
            #[doc = #jet_doc]
            #[derive(Clone, Copy, Debug, PartialEq)]
            pub struct #jet {
                #(#fields)*
            }
        });
        let doc = format!(
            "{what}, with its partial derivatives.{} Each generated function calls it once per distinct \
             argument list and reads from the jet: {}.",
            from(map, [decl.span]),
            if read.is_empty() {
                "nothing".into()
            } else {
                read.join(", ")
            }
        );
        items.push(quote! {
            #[doc = #doc]
            fn #method(&self, #(#args: f64),*) -> #jet;
        });
    }
    Ok(quote! {
        #(#jets)*

        /// The functions the host program supplies, each with its derivatives.
        #[allow(non_snake_case)]
        pub trait Host {
            #(#items)*
        }
    })
}

#[cfg(test)]
mod tests {
    use super::{describe, jet_name, read};
    use quote::format_ident;

    #[test]
    fn derivatives_are_named_by_their_place_and_arguments() {
        let p = ["phi".to_owned(), "s".to_owned()];
        assert_eq!(describe(&[], &p), "`value`");
        assert_eq!(describe(&[0], &p), "`gradient[0]` (`∂/∂phi`)");
        assert_eq!(describe(&[0, 1], &p), "`hessian[0][1]` (`∂²/∂phi∂s`)");
        assert_eq!(describe(&[0, 0, 1], &p), "`d3[0][0][1]` (`∂³/∂phi²∂s`)");
    }

    #[test]
    fn a_component_is_read_after_its_derivative() {
        let j = format_ident!("j0");
        assert_eq!(read(&j, &[1, 2], Some(0)).to_string(), "j0 . hessian [1] [2] [0]");
        assert_eq!(read(&j, &[], None).to_string(), "j0 . value");
    }

    #[test]
    fn jet_structs_are_named_in_camel_case() {
        assert_eq!(jet_name("tibia_medial_gap"), "TibiaMedialGapJet");
        assert_eq!(jet_name("height"), "HeightJet");
        assert_eq!(jet_name("_a__b"), "ABJet");
    }
}

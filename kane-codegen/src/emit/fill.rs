//! A generated function's matrices and vectors filled entry by entry
//! (`m[(2, 1)] = x7;`), each entry or row after a comment citing the
//! `.kane` lines it comes from: a reader finds an entry by the index the
//! listing gives it (`M[2,1]`) and sees where it comes from beside it.

use super::comment::comment;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

/// The statements that fill a function's results.
#[derive(Default)]
pub(super) struct Fill {
    stmts: Vec<TokenStream>,
}

impl Fill {
    /// `let mut name = SMatrix::<f64, rows, cols>::zeros();`
    pub(super) fn matrix(&mut self, name: &Ident, rows: &TokenStream, cols: &TokenStream) {
        self.stmts.push(quote! {
            let mut #name = ::kane_runtime::nalgebra::SMatrix::<f64, #rows, #cols>::zeros();
        });
    }

    /// `let mut name = SVector::<f64, rows>::zeros();`
    pub(super) fn vector(&mut self, name: &Ident, rows: &TokenStream) {
        self.stmts.push(quote! {
            let mut #name = ::kane_runtime::nalgebra::SVector::<f64, #rows>::zeros();
        });
    }

    /// `let mut name = [0.0; len];`
    pub(super) fn array(&mut self, name: &Ident, len: &TokenStream) {
        self.stmts.push(quote!(let mut #name = [0.0; #len];));
    }

    /// The comment `// text` before what follows.
    pub(super) fn note(&mut self, text: &str) {
        self.stmts.push(comment(text));
    }

    /// `name[(r, c)] = value;`
    pub(super) fn entry(&mut self, name: &Ident, (r, c): (usize, usize), value: &TokenStream) {
        let (r, c) = (Literal::usize_unsuffixed(r), Literal::usize_unsuffixed(c));
        self.stmts.push(quote!(#name[(#r, #c)] = #value;));
    }

    /// `name[i] = value;`
    pub(super) fn element(&mut self, name: &Ident, i: usize, value: &TokenStream) {
        let i = Literal::usize_unsuffixed(i);
        self.stmts.push(quote!(#name[#i] = #value;));
    }

    /// The statements, then `result`.
    pub(super) fn then(self, result: TokenStream) -> TokenStream {
        let stmts = self.stmts;
        quote!(#(#stmts)* #result)
    }
}

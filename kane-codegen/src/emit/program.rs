//! A CSE'd [`Program`] as Rust statements: one `let` per temporary.

use crate::Error;
use crate::cse::{Op, Operand, Program};
use crate::expr::{ExtFn, Func, Symbol};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use rustc_hash::FxHashMap;

/// How generated code reads each symbol (`p.m`, `q[0]`, `t`, ...) and calls
/// each external function.
#[derive(Clone, Default)]
pub(super) struct Access {
    /// Each symbol's place.
    pub symbols: FxHashMap<Symbol, TokenStream>,
    /// Each external function's `Host` method.
    pub externals: FxHashMap<ExtFn, super::host::Method>,
}

/// A temporary's variable: `x12`, or for one the model names `z_x12`
/// (`r_A_x_x12` for `r[A.x]`). The number ends every name, so two
/// temporaries never share one.
fn temporary(prog: &Program, i: u32) -> Ident {
    match prog.labels.get(&i) {
        None => format_ident!("x{}", i),
        Some(label) => {
            let mut name: String = label
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect();
            name = name.trim_end_matches('_').to_owned();
            format_ident!("{}_x{}", name, i)
        }
    }
}

fn operand(o: &Operand, prog: &Program, access: &Access) -> Result<TokenStream, Error> {
    Ok(match o {
        Operand::Num(n) => {
            let x = n.to_f64();
            if !x.is_finite() {
                return Err(Error::Model(format!(
                    "a coefficient of the equations is {x}, out of the range of f64"
                )));
            }
            let lit = Literal::f64_unsuffixed(x.abs());
            if x < 0.0 { quote!(-#lit) } else { quote!(#lit) }
        }
        Operand::Sym(s) => access
            .symbols
            .get(s)
            .cloned()
            .ok_or_else(|| Error::Model(format!("`{s}` has no place in the generated code")))?,
        Operand::Tmp(i) => {
            let id = temporary(prog, *i);
            quote!(#id)
        }
    })
}

fn func(f: Func, a: TokenStream) -> TokenStream {
    match f {
        Func::Sin => quote!(f64::sin(#a)),
        Func::Cos => quote!(f64::cos(#a)),
        Func::Tan => quote!(f64::tan(#a)),
        Func::Asin => quote!(f64::asin(#a)),
        Func::Acos => quote!(f64::acos(#a)),
        Func::Atan => quote!(f64::atan(#a)),
        Func::Exp => quote!(f64::exp(#a)),
        Func::Ln => quote!(f64::ln(#a)),
        Func::Abs => quote!(f64::abs(#a)),
        Func::Sign => quote!(::kane_runtime::sign(#a)),
    }
}

/// The statements computing a program's temporaries, and one expression
/// per output. An external function is called once per distinct argument
/// list, where the program first reads it (its arguments are computed by
/// then), and every derivative and component is read from that jet.
pub(super) fn lower(prog: &Program, access: &Access) -> Result<(Vec<TokenStream>, Vec<TokenStream>), Error> {
    let mut stmts = Vec::with_capacity(prog.instrs.len());
    // Each (declaration, arguments)'s jet: the CSE'd program gives equal
    // arguments the same operands, so equal keys are equal calls.
    let mut calls: FxHashMap<(usize, Vec<Operand>), Ident> = FxHashMap::default();
    for (i, op) in prog.instrs.iter().enumerate() {
        let o = |x: &Operand| operand(x, prog, access);
        let value = match op {
            Op::Add(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a + #b)
            }
            Op::Sub(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a - #b)
            }
            Op::Mul(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a * #b)
            }
            Op::Div(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(#a / #b)
            }
            Op::Neg(a) => {
                let a = o(a)?;
                quote!(-#a)
            }
            Op::Powi(a, n) => {
                let a = o(a)?;
                quote!(f64::powi(#a, #n))
            }
            Op::Powf(a, b) => {
                let (a, b) = (o(a)?, o(b)?);
                quote!(f64::powf(#a, #b))
            }
            Op::Sqrt(a) => {
                let a = o(a)?;
                quote!(f64::sqrt(#a))
            }
            Op::Func(f, a) => func(*f, o(a)?),
            Op::Atan2(y, x) => {
                let (y, x) = (o(y)?, o(x)?);
                quote!(f64::atan2(#y, #x))
            }
            Op::Ext { f, partials, args } => {
                let m = access
                    .externals
                    .get(f)
                    .ok_or_else(|| Error::Model(format!("external function `{}` has no host method", f.name())))?;
                let key = (m.decl, args.clone());
                let jet = match calls.get(&key) {
                    Some(id) => id.clone(),
                    None => {
                        let id = format_ident!("j{}", calls.len());
                        let args = args.iter().map(o).collect::<Result<Vec<_>, _>>()?;
                        let (method, ty) = (&m.name, &m.jet);
                        stmts.push(quote!(let #id: #ty = h.#method(#(#args),*);));
                        calls.insert(key, id.clone());
                        id
                    }
                };
                super::host::read(&jet, partials, m.component)
            }
        };
        let id = temporary(prog, i as u32);
        stmts.push(quote!(let #id: f64 = #value;));
    }
    let outs = prog
        .outputs
        .iter()
        .map(|x| operand(x, prog, access))
        .collect::<Result<_, _>>()?;
    Ok((stmts, outs))
}

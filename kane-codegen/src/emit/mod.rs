//! Rust emission: a built model becomes a module of plain `f64` functions.
//!
//! The module holds a `Params` struct (every constant, serde-loadable, with
//! the file's defaults), the sizes and names of the state, and functions for
//! the kinematical equations, the mass matrix and forcing together, the
//! constraint matrices and the outputs. Each function is a straight-line
//! program after common-subexpression elimination: no allocation and no
//! symbolic work at run time. Tokens are built with `quote`, checked by
//! parsing them with `syn` and formatted with `prettyplease`, so the same
//! model always gives the same bytes.

mod program;

use crate::Error;
use crate::cse::Program;
use crate::expr::{Expr, Symbol};
use crate::model::Built;
use proc_macro2::{Ident, Span, TokenStream};
use program::{Access, lower};
use quote::{format_ident, quote};

/// A Rust identifier for a model name (raw if it is a keyword).
fn ident(name: &str) -> Result<Ident, Error> {
    if syn::parse_str::<Ident>(name).is_ok() {
        return Ok(Ident::new(name, Span::call_site()));
    }
    syn::parse_str::<Ident>(&format!("r#{name}"))
        .map_err(|_| Error::Model(format!("`{name}` cannot be a Rust field name; rename it")))
}

/// Where each symbol lives in a generated function's arguments.
fn access(b: &Built) -> Result<Access, Error> {
    let mut a = Access::default();
    for &c in &b.constants {
        let id = ident(&c.name())?;
        a.insert(c, quote!(p.#id));
    }
    let eq = &b.equations;
    let indexed = |a: &mut Access, syms: &[Symbol], arr: &str| {
        let arr = format_ident!("{}", arr);
        for (i, &s) in syms.iter().enumerate() {
            let i = proc_macro2::Literal::usize_unsuffixed(i);
            a.insert(s, quote!(#arr[#i]));
        }
    };
    indexed(&mut a, &eq.coordinates, "q");
    indexed(&mut a, &eq.speeds, "u");
    indexed(&mut a, &b.inputs, "r");
    let rates: Vec<Symbol> = eq.speeds.iter().map(|u| u.rate().expect("speeds have rates")).collect();
    indexed(&mut a, &rates, "udot");
    a.insert(b.time, quote!(t));
    Ok(a)
}

/// One generated function: the arguments, a CSE'd body, and `wrap` turning
/// the output expressions into the return value.
fn function(
    name: &str,
    doc: &str,
    ret: TokenStream,
    exprs: &[Expr],
    access: &Access,
    with_udot: bool,
    wrap: impl FnOnce(Vec<TokenStream>) -> TokenStream,
) -> Result<TokenStream, Error> {
    let prog = Program::new(exprs);
    let (stmts, outs) = lower(&prog, access)?;
    let name = format_ident!("{}", name);
    let body = wrap(outs);
    let udot = if with_udot { quote!(udot: &[f64; NU],) } else { quote!() };
    let ops = prog.op_count();
    let doc = format!("{doc} ({ops} operations after common-subexpression elimination.)");
    Ok(quote! {
        #[doc = #doc]
        #[allow(unused_variables, non_snake_case, clippy::all)]
        pub fn #name(p: &Params, t: f64, q: &[f64; NQ], u: &[f64; NU], #udot r: &[f64; NR]) -> #ret {
            #(#stmts)*
            #body
        }
    })
}

fn names(syms: impl IntoIterator<Item = String>) -> Vec<TokenStream> {
    syms.into_iter().map(|s| quote!(#s)).collect()
}

/// The generated module for `b` as formatted Rust source. `source` names
/// the `.kane` file in the module's documentation.
pub fn emit(b: &Built, source: &str) -> Result<String, Error> {
    let tokens = module(b, source)?;
    let file: syn::File =
        syn::parse2(tokens).map_err(|e| Error::Model(format!("internal: the generated code does not parse: {e}")))?;
    Ok(prettyplease::unparse(&file))
}

fn module(b: &Built, source: &str) -> Result<TokenStream, Error> {
    let eq = &b.equations;
    let (nu, nc) = (eq.speeds.len(), eq.constraints.len());
    let size = proc_macro2::Literal::usize_unsuffixed;
    let (nq_lit, nu_lit, nc_lit, nr_lit) = (size(eq.coordinates.len()), size(nu), size(nc), size(b.inputs.len()));
    let access = access(b)?;

    // Params, with defaults computed in declaration order.
    let fields: Vec<Ident> = b.constants.iter().map(|c| ident(&c.name())).collect::<Result<_, _>>()?;
    let mut defaults = Vec::new();
    let mut local = Access::default();
    for ((&c, d), f) in b.constants.iter().zip(&b.defaults).zip(&fields) {
        let value = match d {
            Some(e) => {
                let (stmts, outs) = lower(&Program::new(&[*e]), &local)?;
                let out = &outs[0];
                if stmts.is_empty() {
                    quote!(#out)
                } else {
                    quote!({ #(#stmts)* #out })
                }
            }
            None => quote!(f64::NAN),
        };
        defaults.push(quote!(let #f: f64 = #value;));
        local.insert(c, quote!(#f));
    }
    let field_docs: Vec<String> = b
        .constants
        .iter()
        .zip(&b.defaults)
        .map(|(c, d)| match d {
            Some(e) => format!("`{c}`, by default `{e}`."),
            None => format!("`{c}` (no default: it must be set)."),
        })
        .collect();

    let kinematics = function(
        "kinematics",
        "The kinematical differential equations: `q'` from `q`, `u` and `t`.",
        quote!([f64; NQ]),
        &eq.kinematics,
        &access,
        false,
        |o| quote!([#(#o),*]),
    )?;
    let mut mf: Vec<Expr> = eq.mass_matrix.iter().flatten().copied().collect();
    mf.extend(&eq.forcing);
    let mass_forcing = function(
        "mass_forcing",
        "The mass matrix `M` and forcing `f` of `M u' = f + Aᵀ λ`.",
        quote!((
            ::kane_runtime::nalgebra::SMatrix<f64, NU, NU>,
            ::kane_runtime::nalgebra::SVector<f64, NU>
        )),
        &mf,
        &access,
        false,
        |o| {
            let (m, f) = o.split_at(nu * nu);
            quote!((
                ::kane_runtime::nalgebra::SMatrix::<f64, NU, NU>::from_row_slice(&[#(#m),*]),
                ::kane_runtime::nalgebra::SVector::<f64, NU>::from_column_slice(&[#(#f),*]),
            ))
        },
    )?;
    let mut cons: Vec<Expr> = eq.constraint_matrix.iter().flatten().copied().collect();
    cons.extend(&eq.constraint_bias);
    cons.extend(&eq.constraint_rhs);
    let constraints = function(
        "constraints",
        "The constraints: `A` and `b` of `A u + b = 0`, and `c` of `A u' = c`.",
        quote!((
            ::kane_runtime::nalgebra::SMatrix<f64, NC, NU>,
            ::kane_runtime::nalgebra::SVector<f64, NC>,
            ::kane_runtime::nalgebra::SVector<f64, NC>
        )),
        &cons,
        &access,
        false,
        |o| {
            let (a, rest) = o.split_at(nc * nu);
            let (bias, rhs) = rest.split_at(nc);
            quote!((
                ::kane_runtime::nalgebra::SMatrix::<f64, NC, NU>::from_row_slice(&[#(#a),*]),
                ::kane_runtime::nalgebra::SVector::<f64, NC>::from_column_slice(&[#(#bias),*]),
                ::kane_runtime::nalgebra::SVector::<f64, NC>::from_column_slice(&[#(#rhs),*]),
            ))
        },
    )?;
    let out_exprs: Vec<Expr> = b.outputs.iter().flat_map(|o| o.values.iter().copied()).collect();
    let nout = size(out_exprs.len());
    let outputs = function(
        "outputs",
        "The outputs, in the order of `OUTPUTS` (vectors as three components).",
        quote!([f64; NOUT]),
        &out_exprs,
        &access,
        true,
        |o| quote!([#(#o),*]),
    )?;
    let nx_lit = size(eq.coordinates.len() + nu);
    let na_lit = size(nu + nc);
    let rhs = quote! {
        /// The state's derivative `x' = (q', u')`, for `x = (q, u)`, and the
        /// multipliers `λ` (the constraint forces), from the constrained
        /// solve `M u' = f + Aᵀ λ`, `A u' = c`.
        pub fn rhs(
            p: &Params,
            t: f64,
            x: &[f64; NX],
            r: &[f64; NR],
        ) -> Result<([f64; NX], [f64; NC]), ::kane_runtime::SolveError> {
            let q: [f64; NQ] = ::core::array::from_fn(|i| x[i]);
            let u: [f64; NU] = ::core::array::from_fn(|i| x[NQ + i]);
            let qd = kinematics(p, t, &q, &u, r);
            let (m, f) = mass_forcing(p, t, &q, &u, r);
            let (a, _, c) = constraints(p, t, &q, &u, r);
            let (ud, lambda) = ::kane_runtime::solve::<NU, NC, #na_lit>(&m, &f, &a, &c)?;
            let mut dx = [0.0; NX];
            dx[..NQ].copy_from_slice(&qd);
            dx[NQ..].copy_from_slice(ud.as_slice());
            Ok((dx, ::core::array::from_fn(|k| lambda[k])))
        }
    };
    let output_names = names(b.outputs.iter().flat_map(|o| {
        match &o.frame {
            None => vec![o.name.clone()],
            Some(f) => ["x", "y", "z"]
                .iter()
                .map(|c| format!("{}.{c} in {f}", o.name))
                .collect(),
        }
    }));
    let coordinate_names = names(eq.coordinates.iter().map(|s| s.name()));
    let speed_names = names(eq.speeds.iter().map(|s| s.name()));
    let input_names = names(b.inputs.iter().map(|s| s.name()));
    let multiplier_names = names(eq.constraints.iter().map(|c| c.multiplier.clone()));
    let model_doc = format!(
        "The constants of the `{}` model, generated by `kane` from `{source}` (do not edit: change the \
         model and rebuild). Load them from a file with serde (TOML or JSON); missing fields take the \
         model's defaults.",
        b.name
    );
    Ok(quote! {
        #[doc = #model_doc]
        #[derive(Clone, Debug, PartialEq, ::kane_runtime::serde::Serialize, ::kane_runtime::serde::Deserialize)]
        #[serde(crate = "::kane_runtime::serde", default, deny_unknown_fields)]
        #[allow(non_snake_case)]
        pub struct Params {
            #(#[doc = #field_docs] pub #fields: f64,)*
        }

        impl Default for Params {
            #[allow(non_snake_case)]
            fn default() -> Params {
                #(#defaults)*
                Params { #(#fields),* }
            }
        }

        /// Number of generalized coordinates.
        pub const NQ: usize = #nq_lit;
        /// Number of generalized speeds.
        pub const NU: usize = #nu_lit;
        /// Size of the state `x = (q, u)`.
        pub const NX: usize = #nx_lit;
        /// Number of constraint rows (and multipliers).
        pub const NC: usize = #nc_lit;
        /// Number of scalar inputs.
        pub const NR: usize = #nr_lit;
        /// Number of output values.
        pub const NOUT: usize = #nout;
        /// The coordinates' names, in the order of `q`.
        pub const COORDINATES: [&str; NQ] = [#(#coordinate_names),*];
        /// The speeds' names, in the order of `u`.
        pub const SPEEDS: [&str; NU] = [#(#speed_names),*];
        /// The inputs' names, in the order of `r`.
        pub const INPUTS: [&str; NR] = [#(#input_names),*];
        /// The multipliers' names, one per constraint row.
        pub const MULTIPLIERS: [&str; NC] = [#(#multiplier_names),*];
        /// The output values' names, in the order of `outputs`.
        pub const OUTPUTS: [&str; NOUT] = [#(#output_names),*];

        #kinematics
        #mass_forcing
        #constraints
        #outputs
        #rhs
    })
}

//! The generated functions that return matrices: `M` and `f`, the
//! constraints at velocity and acceleration level, and the position
//! constraints with their Jacobian. Each fills its results entry by entry,
//! indexed as the listing indexes them, each entry (or constraint row)
//! after a comment with the `.kane` lines it comes from.

use super::fill::Fill;
use super::{Args, Functions, cite, holonomic};
use crate::Error;
use crate::diff::diff;
use crate::expr::Expr;
use crate::mech::{ConstraintKind, Source};
use crate::model::Built;
use kane_dsl::Span;
use kane_dsl::model as m;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Where a load is declared: its value's place (a spring's stiffness, a
/// damper's coefficient).
pub(super) fn load_span(l: &m::Load) -> Span {
    match l {
        m::Load::Force { value, .. } | m::Load::Torque { value, .. } => value.span,
        m::Load::Spring { stiffness, .. } => stiffness.span,
        m::Load::Damper { coefficient, .. } => coefficient.span,
    }
}

/// Where a source of `M` or `f` is declared.
fn source_span(b: &Built, s: Source) -> Option<Span> {
    let d = &b.declared;
    match s {
        Source::Body(k) => Some(d.bodies[k].span),
        Source::Particle(k) => Some(d.particles[k].span),
        Source::Load(k) => Some(load_span(&d.loads[k])),
        Source::Gravity => d.gravity.as_ref().map(|g| g.span),
    }
}

/// `what`, then `: from FILE lines ...` if there are any.
fn noted(map: &kane_dsl::SourceMap, what: String, spans: impl IntoIterator<Item = Span>) -> String {
    let c = cite::cite(map, spans);
    if c.is_empty() {
        what
    } else {
        format!("{what}: from {c}")
    }
}

/// `mass_forcing`: `M` (its upper triangle assigned with its mirror) and
/// `f`, the entries that are not zero.
pub(super) fn mass_forcing(
    fns: &mut Functions,
    b: &Built,
    spans: impl IntoIterator<Item = Span>,
) -> Result<TokenStream, Error> {
    let eq = &b.equations;
    let n = eq.speeds.len();
    let map = fns.map;
    let mut exprs: Vec<Expr> = eq.mass_matrix.iter().flatten().copied().collect();
    exprs.extend(&eq.forcing);
    let zero: Vec<bool> = exprs.iter().map(|e| e.is_zero()).collect();
    let from = |what: String, sources: &[Source]| noted(map, what, sources.iter().filter_map(|&s| source_span(b, s)));
    let ret = quote!((
        ::kane_runtime::nalgebra::SMatrix<f64, NU, NU>,
        ::kane_runtime::nalgebra::SVector<f64, NU>
    ));
    fns.function(
        "mass_forcing",
        "The mass matrix `M` and forcing `f` of `M u' = f + Aᵀ λ`.",
        spans,
        Args::State,
        ret,
        &exprs,
        |o| {
            let (mm, f) = (format_ident!("m"), format_ident!("f"));
            let mut fill = Fill::default();
            fill.matrix(&mm, &quote!(NU), &quote!(NU));
            fill.vector(&f, &quote!(NU));
            for r in 0..n {
                for s in r..n {
                    if zero[r * n + s] {
                        continue;
                    }
                    let what = if s == r {
                        format!("M[{r},{s}]")
                    } else {
                        format!("M[{r},{s}] and M[{s},{r}]")
                    };
                    fill.note(&from(what, &eq.sources.mass[r][s]));
                    fill.entry(&mm, (r, s), &o[r * n + s]);
                    if s != r {
                        fill.entry(&mm, (s, r), &o[s * n + r]);
                    }
                }
            }
            for r in 0..n {
                if !zero[n * n + r] {
                    fill.note(&from(format!("f[{r}]"), &eq.sources.forcing[r]));
                    fill.element(&f, r, &o[n * n + r]);
                }
            }
            fill.then(quote!((#mm, #f)))
        },
    )
}

/// `constraints` (`A`, `b` and `c`) or, without `b`,
/// `acceleration_constraints`, row by row; `spans[k]` declares row `k`.
pub(super) fn constraints(
    fns: &mut Functions,
    b: &Built,
    spans: &[Span],
    with_bias: bool,
) -> Result<TokenStream, Error> {
    let eq = &b.equations;
    let (n, nc) = (eq.speeds.len(), eq.constraints.len());
    let map = fns.map;
    let mut exprs: Vec<Expr> = eq.constraint_matrix.iter().flatten().copied().collect();
    if with_bias {
        exprs.extend(&eq.constraint_bias);
    }
    exprs.extend(&eq.constraint_rhs);
    let zero: Vec<bool> = exprs.iter().map(|e| e.is_zero()).collect();
    let vector = quote!(::kane_runtime::nalgebra::SVector<f64, NC>);
    let (name, doc, ret) = if with_bias {
        (
            "constraints",
            "The constraints at velocity and acceleration level: `A` and `b` of `A u + b = 0`, and `c` of \
             `A u' = c`, one row per multiplier.",
            quote!((::kane_runtime::nalgebra::SMatrix<f64, NC, NU>, #vector, #vector)),
        )
    } else {
        (
            "acceleration_constraints",
            "The constraints at acceleration level alone, `A` and `c` of `A u' = c`: what `rhs` needs, \
             without the velocity-level `b` that `constraints` also forms.",
            quote!((::kane_runtime::nalgebra::SMatrix<f64, NC, NU>, #vector)),
        )
    };
    fns.function(name, doc, spans.iter().copied(), Args::State, ret, &exprs, |o| {
        let (a, bias, c) = (format_ident!("a"), format_ident!("b"), format_ident!("c"));
        let mut fill = Fill::default();
        fill.matrix(&a, &quote!(NC), &quote!(NU));
        let mut vectors = vec![];
        if with_bias {
            vectors.push(bias.clone());
        }
        vectors.push(c.clone());
        for v in &vectors {
            fill.vector(v, &quote!(NC));
        }
        for (k, con) in eq.constraints.iter().enumerate() {
            fill.note(&noted(
                map,
                format!("row {k}, `{}`", con.multiplier),
                spans.get(k).copied(),
            ));
            for s in 0..n {
                if !zero[k * n + s] {
                    fill.entry(&a, (k, s), &o[k * n + s]);
                }
            }
            for (j, v) in vectors.iter().enumerate() {
                let at = nc * n + j * nc + k;
                if !zero[at] {
                    fill.element(v, k, &o[at]);
                }
            }
        }
        fill.then(quote!((#a, #(#vectors),*)))
    })
}

/// `position_constraints`: the residuals `g` and their Jacobian, row by
/// row; `spans[k]` declares constraint `k` (of all the constraints).
pub(super) fn position_constraints(fns: &mut Functions, b: &Built, spans: &[Span]) -> Result<TokenStream, Error> {
    let eq = &b.equations;
    let map = fns.map;
    let nq = eq.coordinates.len();
    let rows: Vec<(usize, &str)> = eq
        .constraints
        .iter()
        .enumerate()
        .filter(|(_, c)| c.kind == ConstraintKind::Configuration)
        .map(|(k, c)| (k, c.multiplier.as_str()))
        .collect();
    let g = holonomic(b);
    let nh = g.len();
    let mut exprs: Vec<Expr> = g.clone();
    for gi in &g {
        exprs.extend(eq.coordinates.iter().map(|&qj| diff(*gi, qj)));
    }
    let zero: Vec<bool> = exprs.iter().map(|e| e.is_zero()).collect();
    fns.function(
        "position_constraints",
        "The position-level constraints (configuration constraints and prescribed motions) `g(q, t) = 0`: \
         the residuals `g` and their Jacobian `∂g/∂q`, for projecting a drifted state back.",
        spans.iter().copied(),
        Args::Coordinates,
        quote!(([f64; NH], ::kane_runtime::nalgebra::SMatrix<f64, NH, NQ>)),
        &exprs,
        |o| {
            let (g, jac) = (format_ident!("g"), format_ident!("jac"));
            let mut fill = Fill::default();
            fill.array(&g, &quote!(NH));
            fill.matrix(&jac, &quote!(NH), &quote!(NQ));
            for (i, &(k, name)) in rows.iter().enumerate() {
                fill.note(&noted(map, format!("row {i}, `{name}`"), spans.get(k).copied()));
                if !zero[i] {
                    fill.element(&g, i, &o[i]);
                }
                for j in 0..nq {
                    let at = nh + i * nq + j;
                    if !zero[at] {
                        fill.entry(&jac, (i, j), &o[at]);
                    }
                }
            }
            fill.then(quote!((#g, #jac)))
        },
    )
}

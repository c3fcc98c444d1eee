//! The run-time test that general speeds' `W(q)` is regular: its
//! determinant and scale for each symbolic block, and the error `rhs`
//! returns where a block is singular.

use super::{Args, Functions, cite};
use crate::Error;
use crate::model::Built;
use kane_dsl::model::Kinematic;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `KINEMATIC_CHECKS`, its thresholds and `kinematic_checks`, or nothing
/// if no block of `W` needs checking.
pub(super) fn checks(b: &Built, fns: &mut Functions) -> Result<TokenStream, Error> {
    let checks = &b.equations.kinematic_checks;
    if checks.is_empty() {
        return Ok(TokenStream::new());
    }
    let d = &b.declared;
    let spans = |rows: &[usize]| {
        d.kinematics
            .iter()
            .filter_map(|(k, s)| matches!(k, Kinematic::Speed(i, _) if rows.contains(i)).then_some(*s))
            .collect::<Vec<_>>()
    };
    let describe: Vec<String> = checks
        .iter()
        .map(|c| {
            let names: Vec<String> = c.rows.iter().map(|&r| format!("`{}`", d.speeds[r].name)).collect();
            format!(
                "the definitions of {} ({})",
                names.join(", "),
                cite::cite(fns.map, spans(&c.rows))
            )
        })
        .collect();
    let thresholds: Vec<Literal> = checks.iter().map(|c| Literal::f64_suffixed(c.threshold())).collect();
    let exprs: Vec<_> = checks.iter().flat_map(|c| [c.det, c.scale]).collect();
    let nk = Literal::usize_unsuffixed(checks.len());
    let function = fns.function(
        "kinematic_checks",
        "For each block of `W` in the speeds' definitions `u = W q' + b` whose determinant depends on the \
         state, `(det, scale)`: the block is regular where `det² > KINEMATIC_THRESHOLDS[k] * scale`.",
        checks.iter().flat_map(|c| spans(&c.rows)),
        Args::Coordinates,
        quote!([(f64, f64); NK]),
        &exprs,
        |o| {
            let pairs = o.chunks(2).map(|p| {
                let (det, scale) = (&p[0], &p[1]);
                quote!((#det, #scale))
            });
            quote!([#(#pairs),*])
        },
    )?;
    Ok(quote! {
        /// Number of blocks of `W` that `rhs` checks for regularity.
        pub const NK: usize = #nk;
        /// Each checked block: the speed definitions it is made of.
        pub const KINEMATIC_CHECKS: [&str; NK] = [#(#describe),*];
        /// Each checked block's `tol²`: eight roundings per row, squared.
        pub const KINEMATIC_THRESHOLDS: [f64; NK] = [#(#thresholds),*];
        #function
    })
}

/// The statement `rhs` starts with: fail where a block of `W` is singular
/// (to working precision) rather than return a `q'` divided by about zero.
pub(super) fn guard(b: &Built) -> TokenStream {
    if b.equations.kinematic_checks.is_empty() {
        return TokenStream::new();
    }
    quote! {
        for (k, (det, scale)) in kinematic_checks(p, h, t, &q).into_iter().enumerate() {
            // Written so that a NaN fails the test too.
            let regular = det * det > KINEMATIC_THRESHOLDS[k] * scale;
            if !regular {
                return Err(::kane_runtime::SolveError::SingularKinematics(KINEMATIC_CHECKS[k]));
            }
        }
    }
}

//! Symbolic engine and Kane's method for the `kane` multibody toolkit.
//!
//! * [`expr`]: a hash-consed expression DAG with canonical simplification.
//! * [`diff`]: partial and total time differentiation, memoised.
//! * [`eval`], [`subs`], [`cse`]: numeric evaluation, substitution, and
//!   common-subexpression elimination into a straight-line program, and
//!   [`tape`]: that program as register code, run without a compiler.
//! * [`mech`]: frames, vectors, points, bodies, and Kane's method with
//!   constraints and their multipliers.
//! * [`linearize`]: Jacobians of the constrained equations about an
//!   operating point, and [`eigen`]: their eigenvalues.

pub mod compile;
pub mod cse;
pub mod diff;
pub mod eigen;
pub mod emit;
pub mod eval;
pub mod expr;
pub mod linearize;
pub mod mech;
pub mod model;
mod nested_sums;
pub mod subs;
pub mod summary;
pub mod tape;

pub use expr::{Expr, ExtFn, Func, Number, SymKind, Symbol, scoped};

/// Errors from building, differentiating or evaluating expressions and from
/// forming equations of motion.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// An external function used with the wrong number of arguments.
    #[error("external function `{name}` takes {expected} argument(s), found {found}")]
    Arity {
        /// The function's name.
        name: String,
        /// Its declared arity.
        expected: usize,
        /// What was supplied.
        found: usize,
    },
    /// A symbol with no value during numeric evaluation.
    #[error("no value for symbol `{0}`")]
    Unbound(String),
    /// An external function the host did not evaluate.
    #[error("no value for external function `{0}`")]
    UnknownExternal(String),
    /// A symbol whose time derivative is unknown.
    #[error("cannot differentiate `{0}` with respect to time: {1}")]
    NoRate(String, &'static str),
    /// The speeds' definitions `u = W(q) q' + b` cannot be solved for `q'`
    /// at the evaluated state: a diagonal block of `W` is singular there.
    #[error(
        "the kinematical equations are singular at this state: the definitions of {} do not determine the coordinates' rates (|det W| relative to its entries: {ratio:.1e})",
        speeds.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
    )]
    SingularKinematics {
        /// The speeds whose definitions form the singular block.
        speeds: Vec<String>,
        /// `|det B|` relative to its bound from the block's rows of `W`
        /// (see [`crate::mech::linsolve::Check`]).
        ratio: f64,
    },
    /// A mechanics-level error: an inconsistent model.
    #[error("{0}")]
    Model(String),
}

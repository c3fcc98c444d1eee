//! Symbolic engine and Kane's method for the `kane` multibody toolkit.
//!
//! * [`expr`]: a hash-consed expression DAG with canonical simplification.
//! * [`diff`]: partial and total time differentiation, memoised.
//! * [`eval`], [`subs`], [`cse`]: numeric evaluation, substitution, and
//!   common-subexpression elimination into a straight-line program.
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
pub mod subs;

pub use expr::{Expr, ExtFn, Func, Number, SymKind, Symbol};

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
    /// A mechanics-level error: an inconsistent model.
    #[error("{0}")]
    Model(String),
}

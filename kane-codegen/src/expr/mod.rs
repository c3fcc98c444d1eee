//! The hash-consed expression DAG.
//!
//! Every expression lives in a per-thread arena and is named by a copyable
//! [`Expr`] handle. Structurally equal expressions are interned to the same
//! handle, so equality and hashing are O(1) and a shared subtree is stored
//! once however many expressions use it. Constructors simplify canonically as
//! they build (see [`build`]), so there is no separate "simplify" pass.
//!
//! Handles are deliberately `!Send`: an `Expr` only means something in the
//! thread whose arena created it.

mod arena;
pub mod build;
mod display;
pub use display::{SharedListing, shared_listing};
mod func;
mod number;
mod ops;
mod symbol;

pub use arena::{Expr, scoped};
pub use func::{ExtFn, Func};
pub use number::Number;
pub use symbol::{SymKind, Symbol};

/// One node of the DAG. Children are handles into the same arena.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A numeric constant.
    Num(Number),
    /// A symbol (parameter, coordinate, speed, time, input, ...).
    Sym(Symbol),
    /// A sum of at least two terms, in canonical order, numeric term first,
    /// no term itself a sum, like terms collected.
    Add(Box<[Expr]>),
    /// A product of at least two factors, in canonical order, numeric factor
    /// first, no factor itself a product, like powers collected.
    Mul(Box<[Expr]>),
    /// `[base, exponent]`.
    Pow([Expr; 2]),
    /// An elementary function of one argument.
    Func(Func, [Expr; 1]),
    /// `atan2([y, x])`.
    Atan2([Expr; 2]),
    /// A partial derivative (`partials` empty for the value itself) of an
    /// external function supplied by the host.
    Ext {
        /// The function.
        f: ExtFn,
        /// Argument indices of the partial derivative, sorted, with
        /// repetition (`[0, 0]` is the second derivative in argument 0).
        partials: Box<[u8]>,
        /// The arguments.
        args: Box<[Expr]>,
    },
}

impl Node {
    /// The node's children, in order.
    pub fn children(&self) -> &[Expr] {
        match self {
            Node::Num(_) | Node::Sym(_) => &[],
            Node::Add(xs) | Node::Mul(xs) => xs,
            Node::Pow(ab) | Node::Atan2(ab) => ab,
            Node::Func(_, a) => a,
            Node::Ext { args, .. } => args,
        }
    }
}

pub(crate) fn arena_diff_cache_get(e: Expr, x: Symbol) -> Option<Expr> {
    arena::with_arena(|a| a.diff_cache.get(&(e, x)).copied())
}

pub(crate) fn arena_diff_cache_put(e: Expr, x: Symbol, d: Expr) {
    arena::with_arena(|a| a.diff_cache.insert((e, x), d));
}

#[cfg(test)]
mod tests;

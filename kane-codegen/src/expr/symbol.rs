//! Symbols: the leaves of expressions that are not numbers.

use super::arena::with_arena;
use std::fmt;
use std::marker::PhantomData;

/// What a symbol stands for; it decides how time differentiation treats it
/// and where generated code reads its value from.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum SymKind {
    /// A model parameter (constant in time).
    Constant,
    /// A generalized coordinate `q`.
    Coordinate,
    /// A generalized speed `u`.
    Speed,
    /// The time derivative `q'` of a coordinate of the same name.
    CoordinateRate,
    /// The time derivative `u'` of a speed of the same name.
    SpeedRate,
    /// Time.
    Time,
    /// A value the host supplies each step (a muscle force, say).
    Input,
    /// A placeholder with no physical meaning (tests, substitution).
    Free,
}

/// An interned symbol: a name and a kind. Two symbols are equal exactly when
/// both name and kind are. Like [`super::Expr`], it means something only in
/// the arena that made it, so it is not `Send`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct Symbol(pub(crate) u32, pub(crate) PhantomData<*const ()>);

impl Symbol {
    /// The symbol `name` of kind `kind`, created on first use.
    pub fn new(name: &str, kind: SymKind) -> Symbol {
        with_arena(|a| a.symbol(name, kind))
    }

    /// The symbol's name.
    pub fn name(self) -> String {
        with_arena(|a| a.symbol_name(self).to_owned())
    }

    /// The symbol's kind.
    pub fn kind(self) -> SymKind {
        with_arena(|a| a.symbol_kind(self))
    }

    /// The time derivative of a coordinate or speed: `q'` or `u'`. `None`
    /// for other kinds.
    pub fn rate(self) -> Option<Symbol> {
        let kind = match self.kind() {
            SymKind::Coordinate => SymKind::CoordinateRate,
            SymKind::Speed => SymKind::SpeedRate,
            _ => return None,
        };
        Some(Symbol::new(&self.name(), kind))
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (name, kind) = with_arena(|a| (a.symbol_name(*self).to_owned(), a.symbol_kind(*self)));
        match kind {
            SymKind::CoordinateRate | SymKind::SpeedRate => write!(f, "{name}'"),
            _ => f.write_str(&name),
        }
    }
}

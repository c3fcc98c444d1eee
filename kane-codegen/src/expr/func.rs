//! Elementary and external functions.

use super::arena::with_arena;
use std::marker::PhantomData;

/// Elementary functions of one argument. Square roots are powers (`x^(1/2)`)
/// so that they combine with other powers.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Arcsine.
    Asin,
    /// Arccosine.
    Acos,
    /// Arctangent.
    Atan,
    /// Natural exponential.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
    /// Sign: -1, 0 or 1.
    Sign,
}

impl Func {
    /// The function's name as written in models and generated code.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
        }
    }

    /// Every function, for parsers and property tests.
    pub const ALL: [Func; 10] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Exp,
        Func::Ln,
        Func::Abs,
        Func::Sign,
    ];

    /// Numeric value at `x`. `sign(0) = 0`, unlike `f64::signum`.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
            Func::Sign => {
                if x == 0.0 {
                    0.0
                } else {
                    x.signum()
                }
            }
        }
    }
}

/// A function the host program evaluates (a contact-point path, a surface
/// normal, ...). The engine knows only its name and arity; derivatives are
/// new symbolic nodes whose values the host also supplies.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, PartialOrd, Ord)]
pub struct ExtFn(pub(crate) u32, pub(crate) PhantomData<*const ()>);

impl ExtFn {
    /// The external function `name` taking `arity` arguments. Declaring the
    /// same name again with the same arity returns the same function.
    pub fn new(name: &str, arity: usize) -> Result<ExtFn, crate::Error> {
        with_arena(|a| a.ext_fn(name, arity))
    }

    /// The function's name.
    pub fn name(self) -> String {
        with_arena(|a| a.ext_fn_info(self).0.to_owned())
    }

    /// The number of arguments.
    pub fn arity(self) -> usize {
        with_arena(|a| a.ext_fn_info(self).1)
    }
}

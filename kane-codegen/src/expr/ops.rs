//! Operator overloading and method-style constructors for [`Expr`].

use super::build::{add, atan2, func, mul, pow, scale};
use super::{Expr, Func, Number, Symbol};
use std::ops;

impl From<i64> for Expr {
    fn from(n: i64) -> Expr {
        Expr::int(n)
    }
}

impl From<i32> for Expr {
    fn from(n: i32) -> Expr {
        Expr::int(n.into())
    }
}

impl From<f64> for Expr {
    fn from(x: f64) -> Expr {
        Expr::real(x)
    }
}

impl From<Number> for Expr {
    fn from(n: Number) -> Expr {
        Expr::num(n)
    }
}

impl From<Symbol> for Expr {
    fn from(s: Symbol) -> Expr {
        Expr::sym(s)
    }
}

macro_rules! binary {
    ($trait:ident, $method:ident, $body:expr) => {
        impl<T: Into<Expr>> ops::$trait<T> for Expr {
            type Output = Expr;
            fn $method(self, rhs: T) -> Expr {
                let f: fn(Expr, Expr) -> Expr = $body;
                f(self, rhs.into())
            }
        }
        impl ops::$trait<Expr> for f64 {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                ops::$trait::$method(Expr::from(self), rhs)
            }
        }
        impl ops::$trait<Expr> for i64 {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                ops::$trait::$method(Expr::from(self), rhs)
            }
        }
    };
}

binary!(Add, add, |a, b| add([a, b]));
binary!(Sub, sub, |a, b| add([a, scale(Number::MINUS_ONE, b)]));
binary!(Mul, mul, |a, b| mul([a, b]));
binary!(Div, div, |a, b| mul([a, pow(b, Expr::int(-1))]));

impl ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        scale(Number::MINUS_ONE, self)
    }
}

impl<T: Into<Expr>> ops::AddAssign<T> for Expr {
    fn add_assign(&mut self, rhs: T) {
        *self = *self + rhs;
    }
}

impl<T: Into<Expr>> ops::SubAssign<T> for Expr {
    fn sub_assign(&mut self, rhs: T) {
        *self = *self - rhs;
    }
}

impl<T: Into<Expr>> ops::MulAssign<T> for Expr {
    fn mul_assign(&mut self, rhs: T) {
        *self = *self * rhs;
    }
}

impl std::iter::Sum for Expr {
    fn sum<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        add(iter)
    }
}

impl std::iter::Product for Expr {
    fn product<I: Iterator<Item = Expr>>(iter: I) -> Expr {
        mul(iter)
    }
}

impl Expr {
    /// `self ^ e`.
    pub fn pow(self, e: impl Into<Expr>) -> Expr {
        pow(self, e.into())
    }

    /// `self ^ n`.
    pub fn powi(self, n: i64) -> Expr {
        pow(self, Expr::int(n))
    }

    /// The square root, `self ^ (1/2)`.
    pub fn sqrt(self) -> Expr {
        pow(self, Expr::rational(1, 2))
    }

    /// `1 / self`.
    pub fn recip(self) -> Expr {
        pow(self, Expr::int(-1))
    }

    /// `atan2(self, x)`.
    pub fn atan2(self, x: Expr) -> Expr {
        atan2(self, x)
    }

    /// `f(self)`.
    pub fn apply(self, f: Func) -> Expr {
        func(f, self)
    }
}

macro_rules! unary {
    ($($name:ident => $f:ident),* $(,)?) => {
        impl Expr {
            $(
                #[doc = concat!("`", stringify!($name), "(self)`.")]
                pub fn $name(self) -> Expr {
                    func(Func::$f, self)
                }
            )*
        }
    };
}

unary!(sin => Sin, cos => Cos, tan => Tan, asin => Asin, acos => Acos, atan => Atan,
    exp => Exp, ln => Ln, abs => Abs, sign => Sign);

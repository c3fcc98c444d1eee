//! Units and dimensions: `[unit]` annotations read and converted to SI,
//! and every expression's dimension checked where it is known.
//!
//! Units are opt-in. A quantity declared without a unit (and anything
//! computed from one) has an unknown dimension, which fits anywhere; a
//! bare number is dimensionless as a factor and fits any sum (`l + 0.1`).
//! The dimensions the language implies (`t` is a time, `pos` a length)
//! are only held against those that units declare: in a model without
//! units `sin(2*t)` is fine, the `2` being a rate nobody wrote down. So a
//! model without units checks as before, and one with units is checked as
//! far as they reach.

use super::Checker;
use crate::ast::BinOp;
use crate::diag::Diagnostic;
use crate::model::*;
use crate::source::Span;
use crate::units::{Dim, Unit};

/// An expression's dimension, as far as it is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum D {
    /// A bare number: dimensionless, and fits any sum.
    Free,
    /// Known; `true` if a declared unit is involved, not only dimensions
    /// the language implies.
    Known(Dim, bool),
    /// From something without a unit: fits anywhere.
    Unknown,
}

impl D {
    /// The dimension, if it comes from a declared unit.
    fn declared(self) -> Option<Dim> {
        match self {
            D::Known(d, true) => Some(d),
            _ => None,
        }
    }

    fn parts(self) -> (Dim, bool) {
        match self {
            D::Known(d, declared) => (d, declared),
            _ => (Dim::NONE, false),
        }
    }

    fn times(self, o: D) -> D {
        match (self, o) {
            (D::Free, D::Free) => D::Free,
            (D::Unknown, _) | (_, D::Unknown) => D::Unknown,
            (a, b) => {
                let ((x, p), (y, q)) = (a.parts(), b.parts());
                D::Known(x.times(y), p || q)
            }
        }
    }

    fn over(self, o: D) -> D {
        self.times(o.pow(-1))
    }

    fn pow(self, n: i32) -> D {
        match self {
            D::Known(d, declared) => D::Known(d.pow(n), declared),
            other => other,
        }
    }
}

/// The dimensions of the declared quantities (`None`: no unit).
#[derive(Default)]
pub(super) struct Dims {
    pub constants: Vec<Option<Dim>>,
    pub coordinates: Vec<Option<Dim>>,
    pub speeds: Vec<Option<Dim>>,
    pub inputs: Vec<Option<Dim>>,
    pub lets: Vec<D>,
}

/// The dimension of a declared quantity.
fn of(d: Option<Dim>) -> D {
    d.map_or(D::Unknown, |d| D::Known(d, true))
}

/// `e` times the unit's factor, exactly where it is rational.
pub(super) fn scaled(e: Expr, u: &Unit) -> Expr {
    if u.is_si() {
        return e;
    }
    let span = e.span;
    let num = |s: String| Expr {
        kind: ExprKind::Num(s),
        ty: Ty::Scalar,
        span,
    };
    let mut rest = vec![
        (BinOp::Mul, num(u.num.to_string())),
        (BinOp::Div, num(u.den.to_string())),
    ];
    let pi = Expr {
        kind: ExprKind::Pi,
        ty: Ty::Scalar,
        span,
    };
    let op = if u.pi > 0 { BinOp::Mul } else { BinOp::Div };
    rest.extend((0..u.pi.unsigned_abs()).map(|_| (op, pi.clone())));
    Expr {
        ty: e.ty,
        kind: ExprKind::Chain(Box::new(e), rest),
        span,
    }
}

impl Checker {
    /// A unit annotation read; an error at `span` if it is not understood.
    pub(super) fn unit(&mut self, text: &str, span: Span) -> Option<Unit> {
        match Unit::parse(text) {
            Ok(u) => Some(u),
            Err(why) => {
                self.error(
                    Diagnostic::error("unknown-unit", span, why)
                        .label("not a unit")
                        .help(format!(
                            "units are products and quotients of {} with whole powers, such as `kg m^2` or `m/s^2`",
                            crate::units::known()
                        )),
                );
                None
            }
        }
    }

    /// The dimension of a state's or an input's unit, which must be an SI
    /// unit: their values are always in SI, so `[mm]` would only mislead.
    pub(super) fn si_unit(&mut self, unit: &Option<(String, Span)>, what: &str) -> Option<Dim> {
        let (text, span) = unit.as_ref()?;
        let u = self.unit(text, *span)?;
        if !u.is_si() {
            self.error(
                Diagnostic::error("unit-not-si", *span, format!("a {what}'s unit must be an SI unit"))
                    .label("not 1 in SI units")
                    .help(format!(
                        "a {what}'s value is always in SI (metres, radians, ...); the unit only gives its dimension"
                    )),
            );
            return None;
        }
        Some(u.dim)
    }

    /// The dimension of `e`, reporting sums of unlike dimensions and
    /// functions of dimensioned arguments inside it.
    pub(super) fn dim(&mut self, e: &Expr) -> D {
        // What the language implies, not a unit.
        let known = |d: Dim| D::Known(d, false);
        match &e.kind {
            ExprKind::Num(_) | ExprKind::Pi => D::Free,
            ExprKind::Time => known(Dim::TIME),
            ExprKind::Dimensioned(_, d) => D::Known(*d, true),
            ExprKind::Quantity(q) => of(match *q {
                Quantity::Constant(i) => self.dims.constants[i],
                Quantity::Coordinate(i) => self.dims.coordinates[i],
                Quantity::Speed(i) => self.dims.speeds[i],
                Quantity::Input(i) => self.dims.inputs[i],
            }),
            ExprKind::Rate(i) => of(self.dims.coordinates[*i]).over(known(Dim::TIME)),
            ExprKind::Let(i) => self.dims.lets[*i],
            ExprKind::Neg(a) => self.dim(a),
            ExprKind::Chain(first, rest) => {
                let mut acc = self.dim(first);
                let additive = matches!(rest.first(), Some((BinOp::Add | BinOp::Sub, _)));
                for (op, x) in rest {
                    let d = self.dim(x);
                    acc = match op {
                        BinOp::Mul => acc.times(d),
                        BinOp::Div => acc.over(d),
                        _ => self.sum(acc, d, first, x),
                    };
                }
                if additive && acc == D::Free { D::Free } else { acc }
            }
            ExprKind::Pow(a, b) => {
                let (base, exp) = (self.dim(a), self.dim(b));
                self.dimensionless(exp, b, "an exponent");
                match (base, integer(b)) {
                    (D::Known(..), Some(n)) => base.pow(n),
                    (D::Known(d, _), None) if d != Dim::NONE => D::Unknown,
                    (other, _) => other,
                }
            }
            ExprKind::Builtin(f, xs) => {
                let ds: Vec<D> = xs.iter().map(|x| self.dim(x)).collect();
                match f {
                    Builtin::Sqrt => match ds[0] {
                        D::Known(d, declared) => d.root(2).map_or(D::Unknown, |d| D::Known(d, declared)),
                        other => other,
                    },
                    Builtin::Abs => ds[0],
                    Builtin::Atan2 => {
                        self.sum(ds[0], ds[1], &xs[0], &xs[1]);
                        D::Free
                    }
                    Builtin::Sign => D::Free,
                    _ => {
                        self.dimensionless(ds[0], &xs[0], "the argument of a function");
                        D::Free
                    }
                }
            }
            ExprKind::External(_, xs) => {
                for x in xs {
                    self.dim(x);
                }
                D::Unknown
            }
            ExprKind::Basis(..) => D::Free,
            ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => {
                let (x, y) = (self.dim(a), self.dim(b));
                x.times(y)
            }
            ExprKind::Mag(a) => self.dim(a),
            ExprKind::Unit(a) => {
                self.dim(a);
                D::Free
            }
            ExprKind::Pos(..) => known(Dim::LENGTH),
            ExprKind::Vel(_) => known(Dim::LENGTH.over(Dim::TIME)),
            ExprKind::Acc(_) => known(Dim::LENGTH.over(Dim::TIME.pow(2))),
            ExprKind::Omega(..) => known(Dim::TIME.pow(-1)),
            ExprKind::Alpha(..) => known(Dim::TIME.pow(-2)),
            ExprKind::Dt(a, _) => self.dim(a).over(known(Dim::TIME)),
            ExprKind::Whole(w) => known(match w {
                Whole::KineticEnergy | Whole::PotentialEnergy => Dim::TORQUE,
                Whole::Momentum => Dim::FORCE.times(Dim::TIME),
                Whole::AngularMomentum(_) => Dim::TORQUE.times(Dim::TIME),
            }),
        }
    }

    /// `a ± b`: like dimensions, or one of them free or unknown (or both
    /// only implied).
    fn sum(&mut self, a: D, b: D, left: &Expr, right: &Expr) -> D {
        match (a, b) {
            (D::Known(x, p), D::Known(y, q)) if x != y && (p || q) => {
                self.error(
                    Diagnostic::error("dimension", right.span, format!("cannot add {x} and {y}"))
                        .label(format!("this has {y}"))
                        .also(left.span, format!("this has {x}")),
                );
                D::Unknown
            }
            (D::Known(x, p), D::Known(_, q)) => D::Known(x, p || q),
            (D::Known(..), _) => a,
            (_, D::Known(..)) => b,
            (D::Unknown, _) | (_, D::Unknown) => D::Unknown,
            _ => D::Free,
        }
    }

    fn dimensionless(&mut self, d: D, e: &Expr, what: &str) {
        if let Some(x) = d.declared().filter(|x| *x != Dim::NONE) {
            self.error(
                Diagnostic::error("dimension", e.span, format!("{what} must be dimensionless, not {x}"))
                    .label(format!("this has {x}"))
                    .help("angles are in radians, which have no dimension; divide lengths by lengths"),
            );
        }
    }

    /// Checks that `e`, which is `what`, has dimension `want` if its own
    /// is known.
    pub(super) fn expect_dim(&mut self, e: &Expr, want: Option<Dim>, what: &str) {
        let got = self.dim(e);
        if let (Some(w), Some(g)) = (want, got.declared())
            && w != g
        {
            self.error(
                Diagnostic::error("dimension", e.span, format!("{what} has {w}, but this has {g}"))
                    .label(format!("this has {g}"))
                    .help("check the units of the constants and states it is computed from"),
            );
        }
    }

    /// Checks that two sides (of a constraint, say) have one dimension.
    pub(super) fn same_dims(&mut self, a: &Expr, b: &Expr) {
        let (x, y) = (self.dim(a), self.dim(b));
        self.sum(x, y, a, b);
    }
}

/// Whether `e` is computed from numbers alone (a default written in a
/// unit can then be converted).
pub(super) fn numbers_only(e: &Expr) -> bool {
    match &e.kind {
        ExprKind::Num(_) | ExprKind::Pi => true,
        ExprKind::Neg(a) | ExprKind::Dimensioned(a, _) => numbers_only(a),
        ExprKind::Chain(a, rest) => numbers_only(a) && rest.iter().all(|(_, x)| numbers_only(x)),
        ExprKind::Pow(a, b) => numbers_only(a) && numbers_only(b),
        ExprKind::Builtin(_, xs) => xs.iter().all(numbers_only),
        _ => false,
    }
}

/// An exponent written as a whole number, `2` or `-1`.
fn integer(e: &Expr) -> Option<i32> {
    match &e.kind {
        ExprKind::Num(s) => s.parse().ok(),
        ExprKind::Neg(a) => integer(a).map(|n| -n),
        _ => None,
    }
}

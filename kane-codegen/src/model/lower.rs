//! Checked `.kane` expressions to engine expressions and vectors.
//!
//! A chain `a + b - c ...` or `a * b / c ...` is formed in one n-ary sum or
//! product: adding its terms one at a time would rebuild (and intern) a
//! growing sum per term, quadratic in the length of the chain.

use super::Builder;
use crate::expr::{Expr, Node, Number, build};
use crate::mech::{FrameId, Vector};
use kane_dsl::Diagnostic;
use kane_dsl::model::{self as m, BinOp, Builtin, ExprKind, Quantity};
use std::collections::BTreeMap;

/// A lowered value.
#[derive(Clone)]
pub(super) enum Value {
    /// A scalar.
    Scalar(Expr),
    /// A vector.
    Vector(Vector),
}

impl Builder {
    pub(super) fn fail(&self, e: &m::Expr, err: impl std::fmt::Display) -> Box<Diagnostic> {
        Box::new(Diagnostic::error("model", e.span, err.to_string()).label("while forming this"))
    }

    /// A scalar expression (the checker guarantees the type).
    pub(super) fn scalar(&self, e: &m::Expr) -> Result<Expr, Box<Diagnostic>> {
        match self.value(e)? {
            Value::Scalar(x) => Ok(x),
            Value::Vector(_) => Err(self.fail(e, "expected a scalar")),
        }
    }

    /// A vector expression.
    pub(super) fn vector(&self, e: &m::Expr) -> Result<Vector, Box<Diagnostic>> {
        match self.value(e)? {
            Value::Vector(v) => Ok(v),
            Value::Scalar(x) if x.is_zero() => Ok(Vector::zero()),
            Value::Scalar(_) => Err(self.fail(e, "expected a vector")),
        }
    }

    fn frame_id(&self, e: &m::Expr, f: m::FrameRef) -> Result<crate::mech::FrameId, Box<Diagnostic>> {
        self.frames
            .get(f)
            .copied()
            .ok_or_else(|| self.fail(e, "a frame is used before it is defined"))
    }

    fn point_id(&self, e: &m::Expr, p: m::PointRef) -> Result<crate::mech::PointId, Box<Diagnostic>> {
        self.points
            .get(p)
            .copied()
            .ok_or_else(|| self.fail(e, "a point is used before it is defined"))
    }

    /// An expression's value; an error where numbers folded into one
    /// that is not a finite `f64` (`2^2000`, or thousands of `2*2*...`),
    /// which nothing downstream could evaluate or emit.
    pub(super) fn value(&self, e: &m::Expr) -> Result<Value, Box<Diagnostic>> {
        let v = self.form(e)?;
        let overflowed = match &v {
            Value::Scalar(x) => overflowed(*x),
            Value::Vector(v) => v.scalars().any(overflowed),
        };
        if overflowed {
            return Err(self.fail(e, "a number here is too large for a 64-bit float"));
        }
        Ok(v)
    }

    fn form(&self, e: &m::Expr) -> Result<Value, Box<Diagnostic>> {
        use Value::{Scalar as S, Vector as V};
        let sys = &self.system;
        let err = |x: crate::Error| self.fail(e, x);
        Ok(match &e.kind {
            ExprKind::Num(s) => {
                let n = Number::parse_decimal(s).ok_or_else(|| self.fail(e, format!("`{s}` is not a number")))?;
                if s.contains(['.', 'e', 'E']) {
                    self.decimals.borrow_mut().insert(n);
                }
                S(Expr::num(n))
            }
            ExprKind::Pi => S(Expr::real(std::f64::consts::PI)),
            ExprKind::Time => S(Expr::sym(self.time)),
            ExprKind::Quantity(q) => S(Expr::sym(match *q {
                Quantity::Constant(i) => self.constants[i],
                Quantity::Coordinate(i) => self.coordinates[i],
                Quantity::Speed(i) => self.speeds[i],
                Quantity::Input(i) => self.inputs[i],
            })),
            ExprKind::Rate(i) => S(Expr::sym(self.coordinates[*i].rate().expect("coordinates have rates"))),
            ExprKind::Dimensioned(a, _) => self.value(a)?,
            ExprKind::Neg(a) => match self.value(a)? {
                S(x) => S(-x),
                V(v) => V(-v),
            },
            ExprKind::Chain(first, rest) => match rest.first() {
                None => self.value(first)?,
                Some((BinOp::Add | BinOp::Sub, _)) => self.sum(e, first, rest)?,
                Some((BinOp::Mul | BinOp::Div, _)) => self.product(e, first, rest)?,
            },
            ExprKind::Pow(a, b) => match (self.value(a)?, self.value(b)?) {
                (S(x), S(y)) => S(x.pow(y)),
                _ => return Err(self.fail(e, "operand types do not match")),
            },
            ExprKind::Builtin(f, args) => {
                let xs: Vec<Expr> = args.iter().map(|a| self.scalar(a)).collect::<Result<_, _>>()?;
                S(match f {
                    Builtin::Sin => xs[0].sin(),
                    Builtin::Cos => xs[0].cos(),
                    Builtin::Tan => xs[0].tan(),
                    Builtin::Asin => xs[0].asin(),
                    Builtin::Acos => xs[0].acos(),
                    Builtin::Atan => xs[0].atan(),
                    Builtin::Atan2 => xs[0].atan2(xs[1]),
                    Builtin::Exp => xs[0].exp(),
                    Builtin::Ln => xs[0].ln(),
                    Builtin::Sqrt => xs[0].sqrt(),
                    Builtin::Abs => xs[0].abs(),
                    Builtin::Sign => xs[0].sign(),
                })
            }
            ExprKind::External(i, args) => {
                let xs: Vec<Expr> = args.iter().map(|a| self.scalar(a)).collect::<Result<_, _>>()?;
                let fns = &self.externals[*i];
                let call = |f| build::ext(f, &[], &xs).map_err(err);
                match self.external_frames[*i] {
                    None => S(call(fns[0])?),
                    Some(f) => V(Vector::new(
                        self.frame_id(e, f)?,
                        [call(fns[0])?, call(fns[1])?, call(fns[2])?],
                    )),
                }
            }
            ExprKind::Basis(f, k) => V(Vector::basis(self.frame_id(e, *f)?, *k, Expr::one())),
            ExprKind::Dot(a, b) => S(sys.dot(&self.vector(a)?, &self.vector(b)?)),
            ExprKind::Cross(a, b) => V(sys.cross(&self.vector(a)?, &self.vector(b)?)),
            ExprKind::Mag(a) => S(sys.magnitude(&self.vector(a)?)),
            ExprKind::Unit(a) => {
                let v = self.vector(a)?;
                if v.is_zero() {
                    return Err(self.fail(e, "the unit vector of a zero vector"));
                }
                V(sys.unit(&v))
            }
            ExprKind::Pos(p, q) => V(sys.position(self.point_id(e, *p)?, self.point_id(e, *q)?)),
            ExprKind::Vel(p) => V(sys.velocity(self.point_id(e, *p)?).map_err(err)?),
            ExprKind::Acc(p) => V(sys.acceleration(self.point_id(e, *p)?).map_err(err)?),
            ExprKind::Omega(f, None) => V(sys.omega(self.frame_id(e, *f)?).map_err(err)?),
            ExprKind::Omega(f, Some(b)) => V(sys
                .omega_in(self.frame_id(e, *f)?, self.frame_id(e, *b)?)
                .map_err(err)?),
            ExprKind::Alpha(f, None) => V(sys.alpha(self.frame_id(e, *f)?).map_err(err)?),
            ExprKind::Alpha(f, Some(b)) => V(sys
                .alpha_in(self.frame_id(e, *f)?, self.frame_id(e, *b)?)
                .map_err(err)?),
            ExprKind::Dt(a, None) => S(sys.dt(self.scalar(a)?).map_err(err)?),
            ExprKind::Dt(a, Some(f)) => V(sys.dt_vector(&self.vector(a)?, self.frame_id(e, *f)?).map_err(err)?),
            ExprKind::Let(i) => self.let_value(*i)?,
            ExprKind::Whole(w) => self.whole(e, *w)?,
        })
    }

    /// `first ± x ± y ...`: scalars in one sum, vectors in one sum per frame
    /// and axis.
    fn sum(&self, e: &m::Expr, first: &m::Expr, rest: &[(BinOp, m::Expr)]) -> Result<Value, Box<Diagnostic>> {
        let mut scalars = Vec::new();
        let mut axes: BTreeMap<FrameId, [Vec<Expr>; 3]> = BTreeMap::new();
        let mut vectors = false;
        for (op, x) in std::iter::once((BinOp::Add, first)).chain(rest.iter().map(|(op, x)| (*op, x))) {
            let signed = match op {
                BinOp::Add => |x: Expr| x,
                BinOp::Sub => |x: Expr| -x,
                _ => return Err(self.fail(e, "a chain mixes `+ -` with `* /`")),
            };
            match self.value(x)? {
                Value::Scalar(s) => scalars.push(signed(s)),
                Value::Vector(v) => {
                    vectors = true;
                    for (f, c) in v.terms() {
                        let slot = axes.entry(*f).or_default();
                        for (k, ck) in c.iter().enumerate() {
                            slot[k].push(signed(*ck));
                        }
                    }
                }
            }
        }
        if !vectors {
            return Ok(Value::Scalar(build::add(scalars)));
        }
        // A zero scalar is also the zero vector (`0` in `F = 0`).
        if scalars.iter().any(|s| !s.is_zero()) {
            return Err(self.fail(e, "operand types do not match"));
        }
        Ok(Value::Vector(
            axes.into_iter()
                .map(|(f, [x, y, z])| Vector::new(f, [build::add(x), build::add(y), build::add(z)]))
                .sum(),
        ))
    }

    /// `first * x / y ...`: the scalar factors in one product, times at
    /// most one vector.
    fn product(&self, e: &m::Expr, first: &m::Expr, rest: &[(BinOp, m::Expr)]) -> Result<Value, Box<Diagnostic>> {
        let mut factors = Vec::new();
        let mut vector = None;
        for (op, x) in std::iter::once((BinOp::Mul, first)).chain(rest.iter().map(|(op, x)| (*op, x))) {
            match (op, self.value(x)?) {
                (BinOp::Mul, Value::Scalar(y)) => factors.push(y),
                (BinOp::Mul, Value::Vector(v)) if vector.is_none() => vector = Some(v),
                (BinOp::Div, Value::Scalar(y)) => {
                    if y.is_zero() {
                        return Err(self.fail(e, "division by zero"));
                    }
                    factors.push(y.recip());
                }
                _ => return Err(self.fail(e, "operand types do not match")),
            }
        }
        let k = build::mul(factors);
        Ok(match vector {
            None => Value::Scalar(k),
            Some(v) => Value::Vector(v * k),
        })
    }
}

/// Whether `x` is, or has as a term or coefficient, a number that is
/// infinite or NaN.
fn overflowed(x: Expr) -> bool {
    let bad = |t: Expr| t.as_number().is_some_and(|n| !n.to_f64().is_finite());
    let coefficient_bad = |t: Expr| match &*t.node() {
        Node::Mul(fs) => bad(fs[0]),
        _ => bad(t),
    };
    match &*x.node() {
        Node::Add(ts) => ts.iter().any(|&t| coefficient_bad(t)),
        _ => coefficient_bad(x),
    }
}

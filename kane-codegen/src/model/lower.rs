//! Checked `.kane` expressions to engine expressions and vectors.

use super::Builder;
use crate::expr::{Expr, Number, build};
use crate::mech::Vector;
use kane_dsl::Diagnostic;
use kane_dsl::model::{self as m, BinOp, Builtin, ExprKind, Quantity};

/// A lowered value.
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

    /// [`Builder::lower`], refusing a number folded out of the range of
    /// `f64` (`1e308*10`): reported here, where it is written, rather than
    /// by `kane gen` with no place, or as a NaN in `kane eval`. The
    /// innermost offending expression is reported, since its operands are
    /// lowered (and checked) first.
    pub(super) fn value(&self, e: &m::Expr) -> Result<Value, Box<Diagnostic>> {
        let v = self.lower(e)?;
        if let Value::Scalar(x) = &v
            && let Some(n) = x.as_number()
            && !n.to_f64().is_finite()
        {
            return Err(Box::new(
                Diagnostic::error(
                    "model",
                    e.span,
                    format!("this evaluates to {}, out of the range of f64", n.to_f64()),
                )
                .label("folded from numbers here"),
            ));
        }
        Ok(v)
    }

    fn lower(&self, e: &m::Expr) -> Result<Value, Box<Diagnostic>> {
        use Value::{Scalar as S, Vector as V};
        let sys = &self.system;
        let err = |x: crate::Error| self.fail(e, x);
        Ok(match &e.kind {
            ExprKind::Num(s) => S(Expr::num(
                Number::parse_decimal(s).ok_or_else(|| self.fail(e, format!("`{s}` is not a number")))?,
            )),
            ExprKind::Pi => S(Expr::real(std::f64::consts::PI)),
            ExprKind::Time => S(Expr::sym(self.time)),
            ExprKind::Quantity(q) => S(Expr::sym(match *q {
                Quantity::Constant(i) => self.constants[i],
                Quantity::Coordinate(i) => self.coordinates[i],
                Quantity::Speed(i) => self.speeds[i],
                Quantity::Input(i) => self.inputs[i],
            })),
            ExprKind::Rate(i) => S(Expr::sym(self.coordinates[*i].rate().expect("coordinates have rates"))),
            ExprKind::Neg(a) => match self.value(a)? {
                S(x) => S(-x),
                V(v) => V(-v),
            },
            ExprKind::Bin(op, a, b) => match (op, self.value(a)?, self.value(b)?) {
                (BinOp::Add, S(x), S(y)) => S(x + y),
                (BinOp::Sub, S(x), S(y)) => S(x - y),
                (BinOp::Mul, S(x), S(y)) => S(x * y),
                (BinOp::Div, S(x), S(y)) => {
                    if y.is_zero() {
                        return Err(self.fail(e, "division by zero"));
                    }
                    S(x / y)
                }
                (BinOp::Pow, S(x), S(y)) => S(x.pow(y)),
                (BinOp::Add, V(x), V(y)) => V(x + y),
                (BinOp::Sub, V(x), V(y)) => V(x - y),
                (BinOp::Mul, S(x), V(v)) | (BinOp::Mul, V(v), S(x)) => V(v * x),
                (BinOp::Div, V(v), S(x)) => {
                    if x.is_zero() {
                        return Err(self.fail(e, "division by zero"));
                    }
                    V(v * x.recip())
                }
                // A zero scalar is also the zero vector (`0` in `F = 0`).
                (BinOp::Add | BinOp::Sub, V(v), S(x)) | (BinOp::Add, S(x), V(v)) if x.is_zero() => V(v),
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
        })
    }
}

//! Typing expressions.

use super::{Checker, Entity};
use crate::ast::{self, BinOp};
use crate::diag::Diagnostic;
use crate::model::*;
use crate::source::Span;
use crate::suggest::closest;

const SCALAR_FUNCTIONS: &[(&str, Builtin, usize)] = &[
    ("sin", Builtin::Sin, 1),
    ("cos", Builtin::Cos, 1),
    ("tan", Builtin::Tan, 1),
    ("asin", Builtin::Asin, 1),
    ("acos", Builtin::Acos, 1),
    ("atan", Builtin::Atan, 1),
    ("atan2", Builtin::Atan2, 2),
    ("exp", Builtin::Exp, 1),
    ("ln", Builtin::Ln, 1),
    ("sqrt", Builtin::Sqrt, 1),
    ("abs", Builtin::Abs, 1),
    ("sign", Builtin::Sign, 1),
];

/// The vector built-ins with their argument counts, for arity messages.
const VECTOR_FUNCTIONS: &[(&str, &str)] = &[
    ("dot", "dot(a, b)"),
    ("cross", "cross(a, b)"),
    ("mag", "mag(v)"),
    ("unit", "unit(v)"),
    ("pos", "pos(P, Q)"),
    ("vel", "vel(P)"),
    ("acc", "acc(P)"),
    ("omega", "omega(A) or omega(A, B)"),
    ("alpha", "alpha(A) or alpha(A, B)"),
    ("dt", "dt(s) or dt(v, A)"),
    ("ke", "ke()"),
    ("pe", "pe()"),
    ("momentum", "momentum()"),
    ("angular_momentum", "angular_momentum(P)"),
];

/// What the checks need to know of an intermediate variable, found once
/// at its definition: walking its value again at every use would take time
/// exponential in a chain of lets that each use the one before twice.
pub(super) struct LetFacts {
    /// Whether it involves speeds or velocities.
    pub motion: bool,
    /// Whether it involves accelerations.
    pub acceleration: bool,
    /// Whether it is computed from constants only.
    pub constant: bool,
    /// What in it is not configuration (a speed, an input, ...), if anything.
    pub moving: Option<String>,
    /// The input it uses, if any, as [`moving`](Self::moving) describes it.
    pub input: Option<String>,
    /// The energy or momentum it uses, if any.
    pub whole: Option<Whole>,
}

fn mk(kind: ExprKind, ty: Ty, span: Span) -> Expr {
    Expr { kind, ty, span }
}

impl Checker {
    /// Types an expression; `None` if it had errors (already reported).
    pub(super) fn expr(&mut self, e: &ast::Expr) -> Option<Expr> {
        use ast::ExprKind as K;
        let span = e.span;
        if !self.spend_node(span) {
            return None;
        }
        match &e.kind {
            K::Error => None,
            K::Num(s) => {
                self.literal(s, span)?;
                Some(mk(ExprKind::Num(s.clone()), Ty::Scalar, span))
            }
            K::Name(n) => self.name_expr(n),
            K::Rate(n) => self.rate(n, span),
            K::Neg(a) => {
                let a = self.expr(a)?;
                let ty = a.ty;
                Some(mk(ExprKind::Neg(Box::new(a)), ty, span))
            }
            K::Chain(first, rest) => {
                let first = self.expr(first);
                let rest: Vec<(BinOp, Option<Expr>)> = rest.iter().map(|(op, x)| (*op, self.expr(x))).collect();
                self.chain(first?, rest, span)
            }
            K::Pow(a, b) => {
                let (a, b) = (self.expr(a), self.expr(b));
                let (a, b) = (a?, b?);
                if (a.ty, b.ty) != (Ty::Scalar, Ty::Scalar) {
                    self.type_mismatch(
                        span,
                        "a power needs scalars",
                        "use `dot(v, v)` for a vector's squared length",
                        a.ty,
                        b.ty,
                    );
                    return None;
                }
                Some(mk(ExprKind::Pow(Box::new(a), Box::new(b)), Ty::Scalar, span))
            }
            K::Call(n, args) => self.call(n, args, span),
            K::WithUnit(num, text, at) => {
                let n = self.expr(num)?;
                let u = self.unit(text, *at)?;
                let value = super::dims::scaled(n, &u);
                Some(mk(ExprKind::Dimensioned(Box::new(value), u.dim), Ty::Scalar, span))
            }
            K::Field(base, field) => self.field(base, field, span),
            K::Tuple(_) => {
                self.error(
                    Diagnostic::error("tuple", span, "a parenthesised list is not a value here")
                        .label("a list of values")
                        .help(
                            "lists appear only as a body's `inertia (ixx, iyy, izz)`; write vectors as `a*N.x + b*N.y`",
                        ),
                );
                None
            }
        }
    }

    /// Types an expression that must be a scalar.
    pub(super) fn scalar(&mut self, e: &ast::Expr) -> Option<Expr> {
        let x = self.expr(e)?;
        if x.ty == Ty::Vector {
            let d = Diagnostic::error("vector-as-scalar", e.span, "expected a scalar, found a vector")
                .label("this is a vector")
                .help("take a component with `dot(v, N.x)` or the length with `mag(v)`");
            let d = self.let_note(&x, d);
            self.error(d);
            return None;
        }
        Some(x)
    }

    /// Types an expression that must be a vector.
    pub(super) fn vector(&mut self, e: &ast::Expr) -> Option<Expr> {
        let x = self.expr(e)?;
        // A literal zero is also the zero vector (`force on P = 0`).
        if matches!(&x.kind, ExprKind::Num(s) if s.parse::<f64>() == Ok(0.0)) {
            return Some(Expr { ty: Ty::Vector, ..x });
        }
        if x.ty == Ty::Scalar {
            let d = Diagnostic::error("scalar-as-vector", e.span, "expected a vector, found a scalar")
                .label("this is a scalar")
                .help("build vectors from basis vectors, such as `f*N.x`");
            let d = self.let_note(&x, d);
            self.error(d);
            return None;
        }
        Some(x)
    }

    /// For a use of an intermediate variable, where it was defined (which
    /// made it a scalar or a vector).
    fn let_note(&self, x: &Expr, d: Diagnostic) -> Diagnostic {
        match x.kind {
            ExprKind::Let(i) => {
                let l = &self.model.lets[i];
                d.also(
                    l.span,
                    format!("`{}` is defined here, as {}", l.name, ty_name(l.value.ty)),
                )
            }
            _ => d,
        }
    }

    fn name_expr(&mut self, n: &ast::Name) -> Option<Expr> {
        if n.index.is_none() {
            let text = n.base.text.as_str();
            if let Some(v) = self.loop_vars.get(text) {
                return Some(mk(ExprKind::Num(v.to_string()), Ty::Scalar, n.span));
            }
            match text {
                "pi" => return Some(mk(ExprKind::Pi, Ty::Scalar, n.span)),
                "t" => return Some(mk(ExprKind::Time, Ty::Scalar, n.span)),
                _ => {}
            }
        }
        let name = self.concrete(n)?;
        let q = match self.lookup(&name, n.span)? {
            Entity::Constant(i) => Quantity::Constant(i),
            Entity::Coordinate(i) => Quantity::Coordinate(i),
            Entity::Speed(i) => Quantity::Speed(i),
            Entity::Input(i) => Quantity::Input(i),
            Entity::Let(i) => {
                if let Some(w) = self.lets[i].whole
                    && let Some(d) = self.whole_forbidden(w, n.span)
                {
                    let def = self.model.lets[i].span;
                    self.error(d.also(def, format!("`{name}` uses `{}`", w.call())));
                    return None;
                }
                return Some(mk(ExprKind::Let(i), self.model.lets[i].value.ty, n.span));
            }
            other => {
                let help = match other {
                    Entity::Frame(_) | Entity::Body(_) => {
                        format!("its basis vectors are `{name}.x`, `{name}.y`, `{name}.z`")
                    }
                    Entity::Point(_) => format!("a point's position is `pos({name}, O)` from another point `O`"),
                    Entity::External(_) => format!("call it: `{name}(...)`"),
                    _ => "multipliers and outputs are results, not inputs to the model".to_owned(),
                };
                let def = self.names.get(&name).map(|d| d.span);
                let mut d = Diagnostic::error(
                    "wrong-kind",
                    n.span,
                    format!("expected a value, found {} `{name}`", other.describe()),
                )
                .label(format!("this is {}", super::article(other.describe())))
                .help(help);
                if let Some(s) = def {
                    d = d.also(s, "defined here");
                }
                self.error(d);
                return None;
            }
        };
        Some(mk(ExprKind::Quantity(q), Ty::Scalar, n.span))
    }

    fn rate(&mut self, n: &ast::Name, span: Span) -> Option<Expr> {
        let name = self.concrete(n)?;
        let entity = self.lookup(&name, n.span)?;
        let Entity::Coordinate(i) = entity else {
            self.mismatch(n.span, "a coordinate before `'`", &name, entity);
            return None;
        };
        if !self.allow_rates {
            self.error(
                Diagnostic::error(
                    "rate-outside-kinematics",
                    span,
                    format!("`{name}'` can only appear in `kinematics`"),
                )
                .label("a coordinate rate")
                .help("elsewhere, use the speeds; `dt(...)` gives the time derivative of an expression"),
            );
            return None;
        }
        Some(mk(ExprKind::Rate(i), Ty::Scalar, span))
    }

    /// Types `first op x op y ...` left to right, as if it were nested
    /// `((first op x) op y)`: a mismatch is reported on the part of the
    /// chain up to the operand that does not fit.
    fn chain(&mut self, first: Expr, rest: Vec<(BinOp, Option<Expr>)>, span: Span) -> Option<Expr> {
        use Ty::{Scalar as S, Vector as V};
        let mut ty = first.ty;
        let mut items = Vec::with_capacity(rest.len());
        for (op, x) in rest {
            let x = x?;
            ty = match (op, ty, x.ty) {
                (BinOp::Add | BinOp::Sub, a, b) if a == b => a,
                (BinOp::Mul, S, S) => S,
                (BinOp::Mul, S, V) | (BinOp::Mul, V, S) => V,
                (BinOp::Div, a, S) => a,
                (op, a, b) => {
                    let (msg, help) = match op {
                        BinOp::Add | BinOp::Sub => (
                            "cannot add a scalar and a vector",
                            "both sides of `+` or `-` must be scalars, or both vectors",
                        ),
                        BinOp::Mul => (
                            "cannot multiply two vectors with `*`",
                            "use `dot(a, b)` or `cross(a, b)`",
                        ),
                        BinOp::Div => ("cannot divide by a vector", "divide by a scalar, such as `mag(v)`"),
                    };
                    self.type_mismatch(first.span.to(x.span), msg, help, a, b);
                    return None;
                }
            };
            items.push((op, x));
        }
        Some(mk(ExprKind::Chain(Box::new(first), items), ty, span))
    }

    fn type_mismatch(&mut self, span: Span, msg: &str, help: &str, left: Ty, right: Ty) {
        self.error(
            Diagnostic::error("type-mismatch", span, msg)
                .label(format!(
                    "{} on the left, {} on the right",
                    ty_name(left),
                    ty_name(right)
                ))
                .help(help),
        );
    }

    /// A number must be a finite, non-zero-if-written-non-zero `f64`: the
    /// equations are evaluated in `f64`, and `1e400` would be infinity.
    fn literal(&mut self, text: &str, span: Span) -> Option<()> {
        let x: f64 = text.parse().ok()?;
        let mantissa = text.split(['e', 'E']).next().unwrap_or(text);
        let written_nonzero = mantissa.bytes().any(|b| matches!(b, b'1'..=b'9'));
        let why = if x.is_infinite() {
            "is too large"
        } else if x == 0.0 && written_nonzero {
            "is too small"
        } else {
            return Some(());
        };
        self.error(
            Diagnostic::error("number-range", span, format!("the number `{text}` {why}"))
                .label("outside the range of a 64-bit float")
                .help("numbers are between about 5e-324 and 1.8e308 in size; rescale the units"),
        );
        None
    }

    fn field(&mut self, base: &ast::Expr, field: &ast::Ident, span: Span) -> Option<Expr> {
        let axis = match field.text.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            other => {
                self.error(
                    Diagnostic::error("bad-axis", field.span, format!("a frame has no axis `{other}`"))
                        .label("expected `x`, `y` or `z`"),
                );
                return None;
            }
        };
        let ast::ExprKind::Name(n) = &base.kind else {
            self.error(
                Diagnostic::error("bad-axis", base.span, "`.x`, `.y`, `.z` follow a frame's name")
                    .label("not a frame")
                    .help("for a vector's component, write `dot(v, N.x)`"),
            );
            return None;
        };
        let f = self.frame_ref(n)?;
        Some(mk(ExprKind::Basis(f, axis), Ty::Vector, span))
    }

    fn arity(&mut self, span: Span, name: &str, usage: &str, got: usize) {
        self.error(arity_error(span, name, usage, got));
    }

    fn call(&mut self, n: &ast::Name, args: &[ast::Expr], span: Span) -> Option<Expr> {
        let fname = n.base.text.as_str();
        if n.index.is_none()
            && let Some(&(_, b, k)) = SCALAR_FUNCTIONS.iter().find(|(s, _, _)| *s == fname)
        {
            if args.len() != k {
                let usage = if k == 1 {
                    format!("{fname}(x)")
                } else {
                    format!("{fname}(y, x)")
                };
                self.arity(span, fname, &usage, args.len());
                return None;
            }
            let xs: Vec<Option<Expr>> = args.iter().map(|a| self.scalar(a)).collect();
            let xs: Vec<Expr> = xs.into_iter().collect::<Option<_>>()?;
            return Some(mk(ExprKind::Builtin(b, xs), Ty::Scalar, span));
        }
        if n.index.is_none()
            && let Some(&(_, usage)) = VECTOR_FUNCTIONS.iter().find(|(s, _)| *s == fname)
        {
            return self.vector_call(fname, usage, args, span);
        }
        let name = self.concrete(n)?;
        let Some(Entity::External(i)) = self.names.get(&name).map(|d| d.entity) else {
            if self.names.contains_key(&name) {
                let ent = self.lookup(&name, n.span)?;
                self.mismatch(n.span, "a function", &name, ent);
                return None;
            }
            let known: Vec<String> = SCALAR_FUNCTIONS
                .iter()
                .map(|f| f.0.to_owned())
                .chain(VECTOR_FUNCTIONS.iter().map(|f| f.0.to_owned()))
                .chain(self.externals_names())
                .collect();
            let mut d =
                Diagnostic::error("unknown-name", n.span, format!("unknown function `{name}`")).label("not defined");
            d = match (
                crate::autolev::function(&name),
                closest(&name, known.iter().map(String::as_str)),
            ) {
                (Some(hint), _) => d.help(hint),
                (None, Some(s)) => d.help(format!("did you mean `{s}`?")),
                (None, None) => d.help("declare host-evaluated functions with `external name(args)`"),
            };
            self.error(d);
            return None;
        };
        self.lookup(&name, n.span);
        let ext = &self.model.externals[i];
        if args.len() != ext.params.len() {
            let usage = format!("{}({})", ext.name, ext.params.join(", "));
            let decl = ext.span;
            self.error(arity_error(span, &name, &usage, args.len()).also(decl, "declared here"));
            return None;
        }
        let ty = if ext.vector_in.is_some() {
            Ty::Vector
        } else {
            Ty::Scalar
        };
        let xs: Vec<Option<Expr>> = args.iter().map(|a| self.scalar(a)).collect();
        let xs: Vec<Expr> = xs.into_iter().collect::<Option<_>>()?;
        Some(mk(ExprKind::External(i, xs), ty, span))
    }

    fn externals_names(&self) -> impl Iterator<Item = String> + '_ {
        self.model.externals.iter().map(|e| e.name.clone())
    }

    fn name_arg<'a>(&mut self, a: &'a ast::Expr, what: &str) -> Option<&'a ast::Name> {
        match &a.kind {
            ast::ExprKind::Name(n) => Some(n),
            _ => {
                self.error(
                    Diagnostic::error("wrong-kind", a.span, format!("expected the name of {what}")).label("not a name"),
                );
                None
            }
        }
    }

    /// The error for energy or momentum where it cannot be used, if it
    /// cannot be used here.
    fn whole_forbidden(&self, w: Whole, span: Span) -> Option<Diagnostic> {
        let place = self.whole_forbidden?;
        Some(
            Diagnostic::error("circular", span, format!("`{}` cannot be used in {place}", w.call()))
                .label("energy or momentum of the whole model")
                .help(
                    "energy and momentum are formed from the masses, inertias, positions, velocities, \
                 gravity and springs, so none of these can use them; use them in loads, constraints, \
                 lets and outputs",
                ),
        )
    }

    /// `ke()`, `pe()`, `momentum()`, `angular_momentum(P)`.
    fn whole(&mut self, fname: &str, args: &[ast::Expr], span: Span) -> Option<Expr> {
        let w = match fname {
            "ke" => Whole::KineticEnergy,
            "pe" => Whole::PotentialEnergy,
            "momentum" => Whole::Momentum,
            _ => Whole::AngularMomentum(self.name_arg(&args[0], "a point").and_then(|n| self.point_ref(n))?),
        };
        if let Some(d) = self.whole_forbidden(w, span) {
            self.error(d);
            return None;
        }
        let ty = match w {
            Whole::KineticEnergy | Whole::PotentialEnergy => Ty::Scalar,
            Whole::Momentum | Whole::AngularMomentum(_) => Ty::Vector,
        };
        Some(mk(ExprKind::Whole(w), ty, span))
    }

    fn vector_call(&mut self, fname: &str, usage: &str, args: &[ast::Expr], span: Span) -> Option<Expr> {
        let two_optional = matches!(fname, "omega" | "alpha" | "dt");
        let ok = match fname {
            "ke" | "pe" | "momentum" => args.is_empty(),
            "angular_momentum" => args.len() == 1,
            "mag" | "unit" | "vel" | "acc" => args.len() == 1,
            "dot" | "cross" | "pos" => args.len() == 2,
            _ => two_optional && (args.len() == 1 || args.len() == 2),
        };
        if !ok {
            self.arity(span, fname, usage, args.len());
            return None;
        }
        let b = Box::new;
        match fname {
            "ke" | "pe" | "momentum" | "angular_momentum" => self.whole(fname, args, span),
            "dot" | "cross" => {
                let (x, y) = (self.vector(&args[0]), self.vector(&args[1]));
                let (x, y) = (x?, y?);
                Some(if fname == "dot" {
                    mk(ExprKind::Dot(b(x), b(y)), Ty::Scalar, span)
                } else {
                    mk(ExprKind::Cross(b(x), b(y)), Ty::Vector, span)
                })
            }
            "mag" => Some(mk(ExprKind::Mag(b(self.vector(&args[0])?)), Ty::Scalar, span)),
            "unit" => Some(mk(ExprKind::Unit(b(self.vector(&args[0])?)), Ty::Vector, span)),
            "pos" => {
                let p = self.name_arg(&args[0], "a point").and_then(|n| self.point_ref(n));
                let q = self.name_arg(&args[1], "a point").and_then(|n| self.point_ref(n));
                Some(mk(ExprKind::Pos(p?, q?), Ty::Vector, span))
            }
            "dt" => {
                let x = self.expr(&args[0])?;
                let frame = match args.get(1) {
                    Some(a) => Some(self.name_arg(a, "a frame").and_then(|n| self.frame_ref(n))?),
                    None => None,
                };
                if x.ty == Ty::Scalar && frame.is_some() {
                    self.error(
                        Diagnostic::error("wrong-kind", span, "a scalar's time derivative takes no frame")
                            .label("a scalar")
                            .help("write `dt(s)`; only vectors are differentiated in a frame"),
                    );
                    return None;
                }
                if x.ty == Ty::Vector && frame.is_none() {
                    self.error(
                        Diagnostic::error("missing-frame", span, "the derivative of a vector depends on the frame")
                            .label("which frame?")
                            .help("write `dt(v, N)` for the derivative in N"),
                    );
                    return None;
                }
                let ty = x.ty;
                Some(mk(ExprKind::Dt(b(x), frame), ty, span))
            }
            "vel" | "acc" => {
                let p = self.name_arg(&args[0], "a point").and_then(|n| self.point_ref(n))?;
                let kind = if fname == "vel" {
                    ExprKind::Vel(p)
                } else {
                    ExprKind::Acc(p)
                };
                Some(mk(kind, Ty::Vector, span))
            }
            _ => {
                let in_frame = match args.get(1) {
                    Some(a) => Some(self.name_arg(a, "a frame").and_then(|n| self.frame_ref(n))?),
                    None => None,
                };
                let f = self.name_arg(&args[0], "a frame").and_then(|n| self.frame_ref(n))?;
                let kind = if fname == "omega" {
                    ExprKind::Omega(f, in_frame)
                } else {
                    ExprKind::Alpha(f, in_frame)
                };
                Some(mk(kind, Ty::Vector, span))
            }
        }
    }
}

fn arity_error(span: Span, name: &str, usage: &str, got: usize) -> Diagnostic {
    Diagnostic::error(
        "arity",
        span,
        format!("`{name}` called with {got} argument{}", plural(got)),
    )
    .label("wrong number of arguments")
    .help(format!("it is used as `{usage}`"))
}

fn ty_name(t: Ty) -> &'static str {
    match t {
        Ty::Scalar => "a scalar",
        Ty::Vector => "a vector",
    }
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// Whether an expression involves speeds or velocities (a motion
/// constraint) rather than only the configuration.
pub(super) fn involves_motion(lets: &[LetFacts], e: &Expr) -> bool {
    let go = |x: &Expr| involves_motion(lets, x);
    match &e.kind {
        ExprKind::Quantity(Quantity::Speed(_))
        | ExprKind::Rate(_)
        | ExprKind::Vel(..)
        | ExprKind::Acc(..)
        | ExprKind::Omega(..)
        | ExprKind::Alpha(..)
        | ExprKind::Dt(..) => true,
        ExprKind::Whole(w) => *w != Whole::PotentialEnergy,
        ExprKind::Let(i) => lets[*i].motion,
        ExprKind::Num(_)
        | ExprKind::Pi
        | ExprKind::Time
        | ExprKind::Quantity(_)
        | ExprKind::Basis(..)
        | ExprKind::Pos(..) => false,
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dimensioned(a, _) => go(a),
        ExprKind::Chain(a, rest) => go(a) || rest.iter().any(|(_, x)| go(x)),
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => go(a) || go(b),
        ExprKind::Builtin(_, xs) | ExprKind::External(_, xs) => xs.iter().any(go),
    }
}

/// Whether an expression involves accelerations.
pub(super) fn involves_acceleration(lets: &[LetFacts], e: &Expr) -> bool {
    let go = |x: &Expr| involves_acceleration(lets, x);
    match &e.kind {
        ExprKind::Acc(..) | ExprKind::Alpha(..) => true,
        ExprKind::Let(i) => lets[*i].acceleration,
        ExprKind::Dt(a, _) => involves_motion(lets, a),
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dimensioned(a, _) => go(a),
        ExprKind::Chain(a, rest) => go(a) || rest.iter().any(|(_, x)| go(x)),
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => go(a) || go(b),
        ExprKind::Builtin(_, xs) | ExprKind::External(_, xs) => xs.iter().any(go),
        _ => false,
    }
}

/// Whether an expression mentions any state, input or time (an initial
/// value must not).
pub(super) fn constant_only(lets: &[LetFacts], e: &Expr) -> bool {
    let go = |x: &Expr| constant_only(lets, x);
    match &e.kind {
        ExprKind::Num(_) | ExprKind::Pi | ExprKind::Quantity(Quantity::Constant(_)) => true,
        ExprKind::Let(i) => lets[*i].constant,
        ExprKind::Neg(a) | ExprKind::Dimensioned(a, _) => go(a),
        ExprKind::Chain(a, rest) => go(a) && rest.iter().all(|(_, x)| go(x)),
        ExprKind::Pow(a, b) => go(a) && go(b),
        ExprKind::Builtin(_, xs) => xs.iter().all(go),
        _ => false,
    }
}

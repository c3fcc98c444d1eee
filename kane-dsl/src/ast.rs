//! The syntax tree, with a span on every node.

use crate::source::Span;

/// A bare identifier.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The text.
    pub text: String,
    /// Where.
    pub span: Span,
}

/// The `{...}` after a name: one index (`q{i}`) or, in declarations, a
/// range (`q{1:8}`, or `q{8}` for `1:8`).
#[derive(Clone, Debug, PartialEq)]
pub enum Index {
    /// `{e}`
    One(Box<Expr>),
    /// `{a:b}`, inclusive.
    Range(Box<Expr>, Box<Expr>),
}

/// A possibly indexed name: `m`, `A{i}`, `q{1:8}`.
#[derive(Clone, Debug, PartialEq)]
pub struct Name {
    /// The identifier before the braces.
    pub base: Ident,
    /// The index, if any.
    pub index: Option<Index>,
    /// The whole name, braces included.
    pub span: Span,
}

/// The operators of a [`ExprKind::Chain`]: `+ -` or `* /`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// An expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What kind.
    pub kind: ExprKind,
    /// Where.
    pub span: Span,
}

/// Expression kinds.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number as written.
    Num(String),
    /// A name.
    Name(Name),
    /// `q'`: the time derivative of a coordinate.
    Rate(Name),
    /// `-e`
    Neg(Box<Expr>),
    /// `a op b op c ...`: a left-associative run of `+ -` or of `* /`,
    /// kept flat so that a long sum is a list rather than a deep tree
    /// (which every walk would recurse through, once per term).
    Chain(Box<Expr>, Vec<(BinOp, Expr)>),
    /// `a ^ b`
    Pow(Box<Expr>, Box<Expr>),
    /// `f(args)`
    Call(Name, Vec<Expr>),
    /// `F.x`: a basis vector (or a component, where allowed).
    Field(Box<Expr>, Ident),
    /// `(a, b, c)`
    Tuple(Vec<Expr>),
    /// `90 [deg]`: a number literal in a unit, as written.
    WithUnit(Box<Expr>, String, Span),
    /// Something that failed to parse (already reported).
    Error,
}

/// A `key value` clause (`mass m`, `stiffness k`).
#[derive(Clone, Debug, PartialEq)]
pub struct Clause {
    /// The key.
    pub key: Ident,
    /// The value.
    pub value: Expr,
}

/// What a force or torque acts on.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// `on P`
    On(Name),
    /// `between P and Q`: the value acts on Q, its negative on P.
    Between(Name, Name),
}

/// The shape of an input.
#[derive(Clone, Debug, PartialEq)]
pub enum InputKind {
    /// A scalar.
    Scalar,
    /// A force at a point, with components in a frame.
    Force {
        /// The point.
        at: Name,
        /// The frame of the components.
        frame: Name,
    },
    /// A torque on a body or frame, with components in a frame.
    Torque {
        /// The body or frame.
        on: Name,
        /// The frame of the components.
        frame: Name,
    },
}

/// A constant's declaration.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstDecl {
    /// The name (maybe a family).
    pub name: Name,
    /// The default value.
    pub value: Option<Expr>,
    /// The unit, as written.
    pub unit: Option<(String, Span)>,
}

/// A statement.
#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    /// What kind.
    pub kind: StmtKind,
    /// The whole statement.
    pub span: Span,
}

/// Statement kinds.
#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `model NAME`
    Model(Ident),
    /// `include "file.kane"`
    Include(String, Span),
    /// `constant a = 1 [m], b{1:3} = 2`
    Constant(Vec<ConstDecl>),
    /// `coordinate q{1:3}, x [m]`
    Coordinate(Vec<(Name, Option<(String, Span)>)>),
    /// `speed u{1:3}, v [m/s]`
    Speed(Vec<(Name, Option<(String, Span)>)>),
    /// `kinematics q' = u` or `kinematics u = W q'`
    Kinematics(Expr, Expr),
    /// `input ...`
    Input {
        /// Name (a family for scalars).
        name: Name,
        /// Scalar, force or torque.
        kind: InputKind,
        /// Unit.
        unit: Option<(String, Span)>,
    },
    /// `external f(a, b) [vector in F]`
    External {
        /// Name.
        name: Ident,
        /// Parameter names (their count is the arity).
        params: Vec<Ident>,
        /// The frame of a vector-valued function.
        vector_in: Option<Name>,
    },
    /// `newtonian N [origin O]`
    Newtonian(Name, Option<Name>),
    /// `frame A = rotate(N, z, q)`
    Frame(Name, Expr),
    /// `angular_velocity A = expr`
    AngularVelocity(Name, Expr),
    /// `point P = O + r`
    Point(Name, Expr),
    /// `velocity P = expr`
    Velocity(Name, Expr),
    /// `body B frame F center G mass m inertia (..)`
    Body(Name, Vec<Clause>),
    /// `particle P mass m`
    Particle(Name, Vec<Clause>),
    /// `force on P = F`, `force between P and Q = F`
    Force(Target, Expr),
    /// `torque on A = T`, `torque between A and B = T`
    Torque(Target, Expr),
    /// `gravity = g_vector`
    Gravity(Expr),
    /// `spring between P and Q stiffness k length l0`
    Spring(Name, Name, Vec<Clause>),
    /// `damper between P and Q coefficient c`
    Damper(Name, Name, Vec<Clause>),
    /// `constraint NAME: lhs = rhs`
    Constraint(Name, Expr, Expr),
    /// `prescribe NAME: q = expr`
    Prescribe(Name, Name, Expr),
    /// `dependent a, b`
    Dependent(Vec<Name>),
    /// `let NAME = expr`: a named scalar or vector, defined once.
    Let(Name, Expr),
    /// `output NAME = expr [in F]`
    Output(Name, Expr, Option<Name>),
    /// `initial NAME = expr`
    Initial(Name, Expr),
    /// `for i in a:b` ... `end`
    For {
        /// The loop variable.
        var: Ident,
        /// First value.
        from: Expr,
        /// Last value (inclusive).
        to: Expr,
        /// The statements repeated.
        body: Vec<Stmt>,
    },
}

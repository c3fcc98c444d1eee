//! The checked model: every name resolved to what it denotes, every
//! expression typed, loops unrolled and includes spliced in. This is what
//! the equation generator consumes; it knows nothing of calculus.

use crate::source::Span;

/// Index into [`Model::constants`].
pub type ConstId = usize;
/// Index into [`Model::frames`].
pub type FrameRef = usize;
/// Index into [`Model::points`].
pub type PointRef = usize;

/// Scalar or vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    /// A number-valued expression.
    Scalar,
    /// A vector.
    Vector,
}

/// Built-in scalar functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Builtin {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// asin
    Asin,
    /// acos
    Acos,
    /// atan
    Atan,
    /// atan2(y, x)
    Atan2,
    /// exp
    Exp,
    /// ln
    Ln,
    /// sqrt
    Sqrt,
    /// abs
    Abs,
    /// sign
    Sign,
}

/// A quantity summed over the whole model's masses (and, for the
/// potential energy, its conservative loads).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Whole {
    /// `ke()`: the kinetic energy in N, `Σ ½ m v·v + ½ ω·I·ω`.
    KineticEnergy,
    /// `pe()`: the potential energy of gravity and the springs.
    PotentialEnergy,
    /// `momentum()`: the linear momentum in N, `Σ m v`.
    Momentum,
    /// `angular_momentum(P)`: the angular momentum about point P, with
    /// velocities in N, `Σ r × m v + I·ω`.
    AngularMomentum(PointRef),
}

impl Whole {
    /// How it is written.
    pub fn call(self) -> &'static str {
        match self {
            Whole::KineticEnergy => "ke()",
            Whole::PotentialEnergy => "pe()",
            Whole::Momentum => "momentum()",
            Whole::AngularMomentum(_) => "angular_momentum(P)",
        }
    }
}

/// A scalar quantity of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// A constant (parameter).
    Constant(ConstId),
    /// A generalized coordinate.
    Coordinate(usize),
    /// A generalized speed.
    Speed(usize),
    /// A scalar input.
    Input(usize),
}

pub use crate::ast::BinOp;

/// A typed expression.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it computes.
    pub kind: ExprKind,
    /// Scalar or vector.
    pub ty: Ty,
    /// Where it was written.
    pub span: Span,
}

/// Expression kinds.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A number, exactly as written (decimal).
    Num(String),
    /// π.
    Pi,
    /// Time.
    Time,
    /// A named quantity.
    Quantity(Quantity),
    /// `q'` of a coordinate.
    Rate(usize),
    /// `-e`
    Neg(Box<Expr>),
    /// `a op b op c ...`, left to right: a run of `+ -` or of `* /`, flat
    /// so that a long sum is a list rather than a deep tree.
    Chain(Box<Expr>, Vec<(BinOp, Expr)>),
    /// `a ^ b`
    Pow(Box<Expr>, Box<Expr>),
    /// `sin(x)` and friends.
    Builtin(Builtin, Vec<Expr>),
    /// An external function: scalar, or a vector in its frame.
    External(usize, Vec<Expr>),
    /// A basis vector `F.x` (axis 0, 1, 2).
    Basis(FrameRef, usize),
    /// `dot(a, b)`
    Dot(Box<Expr>, Box<Expr>),
    /// `cross(a, b)`
    Cross(Box<Expr>, Box<Expr>),
    /// `mag(v)`
    Mag(Box<Expr>),
    /// `unit(v)`
    Unit(Box<Expr>),
    /// `pos(P, Q)`: the position of P from Q.
    Pos(PointRef, PointRef),
    /// `vel(P)`: the velocity of P in N.
    Vel(PointRef),
    /// `acc(P)`: the acceleration of P in N.
    Acc(PointRef),
    /// `omega(A)` in N or `omega(A, B)` in B.
    Omega(FrameRef, Option<FrameRef>),
    /// `alpha(A)` in N or `alpha(A, B)` in B.
    Alpha(FrameRef, Option<FrameRef>),
    /// `dt(s)` of a scalar or `dt(v, A)` of a vector in A.
    Dt(Box<Expr>, Option<FrameRef>),
    /// Energy or momentum of the whole model.
    Whole(Whole),
    /// A number written with a unit (`90 [deg]`), converted to SI: the
    /// value is the number times the unit's factor; the dimension is kept
    /// for the dimension check.
    Dimensioned(Box<Expr>, crate::units::Dim),
    /// A use of an intermediate variable ([`Model::lets`]): one value,
    /// however often it is used.
    Let(usize),
}

/// A constant (parameter).
#[derive(Clone, Debug)]
pub struct Constant {
    /// Its name.
    pub name: String,
    /// Its default, an expression of numbers and earlier constants.
    pub default: Option<Expr>,
    /// Its unit, as written.
    pub unit: Option<String>,
    /// Its declaration.
    pub span: Span,
}

/// A named scalar with a declaration site (coordinates, speeds, inputs).
#[derive(Clone, Debug)]
pub struct Named {
    /// The name.
    pub name: String,
    /// The unit, if given.
    pub unit: Option<String>,
    /// Where declared.
    pub span: Span,
}

/// An external function.
#[derive(Clone, Debug)]
pub struct External {
    /// The name.
    pub name: String,
    /// The parameter names (documentation; their count is the arity).
    pub params: Vec<String>,
    /// For a vector-valued function, the frame of its components.
    pub vector_in: Option<FrameRef>,
    /// Where declared.
    pub span: Span,
}

/// How a frame is oriented in its parent.
#[derive(Clone, Debug)]
pub enum Orientation {
    /// The Newtonian frame.
    Newtonian,
    /// A rotation by an angle about an axis fixed in the parent (a unit
    /// vector expression, often a basis vector).
    Simple {
        /// The parent.
        parent: FrameRef,
        /// The axis (a vector).
        axis: Expr,
        /// The angle.
        angle: Expr,
    },
    /// Three successive rotations: `body_xyz` (body-fixed) or `space_zxz`.
    Sequence {
        /// The parent.
        parent: FrameRef,
        /// Body-fixed (`true`) or space-fixed.
        body_fixed: bool,
        /// The axis sequence, such as `"xyz"`.
        axes: String,
        /// The three angles.
        angles: [Expr; 3],
    },
    /// Direction cosines: `dcm[i][j]` is `parent_i · frame_j`.
    Dcm {
        /// The parent.
        parent: FrameRef,
        /// Row-major 3×3.
        dcm: Vec<Expr>,
    },
}

/// A reference frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The name.
    pub name: String,
    /// Its orientation.
    pub orientation: Orientation,
    /// An angular velocity in the parent frame given instead of the
    /// derived one.
    pub angular_velocity: Option<Expr>,
    /// Where declared.
    pub span: Span,
}

/// A point.
#[derive(Clone, Debug)]
pub struct Point {
    /// The name.
    pub name: String,
    /// The point it is positioned from (`None` for the origin) and the
    /// offset vector (`None` for a coincident point).
    pub from: Option<(PointRef, Option<Expr>)>,
    /// A velocity in N given instead of the derived one.
    pub velocity: Option<Expr>,
    /// Where declared.
    pub span: Span,
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// The name.
    pub name: String,
    /// The body-fixed frame.
    pub frame: FrameRef,
    /// The mass centre.
    pub center: PointRef,
    /// The mass.
    pub mass: Expr,
    /// Central inertia in `frame`: `[ixx, iyy, izz, ixy, iyz, izx]`.
    pub inertia: [Expr; 6],
    /// Where declared.
    pub span: Span,
}

/// A particle.
#[derive(Clone, Debug)]
pub struct Particle {
    /// The point.
    pub point: PointRef,
    /// The mass.
    pub mass: Expr,
    /// Where declared.
    pub span: Span,
}

/// A load.
#[derive(Clone, Debug)]
pub enum Load {
    /// A force at a point; with a reaction point, its negative acts there.
    Force {
        /// Where it acts.
        on: PointRef,
        /// Where the reaction acts.
        reaction: Option<PointRef>,
        /// The force.
        value: Expr,
    },
    /// A torque on a frame; with a reaction frame, its negative acts there.
    Torque {
        /// The frame (or body's frame).
        on: FrameRef,
        /// The reaction frame.
        reaction: Option<FrameRef>,
        /// The torque.
        value: Expr,
    },
    /// A linear spring between two points, pulling them together when
    /// stretched beyond `length`.
    Spring {
        /// One end.
        a: PointRef,
        /// The other end.
        b: PointRef,
        /// Stiffness.
        stiffness: Expr,
        /// Free length.
        length: Expr,
    },
    /// A linear damper between two points, resisting the rate of change
    /// of their distance.
    Damper {
        /// One end.
        a: PointRef,
        /// The other end.
        b: PointRef,
        /// Coefficient.
        coefficient: Expr,
    },
}

/// A kinematical differential equation.
#[derive(Clone, Debug)]
pub enum Kinematic {
    /// `q' = rhs`
    Rate(usize, Expr),
    /// `u = def` with `def` linear in the rates.
    Speed(usize, Expr),
}

/// Whether a constraint restricts speeds or the configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// Involves speeds (or velocities): `e(q, u, t) = 0`.
    Motion,
    /// Involves coordinates and time only: `g(q, t) = 0`.
    Configuration,
}

/// A constraint `expr = 0` with a named multiplier.
#[derive(Clone, Debug)]
pub struct Constraint {
    /// The multiplier's name.
    pub name: String,
    /// Motion or configuration.
    pub kind: ConstraintKind,
    /// `lhs - rhs`.
    pub expr: Expr,
    /// Where declared.
    pub span: Span,
}

/// A prescribed motion `q = value`.
#[derive(Clone, Debug)]
pub struct Prescribed {
    /// The multiplier's name (the driving generalized force).
    pub name: String,
    /// The coordinate.
    pub coordinate: usize,
    /// Its prescribed value (a function of time and other coordinates).
    pub value: Expr,
    /// Where declared.
    pub span: Span,
}

/// A coordinate or a speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// A coordinate.
    Coordinate(usize),
    /// A speed.
    Speed(usize),
}

/// An intermediate variable, `let NAME = expr`.
#[derive(Clone, Debug)]
pub struct Let {
    /// The name.
    pub name: String,
    /// The value, scalar or vector.
    pub value: Expr,
    /// Where declared.
    pub span: Span,
}

/// A named output.
#[derive(Clone, Debug)]
pub struct Output {
    /// The name.
    pub name: String,
    /// The value.
    pub value: Expr,
    /// For a vector, the frame of its components.
    pub frame: Option<FrameRef>,
    /// Where declared.
    pub span: Span,
}

/// A checked model.
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// The model's name.
    pub name: String,
    /// Constants, in declaration order.
    pub constants: Vec<Constant>,
    /// Generalized coordinates.
    pub coordinates: Vec<Named>,
    /// Generalized speeds.
    pub speeds: Vec<Named>,
    /// Scalar inputs (vector inputs appear as three, `F_x`, `F_y`, `F_z`).
    pub inputs: Vec<Named>,
    /// External functions.
    pub externals: Vec<External>,
    /// Frames; the first is Newtonian.
    pub frames: Vec<Frame>,
    /// Points; the first is the origin.
    pub points: Vec<Point>,
    /// Rigid bodies.
    pub bodies: Vec<Body>,
    /// Particles.
    pub particles: Vec<Particle>,
    /// Loads.
    pub loads: Vec<Load>,
    /// Gravity, if any.
    pub gravity: Option<Expr>,
    /// Kinematical differential equations (empty: `q_i' = u_i`).
    pub kinematics: Vec<(Kinematic, Span)>,
    /// Constraints.
    pub constraints: Vec<Constraint>,
    /// Prescribed motions.
    pub prescribed: Vec<Prescribed>,
    /// States declared dependent.
    pub dependent: Vec<State>,
    /// Intermediate variables, in declaration order (each uses only
    /// earlier ones).
    pub lets: Vec<Let>,
    /// Outputs.
    pub outputs: Vec<Output>,
    /// Initial values (operating point) of states.
    pub initial: Vec<(State, Expr)>,
}

impl Model {
    /// The name of a quantity.
    pub fn quantity_name(&self, q: Quantity) -> &str {
        match q {
            Quantity::Constant(i) => &self.constants[i].name,
            Quantity::Coordinate(i) => &self.coordinates[i].name,
            Quantity::Speed(i) => &self.speeds[i].name,
            Quantity::Input(i) => &self.inputs[i].name,
        }
    }
}

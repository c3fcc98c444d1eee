//! Property tests of the symbolic engine against independent numeric oracles.
//!
//! Random expression trees ([`Ast`]) are built into engine expressions and,
//! separately, evaluated directly in `f64` and in forward-mode dual numbers
//! (`num-dual`). The engine's simplification, differentiation, substitution,
//! time differentiation and common-subexpression elimination must agree with
//! those oracles.
//!
//! Floating-point comparisons are honest about rounding: alongside every
//! value we propagate a first-order bound on its rounding error ([`Eb`]),
//! both through the tree as written and through the engine's simplified DAG.
//! A point is only compared when the value is well conditioned there (the
//! bound is tiny relative to the value); the tolerance is then a fixed
//! relative one plus that bound. Each test case must compare at least one
//! point, otherwise it is rejected, so a property cannot pass vacuously.

use kane_codegen::cse::Program;
use kane_codegen::diff::{TimeDerivative, diff};
use kane_codegen::eval::{Env, Values, eval, eval_many};
use kane_codegen::expr::Node;
use kane_codegen::expr::build::ext;
use kane_codegen::subs::subs;
use kane_codegen::{Expr, ExtFn, Func, Number, SymKind, Symbol};
use num_dual::{Dual2_64, Dual64, DualNum, HyperDual64};
use proptest::prelude::*;
use proptest::strategy::Union;
use std::collections::{HashMap, HashSet};

// ---------------------------------------------------------------------------
// The random expression language.

/// A function applied to an arbitrary argument.
#[derive(Clone, Copy, Debug)]
enum Fun {
    Sin,
    Cos,
    Tan,
    Exp,
    Atan,
    Abs,
}

/// A way of making a non-negative argument (for `ln`, `sqrt` and fractional
/// powers) out of an arbitrary one.
#[derive(Clone, Copy, Debug)]
enum Pos {
    /// `1 + a²`.
    OnePlusSq,
    /// `exp(a)`.
    Exp,
    /// `a²` (zero where `a` is; such points are skipped as non-finite).
    Sq,
    /// `2 + sin(a)`.
    TwoPlusSin,
}

#[derive(Clone, Debug)]
enum Ast {
    Var(usize),
    Int(i64),
    Rat(i64, i64),
    Neg(Box<Ast>),
    Add(Box<Ast>, Box<Ast>),
    Sub(Box<Ast>, Box<Ast>),
    Mul(Box<Ast>, Box<Ast>),
    Div(Box<Ast>, Box<Ast>),
    Powi(Box<Ast>, i32),
    Un(Fun, Box<Ast>),
    Ln(Pos, Box<Ast>),
    Sqrt(Pos, Box<Ast>),
    /// `pos(a) ^ (n/d)`.
    PowRat(Pos, Box<Ast>, i64, i64),
    Atan2(Box<Ast>, Box<Ast>),
    /// The external function `h(a, b) = sin(a)·b²`.
    H(Box<Ast>, Box<Ast>),
}

fn leaf() -> BoxedStrategy<Ast> {
    prop_oneof![
        6 => (0usize..3).prop_map(Ast::Var),
        2 => (-3i64..=3).prop_map(Ast::Int),
        1 => (-5i64..=5, 2i64..=4).prop_map(|(n, d)| Ast::Rat(n, d)),
    ]
    .boxed()
}

fn fun() -> impl Strategy<Value = Fun> {
    prop_oneof![
        Just(Fun::Sin),
        Just(Fun::Cos),
        Just(Fun::Tan),
        Just(Fun::Exp),
        Just(Fun::Atan),
        Just(Fun::Abs),
    ]
}

fn pos() -> impl Strategy<Value = Pos> {
    prop_oneof![
        3 => Just(Pos::OnePlusSq),
        2 => Just(Pos::Exp),
        1 => Just(Pos::Sq),
        2 => Just(Pos::TwoPlusSin),
    ]
}

/// Random trees of depth at most `depth` over `x, y, z`, with the external
/// function `h` when `with_h`.
fn ast(depth: u32, with_h: bool) -> BoxedStrategy<Ast> {
    leaf()
        .prop_recursive(depth, 48, 2, move |inner| {
            let b = || inner.clone();
            let pair = || (inner.clone(), inner.clone());
            let mut opts: Vec<(u32, BoxedStrategy<Ast>)> = vec![
                (1, b().prop_map(|a| Ast::Neg(Box::new(a))).boxed()),
                (4, pair().prop_map(|(a, c)| Ast::Add(Box::new(a), Box::new(c))).boxed()),
                (3, pair().prop_map(|(a, c)| Ast::Sub(Box::new(a), Box::new(c))).boxed()),
                (4, pair().prop_map(|(a, c)| Ast::Mul(Box::new(a), Box::new(c))).boxed()),
                (2, pair().prop_map(|(a, c)| Ast::Div(Box::new(a), Box::new(c))).boxed()),
                (2, (b(), -3i32..=4).prop_map(|(a, n)| Ast::Powi(Box::new(a), n)).boxed()),
                (4, (fun(), b()).prop_map(|(f, a)| Ast::Un(f, Box::new(a))).boxed()),
                (1, (pos(), b()).prop_map(|(p, a)| Ast::Ln(p, Box::new(a))).boxed()),
                (1, (pos(), b()).prop_map(|(p, a)| Ast::Sqrt(p, Box::new(a))).boxed()),
                (
                    1,
                    (pos(), b(), -3i64..=3, 2i64..=3)
                        .prop_map(|(p, a, n, d)| Ast::PowRat(p, Box::new(a), n, d))
                        .boxed(),
                ),
                (
                    1,
                    pair().prop_map(|(a, c)| Ast::Atan2(Box::new(a), Box::new(c))).boxed(),
                ),
            ];
            if with_h {
                opts.push((2, pair().prop_map(|(a, c)| Ast::H(Box::new(a), Box::new(c))).boxed()));
            }
            Union::new_weighted(opts).boxed()
        })
        .boxed()
}

/// `n` test cases, times `ENGINE_PROPS_SCALE` if set (for soak runs). Cases
/// with no well-conditioned point are rejected; more rejects than cases
/// fails the test, so no property passes vacuously.
fn config(n: u32) -> ProptestConfig {
    let scale = std::env::var("ENGINE_PROPS_SCALE")
        .ok()
        .and_then(|s| s.parse::<u32>().ok());
    let cases = n * scale.unwrap_or(1).max(1);
    // A fixed seed keeps CI reproducible; `ENGINE_PROPS_SEED` explores others.
    let seed = std::env::var("ENGINE_PROPS_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(0x6b61_6e65);
    ProptestConfig {
        cases,
        max_global_rejects: cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..ProptestConfig::default()
    }
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-2.5f64..2.5)
}

fn points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(point(), 4)
}

// ---------------------------------------------------------------------------
// Building engine expressions from trees.

fn xyz() -> [Symbol; 3] {
    ["x", "y", "z"].map(|n| Symbol::new(n, SymKind::Free))
}

fn h_fn() -> ExtFn {
    ExtFn::new("h", 2).expect("h is declared with one arity")
}

fn build_pos(p: Pos, a: Expr) -> Expr {
    match p {
        Pos::OnePlusSq => 1 + a.powi(2),
        Pos::Exp => a.exp(),
        Pos::Sq => a.powi(2),
        Pos::TwoPlusSin => 2 + a.sin(),
    }
}

/// The engine expression of `a` with variable `i` standing for `vars[i]`.
fn build(a: &Ast, vars: &[Expr; 3]) -> Expr {
    let r = |a: &Ast| build(a, vars);
    match a {
        Ast::Var(i) => vars[*i],
        Ast::Int(n) => Expr::int(*n),
        Ast::Rat(n, d) => Expr::rational(*n, *d),
        Ast::Neg(a) => -r(a),
        Ast::Add(a, b) => r(a) + r(b),
        Ast::Sub(a, b) => r(a) - r(b),
        Ast::Mul(a, b) => r(a) * r(b),
        Ast::Div(a, b) => r(a) / r(b),
        Ast::Powi(a, n) => r(a).powi(i64::from(*n)),
        Ast::Un(f, a) => {
            let a = r(a);
            match f {
                Fun::Sin => a.sin(),
                Fun::Cos => a.cos(),
                Fun::Tan => a.tan(),
                Fun::Exp => a.exp(),
                Fun::Atan => a.atan(),
                Fun::Abs => a.abs(),
            }
        }
        Ast::Ln(p, a) => build_pos(*p, r(a)).ln(),
        Ast::Sqrt(p, a) => build_pos(*p, r(a)).sqrt(),
        Ast::PowRat(p, a, n, d) => build_pos(*p, r(a)).pow(Expr::rational(*n, *d)),
        Ast::Atan2(a, b) => r(a).atan2(r(b)),
        Ast::H(a, b) => ext(h_fn(), &[], &[r(a), r(b)]).expect("h takes two arguments"),
    }
}

fn build_xyz(a: &Ast) -> Expr {
    build(a, &xyz().map(Expr::sym))
}

/// The same tree with the operands of every `+` and `*` swapped.
fn commuted(a: &Ast) -> Ast {
    let c = |a: &Ast| Box::new(commuted(a));
    match a {
        Ast::Var(_) | Ast::Int(_) | Ast::Rat(..) => a.clone(),
        Ast::Neg(a) => Ast::Neg(c(a)),
        Ast::Add(a, b) => Ast::Add(c(b), c(a)),
        Ast::Sub(a, b) => Ast::Sub(c(a), c(b)),
        Ast::Mul(a, b) => Ast::Mul(c(b), c(a)),
        Ast::Div(a, b) => Ast::Div(c(a), c(b)),
        Ast::Powi(a, n) => Ast::Powi(c(a), *n),
        Ast::Un(f, a) => Ast::Un(*f, c(a)),
        Ast::Ln(p, a) => Ast::Ln(*p, c(a)),
        Ast::Sqrt(p, a) => Ast::Sqrt(*p, c(a)),
        Ast::PowRat(p, a, n, d) => Ast::PowRat(*p, c(a), *n, *d),
        Ast::Atan2(a, b) => Ast::Atan2(c(a), c(b)),
        Ast::H(a, b) => Ast::H(c(a), c(b)),
    }
}

// ---------------------------------------------------------------------------
// The host's external function and an environment that evaluates it.

/// `∂^partials h(a, b)` for `h(a, b) = sin(a)·b²`, any order.
fn h_partial(partials: &[u8], a: f64, b: f64) -> Option<f64> {
    let i = partials.iter().filter(|&&p| p == 0).count();
    let j = partials.iter().filter(|&&p| p == 1).count();
    if i + j != partials.len() {
        return None;
    }
    let fa = match i % 4 {
        0 => a.sin(),
        1 => a.cos(),
        2 => -a.sin(),
        _ => -a.cos(),
    };
    let gb = match j {
        0 => b * b,
        1 => 2.0 * b,
        2 => 2.0,
        _ => 0.0,
    };
    Some(fa * gb)
}

/// Symbol values plus the host function `h`.
struct Host {
    vals: Values,
    h: ExtFn,
}

impl Host {
    fn new(vals: Values) -> Host {
        Host { vals, h: h_fn() }
    }

    fn xyz(p: &[f64; 3]) -> Host {
        let [x, y, z] = xyz();
        Host::new(Values::new().with(x, p[0]).with(y, p[1]).with(z, p[2]))
    }
}

impl Env for Host {
    fn symbol(&self, s: Symbol) -> Option<f64> {
        self.vals.symbol(s)
    }
    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        (f == self.h && args.len() == 2)
            .then(|| h_partial(partials, args[0], args[1]))
            .flatten()
    }
}

// ---------------------------------------------------------------------------
// Direct evaluation of trees, generic over f64 and dual numbers.

fn eval_pos<D: DualNum<Primitive = f64> + Copy>(p: Pos, a: D) -> D {
    match p {
        Pos::OnePlusSq => D::from(1.0) + a.powi(2),
        Pos::Exp => a.exp(),
        Pos::Sq => a.powi(2),
        Pos::TwoPlusSin => D::from(2.0) + a.sin(),
    }
}

fn eval_ast<D: DualNum<Primitive = f64> + Copy>(a: &Ast, v: &[D; 3]) -> D {
    let r = |a: &Ast| eval_ast(a, v);
    match a {
        Ast::Var(i) => v[*i],
        Ast::Int(n) => D::from(*n as f64),
        Ast::Rat(n, d) => D::from(*n as f64 / *d as f64),
        Ast::Neg(a) => -r(a),
        Ast::Add(a, b) => r(a) + r(b),
        Ast::Sub(a, b) => r(a) - r(b),
        Ast::Mul(a, b) => r(a) * r(b),
        Ast::Div(a, b) => r(a) / r(b),
        Ast::Powi(a, n) => r(a).powi(*n),
        Ast::Un(f, a) => {
            let a = r(a);
            match f {
                Fun::Sin => a.sin(),
                Fun::Cos => a.cos(),
                Fun::Tan => a.tan(),
                Fun::Exp => a.exp(),
                Fun::Atan => a.atan(),
                Fun::Abs => a.abs(),
            }
        }
        Ast::Ln(p, a) => eval_pos(*p, r(a)).ln(),
        Ast::Sqrt(p, a) => eval_pos(*p, r(a)).sqrt(),
        Ast::PowRat(p, a, n, d) => eval_pos(*p, r(a)).powf(*n as f64 / *d as f64),
        Ast::Atan2(a, b) => r(a).atan2(r(b)),
        Ast::H(a, b) => {
            let (a, b) = (r(a), r(b));
            a.sin() * b * b
        }
    }
}

// ---------------------------------------------------------------------------
// Values with a first-order bound on their accumulated rounding error.

const EPS: f64 = f64::EPSILON;

#[derive(Clone, Copy, Debug)]
struct Eb {
    v: f64,
    e: f64,
}

impl Eb {
    const fn exact(v: f64) -> Eb {
        Eb { v, e: 0.0 }
    }

    fn rounded(v: f64) -> Eb {
        Eb { v, e: EPS * v.abs() }
    }

    fn unknown(v: f64) -> Eb {
        Eb { v, e: f64::INFINITY }
    }

    fn lo(self) -> f64 {
        self.v - self.e
    }

    fn hi(self) -> f64 {
        self.v + self.e
    }

    /// Both the value and its bound are finite. Anything computed from an
    /// infinite or unbounded input is itself unbounded.
    fn finite(self) -> bool {
        self.v.is_finite() && self.e.is_finite()
    }

    /// The error may reach the size of the value: its sign is unknown.
    fn straddles_zero(self) -> bool {
        self.e.is_nan() || self.v.is_nan() || self.e >= self.v.abs()
    }

    fn neg(self) -> Eb {
        Eb { v: -self.v, e: self.e }
    }

    /// A sum of `xs`, bounded independently of the order of summation.
    fn sum(xs: &[Eb]) -> Eb {
        let v: f64 = xs.iter().map(|x| x.v).sum();
        if !xs.iter().all(|x| x.finite()) {
            return Eb::unknown(v);
        }
        let mag: f64 = xs.iter().map(|x| x.v.abs()).sum();
        let e: f64 = xs.iter().map(|x| x.e).sum();
        Eb {
            v,
            e: e + xs.len() as f64 * EPS * mag,
        }
    }

    /// A product of `xs`, bounded independently of the order of multiplication.
    fn product(xs: &[Eb]) -> Eb {
        let v: f64 = xs.iter().map(|x| x.v).product();
        if !xs.iter().all(|x| x.finite()) {
            return Eb::unknown(v);
        }
        let exact: f64 = xs.iter().map(|x| x.v.abs()).product();
        let wide: f64 = xs.iter().map(|x| x.v.abs() + x.e).product();
        Eb {
            v,
            e: (wide - exact) * (1.0 + 4.0 * EPS) + 2.0 * xs.len() as f64 * EPS * wide,
        }
    }

    fn div(self, o: Eb) -> Eb {
        if !self.finite() || !o.finite() || o.straddles_zero() {
            return Eb::unknown(self.v / o.v);
        }
        let v = self.v / o.v;
        Eb {
            v,
            e: (self.e + v.abs() * o.e) / (o.v.abs() - o.e) + 2.0 * EPS * v.abs(),
        }
    }

    /// `f(self)` for a function continuous on `[lo, hi]` with derivative `df`
    /// at the centre.
    fn lift(self, f: impl Fn(f64) -> f64, df: f64) -> Eb {
        let v = f(self.v);
        if !self.finite() {
            return Eb::unknown(v);
        }
        let dev = (f(self.lo()) - v)
            .abs()
            .max((f(self.hi()) - v).abs())
            .max(df.abs() * self.e);
        Eb {
            v,
            e: dev * (1.0 + 1e-6) + 4.0 * EPS * v.abs(),
        }
    }

    fn powi(self, n: i32) -> Eb {
        if n < 0 && self.straddles_zero() {
            return Eb::unknown(self.v.powi(n));
        }
        self.lift(|t| t.powi(n), f64::from(n) * self.v.powi(n - 1))
    }

    /// `self ^ p` for a non-integer `p`: defined for non-negative bases.
    fn powf(self, p: f64) -> Eb {
        if self.lo() < 0.0 {
            if p > 0.0 {
                let v = self.v.powf(p);
                return Eb {
                    v,
                    e: self.hi().max(0.0).powf(p) + v.abs(),
                };
            }
            return Eb::unknown(self.v.powf(p));
        }
        self.lift(|t| t.powf(p), p * self.v.powf(p - 1.0))
    }

    fn func(self, f: Func) -> Eb {
        let x = self.v;
        match f {
            Func::Sin => self.lift(f64::sin, x.cos()),
            Func::Cos => self.lift(f64::cos, x.sin()),
            Func::Tan => {
                let (c0, c1) = (self.lo().cos(), self.hi().cos());
                if c0.signum() != c1.signum() || x.cos().abs() <= self.e {
                    Eb::unknown(x.tan())
                } else {
                    self.lift(f64::tan, 1.0 + x.tan().powi(2))
                }
            }
            Func::Asin | Func::Acos => {
                if x.abs() + self.e >= 1.0 {
                    Eb::unknown(f.apply(x))
                } else {
                    self.lift(|t| f.apply(t), 1.0 / (1.0 - x * x).sqrt())
                }
            }
            Func::Atan => self.lift(f64::atan, 1.0 / (1.0 + x * x)),
            Func::Exp => self.lift(f64::exp, x.exp()),
            Func::Ln => {
                if self.lo() <= 0.0 {
                    Eb::unknown(x.ln())
                } else {
                    self.lift(f64::ln, 1.0 / x)
                }
            }
            Func::Abs => Eb { v: x.abs(), e: self.e },
            Func::Sign => Eb {
                v: f.apply(x),
                e: if self.straddles_zero() { 2.0 } else { 0.0 },
            },
        }
    }

    fn sqrt(self) -> Eb {
        if self.lo() < 0.0 {
            let v = self.v.sqrt();
            return Eb {
                v,
                e: self.hi().max(0.0).sqrt() + v.abs(),
            };
        }
        self.lift(f64::sqrt, 0.5 / self.v.sqrt())
    }

    fn atan2(y: Eb, x: Eb) -> Eb {
        let v = y.v.atan2(x.v);
        if !y.finite() || !x.finite() {
            return Eb::unknown(v);
        }
        // Across the branch cut, or at the origin, the angle is unknown.
        if y.straddles_zero() && (x.v < 0.0 || x.straddles_zero()) {
            return Eb::unknown(v);
        }
        let near = (x.v.abs() - x.e).max(0.0).powi(2) + (y.v.abs() - y.e).max(0.0).powi(2);
        if near <= 0.0 {
            return Eb::unknown(v);
        }
        let dev = ((x.v.abs() + x.e) * y.e + (y.v.abs() + y.e) * x.e) / near;
        Eb {
            v,
            e: dev * (1.0 + 1e-6) + 4.0 * EPS * v.abs(),
        }
    }

    /// `h` or one of its partials at `(a, b)`.
    fn h(partials: &[u8], a: Eb, b: Eb) -> Eb {
        let at = |a: f64, b: f64| h_partial(partials, a, b).unwrap_or(f64::NAN);
        let v = at(a.v, b.v);
        if !a.finite() || !b.finite() {
            return Eb::unknown(v);
        }
        let with = |k: u8| {
            let mut p = partials.to_vec();
            p.push(k);
            h_partial(&p, a.v, b.v).unwrap_or(f64::NAN).abs()
        };
        let mut dev = with(0) * a.e + with(1) * b.e;
        for (da, db) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            dev = dev.max((at(a.v + da * a.e, b.v + db * b.e) - v).abs());
        }
        Eb {
            v,
            e: dev * (1.0 + 1e-6) + 8.0 * EPS * (v.abs() + a.v.abs().max(1.0) * b.v.abs().powi(2)),
        }
    }
}

/// Arithmetic carrying rounding-error bounds: on plain values ([`Eb`]) and,
/// in forward mode, on their derivatives ([`Fwd`], nested for second
/// derivatives). The bound of a derivative covers the rounding of computing
/// it by the chain rule, as dual numbers do.
trait Bound: Copy {
    fn cst(c: f64) -> Self;
    fn plus(self, o: Self) -> Self;
    fn negate(self) -> Self;
    fn times(self, o: Self) -> Self;
    fn over(self, o: Self) -> Self;
    fn pow_i(self, n: i32) -> Self;
    fn pow_f(self, p: f64) -> Self;
    fn root(self) -> Self;
    fn apply(self, f: Func) -> Self;
    fn angle(y: Self, x: Self) -> Self;
    fn host(partials: &[u8], a: Self, b: Self) -> Self;
    fn minus(self, o: Self) -> Self {
        self.plus(o.negate())
    }
}

impl Bound for Eb {
    fn cst(c: f64) -> Eb {
        if c.fract() == 0.0 { Eb::exact(c) } else { Eb::rounded(c) }
    }
    fn plus(self, o: Eb) -> Eb {
        Eb::sum(&[self, o])
    }
    fn negate(self) -> Eb {
        self.neg()
    }
    fn times(self, o: Eb) -> Eb {
        Eb::product(&[self, o])
    }
    fn over(self, o: Eb) -> Eb {
        self.div(o)
    }
    fn pow_i(self, n: i32) -> Eb {
        self.powi(n)
    }
    fn pow_f(self, p: f64) -> Eb {
        self.powf(p)
    }
    fn root(self) -> Eb {
        self.sqrt()
    }
    fn apply(self, f: Func) -> Eb {
        self.func(f)
    }
    fn angle(y: Eb, x: Eb) -> Eb {
        Eb::atan2(y, x)
    }
    fn host(partials: &[u8], a: Eb, b: Eb) -> Eb {
        Eb::h(partials, a, b)
    }
}

/// A value and its derivative in one direction.
#[derive(Clone, Copy, Debug)]
struct Fwd<T> {
    v: T,
    d: T,
}

impl<T: Bound> Bound for Fwd<T> {
    fn cst(c: f64) -> Self {
        Fwd {
            v: T::cst(c),
            d: T::cst(0.0),
        }
    }
    fn plus(self, o: Self) -> Self {
        Fwd {
            v: self.v.plus(o.v),
            d: self.d.plus(o.d),
        }
    }
    fn negate(self) -> Self {
        Fwd {
            v: self.v.negate(),
            d: self.d.negate(),
        }
    }
    fn times(self, o: Self) -> Self {
        Fwd {
            v: self.v.times(o.v),
            d: self.d.times(o.v).plus(self.v.times(o.d)),
        }
    }
    fn over(self, o: Self) -> Self {
        let q = self.v.over(o.v);
        Fwd {
            v: q,
            d: self.d.minus(q.times(o.d)).over(o.v),
        }
    }
    fn pow_i(self, n: i32) -> Self {
        if n == 0 {
            return Self::cst(1.0);
        }
        Fwd {
            v: self.v.pow_i(n),
            d: T::cst(f64::from(n)).times(self.v.pow_i(n - 1)).times(self.d),
        }
    }
    fn pow_f(self, p: f64) -> Self {
        Fwd {
            v: self.v.pow_f(p),
            d: T::cst(p).times(self.v.pow_f(p - 1.0)).times(self.d),
        }
    }
    fn root(self) -> Self {
        let s = self.v.root();
        Fwd {
            v: s,
            d: self.d.over(s.times(T::cst(2.0))),
        }
    }
    fn apply(self, f: Func) -> Self {
        let (x, v) = (self.v, self.v.apply(f));
        let one = T::cst(1.0);
        let slope = match f {
            Func::Sin => x.apply(Func::Cos),
            Func::Cos => x.apply(Func::Sin).negate(),
            Func::Tan => one.plus(v.pow_i(2)),
            Func::Asin => one.minus(x.pow_i(2)).pow_f(-0.5),
            Func::Acos => one.minus(x.pow_i(2)).pow_f(-0.5).negate(),
            Func::Atan => one.over(one.plus(x.pow_i(2))),
            Func::Exp => v,
            Func::Ln => one.over(x),
            Func::Abs => x.apply(Func::Sign),
            Func::Sign => T::cst(0.0),
        };
        Fwd {
            v,
            d: slope.times(self.d),
        }
    }
    fn angle(y: Self, x: Self) -> Self {
        Fwd {
            v: T::angle(y.v, x.v),
            d: x.v
                .times(y.d)
                .minus(y.v.times(x.d))
                .over(x.v.pow_i(2).plus(y.v.pow_i(2))),
        }
    }
    fn host(partials: &[u8], a: Self, b: Self) -> Self {
        let with = |k: u8| [partials, &[k]].concat();
        Fwd {
            v: T::host(partials, a.v, b.v),
            d: T::host(&with(0), a.v, b.v)
                .times(a.d)
                .plus(T::host(&with(1), a.v, b.v).times(b.d)),
        }
    }
}

fn bound_pos<T: Bound>(p: Pos, a: T) -> T {
    match p {
        Pos::OnePlusSq => T::cst(1.0).plus(a.pow_i(2)),
        Pos::Exp => a.apply(Func::Exp),
        Pos::Sq => a.pow_i(2),
        Pos::TwoPlusSin => T::cst(2.0).plus(a.apply(Func::Sin)),
    }
}

/// The tree's value (or derivative) at `v`, with a bound on the rounding
/// error of computing it as written.
fn bound_ast<T: Bound>(a: &Ast, v: &[T; 3]) -> T {
    let r = |a: &Ast| bound_ast(a, v);
    match a {
        Ast::Var(i) => v[*i],
        Ast::Int(n) => T::cst(*n as f64),
        Ast::Rat(n, d) => T::cst(*n as f64 / *d as f64),
        Ast::Neg(a) => r(a).negate(),
        Ast::Add(a, b) => r(a).plus(r(b)),
        Ast::Sub(a, b) => r(a).minus(r(b)),
        Ast::Mul(a, b) => r(a).times(r(b)),
        Ast::Div(a, b) => r(a).over(r(b)),
        Ast::Powi(a, n) => r(a).pow_i(*n),
        Ast::Un(f, a) => r(a).apply(match f {
            Fun::Sin => Func::Sin,
            Fun::Cos => Func::Cos,
            Fun::Tan => Func::Tan,
            Fun::Exp => Func::Exp,
            Fun::Atan => Func::Atan,
            Fun::Abs => Func::Abs,
        }),
        Ast::Ln(p, a) => bound_pos(*p, r(a)).apply(Func::Ln),
        Ast::Sqrt(p, a) => bound_pos(*p, r(a)).root(),
        Ast::PowRat(p, a, n, d) => bound_pos(*p, r(a)).pow_f(*n as f64 / *d as f64),
        Ast::Atan2(a, b) => T::angle(r(a), r(b)),
        Ast::H(a, b) => T::host(&[], r(a), r(b)),
    }
}

fn eb_ast_at(a: &Ast, p: &[f64; 3]) -> Eb {
    bound_ast(a, &p.map(Eb::exact))
}

/// The bounded derivative of the tree in direction `i`.
fn fwd_ast_at(a: &Ast, p: &[f64; 3], i: usize) -> Eb {
    let v: [Fwd<Eb>; 3] = std::array::from_fn(|k| Fwd {
        v: Eb::exact(p[k]),
        d: Eb::exact(if k == i { 1.0 } else { 0.0 }),
    });
    bound_ast(a, &v).d
}

/// The bounded second derivative of the tree in directions `i` and `j`.
fn fwd2_ast_at(a: &Ast, p: &[f64; 3], i: usize, j: usize) -> Eb {
    let seed = |k: usize, s: usize| Eb::exact(if k == s { 1.0 } else { 0.0 });
    let v: [Fwd<Fwd<Eb>>; 3] = std::array::from_fn(|k| Fwd {
        v: Fwd {
            v: Eb::exact(p[k]),
            d: seed(k, j),
        },
        d: Fwd {
            v: seed(k, i),
            d: Eb::exact(0.0),
        },
    });
    bound_ast(a, &v).d.d
}

fn eb_number(n: Number) -> Eb {
    match n {
        Number::Rational(n, 1) if n.unsigned_abs() < 1 << 53 => Eb::exact(n as f64),
        Number::Rational(..) => Eb::rounded(n.to_f64()),
        Number::Real(x) => Eb::exact(x),
    }
}

/// An engine expression's value and a bound on the rounding error of
/// evaluating it node by node (in any order of summation and product).
fn eb_expr(e: Expr, env: &Host, memo: &mut HashMap<Expr, Eb>) -> Eb {
    if let Some(&b) = memo.get(&e) {
        return b;
    }
    let node = e.node();
    let node: &Node = &node;
    let kids: Vec<Eb> = node.children().iter().map(|&c| eb_expr(c, env, memo)).collect();
    let b = match node {
        Node::Num(n) => eb_number(*n),
        Node::Sym(s) => Eb::exact(env.symbol(*s).expect("every symbol has a value")),
        Node::Add(_) => Eb::sum(&kids),
        Node::Mul(_) => Eb::product(&kids),
        Node::Pow([_, p]) => match p.as_number() {
            Some(n) if n.as_integer().is_some_and(|k| i32::try_from(k).is_ok()) => {
                kids[0].powi(n.as_integer().expect("checked integer") as i32)
            }
            Some(n) if n == Number::rational(1, 2) => kids[0].sqrt(),
            Some(n) => kids[0].powf(n.to_f64()),
            None => Eb::unknown(kids[0].v.powf(kids[1].v)),
        },
        Node::Func(f, _) => kids[0].func(*f),
        Node::Atan2(_) => Eb::atan2(kids[0], kids[1]),
        Node::Ext { f, partials, .. } => {
            assert_eq!(*f, env.h, "the only external function is h");
            Eb::h(partials, kids[0], kids[1])
        }
    };
    memo.insert(e, b);
    b
}

fn eb_expr_at(e: Expr, env: &Host) -> Eb {
    eb_expr(e, env, &mut HashMap::new())
}

// ---------------------------------------------------------------------------
// Comparison helpers.

/// Values beyond this size are skipped: they come from overflow-prone
/// compositions (`exp(exp(...))`, poles of `tan`) where nothing useful is
/// compared.
const HUGE: f64 = 1e8;

/// Non-zero values below this size are skipped: the oracles underflow in
/// intermediate steps there (`Dual2::powf` forms `re^(n-3)`, for one).
const TINY: f64 = 1e-30;

/// True when `b` is finite, neither huge nor tiny, and known to relative
/// accuracy `rel`.
fn conditioned(b: Eb, rel: f64) -> bool {
    b.v.is_finite() && b.v.abs() < HUGE && (b.v == 0.0 || b.v.abs() > TINY) && b.e.is_finite() && b.e <= rel * b.v.abs()
}

fn finite_small(v: f64) -> bool {
    v.is_finite() && v.abs() < HUGE
}

/// `|got - want| <= rtol·max(|got|, |want|) + slack`.
fn close(got: f64, want: f64, rtol: f64, slack: f64) -> bool {
    (got - want).abs() <= rtol * got.abs().max(want.abs()) + slack
}

fn dual_in(p: &[f64; 3], i: usize) -> [Dual64; 3] {
    std::array::from_fn(|k| {
        let d = Dual64::from_re(p[k]);
        if k == i { d.derivative() } else { d }
    })
}

fn dual2_in(p: &[f64; 3], i: usize) -> [Dual2_64; 3] {
    std::array::from_fn(|k| {
        let d = Dual2_64::from_re(p[k]);
        if k == i { d.derivative() } else { d }
    })
}

fn hyperdual_in(p: &[f64; 3], i: usize, j: usize) -> [HyperDual64; 3] {
    std::array::from_fn(|k| {
        let mut d = HyperDual64::from_re(p[k]);
        if k == i {
            d = d.derivative1();
        }
        if k == j {
            d = d.derivative2();
        }
        d
    })
}

/// Compares a derivative evaluated through the engine against its
/// dual-number value `dual` (whose rounding is bounded by `dual_bound`), at
/// one point. Returns whether the point was compared.
fn check_derivative(d_expr: Expr, host: &Host, dual: f64, dual_bound: Eb, rtol: f64) -> Result<bool, TestCaseError> {
    if !conditioned(dual_bound, 1e-9) || !finite_small(dual) {
        return Ok(false);
    }
    let bound = eb_expr_at(d_expr, host);
    if !conditioned(bound, 1e-9) {
        return Ok(false);
    }
    let got = eval(d_expr, host).map_err(|e| TestCaseError::fail(format!("eval failed: {e}")))?;
    prop_assert!(
        close(got, dual, rtol, 4.0 * (bound.e + dual_bound.e)),
        "derivative {d_expr}: engine {got}, dual numbers {dual}, bounds {} and {}",
        bound.e,
        dual_bound.e
    );
    Ok(true)
}

// ---------------------------------------------------------------------------
// 1. Simplification preserves values.

fn check_values(a: &Ast, pts: &[[f64; 3]]) -> Result<usize, TestCaseError> {
    let e = build_xyz(a);
    let mut compared = 0;
    for p in pts {
        let host = Host::xyz(p);
        let want = eb_ast_at(a, p);
        let got = eb_expr_at(e, &host);
        if !conditioned(want, 1e-10) || !conditioned(got, 1e-10) {
            continue;
        }
        let v = eval(e, &host).map_err(|err| TestCaseError::fail(format!("eval failed: {err}")))?;
        let direct = eval_ast(a, p);
        prop_assert!(
            close(v, direct, 1e-9, 4.0 * (want.e + got.e)),
            "{a:?} built as {e}: engine {v}, direct {direct} at {p:?}"
        );
        compared += 1;
    }
    Ok(compared)
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn simplification_preserves_values(a in ast(5, false), pts in points()) {
        let compared = check_values(&a, &pts)?;
        prop_assume!(compared > 0, "no well-conditioned point");
    }

    #[test]
    fn simplification_preserves_values_with_externals(a in ast(4, true), pts in points()) {
        let compared = check_values(&a, &pts)?;
        prop_assume!(compared > 0, "no well-conditioned point");
    }
}

// ---------------------------------------------------------------------------
// 2. Derivatives agree with forward-mode dual numbers.

fn check_first_derivatives(a: &Ast, pts: &[[f64; 3]]) -> Result<usize, TestCaseError> {
    let syms = xyz();
    let e = build_xyz(a);
    let mut compared = 0;
    for p in pts {
        let host = Host::xyz(p);
        for (i, &s) in syms.iter().enumerate() {
            let dual = eval_ast(a, &dual_in(p, i)).eps;
            let bound = fwd_ast_at(a, p, i);
            compared += usize::from(check_derivative(diff(e, s), &host, dual, bound, 1e-8)?);
        }
    }
    Ok(compared)
}

fn check_second_derivatives(a: &Ast, pts: &[[f64; 3]], i: usize, j: usize) -> Result<usize, TestCaseError> {
    let syms = xyz();
    let e = build_xyz(a);
    let d2 = diff(diff(e, syms[i]), syms[j]);
    let mut compared = 0;
    for p in pts {
        let host = Host::xyz(p);
        let bound = fwd2_ast_at(a, p, i, j);
        let dual = if i == j {
            eval_ast(a, &dual2_in(p, i)).v2
        } else {
            eval_ast(a, &hyperdual_in(p, i, j)).eps1eps2
        };
        compared += usize::from(check_derivative(d2, &host, dual, bound, 1e-7)?);
    }
    Ok(compared)
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn first_derivatives_match_dual_numbers(a in ast(5, false), pts in points()) {
        let compared = check_first_derivatives(&a, &pts)?;
        prop_assume!(compared > 0, "no well-conditioned point");
    }

    #[test]
    fn second_derivatives_match_dual_numbers(a in ast(4, false), pts in points(), i in 0usize..3, j in 0usize..3) {
        let compared = check_second_derivatives(&a, &pts, i, j)?;
        prop_assume!(compared > 0, "no well-conditioned point");
    }

    #[test]
    fn derivative_order_is_irrelevant(a in ast(4, true), p in point(), i in 0usize..3, j in 0usize..3) {
        // Mixed partials are equal as expressions only up to simplification,
        // but both orders must at least evaluate alike.
        let syms = xyz();
        let e = build_xyz(&a);
        let dij = diff(diff(e, syms[i]), syms[j]);
        let dji = diff(diff(e, syms[j]), syms[i]);
        let host = Host::xyz(&p);
        let (bij, bji) = (eb_expr_at(dij, &host), eb_expr_at(dji, &host));
        prop_assume!(conditioned(bij, 1e-9) && conditioned(bji, 1e-9));
        let (vij, vji) = (eval(dij, &host).unwrap(), eval(dji, &host).unwrap());
        prop_assert!(close(vij, vji, 1e-9, 4.0 * (bij.e + bji.e)), "{dij} = {vij} but {dji} = {vji}");
    }
}

// ---------------------------------------------------------------------------
// 3. Common-subexpression elimination.

/// Distinct DAG nodes reachable from `es`.
fn dag_nodes(es: &[Expr]) -> Vec<Expr> {
    let mut seen = HashSet::new();
    let mut order = Vec::new();
    let mut stack: Vec<Expr> = es.to_vec();
    while let Some(e) = stack.pop() {
        if seen.insert(e) {
            order.push(e);
            stack.extend_from_slice(e.node().children());
        }
    }
    order
}

/// An upper bound on the instructions lowering can emit for `es` when every
/// distinct node is lowered once: a sum of `k` terms costs `k - 1` additions
/// (a subtracted term may need its negation lowered: a product of at most as
/// many factors); a product of `k` factors costs at most `k + 1` (a rational
/// coefficient splits into numerator and denominator, plus a division and a
/// negation) plus one power per denominator factor; a power at most two; a
/// function, `atan2` or external call one.
fn op_bound(es: &[Expr]) -> usize {
    dag_nodes(es)
        .iter()
        .map(|e| {
            let node = e.node();
            let node: &Node = &node;
            let k = node.children().len();
            match node {
                Node::Num(_) | Node::Sym(_) => 0,
                Node::Add(_) => k - 1,
                Node::Mul(_) => 2 * (2 * k + 1),
                Node::Pow(_) => 2,
                Node::Func(..) | Node::Atan2(_) | Node::Ext { .. } => 1,
            }
        })
        .sum()
}

/// Outputs with plenty of sharing: the expressions, their derivatives, and
/// products and functions of them.
fn shared_outputs(asts: &[Ast]) -> Vec<Expr> {
    let [x, y, _] = xyz();
    let es: Vec<Expr> = asts.iter().map(build_xyz).collect();
    let mut out = es.clone();
    for (k, &e) in es.iter().enumerate() {
        out.push(diff(e, x));
        out.push(e * es[(k + 1) % es.len()] - e.sin());
        out.push(diff(diff(e, x), y));
    }
    out
}

/// `t ↦ sin(t)·t + t/(1 + t²)` iterated: tree size exponential, DAG linear.
fn iterated(seed: Expr, n: usize) -> Expr {
    (0..n).fold(seed, |t, _| t.sin() * t + t / (1 + t.powi(2)))
}

fn check_program(outputs: &[Expr], pts: &[[f64; 3]]) -> Result<usize, TestCaseError> {
    let prog = Program::new(outputs);
    prop_assert_eq!(prog.outputs.len(), outputs.len());
    let bound = op_bound(outputs);
    prop_assert!(
        prog.op_count() <= bound,
        "{} operations for {} distinct nodes (bound {bound})",
        prog.op_count(),
        dag_nodes(outputs).len()
    );
    let mut compared = 0;
    for p in pts {
        let host = Host::xyz(p);
        let (Ok(many), Ok(straight)) = (eval_many(outputs, &host), prog.eval(&host)) else {
            return Err(TestCaseError::fail("evaluation failed"));
        };
        let mut memo = HashMap::new();
        for ((&e, &m), &s) in outputs.iter().zip(&many).zip(&straight) {
            let b = eb_expr(e, &host, &mut memo);
            if !conditioned(b, 1e-8) {
                continue;
            }
            prop_assert!(
                close(s, m, 1e-12, 4.0 * b.e),
                "{e}: program {s}, eval_many {m}, bound {}",
                b.e
            );
            compared += 1;
        }
    }
    Ok(compared)
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn program_matches_eval_many(asts in prop::collection::vec(ast(4, true), 1..4), pts in points()) {
        let outputs = shared_outputs(&asts);
        let compared = check_program(&outputs, &pts)?;
        prop_assume!(compared > 0, "no well-conditioned output");
    }

    #[test]
    fn program_shares_repeated_subexpressions(a in ast(2, false), n in 1usize..12, pts in points()) {
        let e = iterated(build_xyz(&a), n);
        let outputs = [e, diff(e, xyz()[0])];
        let compared = check_program(&outputs, &pts)?;
        prop_assume!(compared > 0, "no well-conditioned output");
    }
}

// ---------------------------------------------------------------------------
// 4. Substitution.

/// A replacement for `x`: a tree over `y` and `z` only.
fn replacement() -> BoxedStrategy<Ast> {
    let no_x = |a: Ast| {
        fn strip(a: &Ast) -> Ast {
            let s = |a: &Ast| Box::new(strip(a));
            match a {
                Ast::Var(0) => Ast::Var(1),
                Ast::Var(_) | Ast::Int(_) | Ast::Rat(..) => a.clone(),
                Ast::Neg(a) => Ast::Neg(s(a)),
                Ast::Add(a, b) => Ast::Add(s(a), s(b)),
                Ast::Sub(a, b) => Ast::Sub(s(a), s(b)),
                Ast::Mul(a, b) => Ast::Mul(s(a), s(b)),
                Ast::Div(a, b) => Ast::Div(s(a), s(b)),
                Ast::Powi(a, n) => Ast::Powi(s(a), *n),
                Ast::Un(f, a) => Ast::Un(*f, s(a)),
                Ast::Ln(p, a) => Ast::Ln(*p, s(a)),
                Ast::Sqrt(p, a) => Ast::Sqrt(*p, s(a)),
                Ast::PowRat(p, a, n, d) => Ast::PowRat(*p, s(a), *n, *d),
                Ast::Atan2(a, b) => Ast::Atan2(s(a), s(b)),
                Ast::H(a, b) => Ast::H(s(a), s(b)),
            }
        }
        strip(&a)
    };
    prop_oneof![
        1 => Just(Ast::Add(Box::new(Ast::Var(1)), Box::new(Ast::Int(1)))),
        2 => ast(3, true).prop_map(no_x),
    ]
    .boxed()
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn substitution_matches_composition(f in ast(4, true), g in replacement(), pts in points()) {
        let [x, ..] = xyz();
        let e = build_xyz(&f);
        let ge = build_xyz(&g);
        let s = subs(e, &[(Expr::sym(x), ge)]);
        prop_assert_eq!(subs(e, &[(Expr::sym(x), Expr::sym(x))]), e);
        let mut compared = 0;
        for p in &pts {
            let host = Host::xyz(p);
            let gv = eb_ast_at(&g, p);
            let want = bound_ast(&f, &[gv, Eb::exact(p[1]), Eb::exact(p[2])]);
            let got = eb_expr_at(s, &host);
            if !conditioned(want, 1e-10) || !conditioned(got, 1e-10) {
                continue;
            }
            let v = eval(s, &host).unwrap();
            let direct = eval_ast(&f, &[gv.v, p[1], p[2]]);
            prop_assert!(
                close(v, direct, 1e-9, 4.0 * (want.e + got.e)),
                "{e} with x := {ge} is {s}: engine {v}, direct {direct} at {p:?}"
            );
            compared += 1;
        }
        prop_assume!(compared > 0, "no well-conditioned point");
    }
}

// ---------------------------------------------------------------------------
// 5. Total time derivatives.

struct Model {
    q1: Symbol,
    q2: Symbol,
    w: Symbol,
    u1: Symbol,
    u2: Symbol,
}

impl Model {
    fn new() -> Model {
        Model {
            q1: Symbol::new("q1", SymKind::Coordinate),
            q2: Symbol::new("q2", SymKind::Coordinate),
            w: Symbol::new("w", SymKind::Speed),
            u1: Symbol::new("u1", SymKind::Speed),
            u2: Symbol::new("u2", SymKind::Speed),
        }
    }

    /// The tree's variables stand for `q1, q2, w`.
    fn vars(&self) -> [Expr; 3] {
        [self.q1, self.q2, self.w].map(Expr::sym)
    }

    /// `q2' = u2·cos(q1)`, a rate that depends on a coordinate.
    fn q2_rate(&self) -> Expr {
        Expr::sym(self.u2) * Expr::sym(self.q1).cos()
    }
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn time_derivative_is_chain_rule(
        a in ast(4, true),
        p in point(),
        rates in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let m = Model::new();
        let f = build(&a, &m.vars());
        let wdot = Symbol::new("w", SymKind::SpeedRate);
        let mut td = TimeDerivative::new();
        td.set_rate(m.q1, Expr::sym(m.u1));
        td.set_rate(m.q2, m.q2_rate());
        let dt = td.dt(f).unwrap();
        let chain = diff(f, m.q1) * Expr::sym(m.u1) + diff(f, m.q2) * m.q2_rate() + diff(f, m.w) * Expr::sym(wdot);
        let host = Host::new(
            Values::new()
                .with(m.q1, p[0])
                .with(m.q2, p[1])
                .with(m.w, p[2])
                .with(m.u1, rates[0])
                .with(m.u2, rates[1])
                .with(wdot, rates[2]),
        );
        let q2dot = rates[1] * p[0].cos();
        // Along the trajectory the tree's variables move at (u1, u2·cos q1, w').
        let duals = [
            Dual64::new(p[0], rates[0]),
            Dual64::new(p[1], q2dot),
            Dual64::new(p[2], rates[2]),
        ];
        let along = eval_ast(&a, &duals).eps;
        let seeds = [
            Eb::exact(rates[0]),
            Eb::product(&[Eb::exact(rates[1]), Eb::exact(p[0]).func(Func::Cos)]),
            Eb::exact(rates[2]),
        ];
        let fwd: [Fwd<Eb>; 3] = std::array::from_fn(|k| Fwd { v: Eb::exact(p[k]), d: seeds[k] });
        let along_bound = bound_ast(&a, &fwd).d;
        let (bd, bc) = (eb_expr_at(dt, &host), eb_expr_at(chain, &host));
        prop_assume!(conditioned(bd, 1e-9) && conditioned(bc, 1e-9));
        let (vd, vc) = (eval(dt, &host).unwrap(), eval(chain, &host).unwrap());
        prop_assert!(close(vd, vc, 1e-9, 4.0 * (bd.e + bc.e)), "d/dt {f} = {dt} = {vd}, chain rule {vc}");
        if conditioned(along_bound, 1e-9) && finite_small(along) {
            prop_assert!(
                close(vd, along, 1e-8, 4.0 * (bd.e + along_bound.e)),
                "d/dt {f} = {dt} = {vd}, dual numbers {along}"
            );
        }

        // A new rate must invalidate the memo.
        td.set_rate(m.q1, 2 * Expr::sym(m.u1));
        let dt2 = td.dt(f).unwrap();
        let chain2 = chain + diff(f, m.q1) * Expr::sym(m.u1);
        let (b2, c2) = (eb_expr_at(dt2, &host), eb_expr_at(chain2, &host));
        prop_assume!(conditioned(b2, 1e-9) && conditioned(c2, 1e-9));
        let (v2, w2) = (eval(dt2, &host).unwrap(), eval(chain2, &host).unwrap());
        prop_assert!(close(v2, w2, 1e-9, 4.0 * (b2.e + c2.e)), "after set_rate: {dt2} = {v2}, want {w2}");
    }
}

#[test]
fn time_derivative_rejects_symbols_without_rates() {
    let [x, ..] = xyz();
    let q = Symbol::new("q_norate", SymKind::Coordinate);
    let k = Symbol::new("k", SymKind::Constant);
    let t = Symbol::new("t", SymKind::Time);
    let mut td = TimeDerivative::new();
    assert!(td.dt(Expr::sym(x).sin()).is_err());
    assert!(td.dt(Expr::sym(q) * 2).is_err());
    assert_eq!(td.dt(Expr::sym(k) * Expr::sym(t)).unwrap(), Expr::sym(k));
}

// ---------------------------------------------------------------------------
// 6. External functions.

#[test]
fn external_function_composition_differentiates_by_chain_rule() {
    let [x, y, z] = xyz();
    let (xe, ye, ze) = (Expr::sym(x), Expr::sym(y), Expr::sym(z));
    let h = h_fn();
    let e = ext(h, &[], &[xe * ye, xe + ze]).unwrap() * xe.cos() + ext(h, &[], &[xe.powi(2), ye]).unwrap();
    let f = |v: [Dual2_64; 3]| {
        let hh = |a: Dual2_64, b: Dual2_64| a.sin() * b * b;
        hh(v[0] * v[1], v[0] + v[2]) * v[0].cos() + hh(v[0].powi(2), v[1])
    };
    for p in [[0.3, -1.2, 0.8], [1.7, 0.4, -2.1], [-0.9, 2.2, 0.05]] {
        let host = Host::xyz(&p);
        for (i, &s) in [x, y, z].iter().enumerate() {
            let d = f(dual2_in(&p, i));
            let d1 = eval(diff(e, s), &host).unwrap();
            let d2 = eval(diff(diff(e, s), s), &host).unwrap();
            assert!(close(d1, d.v1, 1e-10, 1e-12), "d/d{s}: {d1} vs {}", d.v1);
            assert!(close(d2, d.v2, 1e-9, 1e-11), "d²/d{s}²: {d2} vs {}", d.v2);
        }
    }
    // The partials are sorted: ∂0∂1 and ∂1∂0 are one node.
    let a = [xe, ye];
    assert_eq!(ext(h, &[0, 1], &a).unwrap(), ext(h, &[1, 0], &a).unwrap());
    assert!(ext(h, &[2], &a).is_err());
    assert!(ext(h, &[], &[xe]).is_err());
    assert!(ExtFn::new("h", 3).is_err());
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn external_derivatives_match_dual_numbers(a in ast(4, true), pts in points(), i in 0usize..3, j in 0usize..3) {
        let mut compared = check_first_derivatives(&a, &pts)?;
        compared += check_second_derivatives(&a, &pts, i, j)?;
        prop_assume!(compared > 0, "no well-conditioned point");
    }
}

// ---------------------------------------------------------------------------
// 7. Canonical form.

/// Whether every number in `e` is finite.
fn numbers_finite(e: Expr) -> bool {
    let node = e.node();
    match &*node {
        Node::Num(n) => n.to_f64().is_finite(),
        _ => node.children().iter().all(|&c| numbers_finite(c)),
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn building_is_deterministic_and_commutative(a in ast(5, true)) {
        let e = build_xyz(&a);
        prop_assert_eq!(build_xyz(&a), e);
        prop_assert_eq!(build_xyz(&commuted(&a)), e, "commuted tree {:?}", commuted(&a));
    }

    #[test]
    fn sums_and_products_are_canonical(a in ast(3, true), b in ast(3, true), c in ast(3, true)) {
        let (a, b, c) = (build_xyz(&a), build_xyz(&b), build_xyz(&c));
        // A power of zero with a negative exponent folds to NaN, for which
        // `a - a = 0` does not hold; such trees are not what this tests.
        prop_assume!([a, b, c].iter().all(|&e| numbers_finite(e)));
        prop_assert_eq!(a + b, b + a);
        prop_assert_eq!(a * b, b * a);
        prop_assert_eq!((a + b) + c, a + (b + c));
        prop_assert_eq!(a - a, Expr::zero());
        prop_assert_eq!(a + a, 2 * a);
        prop_assert_eq!(-(-a), a);
        prop_assert_eq!(a - b, a + (-b));
    }

    /// Found the bugs behind the regressions below, the last of which
    /// (`bug_collected_sum_is_not_primitive`) still fails.
    #[test]
    fn products_are_associative(a in ast(3, true), b in ast(3, true), c in ast(3, true)) {
        let (a, b, c) = (build_xyz(&a), build_xyz(&b), build_xyz(&c));
        prop_assert_eq!((a * b) * c, a * (b * c), "a = {}, b = {}, c = {}", a, b, c);
        prop_assert_eq!(a * a, a.powi(2), "a = {}", a);
    }
}

// ---------------------------------------------------------------------------
// Regressions: minimal reproductions of canonical-form bugs the properties
// above found (values were right; equal expressions got different handles).

fn free(name: &str) -> Expr {
    Expr::sym(Symbol::new(name, SymKind::Free))
}

/// A number times a lone sum distributes (`mul` → `scale`), a number times a
/// longer product does not, so grouping changes the result:
/// `(x·(y+1))·2` is `2·x·(1 + y)` but `x·((y+1)·2)` is `x·(2 + 2·y)`.
#[test]
fn regression_product_with_sum_is_associative() {
    let (x, y) = (free("x"), free("y"));
    assert_eq!((x * (y + 1)) * 2, x * ((y + 1) * 2));
}

/// `mul` collects exponents per base, but a collected power can come out as a
/// power of another base already present (`(x²)^(1/2)·(x²)^(1/2)` is `x²`,
/// base `x`), and it is not merged: `a·a` with `a = x·sqrt(x²)` is the
/// product `x²·x²` (one factor twice), while `a²` is `x⁴`.
#[test]
fn regression_collected_power_of_power_is_merged() {
    let x = free("x");
    let r = x.powi(2).sqrt();
    assert_eq!(r * (r * x), x.powi(3));
    let a = x * r;
    assert_eq!(a * a, a.powi(2));
}

/// The Pythagorean rule turns `c·sin²u·R + c·cos²u·R` into `c·R` but pushes
/// `R` as a single term even when it is a sum, leaving a sum nested in a sum
/// (which `Node::Add` forbids): `(sin²x·(1+y) + z) + cos²x·(1+y)` is
/// `z + (1 + y)`, and `(sin²x·(1+y) - y) + cos²x·(1+y)` is `-y + (1 + y)`,
/// not `1`.
#[test]
fn regression_pythagorean_rule_keeps_sums_flat() {
    let (x, y, z) = (free("x"), free("y"), free("z"));
    let (s2, c2) = (x.sin().powi(2), x.cos().powi(2));
    assert_eq!((s2 * (1 + y) + z) + c2 * (1 + y), 1 + y + z);
    assert_eq!((s2 * (1 + y) - y) + c2 * (1 + y), Expr::one());
}

/// Found after the primitive-sum change: a sum that comes back from
/// collected powers (`sqrt(s)·sqrt(s)` is `s`, exponent one, so `pow` returns
/// the base untouched) is put in the product as is, not made primitive. With
/// `s = 1 + x²/4`, `(sqrt(s)·y)·sqrt(s)` is `y·(1 + x²/4)` while `y·s` is
/// `y·(4 + x²)/4`; likewise `a·a` differs from `a²` for `a = sin(x)·sqrt(s)`.
#[test]
fn regression_collected_sum_is_primitive() {
    let (x, y) = (free("x"), free("y"));
    let s = 1 + x.powi(2) / 4;
    let r = s.sqrt();
    assert_eq!((r * y) * r, y * s);
    let a = x.sin() * r;
    assert_eq!(a * a, a.powi(2));
}

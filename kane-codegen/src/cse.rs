//! Common-subexpression elimination: a set of output expressions becomes a
//! straight-line program of binary operations on temporaries.
//!
//! The DAG is already hash-consed, so every shared subexpression is one node;
//! lowering visits each reachable node once and assigns it one temporary.
//! Sums with negative terms become subtractions and products with negative
//! powers become divisions, so the operation count is what a compiler sees.

use crate::Error;
use crate::eval::Env;
use crate::expr::build::split_coeff;
use crate::expr::{Expr, ExtFn, Func, Node, Number, Symbol};
use rustc_hash::FxHashMap;

/// An operand of an instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Operand {
    /// A numeric literal.
    Num(Number),
    /// A symbol's value.
    Sym(Symbol),
    /// The result of instruction `i`.
    Tmp(u32),
}

/// One instruction; its result is the next temporary.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// `a + b`.
    Add(Operand, Operand),
    /// `a - b`.
    Sub(Operand, Operand),
    /// `a * b`.
    Mul(Operand, Operand),
    /// `a / b`.
    Div(Operand, Operand),
    /// `-a`.
    Neg(Operand),
    /// `a ^ n`, integer `n ≥ 2`.
    Powi(Operand, i32),
    /// `a ^ b`, real.
    Powf(Operand, Operand),
    /// `sqrt(a)`.
    Sqrt(Operand),
    /// `f(a)`.
    Func(Func, Operand),
    /// `atan2(y, x)`.
    Atan2(Operand, Operand),
    /// An external function's value or partial derivative.
    Ext {
        /// The function.
        f: ExtFn,
        /// Partial-derivative argument indices (empty for the value).
        partials: Vec<u8>,
        /// The arguments.
        args: Vec<Operand>,
    },
}

/// A straight-line program computing several outputs.
#[derive(Clone, Debug, Default)]
pub struct Program {
    /// Instructions; instruction `i` defines temporary `i`.
    pub instrs: Vec<Op>,
    /// One operand per output expression, in order.
    pub outputs: Vec<Operand>,
    /// The temporaries that compute a subexpression the model names (an
    /// intermediate variable), with its name.
    pub labels: FxHashMap<u32, String>,
}

struct Lowering {
    prog: Program,
    memo: FxHashMap<Expr, Operand>,
    /// Every instruction emitted, so that an identical one is reused: the
    /// expression DAG shares whole subterms, but the binary chains that
    /// n-ary sums and products become (`2 l` inside `2 l cos q1` and
    /// `2 l sin q2`) are only shared here.
    numbered: FxHashMap<Op, Operand>,
    /// Sums lowered as a smaller sum plus their other terms
    /// ([`crate::nested_sums`]).
    nested: FxHashMap<Expr, Expr>,
}

impl Lowering {
    fn emit(&mut self, op: Op) -> Operand {
        let op = match op {
            Op::Add(a, b) if b < a => Op::Add(b, a),
            Op::Mul(a, b) if b < a => Op::Mul(b, a),
            op => op,
        };
        if let Some(&o) = self.numbered.get(&op) {
            return o;
        }
        self.prog.instrs.push(op.clone());
        let o = Operand::Tmp(self.prog.instrs.len() as u32 - 1);
        self.numbered.insert(op, o);
        o
    }

    /// What [`Lowering::lower`] lowers before `e` itself: its operands,
    /// written as `lower` asks for them (a negated term of a sum, the base
    /// of a reciprocal). Lowering these first, bottom-up, keeps `lower`'s
    /// own recursion one level deep.
    fn operands(&self, e: Expr) -> Vec<Expr> {
        match &*e.node() {
            Node::Num(_) | Node::Sym(_) => Vec::new(),
            Node::Add(_) if self.nested.contains_key(&e) => {
                let (inner, rest) = self.split_sum(e);
                let term = |x: Expr| if split_coeff(x).0.is_negative() { -x } else { x };
                std::iter::once(inner).chain(rest.into_iter().map(term)).collect()
            }
            Node::Add(xs) => {
                let first = xs.iter().position(|&x| !split_coeff(x).0.is_negative()).unwrap_or(0);
                let term = |&x: &Expr| if split_coeff(x).0.is_negative() { -x } else { x };
                let rest = xs.iter().enumerate().filter(|&(i, _)| i != first).map(|(_, x)| term(x));
                std::iter::once(xs[first]).chain(rest).collect()
            }
            Node::Mul(_) => {
                let (_, rest) = split_coeff(e);
                let factors: Vec<Expr> = match &*rest.node() {
                    Node::Mul(fs) => fs.to_vec(),
                    _ => vec![rest],
                };
                let factor = |f: Expr| match &*f.node() {
                    Node::Pow([b, p]) if p.as_number().is_some_and(Number::is_negative) => b.pow(-*p),
                    _ => f,
                };
                factors.into_iter().map(factor).collect()
            }
            Node::Pow([b, p]) => vec![*b, *p],
            node => node.children().to_vec(),
        }
    }

    /// [`Lowering::lower`] with an explicit stack for the depth.
    fn lower_deep(&mut self, e: Expr) -> Operand {
        let mut stack = vec![(e, false)];
        while let Some((x, ready)) = stack.pop() {
            if self.memo.contains_key(&x) {
                continue;
            }
            if ready {
                self.lower(x);
            } else {
                stack.push((x, true));
                // Reversed, so the first operand is lowered first, as the
                // recursion would: the temporaries keep their numbers.
                let pending: Vec<Expr> = self
                    .operands(x)
                    .into_iter()
                    .filter(|o| !self.memo.contains_key(o))
                    .collect();
                stack.extend(pending.into_iter().rev().map(|o| (o, false)));
            }
        }
        self.memo[&e]
    }

    fn lower(&mut self, e: Expr) -> Operand {
        if let Some(&o) = self.memo.get(&e) {
            return o;
        }
        let o = match &*e.node() {
            Node::Num(n) => Operand::Num(*n),
            Node::Sym(s) => Operand::Sym(*s),
            Node::Add(_) if self.nested.contains_key(&e) => {
                let (inner, rest) = self.split_sum(e);
                let acc = self.lower(inner);
                self.add_terms(acc, &rest)
            }
            Node::Add(xs) => self.lower_sum(xs),
            Node::Mul(_) => {
                let (c, rest) = split_coeff(e);
                let factors: Vec<Expr> = match &*rest.node() {
                    Node::Mul(fs) => fs.to_vec(),
                    _ => vec![rest],
                };
                self.lower_product(c, &factors)
            }
            Node::Pow([b, p]) => self.lower_power(*b, *p),
            Node::Func(f, [a]) => {
                let a = self.lower(*a);
                self.emit(Op::Func(*f, a))
            }
            Node::Atan2([y, x]) => {
                let (y, x) = (self.lower(*y), self.lower(*x));
                self.emit(Op::Atan2(y, x))
            }
            Node::Ext { f, partials, args } => {
                let args = args.iter().map(|&a| self.lower(a)).collect();
                self.emit(Op::Ext {
                    f: *f,
                    partials: partials.to_vec(),
                    args,
                })
            }
        };
        self.memo.insert(e, o);
        o
    }

    /// A sum's smaller sum and its other terms, in order.
    fn split_sum(&self, e: Expr) -> (Expr, Vec<Expr>) {
        let inner = self.nested[&e];
        let held = inner.node();
        let rest = e
            .node()
            .children()
            .iter()
            .copied()
            .filter(|x| !held.children().contains(x))
            .collect();
        (inner, rest)
    }

    fn lower_sum(&mut self, xs: &[Expr]) -> Operand {
        // Start from a positive term where there is one, so `-a + b` is `b - a`.
        let first = xs.iter().position(|&x| !split_coeff(x).0.is_negative()).unwrap_or(0);
        let acc = self.lower(xs[first]);
        let rest: Vec<Expr> = xs
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != first)
            .map(|(_, &x)| x)
            .collect();
        self.add_terms(acc, &rest)
    }

    /// `acc` plus each of `xs`, negative terms subtracted.
    fn add_terms(&mut self, mut acc: Operand, xs: &[Expr]) -> Operand {
        for &x in xs {
            if split_coeff(x).0.is_negative() {
                let t = self.lower(-x);
                acc = self.emit(Op::Sub(acc, t));
            } else {
                let t = self.lower(x);
                acc = self.emit(Op::Add(acc, t));
            }
        }
        acc
    }

    fn lower_product(&mut self, c: Number, factors: &[Expr]) -> Operand {
        let negative = c.is_negative();
        let c = if negative { -c } else { c };
        let mut num = Vec::new();
        let mut den = Vec::new();
        if !c.is_one() {
            match c {
                // A decimal such as 9.81 is one literal, as the model wrote
                // it, rather than `* 981.0 / 100.0`: `981.0 / 100.0` rounds
                // to the literal 9.81 anyway. A fraction with a power of two
                // below (`/ 2.0`) divides exactly and stays a division.
                Number::Rational(_, d) if !(d as u64).is_power_of_two() && c.as_decimal().is_some() => {
                    num.push(Operand::Num(c))
                }
                Number::Rational(n, d) if d != 1 => {
                    if n != 1 {
                        num.push(Operand::Num(Number::int(n)));
                    }
                    den.push(Operand::Num(Number::int(d)));
                }
                _ => num.push(Operand::Num(c)),
            }
        }
        for &f in factors {
            match &*f.node() {
                Node::Pow([b, p]) if p.as_number().is_some_and(Number::is_negative) => den.push(self.lower(b.pow(-*p))),
                _ => num.push(self.lower(f)),
            }
        }
        let top = self.chain(&num, Op::Mul);
        let out = match (top, self.chain(&den, Op::Mul)) {
            (Some(t), Some(b)) => self.emit(Op::Div(t, b)),
            (None, Some(b)) => self.emit(Op::Div(Operand::Num(Number::ONE), b)),
            (Some(t), None) => t,
            (None, None) => Operand::Num(Number::ONE),
        };
        if negative { self.emit(Op::Neg(out)) } else { out }
    }

    fn chain(&mut self, xs: &[Operand], op: fn(Operand, Operand) -> Op) -> Option<Operand> {
        let (&first, rest) = xs.split_first()?;
        Some(rest.iter().fold(first, |acc, &x| self.emit(op(acc, x))))
    }

    fn lower_power(&mut self, b: Expr, p: Expr) -> Operand {
        let base = self.lower(b);
        let half = Number::rational(1, 2);
        match p.as_number() {
            Some(n) if n == half => self.emit(Op::Sqrt(base)),
            Some(n) if n == -half => {
                let s = self.emit(Op::Sqrt(base));
                self.emit(Op::Div(Operand::Num(Number::ONE), s))
            }
            Some(n) if n.as_integer().is_some_and(|k| i32::try_from(k).is_ok()) => {
                let k = n.as_integer().expect("checked integer") as i32;
                let pos = if k.abs() == 1 {
                    base
                } else {
                    self.emit(Op::Powi(base, k.abs()))
                };
                if k < 0 {
                    self.emit(Op::Div(Operand::Num(Number::ONE), pos))
                } else {
                    pos
                }
            }
            _ => {
                let e = self.lower(p);
                self.emit(Op::Powf(base, e))
            }
        }
    }
}

impl Program {
    /// Lowers `outputs` into one program, sharing every common subexpression.
    pub fn new(outputs: &[Expr]) -> Program {
        Program::labelled(outputs, &[])
    }

    /// [`Program::new`], naming the temporary of each labelled subexpression
    /// that the program computes as a whole (the first label of a node wins).
    pub fn labelled(outputs: &[Expr], labels: &[(Expr, String)]) -> Program {
        let mut l = Lowering {
            prog: Program::default(),
            memo: FxHashMap::default(),
            numbered: FxHashMap::default(),
            nested: crate::nested_sums::nested_sums(outputs),
        };
        for &e in outputs {
            let o = l.lower_deep(e);
            l.prog.outputs.push(o);
        }
        for (e, name) in labels {
            if let Some(&Operand::Tmp(i)) = l.memo.get(e) {
                l.prog.labels.entry(i).or_insert_with(|| name.clone());
            }
        }
        l.prog
    }

    /// Arithmetic and function operations, each counted once (a power with
    /// an integer exponent counts as one, as in SymPy's `count_ops`).
    pub fn op_count(&self) -> usize {
        self.instrs.len()
    }

    /// Evaluates the program.
    pub fn eval(&self, env: &dyn Env) -> Result<Vec<f64>, Error> {
        let mut tmp: Vec<f64> = Vec::with_capacity(self.instrs.len());
        let val = |o: Operand, tmp: &[f64]| -> Result<f64, Error> {
            Ok(match o {
                Operand::Num(n) => n.to_f64(),
                Operand::Sym(s) => env.symbol(s).ok_or_else(|| Error::Unbound(s.to_string()))?,
                Operand::Tmp(i) => tmp[i as usize],
            })
        };
        for op in &self.instrs {
            let v = match op {
                Op::Add(a, b) => val(*a, &tmp)? + val(*b, &tmp)?,
                Op::Sub(a, b) => val(*a, &tmp)? - val(*b, &tmp)?,
                Op::Mul(a, b) => val(*a, &tmp)? * val(*b, &tmp)?,
                Op::Div(a, b) => val(*a, &tmp)? / val(*b, &tmp)?,
                Op::Neg(a) => -val(*a, &tmp)?,
                Op::Powi(a, n) => val(*a, &tmp)?.powi(*n),
                Op::Powf(a, b) => val(*a, &tmp)?.powf(val(*b, &tmp)?),
                Op::Sqrt(a) => val(*a, &tmp)?.sqrt(),
                Op::Func(f, a) => f.apply(val(*a, &tmp)?),
                Op::Atan2(y, x) => val(*y, &tmp)?.atan2(val(*x, &tmp)?),
                Op::Ext { f, partials, args } => {
                    let xs = args.iter().map(|&a| val(a, &tmp)).collect::<Result<Vec<_>, _>>()?;
                    env.external(*f, partials, &xs)
                        .ok_or_else(|| Error::UnknownExternal(f.name()))?
                }
            };
            tmp.push(v);
        }
        self.outputs.iter().map(|&o| val(o, &tmp)).collect()
    }
}

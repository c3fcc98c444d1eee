//! Differentiation: partial derivatives with respect to a symbol, and total
//! time derivatives given the kinematical differential equations.
//!
//! Both walk the DAG once with a memo, so differentiating an expression of
//! `n` distinct nodes costs O(n) however much the nodes are shared. A per-node
//! bloom mask of contained symbols skips subtrees that cannot depend on the
//! variable.

use crate::Error;
use crate::expr::build::{add, ext, mul, pow};
use crate::expr::{Expr, Func, Node, SymKind, Symbol};
use rustc_hash::FxHashMap;

fn bit(s: Symbol) -> u64 {
    1u64 << (s.0 % 64)
}

/// How leaves differentiate, and where results are memoised.
trait Rule {
    fn leaf(&mut self, s: Symbol) -> Result<Expr, Error>;
    fn mask(&self) -> u64;
    fn cached(&self, e: Expr) -> Option<Expr>;
    fn store(&mut self, e: Expr, d: Expr);
}

/// The derivative of `e`, known already: zero where the mask rules the
/// variable out, else memoised.
fn known(e: Expr, rule: &dyn Rule) -> Option<Expr> {
    if e.symbol_mask() & rule.mask() == 0 {
        return Some(Expr::zero());
    }
    rule.cached(e)
}

/// Walks the DAG in post-order with an explicit stack, so that a node is
/// differentiated once its children are and an expression's depth costs
/// heap rather than call stack.
fn derive(e: Expr, rule: &mut dyn Rule) -> Result<Expr, Error> {
    let mut stack = vec![(e, false)];
    while let Some((x, ready)) = stack.pop() {
        if known(x, rule).is_some() {
            continue;
        }
        if !ready {
            stack.push((x, true));
            let node = x.node();
            stack.extend(
                node.children()
                    .iter()
                    .filter(|&&c| known(c, rule).is_none())
                    .map(|&c| (c, false)),
            );
            continue;
        }
        let d = combine(x, rule)?;
        rule.store(x, d);
    }
    Ok(known(e, rule).expect("derived"))
}

/// The derivative of `e` from its children's, which are known.
fn combine(e: Expr, rule: &mut dyn Rule) -> Result<Expr, Error> {
    let d = |x: Expr, rule: &dyn Rule| known(x, rule).expect("a child is derived first");
    Ok(match &*e.node() {
        Node::Num(_) => Expr::zero(),
        Node::Sym(s) => rule.leaf(*s)?,
        Node::Add(xs) => add(xs.iter().map(|&x| d(x, rule))),
        Node::Mul(xs) => {
            let mut terms = Vec::new();
            for (i, &x) in xs.iter().enumerate() {
                let dx = d(x, rule);
                if !dx.is_zero() {
                    let others = xs.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, &y)| y);
                    terms.push(mul(others.chain([dx])));
                }
            }
            add(terms)
        }
        Node::Pow([b, p]) => {
            let (db, dp) = (d(*b, rule), d(*p, rule));
            if dp.is_zero() {
                mul([*p, pow(*b, *p - 1), db])
            } else {
                e * (dp * b.ln() + *p * db / *b)
            }
        }
        Node::Func(f, [a]) => {
            let da = d(*a, rule);
            let outer = match f {
                Func::Sin => a.cos(),
                Func::Cos => -a.sin(),
                Func::Tan => 1 + e.powi(2),
                Func::Asin => (1 - a.powi(2)).pow(Expr::rational(-1, 2)),
                Func::Acos => -(1 - a.powi(2)).pow(Expr::rational(-1, 2)),
                Func::Atan => (1 + a.powi(2)).recip(),
                Func::Exp => e,
                Func::Ln => a.recip(),
                Func::Abs => a.sign(),
                Func::Sign => Expr::zero(),
            };
            outer * da
        }
        Node::Atan2([y, x]) => {
            let (dy, dx) = (d(*y, rule), d(*x, rule));
            (*x * dy - *y * dx) / (x.powi(2) + y.powi(2))
        }
        Node::Ext { f, partials, args } => {
            let mut terms = Vec::new();
            for (i, &a) in args.iter().enumerate() {
                let da = d(a, rule);
                if !da.is_zero() {
                    let mut p = partials.to_vec();
                    p.push(i as u8);
                    terms.push(ext(*f, &p, args)? * da);
                }
            }
            add(terms)
        }
    })
}

struct Partial(Symbol);

impl Rule for Partial {
    fn leaf(&mut self, s: Symbol) -> Result<Expr, Error> {
        Ok(if s == self.0 { Expr::one() } else { Expr::zero() })
    }
    fn mask(&self) -> u64 {
        bit(self.0)
    }
    fn cached(&self, e: Expr) -> Option<Expr> {
        crate::expr::arena_diff_cache_get(e, self.0)
    }
    fn store(&mut self, e: Expr, d: Expr) {
        crate::expr::arena_diff_cache_put(e, self.0, d);
    }
}

/// `∂e/∂x`. Memoised across calls for the life of the thread, so Kane's
/// method can ask for the same partials repeatedly at no extra cost.
pub fn diff(e: Expr, x: Symbol) -> Expr {
    derive(e, &mut Partial(x)).expect("partial differentiation has no failing leaves")
}

/// Total time differentiation with known rates for the model's symbols.
///
/// Speeds differentiate to their rate symbols `u'`, time to 1, constants to
/// 0; each coordinate needs its rate from the kinematical differential
/// equations ([`TimeDerivative::set_rate`]). Any other symbol (an input, say)
/// is an error unless given a rate, since its derivative is unknown.
#[derive(Default)]
pub struct TimeDerivative {
    rates: FxHashMap<Symbol, Expr>,
    mask: u64,
    cache: FxHashMap<Expr, Expr>,
}

impl TimeDerivative {
    /// A differentiator with no coordinate rates yet.
    pub fn new() -> TimeDerivative {
        TimeDerivative::default()
    }

    /// Declares `d s / dt = rate`. Clears the memo, since earlier results
    /// may have depended on the old rate.
    pub fn set_rate(&mut self, s: Symbol, rate: Expr) {
        self.rates.insert(s, rate);
        self.cache.clear();
    }

    /// The declared rate of `s`, if any.
    pub fn rate(&self, s: Symbol) -> Option<Expr> {
        self.rates.get(&s).copied()
    }

    /// `d e / dt`.
    pub fn dt(&mut self, e: Expr) -> Result<Expr, Error> {
        self.mask = !0;
        derive(e, self)
    }
}

impl Rule for TimeDerivative {
    fn leaf(&mut self, s: Symbol) -> Result<Expr, Error> {
        if let Some(&r) = self.rates.get(&s) {
            return Ok(r);
        }
        match s.kind() {
            SymKind::Constant => Ok(Expr::zero()),
            SymKind::Time => Ok(Expr::one()),
            SymKind::Speed => Ok(Expr::sym(s.rate().expect("speeds have rates"))),
            SymKind::Coordinate => Err(Error::NoRate(
                s.name(),
                "the coordinate has no kinematical differential equation",
            )),
            SymKind::Input => Err(Error::NoRate(
                s.name(),
                "inputs are held between steps and have no derivative",
            )),
            SymKind::CoordinateRate | SymKind::SpeedRate => {
                Err(Error::NoRate(s.to_string(), "second derivatives are not formed"))
            }
            SymKind::Free => Err(Error::NoRate(s.name(), "the symbol has no declared rate")),
        }
    }
    fn mask(&self) -> u64 {
        self.mask
    }
    fn cached(&self, e: Expr) -> Option<Expr> {
        self.cache.get(&e).copied()
    }
    fn store(&mut self, e: Expr, d: Expr) {
        self.cache.insert(e, d);
    }
}

/// The Jacobian `∂es/∂xs`, row per expression.
pub fn jacobian(es: &[Expr], xs: &[Symbol]) -> Vec<Vec<Expr>> {
    es.iter().map(|&e| xs.iter().map(|&x| diff(e, x)).collect()).collect()
}

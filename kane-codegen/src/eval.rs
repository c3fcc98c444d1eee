//! Numeric evaluation of expressions.

use crate::Error;
use crate::expr::{Expr, ExtFn, Node, Symbol};
use rustc_hash::FxHashMap;

/// Supplies symbol values and external-function values to evaluation.
pub trait Env {
    /// The value of `s`, or `None` if unbound.
    fn symbol(&self, s: Symbol) -> Option<f64>;
    /// The value of the partial derivative `partials` (empty for the value)
    /// of `f` at `args`, or `None` if the host has no such function.
    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        let _ = (f, partials, args);
        None
    }
}

/// A plain table of symbol values with no external functions.
#[derive(Clone, Debug, Default)]
pub struct Values(pub FxHashMap<Symbol, f64>);

impl Values {
    /// An empty table.
    pub fn new() -> Values {
        Values::default()
    }

    /// Sets `s = v`, returning `self` for chaining.
    pub fn with(mut self, s: Symbol, v: f64) -> Values {
        self.0.insert(s, v);
        self
    }

    /// Sets `s = v`.
    pub fn set(&mut self, s: Symbol, v: f64) {
        self.0.insert(s, v);
    }
}

impl Env for Values {
    fn symbol(&self, s: Symbol) -> Option<f64> {
        self.0.get(&s).copied()
    }
}

/// Symbol values from a table and external functions from a host: how a
/// program with hand-written geometry evaluates a model that declares
/// external functions.
pub struct WithHost<'a> {
    /// The symbols' values.
    pub values: &'a Values,
    /// Supplies the external functions (its symbols are not consulted).
    pub host: &'a dyn Env,
}

impl Env for WithHost<'_> {
    fn symbol(&self, s: Symbol) -> Option<f64> {
        self.values.symbol(s)
    }

    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        self.host.external(f, partials, args)
    }
}

/// Applies one node's operation to its children's values.
pub(crate) fn apply(node: &Node, child: &[f64], env: &dyn Env) -> Result<f64, Error> {
    Ok(match node {
        Node::Num(n) => n.to_f64(),
        Node::Sym(s) => env.symbol(*s).ok_or_else(|| Error::Unbound(s.to_string()))?,
        Node::Add(_) => child.iter().sum(),
        Node::Mul(_) => child.iter().product(),
        Node::Pow([_, e]) => match e.as_number().and_then(|n| n.as_integer()) {
            Some(n) if i32::try_from(n).is_ok() => child[0].powi(n as i32),
            _ => child[0].powf(child[1]),
        },
        Node::Func(f, _) => f.apply(child[0]),
        Node::Atan2(_) => child[0].atan2(child[1]),
        Node::Ext { f, partials, .. } => env
            .external(*f, partials, child)
            .ok_or_else(|| Error::UnknownExternal(f.name()))?,
    })
}

/// Evaluates many expressions, sharing work on common subexpressions.
pub fn eval_many(es: &[Expr], env: &dyn Env) -> Result<Vec<f64>, Error> {
    let mut memo: FxHashMap<Expr, f64> = FxHashMap::default();
    let mut stack: Vec<(Expr, bool)> = Vec::new();
    let mut buf = Vec::new();
    for &root in es {
        stack.push((root, false));
        while let Some((e, ready)) = stack.pop() {
            if memo.contains_key(&e) {
                continue;
            }
            let node = e.node();
            if ready {
                buf.clear();
                buf.extend(node.children().iter().map(|c| memo[c]));
                let v = apply(&node, &buf, env)?;
                memo.insert(e, v);
            } else {
                stack.push((e, true));
                stack.extend(
                    node.children()
                        .iter()
                        .filter(|c| !memo.contains_key(c))
                        .map(|&c| (c, false)),
                );
            }
        }
    }
    Ok(es.iter().map(|e| memo[e]).collect())
}

/// Evaluates one expression.
pub fn eval(e: Expr, env: &dyn Env) -> Result<f64, Error> {
    Ok(eval_many(&[e], env)?[0])
}

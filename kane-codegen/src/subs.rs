//! Substitution of subexpressions.

use crate::expr::build::{add, atan2, ext, func, mul, pow};
use crate::expr::{Expr, Node};
use rustc_hash::FxHashMap;

/// Rebuilds `node` with new children through the simplifying constructors.
pub fn rebuild(node: &Node, children: &[Expr]) -> Expr {
    match node {
        Node::Num(_) | Node::Sym(_) => Expr::intern(node.clone()),
        Node::Add(_) => add(children.iter().copied()),
        Node::Mul(_) => mul(children.iter().copied()),
        Node::Pow(_) => pow(children[0], children[1]),
        Node::Func(f, _) => func(*f, children[0]),
        Node::Atan2(_) => atan2(children[0], children[1]),
        Node::Ext { f, partials, .. } => ext(*f, partials, children).expect("arity is unchanged by substitution"),
    }
}

/// A reusable substitution: replaces each key by its value wherever it
/// occurs, re-simplifying on the way up. Memoised across calls.
pub struct Substitution {
    map: FxHashMap<Expr, Expr>,
    memo: FxHashMap<Expr, Expr>,
}

impl Substitution {
    /// A substitution of `pairs` (from, to).
    pub fn new(pairs: impl IntoIterator<Item = (Expr, Expr)>) -> Substitution {
        Substitution {
            map: pairs.into_iter().collect(),
            memo: FxHashMap::default(),
        }
    }

    /// `e` with the substitution applied.
    pub fn apply(&mut self, e: Expr) -> Expr {
        // Post-order with an explicit stack: a node is rebuilt once its
        // children are, however deep the expression.
        let mut stack = vec![(e, false)];
        while let Some((x, ready)) = stack.pop() {
            if self.done(x).is_some() {
                continue;
            }
            let node = x.node();
            if !ready {
                stack.push((x, true));
                let pending = node.children().iter().filter(|&&c| self.done(c).is_none());
                stack.extend(pending.map(|&c| (c, false)));
                continue;
            }
            let kids: Vec<Expr> = node
                .children()
                .iter()
                .map(|&c| self.done(c).expect("a child first"))
                .collect();
            let r = if kids.as_slice() == node.children() {
                x
            } else {
                rebuild(&node, &kids)
            };
            self.memo.insert(x, r);
        }
        self.done(e).expect("applied")
    }

    fn done(&self, e: Expr) -> Option<Expr> {
        self.map.get(&e).or_else(|| self.memo.get(&e)).copied()
    }
}

/// `e` with each `from` replaced by its `to`.
pub fn subs(e: Expr, pairs: &[(Expr, Expr)]) -> Expr {
    Substitution::new(pairs.iter().copied()).apply(e)
}

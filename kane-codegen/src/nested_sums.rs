//! Sums that contain a smaller sum: the canonical form flattens `s + t`
//! into one sum of all the terms, so a sum built up step by step (a force
//! carried down a chain, a composite inertia) would be added up again at
//! every step. Lowering the largest smaller sum first and adding the rest
//! to it restores the sharing.

use crate::expr::{Expr, Node};
use rustc_hash::{FxHashMap, FxHashSet};

/// How many sums holding one term are searched: a bound on the time, so a
/// term shared by thousands of sums costs no more than a few hundred.
const SEARCHED: usize = 256;

/// Terms of a sum that probe for a smaller sum inside it: the smaller sum
/// holds most of the terms when a sum grows by a few, so a few probes find
/// it.
const PROBES: usize = 3;

/// For each sum reachable from `outputs` that holds every term of another
/// reachable sum, the largest such sum (the first created among equals).
pub(crate) fn nested_sums(outputs: &[Expr]) -> FxHashMap<Expr, Expr> {
    let mut seen = FxHashSet::default();
    let mut stack = outputs.to_vec();
    let mut sums = Vec::new();
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        let node = e.node();
        if matches!(&*node, Node::Add(_)) {
            sums.push(e);
        }
        stack.extend_from_slice(node.children());
    }
    sums.sort_by_key(|e| e.index());
    let mut holding: FxHashMap<Expr, Vec<Expr>> = FxHashMap::default();
    for &s in &sums {
        for &t in s.node().children() {
            holding.entry(t).or_default().push(s);
        }
    }
    let mut nested = FxHashMap::default();
    for &s in &sums {
        let node = s.node();
        let terms = node.children();
        let set: FxHashSet<Expr> = terms.iter().copied().collect();
        let step = terms.len().div_ceil(PROBES).max(1);
        let mut best: Option<(usize, Expr)> = None;
        for &t in terms.iter().step_by(step) {
            for &b in holding[&t].iter().rev().take(SEARCHED) {
                let inner = b.node();
                let size = inner.children().len();
                if size >= terms.len()
                    || best
                        .is_some_and(|(n, e)| (n, std::cmp::Reverse(e.index())) >= (size, std::cmp::Reverse(b.index())))
                {
                    continue;
                }
                if inner.children().iter().all(|x| set.contains(x)) {
                    best = Some((size, b));
                }
            }
        }
        if let Some((_, b)) = best {
            nested.insert(s, b);
        }
    }
    nested
}

#[cfg(test)]
mod tests {
    use crate::cse::Program;
    use crate::eval::{Values, eval_many};
    use crate::expr::{Expr, SymKind, Symbol};

    /// Partial sums `x1 + … + xk` (each flattened by the canonical form) take
    /// one addition each, not k − 1, and keep their values.
    #[test]
    fn partial_sums_take_one_addition_each() {
        let xs: Vec<Symbol> = (0..40).map(|i| Symbol::new(&format!("x{i}"), SymKind::Free)).collect();
        let mut sums = Vec::new();
        let mut s = Expr::zero();
        for (i, &x) in xs.iter().enumerate() {
            // Alternate signs and a scaled term, so subtractions and products
            // are in the chain too.
            s += if i % 3 == 1 { -Expr::sym(x) * 2 } else { Expr::sym(x) };
            sums.push(s);
        }
        let prog = Program::new(&sums);
        let products = xs.len() / 3 + 1;
        assert!(prog.op_count() <= xs.len() + products, "{} operations", prog.op_count());
        let mut values = Values::new();
        for (i, &x) in xs.iter().enumerate() {
            values.set(x, (i as f64).sin());
        }
        let want = eval_many(&sums, &values).unwrap();
        for (a, b) in prog.eval(&values).unwrap().iter().zip(&want) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0));
        }
    }
}

//! Human-readable printing, used by `kane eom`, doc comments and errors.

use super::build::split_coeff;
use super::{Expr, Node, Number};
use rustc_hash::{FxHashMap, FxHashSet};
use std::cell::RefCell;
use std::fmt;

/// The state of a shared listing being printed.
struct Shared {
    /// The name of each shared term.
    names: FxHashMap<Expr, String>,
    /// The term being defined (printed in full rather than by its name).
    defining: Option<Expr>,
    /// The shared terms the current text refers to.
    used: FxHashSet<Expr>,
}

thread_local! {
    /// Set while a shared listing is printed.
    static SHARED: RefCell<Option<Shared>> = const { RefCell::new(None) };
}

fn shared_name(e: Expr) -> Option<String> {
    SHARED.with_borrow_mut(|s| {
        let s = s.as_mut()?;
        if s.defining == Some(e) {
            return None;
        }
        let name = s.names.get(&e).cloned()?;
        s.used.insert(e);
        Some(name)
    })
}

/// Expressions printed with their shared subterms named once, so that the
/// text grows with the DAG and not with the expanded tree.
#[derive(Clone, Debug, Default)]
pub struct SharedListing {
    /// `(name, definition)` in dependency order.
    pub terms: Vec<(String, String)>,
    /// The expressions, in terms of the names.
    pub roots: Vec<String>,
}

/// Prints `roots`, naming `$1, $2, ...` (names no model can use) every
/// compound subterm used more than once: sums, products and powers that
/// contain more than symbols and numbers (`sin(q)` stays inline).
pub fn shared_listing(roots: &[Expr]) -> SharedListing {
    let mut uses: FxHashMap<Expr, u32> = FxHashMap::default();
    let mut order = Vec::new();
    let mut seen = FxHashSet::default();
    // Iterative post-order, so that deep expressions cannot overflow the stack.
    let mut stack: Vec<(Expr, bool)> = roots.iter().rev().map(|&r| (r, false)).collect();
    while let Some((e, done)) = stack.pop() {
        if done {
            order.push(e);
            continue;
        }
        if !seen.insert(e) {
            continue;
        }
        stack.push((e, true));
        let node = e.node();
        for &c in node.children().iter().rev() {
            *uses.entry(c).or_default() += 1;
            stack.push((c, false));
        }
    }
    let worth_naming = |e: Expr| {
        let node = e.node();
        matches!(&*node, Node::Add(_) | Node::Mul(_) | Node::Pow(_))
            && node
                .children()
                .iter()
                .any(|c| !matches!(&*c.node(), Node::Num(_) | Node::Sym(_)))
    };
    let candidates: Vec<Expr> = order
        .into_iter()
        .filter(|&e| uses.get(&e).copied().unwrap_or(0) >= 2 && worth_naming(e))
        .collect();
    // The printer rewrites some nodes (negations, reciprocals) as it goes,
    // so a term used twice in the DAG may never be printed by name. A first
    // pass finds the terms the text really refers to; the second names only
    // those.
    let (_, refs) = print_shared(roots, &candidates);
    let index: FxHashMap<Expr, usize> = candidates.iter().enumerate().map(|(k, &c)| (c, k)).collect();
    let mut keep: FxHashSet<Expr> = FxHashSet::default();
    let mut todo: Vec<Expr> = refs.last().map(|r| r.iter().copied().collect()).unwrap_or_default();
    while let Some(e) = todo.pop() {
        if keep.insert(e) {
            todo.extend(refs[index[&e]].iter().copied());
        }
    }
    let named: Vec<Expr> = candidates.into_iter().filter(|e| keep.contains(e)).collect();
    print_shared(roots, &named).0
}

/// Prints the terms `named` and then `roots`; also returns, per term and
/// last for the roots together, the terms each text refers to.
fn print_shared(roots: &[Expr], named: &[Expr]) -> (SharedListing, Vec<FxHashSet<Expr>>) {
    let names: FxHashMap<Expr, String> = named
        .iter()
        .enumerate()
        .map(|(i, &e)| (e, format!("${}", i + 1)))
        .collect();
    SHARED.with_borrow_mut(|s| {
        *s = Some(Shared {
            names,
            defining: None,
            used: FxHashSet::default(),
        })
    });
    let take_used = || SHARED.with_borrow_mut(|s| std::mem::take(&mut s.as_mut().expect("set above").used));
    let mut refs = Vec::with_capacity(named.len() + 1);
    let mut terms = Vec::with_capacity(named.len());
    for (i, &e) in named.iter().enumerate() {
        SHARED.with_borrow_mut(|s| s.as_mut().expect("set above").defining = Some(e));
        terms.push((format!("${}", i + 1), e.to_string()));
        refs.push(take_used());
    }
    SHARED.with_borrow_mut(|s| s.as_mut().expect("set above").defining = None);
    let printed = roots.iter().map(|r| r.to_string()).collect();
    refs.push(take_used());
    SHARED.with_borrow_mut(|s| *s = None);
    (SharedListing { terms, roots: printed }, refs)
}

/// Binding strength, for deciding where parentheses are needed.
#[derive(PartialEq, PartialOrd, Clone, Copy)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

fn prec(e: Expr) -> Prec {
    if shared_name(e).is_some() {
        return Prec::Atom;
    }
    match &*e.node() {
        Node::Add(_) => Prec::Sum,
        Node::Mul(_) => Prec::Product,
        Node::Num(Number::Rational(_, d)) if *d != 1 => Prec::Product,
        Node::Num(n) if n.is_negative() => Prec::Sum,
        Node::Pow(_) => Prec::Power,
        _ => Prec::Atom,
    }
}

fn write_at(f: &mut fmt::Formatter<'_>, e: Expr, min: Prec) -> fmt::Result {
    if prec(e) < min {
        write!(f, "({e})")
    } else {
        write!(f, "{e}")
    }
}

/// Writes a product of factors with positive exponents over those with
/// negative ones, with `coeff` in front.
fn write_product(f: &mut fmt::Formatter<'_>, coeff: Number, factors: &[Expr]) -> fmt::Result {
    let (mut num, mut den) = (Vec::new(), Vec::new());
    for &x in factors {
        match &*x.node() {
            Node::Pow([b, p]) if p.as_number().is_some_and(Number::is_negative) => den.push(b.pow(-*p)),
            _ => num.push(x),
        }
    }
    let (n, d) = match coeff {
        Number::Rational(n, d) => (Number::int(n), d),
        real => (real, 1),
    };
    let mut first = true;
    if !n.is_one() || num.is_empty() {
        write!(f, "{n}")?;
        first = false;
    }
    for x in num {
        if !first {
            f.write_str("*")?;
        }
        first = false;
        write_at(f, x, Prec::Power)?;
    }
    if d != 1 || !den.is_empty() {
        f.write_str("/")?;
        let mut parts: Vec<String> = den
            .iter()
            .map(|&x| {
                if prec(x) < Prec::Power {
                    format!("({x})")
                } else {
                    x.to_string()
                }
            })
            .collect();
        if d != 1 {
            parts.insert(0, d.to_string());
        }
        if parts.len() == 1 {
            f.write_str(&parts[0])?;
        } else {
            write!(f, "({})", parts.join("*"))?;
        }
    }
    Ok(())
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(name) = shared_name(*self) {
            return f.write_str(&name);
        }
        match &*self.node() {
            Node::Num(n) => write!(f, "{n}"),
            Node::Sym(s) => write!(f, "{s}"),
            Node::Add(xs) => {
                write!(f, "{}", xs[0])?;
                for &x in &xs[1..] {
                    let negative = split_coeff(x).0.is_negative();
                    f.write_str(if negative { " - " } else { " + " })?;
                    write_at(f, if negative { -x } else { x }, Prec::Product)?;
                }
                Ok(())
            }
            Node::Mul(_) => {
                let (c, rest) = split_coeff(*self);
                if c.is_negative() {
                    f.write_str("-")?;
                }
                let c = if c.is_negative() { -c } else { c };
                let rest_node = rest.node();
                let factors: &[Expr] = match &*rest_node {
                    Node::Mul(xs) => xs,
                    _ => std::slice::from_ref(&rest),
                };
                write_product(f, c, factors)
            }
            Node::Pow([b, e]) => {
                if e.as_number() == Some(Number::rational(1, 2)) {
                    return write!(f, "sqrt({b})");
                }
                if e.as_number().is_some_and(Number::is_negative) {
                    return write_product(f, Number::ONE, std::slice::from_ref(self));
                }
                write_at(f, *b, Prec::Atom)?;
                f.write_str("^")?;
                write_at(f, *e, Prec::Atom)
            }
            Node::Func(func, [a]) => write!(f, "{}({a})", func.name()),
            Node::Atan2([y, x]) => write!(f, "atan2({y}, {x})"),
            Node::Ext { f: g, partials, args } => {
                if partials.is_empty() {
                    write!(f, "{}(", g.name())?;
                } else {
                    let idx: Vec<String> = partials.iter().map(|i| (i + 1).to_string()).collect();
                    write!(f, "D{}_{}(", idx.join(""), g.name())?;
                }
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{a}")?;
                }
                f.write_str(")")
            }
        }
    }
}

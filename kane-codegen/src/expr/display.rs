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
    /// The numbers the model wrote as decimals, printed so (`9.81`, not
    /// `981/100`).
    decimals: FxHashSet<Number>,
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

/// `n` as the decimal the model wrote it as, if it wrote it so (either
/// sign); `None` outside a listing.
fn written_decimal(n: Number) -> Option<String> {
    let magnitude = if n.is_negative() { -n } else { n };
    let written = SHARED.with_borrow(|s| s.as_ref().is_some_and(|s| s.decimals.contains(&magnitude)));
    if written { n.as_decimal() } else { None }
}

/// Expressions printed with their shared subterms named once, so that the
/// text grows with the DAG and not with the expanded tree.
#[derive(Clone, Debug, Default)]
pub struct SharedListing {
    /// `(name, definition)`, each after the terms it refers to.
    pub terms: Vec<(String, String)>,
    /// The expressions, in terms of the names.
    pub roots: Vec<String>,
}

/// Prints `roots`, naming every compound subterm used more than once:
/// sums, products and powers that contain more than symbols and numbers
/// (`sin(q)` stays inline).
///
/// A shared term is named `$` and five hex digits of its structural hash
/// (a name no model can use), so its name depends on the term alone: an
/// edit to the model renames only the terms it changes, where numbering
/// them in order of use renamed every term after the first one changed.
/// Terms whose digits collide take `_2`, `_3`, ... in the order of their
/// full hashes. The terms are listed after the terms they refer to and
/// otherwise in order of name, which an edit does not reorder either.
///
/// `labels` are subterms named by the model (its intermediate variables):
/// each is a term under its own name, used or not, compound or not (a
/// label of a term as plain as a number, a symbol or a function of one,
/// or of a node labelled before, is listed after the others, by its value,
/// and not printed in its place). `decimals` are the numbers the
/// model wrote as decimals, printed as such.
pub fn shared_listing(roots: &[Expr], labels: &[(Expr, String)], decimals: &[Number]) -> SharedListing {
    let mut uses: FxHashMap<Expr, u32> = FxHashMap::default();
    let mut order = Vec::new();
    let mut seen = FxHashSet::default();
    let atomic = |e: Expr| matches!(&*e.node(), Node::Num(_) | Node::Sym(_));
    let mut label_of: FxHashMap<Expr, &str> = FxHashMap::default();
    let mut plain = Vec::new();
    for (e, name) in labels {
        if plain_label(*e) || label_of.contains_key(e) {
            plain.push((*e, name.as_str()));
        } else {
            label_of.insert(*e, name);
        }
    }
    // Iterative post-order, so that deep expressions cannot overflow the stack.
    let walked = roots.iter().chain(labels.iter().map(|(e, _)| e));
    let mut stack: Vec<(Expr, bool)> = walked.rev().map(|&r| (r, false)).collect();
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
        matches!(&*node, Node::Add(_) | Node::Mul(_) | Node::Pow(_)) && node.children().iter().any(|&c| !atomic(c))
    };
    let candidates: Vec<Expr> = order
        .into_iter()
        .filter(|&e| label_of.contains_key(&e) || (uses.get(&e).copied().unwrap_or(0) >= 2 && worth_naming(e)))
        .collect();
    let decimals: FxHashSet<Number> = decimals.iter().map(|&n| if n.is_negative() { -n } else { n }).collect();
    // The printer rewrites some nodes (negations, reciprocals) as it goes,
    // so a term used twice in the DAG may never be printed by name. A first
    // pass finds the terms the text really refers to; the second names only
    // those, and the labels.
    let (_, refs) = print_shared(roots, &stable_names(&candidates, &label_of), &[], &decimals);
    let index: FxHashMap<Expr, usize> = candidates.iter().enumerate().map(|(k, &c)| (c, k)).collect();
    let mut keep: FxHashSet<Expr> = FxHashSet::default();
    let mut todo: Vec<Expr> = refs.last().map(|r| r.iter().copied().collect()).unwrap_or_default();
    todo.extend(label_of.keys());
    while let Some(e) = todo.pop() {
        if keep.insert(e) {
            todo.extend(refs[index[&e]].iter().copied());
        }
    }
    let named: Vec<Expr> = candidates.into_iter().filter(|e| keep.contains(e)).collect();
    let names = stable_names(&named, &label_of);
    let (mut listing, refs) = print_shared(roots, &names, &plain, &decimals);
    let plain_terms = listing.terms.split_off(names.len());
    let mut terms = in_dependency_order(listing.terms, &names, &refs);
    terms.extend(plain_terms);
    listing.terms = terms;
    listing
}

/// Whether a labelled term is too plain to print by its label: a number, a
/// symbol, a function of one, or a number times one of those. A label
/// stands for its term wherever the term appears, and such a term is
/// often incidental: the knee's damper axis has the component
/// `sin(rotation)`, whose label once stood in the mediolateral constraint.
fn plain_label(e: Expr) -> bool {
    let leaf = |x: &Expr| matches!(&*x.node(), Node::Num(_) | Node::Sym(_));
    let plain = |x: &Expr| match &*x.node() {
        Node::Num(_) | Node::Sym(_) => true,
        Node::Func(_, [a]) => leaf(a),
        Node::Atan2(args) => args.iter().all(leaf),
        _ => false,
    };
    match &*e.node() {
        Node::Mul(f) => matches!(&f[..], [n, x] if matches!(&*n.node(), Node::Num(_)) && plain(x)),
        _ => plain(&e),
    }
}

/// Each term's name: its label, or `$` and the top five hex digits of its
/// structural hash, with `_2`, `_3`, ... for the terms that share the
/// digits (in the order of their full hashes, then of `named`).
fn stable_names(named: &[Expr], label_of: &FxHashMap<Expr, &str>) -> Vec<(Expr, String)> {
    // SplitMix64's finaliser, so that the leading digits mix every bit.
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let hashes: Vec<u64> = named.iter().map(|e| mix(e.structural_hash())).collect();
    let mut by_digits: FxHashMap<u64, Vec<usize>> = FxHashMap::default();
    for (k, (e, h)) in named.iter().zip(&hashes).enumerate() {
        if !label_of.contains_key(e) {
            by_digits.entry(h >> 44).or_default().push(k);
        }
    }
    let mut names: Vec<String> = named
        .iter()
        .map(|e| label_of.get(e).map_or_else(String::new, |l| l.to_string()))
        .collect();
    for (digits, mut group) in by_digits {
        group.sort_by_key(|&k| (hashes[k], k));
        for (n, k) in group.into_iter().enumerate() {
            names[k] = if n == 0 {
                format!("${digits:05x}")
            } else {
                format!("${digits:05x}_{}", n + 1)
            };
        }
    }
    named.iter().copied().zip(names).collect()
}

/// `terms` (one per `named`, `refs[k]` the named terms the k-th refers to)
/// with every term after those it refers to, and otherwise by name.
fn in_dependency_order(
    terms: Vec<(String, String)>,
    named: &[(Expr, String)],
    refs: &[FxHashSet<Expr>],
) -> Vec<(String, String)> {
    let index: FxHashMap<Expr, usize> = named.iter().enumerate().map(|(k, (e, _))| (*e, k)).collect();
    let mut waiting: Vec<usize> = refs[..named.len()].iter().map(FxHashSet::len).collect();
    let mut users: Vec<Vec<usize>> = vec![Vec::new(); named.len()];
    for (k, r) in refs[..named.len()].iter().enumerate() {
        for e in r {
            users[index[e]].push(k);
        }
    }
    let mut ready: std::collections::BTreeSet<(&str, usize)> = (0..named.len())
        .filter(|&k| waiting[k] == 0)
        .map(|k| (named[k].1.as_str(), k))
        .collect();
    let mut slots: Vec<Option<(String, String)>> = terms.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(slots.len());
    while let Some((_, k)) = ready.pop_first() {
        out.push(slots[k].take().expect("each term is ready once"));
        for &u in &users[k] {
            waiting[u] -= 1;
            if waiting[u] == 0 {
                ready.insert((named[u].1.as_str(), u));
            }
        }
    }
    out
}

/// Prints the terms `named`, then the `plain` labels and then `roots`;
/// also returns, per named term and last for the rest together, the terms
/// each text refers to.
fn print_shared(
    roots: &[Expr],
    named: &[(Expr, String)],
    plain: &[(Expr, &str)],
    decimals: &FxHashSet<Number>,
) -> (SharedListing, Vec<FxHashSet<Expr>>) {
    let names: FxHashMap<Expr, String> = named.iter().cloned().collect();
    SHARED.with_borrow_mut(|s| {
        *s = Some(Shared {
            names,
            defining: None,
            used: FxHashSet::default(),
            decimals: decimals.clone(),
        })
    });
    let take_used = || SHARED.with_borrow_mut(|s| std::mem::take(&mut s.as_mut().expect("set above").used));
    let mut refs = Vec::with_capacity(named.len() + 1);
    let mut terms = Vec::with_capacity(named.len() + plain.len());
    for (e, name) in named {
        SHARED.with_borrow_mut(|s| s.as_mut().expect("set above").defining = Some(*e));
        terms.push((name.clone(), e.to_string()));
        refs.push(take_used());
    }
    SHARED.with_borrow_mut(|s| s.as_mut().expect("set above").defining = None);
    terms.extend(plain.iter().map(|(e, name)| (name.to_string(), e.to_string())));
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
        Node::Num(n) if written_decimal(*n).is_some() => {
            if n.is_negative() {
                Prec::Sum
            } else {
                Prec::Atom
            }
        }
        Node::Num(Number::Rational(_, d)) if *d != 1 => Prec::Product,
        Node::Num(n) if n.is_negative() => Prec::Sum,
        Node::Pow(_) => Prec::Power,
        _ => Prec::Atom,
    }
}

/// A piece of an expression's text: printed as is, an expression, or an
/// expression in parentheses where it binds looser than `Prec`.
enum Piece {
    Text(String),
    Show(Expr),
    At(Expr, Prec),
}

fn text(s: impl Into<String>) -> Piece {
    Piece::Text(s.into())
}

/// A product of factors with positive exponents over those with negative
/// ones, with `coeff` in front.
fn product(coeff: Number, factors: &[Expr]) -> Vec<Piece> {
    let (mut num, mut den) = (Vec::new(), Vec::new());
    for &x in factors {
        match &*x.node() {
            Node::Pow([b, p]) if p.as_number().is_some_and(Number::is_negative) => den.push(b.pow(-*p)),
            _ => num.push(x),
        }
    }
    let written = written_decimal(coeff);
    let (n, d) = match coeff {
        Number::Rational(n, d) if written.is_none() => (Number::int(n), d),
        other => (other, 1),
    };
    let mut out = Vec::new();
    if !n.is_one() || num.is_empty() {
        out.push(text(written.unwrap_or_else(|| n.to_string())));
    }
    for x in num {
        if !out.is_empty() {
            out.push(text("*"));
        }
        out.push(Piece::At(x, Prec::Power));
    }
    if d != 1 || !den.is_empty() {
        out.push(text("/"));
        let mut parts: Vec<Piece> = den.into_iter().map(|x| Piece::At(x, Prec::Power)).collect();
        if d != 1 {
            parts.insert(0, text(d.to_string()));
        }
        let grouped = parts.len() > 1;
        if grouped {
            out.push(text("("));
        }
        for (k, part) in parts.into_iter().enumerate() {
            if k > 0 {
                out.push(text("*"));
            }
            out.push(part);
        }
        if grouped {
            out.push(text(")"));
        }
    }
    out
}

/// The pieces `e` prints as, one level down.
fn pieces(e: Expr) -> Vec<Piece> {
    if let Some(name) = shared_name(e) {
        return vec![text(name)];
    }
    match &*e.node() {
        Node::Num(n) => vec![text(written_decimal(*n).unwrap_or_else(|| n.to_string()))],
        Node::Sym(s) => vec![text(s.to_string())],
        Node::Add(xs) => {
            let mut out = vec![Piece::Show(xs[0])];
            for &x in &xs[1..] {
                let negative = split_coeff(x).0.is_negative();
                out.push(text(if negative { " - " } else { " + " }));
                out.push(Piece::At(if negative { -x } else { x }, Prec::Product));
            }
            out
        }
        Node::Mul(_) => {
            let (c, rest) = split_coeff(e);
            let mut out = Vec::new();
            if c.is_negative() {
                out.push(text("-"));
            }
            let c = if c.is_negative() { -c } else { c };
            let rest_node = rest.node();
            let factors: &[Expr] = match &*rest_node {
                Node::Mul(xs) => xs,
                _ => std::slice::from_ref(&rest),
            };
            out.extend(product(c, factors));
            out
        }
        Node::Pow([b, p]) => {
            if p.as_number() == Some(Number::rational(1, 2)) {
                return vec![text("sqrt("), Piece::Show(*b), text(")")];
            }
            if p.as_number().is_some_and(Number::is_negative) {
                return product(Number::ONE, std::slice::from_ref(&e));
            }
            vec![Piece::At(*b, Prec::Atom), text("^"), Piece::At(*p, Prec::Atom)]
        }
        Node::Func(func, [a]) => vec![text(format!("{}(", func.name())), Piece::Show(*a), text(")")],
        Node::Atan2([y, x]) => vec![text("atan2("), Piece::Show(*y), text(", "), Piece::Show(*x), text(")")],
        Node::Ext { f: g, partials, args } => {
            let head = if partials.is_empty() {
                format!("{}(", g.name())
            } else {
                let idx: Vec<String> = partials.iter().map(|i| (i + 1).to_string()).collect();
                format!("D{}_{}(", idx.join(""), g.name())
            };
            let mut out = vec![text(head)];
            for (i, &a) in args.iter().enumerate() {
                if i > 0 {
                    out.push(text(", "));
                }
                out.push(Piece::Show(a));
            }
            out.push(text(")"));
            out
        }
    }
}

impl fmt::Display for Expr {
    /// With an explicit stack of pieces, so that printing costs heap, not
    /// call stack, however deep the expression.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut stack = vec![Piece::Show(*self)];
        while let Some(piece) = stack.pop() {
            match piece {
                Piece::Text(s) => f.write_str(&s)?,
                Piece::At(e, min) if prec(e) < min => {
                    stack.extend([text(")"), Piece::Show(e), text("(")]);
                }
                Piece::At(e, _) | Piece::Show(e) => stack.extend(pieces(e).into_iter().rev()),
            }
        }
        Ok(())
    }
}

//! Human-readable printing, used by `kane eom`, doc comments and errors.

use super::build::split_coeff;
use super::{Expr, Node, Number};
use std::fmt;

/// Binding strength, for deciding where parentheses are needed.
#[derive(PartialEq, PartialOrd, Clone, Copy)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

fn prec(e: Expr) -> Prec {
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

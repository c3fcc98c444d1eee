//! Simplifying constructors: every expression is built through these, so
//! every interned node is in canonical form.
//!
//! The rules are local and cheap: sums and products are flattened, sorted
//! and have like terms (powers) collected; numbers fold exactly; identities
//! for 0 and 1 apply; odd and even functions absorb signs; and
//! `c·sin²x·R + c·cos²x·R` becomes `c·R` where both terms appear. Nothing
//! expands products of sums, which is what keeps large models from swelling.

use super::{Expr, ExtFn, Func, Node, Number};
use rustc_hash::FxHashMap;

/// Splits `e` into its numeric coefficient and the rest: `3·x·y` gives
/// `(3, x·y)`, a number `n` gives `(n, 1)`.
pub fn split_coeff(e: Expr) -> (Number, Expr) {
    match &*e.node() {
        Node::Num(n) => (*n, Expr::one()),
        Node::Mul(xs) => match xs[0].as_number() {
            Some(c) if xs.len() == 2 => (c, xs[1]),
            Some(c) => (c, Expr::intern(Node::Mul(xs[1..].into()))),
            None => (Number::ONE, e),
        },
        _ => (Number::ONE, e),
    }
}

/// `c · e` for a number `c`, without re-sorting `e`'s factors.
pub fn scale(c: Number, e: Expr) -> Expr {
    if c.is_zero() {
        return Expr::zero();
    }
    let (c0, rest) = split_coeff(e);
    let c = c * c0;
    if rest.is_one() {
        return Expr::num(c);
    }
    if c.is_one() {
        return rest;
    }
    match &*rest.node() {
        // Numbers distribute over sums, as in SymPy, so that `a - (a - b)`
        // cancels.
        Node::Add(ts) => add(ts.iter().map(|&t| scale(c, t))),
        Node::Mul(xs) => {
            let mut v = Vec::with_capacity(xs.len() + 1);
            v.push(Expr::num(c));
            v.extend_from_slice(xs);
            Expr::intern(Node::Mul(v.into()))
        }
        _ => Expr::intern(Node::Mul(Box::new([Expr::num(c), rest]))),
    }
}

/// True if `e` carries a negative numeric sign (`-3`, `-2·x`).
pub fn is_negated(e: Expr) -> bool {
    split_coeff(e).0.is_negative()
}

#[derive(Default)]
struct Terms {
    constant: Option<Number>,
    order: Vec<Expr>,
    coeffs: FxHashMap<Expr, Number>,
}

impl Terms {
    fn push(&mut self, e: Expr) {
        match &*e.node() {
            Node::Add(xs) => xs.iter().for_each(|&x| self.push(x)),
            Node::Num(n) => self.constant = Some(self.constant.map_or(*n, |c| c + *n)),
            _ => {
                let (c, rest) = split_coeff(e);
                self.push_scaled(c, rest);
            }
        }
    }

    fn push_scaled(&mut self, c: Number, rest: Expr) {
        match self.coeffs.get_mut(&rest) {
            Some(old) => *old = *old + c,
            None => {
                self.order.push(rest);
                self.coeffs.insert(rest, c);
            }
        }
    }

    /// Replaces pairs `c·sin²x·R + c·cos²x·R` by `c·R`. Returns true if it
    /// changed anything.
    fn pythagorean(&mut self) -> bool {
        let mut sines: FxHashMap<(Expr, Expr, Number), Expr> = FxHashMap::default();
        let mut pairs = Vec::new();
        for &rest in &self.order {
            let c = self.coeffs[&rest];
            if c.is_zero() {
                continue;
            }
            if let Some((x, other)) = squared_trig_factor(rest, Func::Sin) {
                sines.insert((x, other, c), rest);
            }
        }
        if sines.is_empty() {
            return false;
        }
        for &rest in &self.order {
            let c = self.coeffs[&rest];
            if let Some((x, other)) = squared_trig_factor(rest, Func::Cos)
                && let Some(sin_term) = sines.remove(&(x, other, c))
            {
                pairs.push((sin_term, rest, c, other));
            }
        }
        for &(s, k, c, other) in &pairs {
            *self.coeffs.get_mut(&s).expect("collected term") = Number::ZERO;
            *self.coeffs.get_mut(&k).expect("collected term") = Number::ZERO;
            // `other` may be a sum; pushing its scaled form keeps sums flat.
            self.push(scale(c, other));
        }
        !pairs.is_empty()
    }

    fn finish(mut self) -> Expr {
        while self.pythagorean() {}
        // Ordered by the terms without their coefficients, so that scaling a
        // sum never reorders it (which `primitive` relies on).
        let mut rests: Vec<Expr> = self
            .order
            .iter()
            .copied()
            .filter(|r| !self.coeffs[r].is_zero())
            .collect();
        rests.sort_by_key(|r| r.sort_key());
        let mut terms: Vec<Expr> = rests.iter().map(|&r| scale(self.coeffs[&r], r)).collect();
        if let Some(c) = self.constant.filter(|c| !c.is_zero()) {
            terms.insert(0, Expr::num(c));
        }
        match terms.len() {
            0 => Expr::num(match self.constant {
                Some(Number::Real(x)) => Number::Real(x),
                _ => Number::ZERO,
            }),
            1 => terms[0],
            _ => Expr::intern(Node::Add(terms.into())),
        }
    }
}

/// If `e` (a term without coefficient) has the factor `f(x)²`, returns `x`
/// and the product of the other factors.
fn squared_trig_factor(e: Expr, f: Func) -> Option<(Expr, Expr)> {
    let is_sq = |g: Expr| match &*g.node() {
        Node::Pow([b, p]) if p.as_number() == Some(Number::int(2)) => match &*b.node() {
            Node::Func(h, [x]) if *h == f => Some(*x),
            _ => None,
        },
        _ => None,
    };
    match &*e.node() {
        Node::Mul(xs) => xs.iter().enumerate().find_map(|(i, &g)| {
            let x = is_sq(g)?;
            let others: Vec<Expr> = xs
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, &y)| y)
                .collect();
            Some((x, mul(others)))
        }),
        _ => is_sq(e).map(|x| (x, Expr::one())),
    }
}

/// The canonical sum of `terms`.
pub fn add(terms: impl IntoIterator<Item = Expr>) -> Expr {
    let mut t = Terms::default();
    terms.into_iter().for_each(|e| t.push(e));
    t.finish()
}

fn gcd_i64(a: i64, b: i64) -> Option<i64> {
    let (mut a, mut b) = (a.checked_abs()?, b.checked_abs()?);
    while b != 0 {
        (a, b) = (b, a % b);
    }
    Some(a)
}

/// Splits a sum into its rational content and a primitive sum: one whose
/// first term (in canonical order) has a positive coefficient and whose
/// coefficients share no common factor. Products hold only primitive sums,
/// so `x·(2 + 2y)`, `2x·(1 + y)` and `-x·(-1 - y)` are one expression and
/// multiplication is associative. Sums with real coefficients are left
/// whole, since dividing them would round.
pub fn primitive(e: Expr) -> (Number, Expr) {
    let node = e.node();
    let Node::Add(terms) = &*node else {
        return (Number::ONE, e);
    };
    let mut num = 0i64;
    let mut den = 1i64;
    for &t in terms.iter() {
        let Number::Rational(n, d) = split_coeff(t).0 else {
            return (Number::ONE, e);
        };
        let (Some(g), Some(dg)) = (gcd_i64(num, n), gcd_i64(den, d)) else {
            return (Number::ONE, e);
        };
        num = g;
        match (den / dg).checked_mul(d) {
            Some(l) => den = l,
            None => return (Number::ONE, e),
        }
    }
    let mut content = Number::rational(num, den);
    if split_coeff(terms[0]).0.is_negative() {
        content = -content;
    }
    if content.is_one() || content.is_zero() {
        return (Number::ONE, e);
    }
    let inv = content.recip();
    (content, add(terms.iter().map(|&t| scale(inv, t))))
}

/// The canonical product of `factors`.
pub fn mul(factors: impl IntoIterator<Item = Expr>) -> Expr {
    let mut coeff = Number::ONE;
    let mut order: Vec<Expr> = Vec::new();
    let mut exps: FxHashMap<Expr, Vec<Expr>> = FxHashMap::default();
    let mut stack: Vec<Expr> = factors.into_iter().collect();
    stack.reverse();
    while let Some(f) = stack.pop() {
        match &*f.node() {
            Node::Mul(xs) => stack.extend(xs.iter().rev()),
            Node::Num(n) => coeff = coeff * *n,
            _ => {
                let (b, e) = match &*f.node() {
                    Node::Pow([b, e]) => (*b, *e),
                    Node::Add(_) => {
                        let (c, p) = primitive(f);
                        coeff = coeff * c;
                        (p, Expr::one())
                    }
                    _ => (f, Expr::one()),
                };
                exps.entry(b)
                    .or_insert_with(|| {
                        order.push(b);
                        Vec::new()
                    })
                    .push(e);
            }
        }
    }
    if coeff.is_zero() && matches!(coeff, Number::Rational(..)) {
        return Expr::zero();
    }
    let mut out = Vec::with_capacity(order.len() + 1);
    let mut redo = Vec::new();
    for b in order {
        let e = add(exps.remove(&b).expect("base collected"));
        let p = pow(b, e);
        match &*p.node() {
            Node::Num(n) => coeff = coeff * *n,
            Node::Mul(_) => redo.push(p),
            // A power that simplified onto another base (`(x²)^(1/2)·(x²)^(1/2)`
            // is `x²`) must meet that base's other powers.
            Node::Pow([pb, _]) if *pb != b => redo.push(p),
            // A sum that came back from a power (`sqrt(s)·sqrt(s)` is `s`)
            // must be primitive like every other sum in a product.
            Node::Add(_) if !primitive(p).0.is_one() => redo.push(p),
            _ if !matches!(&*p.node(), Node::Pow(_)) && p != b => redo.push(p),
            _ => out.push(p),
        }
    }
    if !redo.is_empty() {
        out.extend(redo);
        out.push(Expr::num(coeff));
        return mul(out);
    }
    out.sort_by_key(|f| f.sort_key());
    if out.is_empty() {
        return Expr::num(coeff);
    }
    if coeff.is_one() && out.len() == 1 {
        return out[0];
    }
    if out.len() == 1 {
        return scale(coeff, out[0]);
    }
    if !coeff.is_one() {
        out.insert(0, Expr::num(coeff));
    }
    Expr::intern(Node::Mul(out.into()))
}

/// `base ^ exp`, simplified.
pub fn pow(base: Expr, exp: Expr) -> Expr {
    if exp.is_zero() || base.is_one() {
        return Expr::one();
    }
    if exp.is_one() {
        return base;
    }
    let int_exp = exp.as_number().and_then(Number::as_integer);
    match (&*base.node(), exp.as_number()) {
        (Node::Num(b), Some(e)) => {
            if let Some(n) = int_exp {
                if !(b.is_zero() && n < 0) {
                    return Expr::num(b.powi(n));
                }
            } else if let (Number::Rational(..), Number::Rational(p, q)) = (*b, e) {
                if let Some(r) = u32::try_from(q).ok().and_then(|q| b.exact_root(q)) {
                    return Expr::num(r.powi(p));
                }
            } else {
                let v = b.to_f64().powf(e.to_f64());
                if v.is_finite() {
                    return Expr::real(v);
                }
            }
        }
        (Node::Num(b), None) if b.is_zero() => {}
        (Node::Pow([b, f]), _) if int_exp.is_some() => return pow(*b, mul([*f, exp])),
        (Node::Mul(xs), _) if int_exp.is_some() => return mul(xs.iter().map(|&x| pow(x, exp))),
        (Node::Add(_), _) if int_exp.is_some() => {
            let (c, p) = primitive(base);
            if !c.is_one() {
                return mul([Expr::num(c).pow(exp), p.pow(exp)]);
            }
        }
        _ => {}
    }
    Expr::intern(Node::Pow([base, exp]))
}

fn exact_value(f: Func, n: Number) -> Option<Number> {
    let zero = n.is_zero();
    match f {
        Func::Sin | Func::Tan | Func::Asin | Func::Atan if zero => Some(Number::ZERO),
        Func::Cos | Func::Exp if zero => Some(Number::ONE),
        Func::Ln | Func::Acos if n.is_one() => Some(Number::ZERO),
        Func::Abs => Some(if n.is_negative() { -n } else { n }),
        Func::Sign => Some(Number::int(if zero {
            0
        } else if n.is_negative() {
            -1
        } else {
            1
        })),
        _ => None,
    }
}

/// `f(a)`, simplified.
pub fn func(f: Func, a: Expr) -> Expr {
    if let Some(n) = a.as_number() {
        if let Some(v) = exact_value(f, n) {
            return Expr::num(v);
        }
        if let Number::Real(x) = n {
            let v = f.apply(x);
            if v.is_finite() {
                return Expr::real(v);
            }
        }
    }
    let odd = matches!(f, Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sign);
    let even = matches!(f, Func::Cos | Func::Abs);
    if (odd || even) && is_negated(a) {
        let inner = func(f, scale(Number::MINUS_ONE, a));
        return if odd { scale(Number::MINUS_ONE, inner) } else { inner };
    }
    match (f, &*a.node()) {
        (Func::Exp, Node::Func(Func::Ln, [x])) | (Func::Ln, Node::Func(Func::Exp, [x])) => return *x,
        (Func::Abs, Node::Func(Func::Abs, _)) | (Func::Sign, Node::Func(Func::Sign, _)) => return a,
        _ => {}
    }
    Expr::intern(Node::Func(f, [a]))
}

/// `atan2(y, x)`, simplified.
pub fn atan2(y: Expr, x: Expr) -> Expr {
    if let (Some(a), Some(b)) = (y.as_number(), x.as_number())
        && (matches!(a, Number::Real(_)) || matches!(b, Number::Real(_)))
    {
        return Expr::real(a.to_f64().atan2(b.to_f64()));
    }
    if y.is_zero() && x.as_number().is_some_and(|n| !n.is_negative() && !n.is_zero()) {
        return Expr::zero();
    }
    Expr::intern(Node::Atan2([y, x]))
}

/// A partial derivative of an external function (`partials` empty for its
/// value). Fails if the number of arguments or a partial index is wrong.
pub fn ext(f: ExtFn, partials: &[u8], args: &[Expr]) -> Result<Expr, crate::Error> {
    let arity = f.arity();
    if args.len() != arity {
        return Err(crate::Error::Arity {
            name: f.name(),
            expected: arity,
            found: args.len(),
        });
    }
    if let Some(&bad) = partials.iter().find(|&&i| i as usize >= arity) {
        return Err(crate::Error::Arity {
            name: f.name(),
            expected: arity,
            found: bad as usize + 1,
        });
    }
    let mut partials = partials.to_vec();
    partials.sort_unstable();
    Ok(Expr::intern(Node::Ext {
        f,
        partials: partials.into(),
        args: args.into(),
    }))
}

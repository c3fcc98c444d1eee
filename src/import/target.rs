//! `.kane` expressions, built by the translation and printed with only the
//! brackets their precedence needs (substituted intermediates would
//! otherwise pile up brackets).

/// A `.kane` expression.
#[derive(Clone, Debug, PartialEq)]
pub enum K {
    /// A number as written.
    Num(String),
    /// The zero vector (printed `0`, which `.kane` takes as one).
    Zero,
    /// A name.
    Name(String),
    /// A rate `q'`, only inside `kinematics`.
    Rate(String),
    /// A basis vector `F.x`.
    Axis(String, char),
    /// A call: `sin(q)`, `pos(P, O)`.
    Call(&'static str, Vec<K>),
    /// Unary minus.
    Neg(Box<K>),
    /// `+ - * / ^`.
    Bin(char, Box<K>, Box<K>),
}

impl K {
    /// `a op b`, with the zero vector dropped from sums and products.
    /// A term that starts with a minus is subtracted instead (`a + -b*c`
    /// is `a - b*c`).
    pub fn bin(op: char, a: K, b: K) -> K {
        match (op, &a, &b) {
            ('+', K::Zero, _) => b,
            ('+' | '-', _, K::Zero) => a,
            ('-', K::Zero, _) => K::negated(b),
            ('*', K::Zero, _) | ('*', _, K::Zero) | ('/', K::Zero, _) => K::Zero,
            ('+' | '-', _, _) => match b.without_sign() {
                Ok(positive) => K::Bin(if op == '+' { '-' } else { '+' }, Box::new(a), Box::new(positive)),
                Err(b) => K::Bin(op, Box::new(a), Box::new(b)),
            },
            _ => K::Bin(op, Box::new(a), Box::new(b)),
        }
    }

    /// `Ok(x)` when `self` is `-x` or a product whose first factor is
    /// `-y` (then `x` is the product with `y`); `Err(self)` otherwise.
    fn without_sign(self) -> Result<K, K> {
        match self {
            K::Neg(x) => Ok(*x),
            K::Bin(op @ ('*' | '/'), a, b) => match a.without_sign() {
                Ok(a) => Ok(K::Bin(op, Box::new(a), b)),
                Err(a) => Err(K::Bin(op, Box::new(a), b)),
            },
            other => Err(other),
        }
    }

    /// `-a`.
    pub fn negated(a: K) -> K {
        match a {
            K::Zero => K::Zero,
            a => K::Neg(Box::new(a)),
        }
    }

    /// Every name the expression refers to (frames of basis vectors
    /// included), for ordering statements after what they use.
    pub fn names(&self, out: &mut Vec<String>) {
        match self {
            K::Num(_) | K::Zero => {}
            K::Name(n) | K::Rate(n) | K::Axis(n, _) => out.push(n.clone()),
            K::Call(_, args) => args.iter().for_each(|a| a.names(out)),
            K::Neg(a) => a.names(out),
            K::Bin(_, a, b) => {
                a.names(out);
                b.names(out);
            }
        }
    }

    /// The number of nodes and the nesting depth.
    pub fn measure(&self) -> (u64, usize) {
        match self {
            K::Num(_) | K::Zero | K::Name(_) | K::Rate(_) | K::Axis(..) => (1, 1),
            K::Call(_, args) => args
                .iter()
                .map(K::measure)
                .fold((1, 1), |(n, d), (m, e)| (n + m, d.max(e + 1))),
            K::Neg(a) => {
                let (n, d) = a.measure();
                (n + 1, d + 1)
            }
            K::Bin(_, a, b) => {
                let ((n, d), (m, e)) = (a.measure(), b.measure());
                (n + m + 1, d.max(e) + 1)
            }
        }
    }

    fn level(&self) -> u8 {
        match self {
            K::Bin('+' | '-', ..) => 1,
            K::Bin('*' | '/', ..) => 2,
            K::Neg(_) => 3,
            K::Bin('^', ..) => 4,
            // A number with an exponent prints as it is; a negative one
            // cannot occur (minus is an operator).
            _ => 5,
        }
    }
}

impl std::fmt::Display for K {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            K::Num(n) => write!(f, "{n}"),
            K::Zero => write!(f, "0"),
            K::Name(n) => write!(f, "{n}"),
            K::Rate(n) => write!(f, "{n}'"),
            K::Axis(frame, axis) => write!(f, "{frame}.{axis}"),
            K::Call(name, args) => {
                write!(f, "{name}(")?;
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        write!(f, ", ")?;
                    }
                    write!(f, "{a}")?;
                }
                write!(f, ")")
            }
            K::Neg(a) => {
                write!(f, "-")?;
                // `--x` would read as one operator in neither language;
                // `-(a*b)` is kept as `-a*b`, the same value.
                bracket(f, a, a.level() < 2 || matches!(**a, K::Neg(_)))
            }
            K::Bin(op, a, b) => {
                let me = self.level();
                // `^` is right-associative, the others left: the operand on
                // the associative side may share the level.
                let (left_strict, right_strict) = if *op == '^' { (true, false) } else { (false, true) };
                bracket(f, a, a.level() < me || (left_strict && a.level() == me))?;
                match op {
                    '+' | '-' => write!(f, " {op} ")?,
                    _ => write!(f, "{op}")?,
                }
                let b_level = b.level();
                bracket(
                    f,
                    b,
                    b_level < me || (right_strict && b_level == me) || (b_level == 3 && *op != '^'),
                )
            }
        }
    }
}

fn bracket(f: &mut std::fmt::Formatter<'_>, e: &K, needed: bool) -> std::fmt::Result {
    if needed { write!(f, "({e})") } else { write!(f, "{e}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn n(s: &str) -> K {
        K::Name(s.into())
    }

    #[test]
    fn brackets_only_where_precedence_needs_them() {
        let sum = K::bin('-', n("LB"), K::bin('/', n("H"), K::Num("2".into())));
        assert_eq!(K::bin('/', sum.clone(), K::Num("2".into())).to_string(), "(LB - H/2)/2");
        assert_eq!(K::bin('-', n("a"), sum.clone()).to_string(), "a - (LB - H/2)");
        assert_eq!(K::bin('+', sum.clone(), n("a")).to_string(), "LB - H/2 + a");
        assert_eq!(K::bin('^', K::bin('^', n("a"), n("b")), n("c")).to_string(), "(a^b)^c");
        assert_eq!(K::bin('^', n("a"), K::bin('^', n("b"), n("c"))).to_string(), "a^b^c");
        assert_eq!(K::bin('^', K::negated(n("a")), n("b")).to_string(), "(-a)^b");
        assert_eq!(K::bin('*', n("a"), K::negated(n("b"))).to_string(), "a*(-b)");
        assert_eq!(K::bin('/', n("a"), K::bin('*', n("b"), n("c"))).to_string(), "a/(b*c)");
        assert_eq!(K::negated(K::negated(n("a"))).to_string(), "-(-a)");
        assert_eq!(K::negated(sum).to_string(), "-(LB - H/2)");
    }

    #[test]
    fn the_zero_vector_drops_out() {
        let v = K::Axis("N".into(), 'x');
        assert_eq!(K::bin('+', K::Zero, v.clone()), v);
        assert_eq!(K::bin('*', n("a"), K::Zero), K::Zero);
        assert_eq!(K::bin('-', K::Zero, v.clone()).to_string(), "-N.x");
    }

    #[test]
    fn a_negative_term_is_subtracted() {
        let minus_l = K::bin('/', K::negated(n("L")), K::Num("2".into()));
        let term = K::bin('*', minus_l, K::Axis("A".into(), 'y'));
        assert_eq!(K::bin('+', n("No"), term.clone()).to_string(), "No - L/2*A.y");
        assert_eq!(K::bin('-', n("No"), term).to_string(), "No + L/2*A.y");
        assert_eq!(
            K::bin('-', n("a"), K::negated(K::bin('+', n("b"), n("c")))).to_string(),
            "a + (b + c)"
        );
    }
}

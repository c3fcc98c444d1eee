//! AUTOLEV expressions as `.kane` expressions: names resolved, basis
//! vectors (`N1>` is `N.x`), AUTOLEV's kinematic vectors (`P_O_P>` is
//! `pos(P, O)`, `W_A_N>` is `omega(A)`), functions in `.kane`'s spelling,
//! and intermediates (`Z = ...`, `R> = ...`) substituted.

use super::Located;
use super::kinematics::Plan;
use super::lexer::Pos;
use super::names::{Names, Role};
use super::parser::Expr;
use super::target::K;
use kane_dsl::limits::{MAX_NESTING, MAX_NODES};
use std::cell::Cell;
use std::collections::HashMap;

/// What a rate `q'` becomes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Rates {
    /// `q'`, as written: inside `kinematics`.
    Kept,
    /// The speed it equals, or `dt(q)`: everywhere else.
    Replaced,
}

/// Everything an expression's names can mean at one point of the file.
#[derive(Default)]
pub struct Scope {
    /// The declared names.
    pub names: Names,
    /// The variables' reading.
    pub plan: Plan,
    /// Scalar intermediates by upper-case name, with their sizes.
    scalars: HashMap<String, (K, u64)>,
    /// Vector intermediates by upper-case name, with their sizes.
    vectors: HashMap<String, (K, u64)>,
    /// The nodes substituted so far: intermediates that use intermediates
    /// grow geometrically, and the output must stay within what `.kane`
    /// reads.
    substituted: Cell<u64>,
    /// The `.kane` speed a coordinate's rate is (upper-case coordinate).
    pub rate: HashMap<String, String>,
}

impl Scope {
    /// `e` in `.kane`, refused if its intermediates nest it deeper than
    /// `.kane` reads.
    pub fn expr(&self, e: &Expr, rates: Rates) -> Result<K, Located> {
        let k = self.build(e, rates)?;
        if k.measure().1 > MAX_NESTING {
            return Err(Located::new(
                e.pos(),
                format!("with its intermediates substituted, this nests deeper than {MAX_NESTING} levels"),
            ));
        }
        Ok(k)
    }

    /// Makes `upper` (a name, or a vector's name when `vector`) stand for
    /// `k` from here on.
    pub fn define(&mut self, upper: String, vector: bool, k: K) {
        let size = k.measure().0;
        let table = if vector { &mut self.vectors } else { &mut self.scalars };
        table.insert(upper, (k, size));
    }

    /// Whether `upper` is a scalar intermediate.
    pub fn is_intermediate(&self, upper: &str) -> bool {
        self.scalars.contains_key(upper)
    }

    /// A copy of an intermediate, counted against the limit on nodes.
    fn substitute(&self, (k, size): &(K, u64), pos: Pos) -> Result<K, Located> {
        let total = self.substituted.get() + size;
        if total > MAX_NODES {
            return Err(Located::syntax(
                pos,
                format!("substituting the intermediates passes {MAX_NODES} expression nodes, more than `.kane` reads"),
            ));
        }
        self.substituted.set(total);
        Ok(k.clone())
    }

    fn build(&self, e: &Expr, rates: Rates) -> Result<K, Located> {
        Ok(match e {
            Expr::Num(n, _) => K::Num(n.clone()),
            Expr::Name(n, primes, pos) => self.name(n, *primes, *pos, rates)?,
            Expr::Vector(n, pos) => self.vector(n, *pos)?,
            Expr::Call(f, args, pos) => self.call(f, args, *pos, rates)?,
            Expr::Index(n, _, pos) => return Err(Located::new(*pos, format!("`{n}[...]` has no value in `.kane`"))),
            Expr::Matrix(_, pos) => {
                return Err(Located::new(
                    *pos,
                    "a matrix is only translated as a frame's direction cosines",
                ));
            }
            Expr::Neg(a) => K::negated(self.build(a, rates)?),
            Expr::Bin(op, a, b) => K::bin(*op, self.build(a, rates)?, self.build(b, rates)?),
        })
    }

    fn name(&self, n: &str, primes: usize, pos: Pos, rates: Rates) -> Result<K, Located> {
        let up = n.to_ascii_uppercase();
        if primes == 0 {
            if let Some(k) = self.scalars.get(&up) {
                return self.substitute(k, pos);
            }
            return match self.names.get(n) {
                Some((k, r)) if r.is_scalar() => Ok(K::Name(k.to_owned())),
                Some((_, r)) => Err(Located::new(
                    pos,
                    format!("`{n}` is a {} where a value is wanted", what(r)),
                )),
                None if up == "T" => Ok(K::Name("t".into())),
                None if up == "PI" => Ok(K::Name("pi".into())),
                None => Err(Located::new(pos, format!("`{n}` is not declared"))),
            };
        }
        let Some((k, role)) = self.names.get(n) else {
            return Err(Located::new(pos, format!("`{n}` is not declared")));
        };
        let first = match role {
            Role::Coordinate if rates == Rates::Kept && primes == 1 => return Ok(K::Rate(k.to_owned())),
            Role::Coordinate => match self.rate_of(&up) {
                Some(u) => K::Name(u),
                None => K::Call("dt", vec![K::Name(k.to_owned())]),
            },
            Role::Speed | Role::Input if rates == Rates::Replaced => K::Call("dt", vec![K::Name(k.to_owned())]),
            _ => return Err(Located::new(pos, format!("`{n}'` is not a rate `.kane` has"))),
        };
        Ok((1..primes).fold(first, |e, _| K::Call("dt", vec![e])))
    }

    /// The speed a coordinate's rate is: its own, or `U` of `Q' = U`.
    fn rate_of(&self, upper: &str) -> Option<String> {
        self.rate
            .get(upper)
            .cloned()
            .or_else(|| self.plan.rate_of.get(upper).and_then(|u| self.names.kane(u)))
    }

    fn frame(&self, n: &str, pos: Pos) -> Result<String, Located> {
        match self.names.get(n) {
            Some((k, r)) if r.is_frame() => Ok(k.to_owned()),
            _ => Err(Located::new(pos, format!("`{n}` is not a frame or body"))),
        }
    }

    /// A frame written as a bare name: its upper-case and `.kane` names.
    pub fn frame_of(&self, e: &Expr) -> Result<(String, String), Located> {
        match e {
            Expr::Name(n, 0, p) => self.frame(n, *p).map(|k| (n.to_ascii_uppercase(), k)),
            other => Err(Located::new(other.pos(), "expected a frame's name")),
        }
    }

    /// A point written as a bare name: its `.kane` name.
    pub fn point_of(&self, e: &Expr) -> Result<String, Located> {
        match e {
            Expr::Name(n, 0, p) => self.point(n, *p),
            other => Err(Located::new(other.pos(), "expected a point's name")),
        }
    }

    /// The coordinate whose rate is the speed `u` (`.kane` names).
    pub fn coordinate_of(&self, u: &str) -> Option<String> {
        let own = self.rate.iter().find(|(_, s)| *s == u).map(|(q, _)| q.clone());
        let paired = || {
            self.plan
                .rate_of
                .iter()
                .find(|(_, s)| self.names.kane(s).as_deref() == Some(u))
                .map(|(q, _)| q.clone())
        };
        own.or_else(paired).and_then(|q| self.names.kane(&q))
    }

    /// A point's `.kane` name; a body stands for its mass centre.
    pub fn point(&self, n: &str, pos: Pos) -> Result<String, Located> {
        match self.names.get(n) {
            Some((k, r)) if r.is_point() => Ok(k.to_owned()),
            Some((k, Role::Body)) => Ok(format!("{k}o")),
            _ => Err(Located::new(pos, format!("`{n}` is not a point"))),
        }
    }

    fn is_newtonian(&self, n: &str) -> bool {
        self.names.role(n) == Some(Role::Newtonian)
    }

    fn vector(&self, n: &str, pos: Pos) -> Result<K, Located> {
        let up = n.to_ascii_uppercase();
        if up.chars().all(|c| c == '0' || c == '.') {
            return Ok(K::Zero);
        }
        if let Some(axis) = up.strip_suffix(['1', '2', '3'])
            && self.names.role(axis).is_some_and(Role::is_frame)
        {
            let c = match up.as_bytes()[up.len() - 1] {
                b'1' => 'x',
                b'2' => 'y',
                _ => 'z',
            };
            return Ok(K::Axis(self.frame(axis, pos)?, c));
        }
        if let Some(k) = self.vectors.get(&up) {
            return self.substitute(k, pos);
        }
        let split = |prefix: &str, a: fn(Role) -> bool, b: fn(Role) -> bool| {
            n.get(..prefix.len())
                .filter(|p| p.eq_ignore_ascii_case(prefix))
                .and_then(|_| self.names.split(&n[prefix.len()..], a, b))
        };
        if let Some((from, to)) = split("P_", Role::is_point, Role::is_point) {
            return Ok(K::Call(
                "pos",
                vec![K::Name(self.point(&to, pos)?), K::Name(self.point(&from, pos)?)],
            ));
        }
        for (prefix, f) in [("V_", "vel"), ("A_", "acc")] {
            if let Some((p, frame)) = split(prefix, Role::is_point, Role::is_frame) {
                if !self.is_newtonian(&frame) {
                    return Err(Located::new(
                        pos,
                        format!("`{n}>` is in `{frame}`; `.kane`'s `{f}` is in the Newtonian frame"),
                    ));
                }
                return Ok(K::Call(f, vec![K::Name(self.point(&p, pos)?)]));
            }
        }
        for (prefix, f) in [("W_", "omega"), ("ALF_", "alpha")] {
            if let Some((a, b)) = split(prefix, Role::is_frame, Role::is_frame) {
                let mut args = vec![K::Name(self.frame(&a, pos)?)];
                if !self.is_newtonian(&b) {
                    args.push(K::Name(self.frame(&b, pos)?));
                }
                return Ok(K::Call(f, args));
            }
        }
        Err(Located::new(pos, format!("`{n}>` is not a vector of this file")))
    }

    fn call(&self, f: &str, args: &[Expr], pos: Pos, rates: Rates) -> Result<K, Located> {
        let up = f.to_ascii_uppercase();
        let (name, arity): (&'static str, &[usize]) = match up.as_str() {
            "SIN" => ("sin", &[1]),
            "COS" => ("cos", &[1]),
            "TAN" => ("tan", &[1]),
            "ASIN" => ("asin", &[1]),
            "ACOS" => ("acos", &[1]),
            "ATAN" => ("atan", &[1]),
            "ATAN2" => ("atan2", &[2]),
            "EXP" => ("exp", &[1]),
            "LOG" | "LN" => ("ln", &[1]),
            "SQRT" => ("sqrt", &[1]),
            "ABS" => ("abs", &[1]),
            "SIGN" => ("sign", &[1]),
            "DOT" => ("dot", &[2]),
            "CROSS" => ("cross", &[2]),
            "MAG" => ("mag", &[1]),
            "UNITVEC" => ("unit", &[1]),
            "DT" => ("dt", &[1, 2]),
            // A `.kane` vector belongs to no frame: expressing it in one
            // changes nothing. EXPLICIT only undoes AUTOLEV's own Z
            // shorthand, which is never made here.
            "EXPRESS" => ("", &[2]),
            "EXPLICIT" => ("", &[1]),
            _ => {
                return Err(Located::new(
                    pos,
                    format!("AUTOLEV's `{f}(...)` has no `.kane` equivalent"),
                ));
            }
        };
        if !arity.contains(&args.len()) {
            let want: Vec<String> = arity.iter().map(usize::to_string).collect();
            return Err(Located::new(
                pos,
                format!("`{f}` takes {} argument(s), not {}", want.join(" or "), args.len()),
            ));
        }
        if name.is_empty() {
            return self.build(&args[0], rates);
        }
        let mut out = vec![self.build(&args[0], rates)?];
        if let Some(second) = args.get(1) {
            out.push(match (name, second) {
                ("dt", Expr::Name(n, 0, p)) => K::Name(self.frame(n, *p)?),
                _ => self.build(second, rates)?,
            });
        }
        Ok(K::Call(name, out))
    }
}

/// A role in words.
pub fn what(r: Role) -> &'static str {
    match r {
        Role::Constant => "constant",
        Role::Coordinate => "coordinate",
        Role::Speed => "speed",
        Role::Input => "input",
        Role::Newtonian => "Newtonian frame",
        Role::Frame => "frame",
        Role::Body => "body",
        Role::Point => "point",
        Role::Particle => "particle",
    }
}

#[cfg(test)]
mod tests {
    use super::super::{lexer::lex, parser::Cursor};
    use super::*;

    fn scope() -> Scope {
        let mut s = Scope::default();
        s.names.declare("N", None, Role::Newtonian).expect("new");
        s.names.declare("NO", Some("No"), Role::Point).expect("new");
        s.names.declare("A", None, Role::Body).expect("new");
        s.names.declare("AO", Some("Ao"), Role::Point).expect("new");
        s.names.declare("Q1", None, Role::Coordinate).expect("new");
        s.names.declare("U1", None, Role::Speed).expect("new");
        s.names.declare("Q2", None, Role::Coordinate).expect("new");
        s.names.declare("L", None, Role::Constant).expect("new");
        s.rate.insert("Q1".into(), "U1".into());
        s.define("LA".into(), false, K::bin('/', K::Name("L".into()), K::Num("2".into())));
        s
    }

    fn tr(s: &Scope, text: &str, rates: Rates) -> Result<String, Located> {
        let t = lex(text).expect("lexes");
        let e = Cursor::args(&t, Pos::default()).expr().expect("parses");
        s.expr(&e, rates).map(|k| k.to_string())
    }

    #[test]
    fn vectors_functions_and_intermediates() {
        let s = scope();
        let r = Rates::Replaced;
        assert_eq!(tr(&s, "2*la*a3> + 0>", r).as_deref(), Ok("2*(L/2)*A.z"));
        assert_eq!(
            tr(&s, "DOT(EXPRESS(V_AO_N>, A), A1>)", r).as_deref(),
            Ok("dot(vel(Ao), A.x)")
        );
        assert_eq!(
            tr(&s, "MAG(P_AO_NO>) - UNITVEC(W_A_N>)", r).as_deref(),
            Ok("mag(pos(No, Ao)) - unit(omega(A))")
        );
        assert_eq!(
            tr(&s, "DT(P_NO_AO>, N) + LOG(T)*N1>", r).as_deref(),
            Ok("dt(pos(Ao, No), N) + ln(t)*N.x")
        );
        assert_eq!(tr(&s, "EXPLICIT(SIN(PI*Q2))", r).as_deref(), Ok("sin(pi*Q2)"));
    }

    #[test]
    fn rates_are_speeds_outside_kinematics() {
        let s = scope();
        assert_eq!(tr(&s, "Q1' + Q2'", Rates::Replaced).as_deref(), Ok("U1 + dt(Q2)"));
        assert_eq!(tr(&s, "Q1''", Rates::Replaced).as_deref(), Ok("dt(U1)"));
        assert_eq!(tr(&s, "Q1' + Q2'", Rates::Kept).as_deref(), Ok("Q1' + Q2'"));
        assert!(tr(&s, "L'", Rates::Replaced).is_err());
    }

    #[test]
    fn what_has_no_equivalent_is_located() {
        let s = scope();
        let e = tr(&s, "1 + EVALUATE(Q1, 0)", Rates::Replaced).expect_err("no equivalent");
        assert_eq!((e.pos.col, e.message.contains("EVALUATE")), (5, true));
        let e = tr(&s, "X + 1", Rates::Replaced).expect_err("undeclared");
        assert!(e.message.contains("`X` is not declared"), "{}", e.message);
        let e = tr(&s, "SIN(1, 2)", Rates::Replaced).expect_err("arity");
        assert!(e.message.contains("takes 1 argument(s)"), "{}", e.message);
        assert!(tr(&s, "V_AO_A>", Rates::Replaced).is_err());
        assert!(tr(&s, "A", Rates::Replaced).is_err());
    }
}

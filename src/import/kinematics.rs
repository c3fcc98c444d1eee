//! Which of AUTOLEV's variables are coordinates, speeds, inputs or
//! intermediates, read from the whole file before translating it.
//!
//! AUTOLEV declares `MOTIONVARIABLES' Q{2}', U{2}'` without saying which
//! is which; the kinematical equations do (`Q1' = U1` makes `Q1` a
//! coordinate and `U1` a speed, `OMEGA = THETA'` makes `OMEGA` a speed).
//! A coordinate with no such equation (`Q{2}''`) gets a speed of its own
//! for its rate. `.kane` takes kinematics in one form, rates (`q' = ...`)
//! or speeds (`u = ...`): a speed equal to a bare rate is turned round to
//! join the rate form; other speed definitions beside rate equations are
//! not translated.

use super::lexer::Tok;
use super::parser::{Cursor, Expr, Kind, Stmt};
use std::collections::{HashMap, HashSet};

/// What a declared variable becomes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Var {
    /// A generalized coordinate.
    Coordinate,
    /// A generalized speed.
    Speed,
    /// A `.kane` input: a `SPECIFIED` or plain `VARIABLES` name that is
    /// never assigned.
    Input,
    /// A name given a value by assignment, substituted where it is used.
    Intermediate,
}

/// How a kinematical equation is translated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Equation {
    /// As written, `kinematics q' = ...` or `kinematics u = ...`.
    AsWritten,
    /// `U = Q'` written as `kinematics Q' = U`.
    TurnedRound(String),
    /// A speed definition beside rate equations, which `.kane` cannot mix.
    Mixed,
}

/// The reading of the whole file's variables.
#[derive(Default)]
pub struct Plan {
    /// Each declared variable (upper case) and what it becomes.
    pub vars: HashMap<String, Var>,
    /// The coordinates that get a speed for their rate, in upper case.
    pub own_speed: HashSet<String>,
    /// Whether the kinematics is written as speed definitions.
    pub speed_form: bool,
    /// The kinematical equations, by statement index.
    pub equations: HashMap<usize, Equation>,
    /// `Q -> U` where `Q' = U` (upper case): the rate of `Q` is `U`.
    pub rate_of: HashMap<String, String>,
}

/// The declarations and kinematical equations of `stmts`. Declaration
/// lists that do not parse are left for the translation to report.
pub fn plan(stmts: &[Stmt]) -> Plan {
    // (upper name, primes, from MOTIONVARIABLES, from SPECIFIED)
    let mut declared: Vec<(String, usize, bool, bool)> = Vec::new();
    for s in stmts {
        if let Kind::Command(word, toks) = &s.kind {
            let (motion, specified) = match word.as_str() {
                "MOTIONVARIABLES" | "MOTIONVARIABLE" => (true, false),
                "VARIABLES" | "VARIABLE" => (false, false),
                "SPECIFIED" => (false, true),
                _ => continue,
            };
            let skip = usize::from(toks.first().is_some_and(|t| t.tok == Tok::Sym('\'')));
            // Past `.kane`'s limit on names the translation stops anyway.
            if declared.len() as u64 > kane_dsl::limits::MAX_NODES {
                break;
            }
            if let Ok(ds) = Cursor::args(&toks[skip..], s.pos).declarations() {
                declared.extend(
                    ds.into_iter()
                        .map(|d| (d.name.to_ascii_uppercase(), d.primes, motion, specified)),
                );
            }
        }
    }
    let is_declared: HashSet<String> = declared.iter().map(|d| d.0.clone()).collect();
    let (mut rate_eqs, mut speed_eqs, mut assigned) = (Vec::new(), Vec::new(), HashSet::new());
    for (k, s) in stmts.iter().enumerate() {
        let Kind::Assign(lhs, rhs) = &s.kind else { continue };
        let up = lhs.name.to_ascii_uppercase();
        if lhs.vector || !lhs.index.is_empty() || !is_declared.contains(&up) {
            continue;
        }
        let mut rates = Vec::new();
        names(rhs, &mut rates);
        let rates: Vec<String> = rates
            .into_iter()
            .filter(|(n, p)| *p > 0 && is_declared.contains(n))
            .map(|(n, _)| n)
            .collect();
        match lhs.primes {
            1 => rate_eqs.push((k, up, rhs)),
            0 if !rates.is_empty() => speed_eqs.push((k, up, rhs, rates)),
            0 => {
                assigned.insert(up);
            }
            _ => {}
        }
    }
    let mut p = Plan {
        speed_form: rate_eqs.is_empty() && speed_eqs.iter().any(|e| bare_rate(e.2).is_none()),
        ..Plan::default()
    };
    for (k, q, rhs) in &rate_eqs {
        p.vars.insert(q.clone(), Var::Coordinate);
        p.equations.insert(*k, Equation::AsWritten);
        let mut used = Vec::new();
        names(rhs, &mut used);
        for (n, primes) in used {
            if primes == 0 && is_declared.contains(&n) && n != *q {
                p.vars.entry(n.clone()).or_insert(Var::Speed);
                if matches!(rhs, Expr::Name(..)) {
                    p.rate_of.insert(q.clone(), n);
                }
            }
        }
    }
    for (k, u, rhs, rates) in &speed_eqs {
        p.vars.insert(u.clone(), Var::Speed);
        for q in rates {
            p.vars.insert(q.clone(), Var::Coordinate);
        }
        let eq = match bare_rate(rhs) {
            Some(_) if p.speed_form => Equation::AsWritten,
            Some(q) => {
                p.rate_of.insert(q.clone(), u.clone());
                Equation::TurnedRound(q)
            }
            None if p.speed_form => Equation::AsWritten,
            None => Equation::Mixed,
        };
        p.equations.insert(*k, eq);
    }
    let defined: HashSet<String> = if p.speed_form {
        speed_eqs.iter().flat_map(|e| e.3.iter().cloned()).collect()
    } else {
        p.rate_of
            .keys()
            .cloned()
            .chain(rate_eqs.iter().map(|e| e.1.clone()))
            .collect()
    };
    for (name, primes, motion, specified) in &declared {
        let role = match p.vars.get(name) {
            Some(r) => *r,
            None if assigned.contains(name) => Var::Intermediate,
            None if *motion || (!*specified && *primes > 0) => Var::Coordinate,
            None => Var::Input,
        };
        p.vars.insert(name.clone(), role);
        if role == Var::Coordinate && !defined.contains(name) {
            p.own_speed.insert(name.clone());
        }
    }
    p
}

/// `Q` when `e` is `Q'` alone.
fn bare_rate(e: &Expr) -> Option<String> {
    match e {
        Expr::Name(n, 1, _) => Some(n.to_ascii_uppercase()),
        _ => None,
    }
}

/// Every name in `e` (upper case) with its `'` count.
pub fn names(e: &Expr, out: &mut Vec<(String, usize)>) {
    match e {
        Expr::Name(n, p, _) => out.push((n.to_ascii_uppercase(), *p)),
        Expr::Num(..) | Expr::Vector(..) => {}
        Expr::Call(_, args, _) | Expr::Index(_, args, _) => args.iter().for_each(|a| names(a, out)),
        Expr::Neg(a) => names(a, out),
        Expr::Bin(_, a, b) => {
            names(a, out);
            names(b, out);
        }
        Expr::Matrix(rows, _) => rows.iter().flatten().for_each(|a| names(a, out)),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{lexer::lex, parser::statements};
    use super::*;

    fn plan_of(s: &str) -> Plan {
        plan(&statements(s, &lex(s).expect("lexes")).expect("parses"))
    }

    #[test]
    fn rate_equations_name_coordinates_and_speeds() {
        let p = plan_of("MOTIONVARIABLES' Q{2}', U{2}'\nQ1' = U1\nQ2' = U2 - U1\n");
        assert_eq!(p.vars["Q1"], Var::Coordinate);
        assert_eq!(p.vars["U2"], Var::Speed);
        assert_eq!(p.rate_of.get("Q1").map(String::as_str), Some("U1"));
        assert_eq!(p.rate_of.get("Q2"), None);
        assert!(p.own_speed.is_empty() && !p.speed_form);
    }

    #[test]
    fn a_speed_equal_to_a_rate_is_turned_round() {
        let p = plan_of("MOTIONVARIABLES' THETA'', OMEGA'\nOMEGA = THETA'\n");
        assert_eq!(p.vars["THETA"], Var::Coordinate);
        assert_eq!(p.vars["OMEGA"], Var::Speed);
        assert_eq!(p.equations[&1], Equation::TurnedRound("THETA".into()));
        assert!(!p.speed_form);
    }

    #[test]
    fn general_speeds_keep_the_speed_form() {
        let p = plan_of("MOTIONVARIABLES' Q{2}', U{2}'\nU1 = Q1'\nU2 = Q1' + Q2'\n");
        assert!(p.speed_form);
        assert_eq!(p.equations[&2], Equation::AsWritten);
        let p = plan_of("MOTIONVARIABLES' Q{2}', U{2}'\nQ1' = U1\nU2 = Q1' + Q2'\n");
        assert_eq!(p.equations[&2], Equation::Mixed);
    }

    #[test]
    fn coordinates_without_equations_get_their_own_speed() {
        let p = plan_of("MOTIONVARIABLES' Q{2}''\nVARIABLES O, R'\nSPECIFIED S, F\nF = 2*T\n");
        assert!(p.own_speed.contains("Q1") && p.own_speed.contains("Q2") && p.own_speed.contains("R"));
        assert_eq!(p.vars["O"], Var::Input);
        assert_eq!(p.vars["S"], Var::Input);
        assert_eq!(p.vars["F"], Var::Intermediate);
    }
}

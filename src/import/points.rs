//! Positions and velocities: `P_O_P>` as `point` lines, `V_P_N>` as
//! `velocity`, and points AUTOLEV never positions put at the origin.

use super::Located;
use super::expr::Scope;
use super::lexer::Pos;
use super::output::{Output, needs};
use super::target::K;
use std::collections::{HashMap, HashSet};

/// The points declared and placed so far.
#[derive(Default)]
pub struct Points {
    /// Points placed (`.kane` names).
    placed: HashSet<String>,
    /// Points placed at the Newtonian origin for want of a position, with
    /// the item placing them: a position given later replaces it.
    at_origin: HashMap<String, usize>,
    /// Each placed point's base point.
    base: HashMap<String, String>,
    /// The declared points (upper case) and their statements.
    declared: Vec<(String, usize)>,
    /// Where each point (`.kane` name) is declared.
    keys: HashMap<String, usize>,
    /// `V_P_N>` statements, decided at the end: a zero velocity of a point
    /// left at the origin is what `.kane` derives anyway.
    velocities: Vec<(usize, String, K, String)>,
}

impl Points {
    /// Notes the point `upper` (`.kane` name `kane`) declared at `key`.
    pub fn declare(&mut self, upper: String, kane: String, key: usize) {
        self.declared.push((upper, key));
        self.keys.insert(kane, key);
    }

    /// Notes a point placed by its declaration (the Newtonian origin).
    pub fn fixed(&mut self, kane: String) {
        self.placed.insert(kane);
    }

    /// `P_FROM_TO> = r`: TO from FROM, or FROM from TO when TO is the one
    /// placed already.
    pub fn position(
        &mut self,
        out: &mut Output,
        s: &Scope,
        k: usize,
        (from, to): (&str, &str),
        r: K,
        pos: Pos,
    ) -> Result<(), Located> {
        let (f, t) = (s.point(from, pos)?, s.point(to, pos)?);
        // A point is free to be placed if it is not, or only at the origin
        // by default, and placing it from the other keeps positions a tree.
        let free = |p: &str, from: &str| {
            (!self.placed.contains(p) || self.at_origin.contains_key(p)) && !self.descends(from, p)
        };
        let (defined, base, offset) = if free(&t, &f) {
            if !self.placed.contains(&f) {
                self.place_at_origin(out, s, &f);
            }
            (t, f, r)
        } else if free(&f, &t) {
            (f, t, K::negated(r))
        } else {
            return Err(Located::new(pos, format!("`{t}` and `{from}` are both placed already")));
        };
        let value = K::bin('+', K::Name(base.clone()), offset);
        let mut used = needs(&[&value]);
        used.retain(|n| *n != defined);
        let line = format!("point {defined} = {value}");
        self.placed.insert(defined.clone());
        self.base.insert(defined.clone(), base);
        match self.at_origin.remove(&defined) {
            Some(item) => {
                out.items[item].lines = vec![line];
                out.items[item].needs = used;
            }
            None => {
                out.put(k, line, vec![defined], used);
            }
        }
        Ok(())
    }

    /// Whether `p` is `ancestor` or placed from it, through its bases.
    fn descends(&self, p: &str, ancestor: &str) -> bool {
        let mut at = p;
        // Each point has one base and positions form a tree, so this ends.
        loop {
            if at == ancestor {
                return true;
            }
            match self.base.get(at) {
                Some(b) => at = b,
                None => return false,
            }
        }
    }

    /// Puts a point that has no position of its own at the Newtonian
    /// origin, beside its declaration.
    fn place_at_origin(&mut self, out: &mut Output, s: &Scope, p: &str) {
        let Some(origin) = s.names.newtonian.as_ref().map(|n| format!("{n}o")) else {
            return;
        };
        let key = self.keys.get(p).copied().unwrap_or(0);
        self.placed.insert(p.to_owned());
        let item = out.put(
            key,
            format!("point {p} = {origin}  # no position in the AUTOLEV file: at the origin"),
            vec![p.to_owned()],
            vec![origin],
        );
        self.at_origin.insert(p.to_owned(), item);
    }

    /// `V_P_N> = v` at statement `k` (`text`), written at the end.
    pub fn velocity(&mut self, k: usize, p: String, v: K, text: String) {
        self.velocities.push((k, p, v, text));
    }

    /// Places the points never positioned and writes the velocities.
    pub fn finish(&mut self, out: &mut Output, s: &Scope) {
        for (up, _) in std::mem::take(&mut self.declared) {
            let p = s.names.kane(&up).expect("declared");
            if !self.placed.contains(&p) {
                self.place_at_origin(out, s, &p);
            }
        }
        for (k, p, v, text) in std::mem::take(&mut self.velocities) {
            if v == K::Zero && self.at_origin.contains_key(&p) {
                out.line(
                    k,
                    format!("# {text}: {p} is fixed in the Newtonian frame, as kane derives"),
                );
            } else {
                let mut used = needs(&[&v]);
                used.push(p.clone());
                out.put(k, format!("velocity {p} = {v}"), Vec::new(), used);
            }
        }
    }
}

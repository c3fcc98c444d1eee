//! Constraints: `DEPENDENT[i]` and `CONFIG[i]` as `constraint` lines and
//! `CONSTRAIN(DEPENDENT[...])` as `dependent`.

use super::Located;
use super::expr::{Rates, Scope};
use super::lexer::Pos;
use super::names::Role;
use super::output::{Output, needs};
use super::parser::{Expr, Lhs};
use super::target::K;
use std::collections::HashMap;

/// The constraints read so far.
#[derive(Default)]
pub struct Constraints {
    /// `DEPENDENT[i]` items by `i`, with where they are written.
    dependent: HashMap<u32, (usize, Pos)>,
    /// `CONFIG[i]` items by `i`.
    config: HashMap<u32, usize>,
    /// `CONSTRAIN(DEPENDENT[...])`: the speeds, where, and its statement.
    constrain: Option<(Vec<String>, Pos, usize)>,
}

impl Constraints {
    /// `DEPENDENT[i] = e` or `CONFIG[i] = e` at statement `k`.
    pub fn row(&mut self, out: &mut Output, s: &mut Scope, k: usize, lhs: &Lhs, rhs: &Expr) -> Result<(), Located> {
        let i = match lhs.index.as_slice() {
            [Expr::Num(n, p)] => n
                .parse::<u32>()
                .map_err(|_| Located::new(*p, "expected a whole-number index"))?,
            _ => return Err(Located::new(lhs.pos, "expected one whole-number index")),
        };
        let kind = match lhs.name.to_ascii_uppercase().as_str() {
            "DEPENDENT" => "dependent",
            "CONFIG" => "config",
            _ => return Err(Located::new(lhs.pos, format!("`{}[...]` is not translated", lhs.name))),
        };
        let v = s.expr(rhs, Rates::Replaced)?;
        let name = s.names.fresh(&format!("{kind}{i}"));
        let used = needs(&[&v]);
        let item = out.put(k, format!("constraint {name}: {v} = 0"), vec![name], used);
        if kind == "dependent" {
            self.dependent.insert(i, (item, lhs.pos));
        } else {
            self.config.insert(i, item);
        }
        Ok(())
    }

    /// `CONSTRAIN(DEPENDENT[u, q', ...])` at statement `k`.
    pub fn constrain(&mut self, s: &Scope, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let speeds = match args {
            [Expr::Index(n, speeds, _)] if n.eq_ignore_ascii_case("DEPENDENT") => speeds,
            _ => {
                return Err(Located::new(
                    pos,
                    "CONSTRAIN is translated as CONSTRAIN(DEPENDENT[speeds])",
                ));
            }
        };
        let mut out = Vec::new();
        for e in speeds {
            match s.expr(e, Rates::Replaced)? {
                K::Name(u) if s.names.get(&u).is_none_or(|(_, r)| r == Role::Speed) => out.push(u),
                _ => {
                    return Err(Located::new(
                        e.pos(),
                        "a dependent speed must be a speed or a coordinate's rate",
                    ));
                }
            }
        }
        self.constrain = Some((out, pos, k));
        Ok(())
    }

    /// Pairs `CONFIG[i]` with `DEPENDENT[i]` and writes the dependent
    /// states.
    pub fn finish(mut self, out: &mut Output, s: &Scope) {
        self.pair(out);
        self.dependent_states(out, s);
    }

    /// AUTOLEV's dynamics uses `DEPENDENT[i]`, the motion constraint, and
    /// `CONFIG[i]` only to make a start consistent; `.kane` takes the
    /// configuration constraint and differentiates it itself. By AUTOLEV's
    /// habit `DEPENDENT[i]` is `CONFIG[i]`'s derivative; keeping both would
    /// constrain one motion twice.
    fn pair(&mut self, out: &mut Output) {
        let mut pairs: Vec<(u32, usize, Pos)> = self
            .config
            .keys()
            .filter_map(|i| self.dependent.get(i).map(|(item, pos)| (*i, *item, *pos)))
            .collect();
        pairs.sort();
        for (i, item, pos) in pairs {
            let it = &mut out.items[item];
            it.lines[0] = format!("# {}  (CONFIG[{i}] stands for it)", it.lines[0]);
            it.defines.clear();
            it.needs.clear();
            self.dependent.remove(&i);
            out.warn(
                pos,
                format!(
                    "DEPENDENT[{i}] is taken to be the time derivative of CONFIG[{i}], \
                     which kane differentiates itself: only CONFIG[{i}] is kept"
                ),
            );
        }
    }

    fn dependent_states(&mut self, out: &mut Output, s: &Scope) {
        let Some((speeds, pos, key)) = self.constrain.take() else {
            return;
        };
        let rows = self.dependent.len() + self.config.len();
        if speeds.len() != rows {
            out.warn(
                pos,
                format!(
                    "not translated: CONSTRAIN names {} dependent speeds for {rows} constraints; \
                     kane chooses the dependent states itself",
                    speeds.len()
                ),
            );
            return;
        }
        // A configuration constraint also fixes a coordinate: the one
        // whose rate is the first dependent speeds.
        let mut states = Vec::new();
        for u in speeds.iter().take(self.config.len()) {
            match s.coordinate_of(u) {
                Some(q) => states.push(q),
                None => {
                    out.warn(
                        pos,
                        format!(
                            "not translated: no coordinate has the rate `{u}`; kane chooses the dependent states itself"
                        ),
                    );
                    return;
                }
            }
        }
        states.extend(speeds);
        // After the constraints, wherever CONSTRAIN stands.
        let mut used: Vec<String> = self
            .dependent
            .values()
            .map(|(i, _)| *i)
            .chain(self.config.values().copied())
            .flat_map(|i| out.items[i].defines.clone())
            .collect();
        used.extend(states.iter().cloned());
        out.put(key, format!("dependent {}", states.join(", ")), Vec::new(), used);
    }
}

//! Orientations: `SIMPROT`, `DIRCOS` and direction-cosine matrices as
//! `frame` lines, `W_A_B>` as `angular_velocity`, and frames left
//! unoriented.

use super::Located;
use super::expr::{Rates, Scope};
use super::lexer::Pos;
use super::names::Role;
use super::output::{Output, list, needs};
use super::parser::Expr;
use super::target::K;
use std::collections::HashMap;

/// The frames declared and oriented so far.
#[derive(Default)]
pub struct Frames {
    /// Each oriented frame's parent (upper case).
    parent: HashMap<String, String>,
    /// The declared frames (upper case) and their statements.
    declared: Vec<(String, usize)>,
}

impl Frames {
    /// Notes the frame `upper` declared at statement `key`.
    pub fn declare(&mut self, upper: String, key: usize) {
        self.declared.push((upper, key));
    }

    fn is_oriented(&self, s: &Scope, upper: &str) -> bool {
        self.parent.contains_key(upper) || s.names.role(upper) == Some(Role::Newtonian)
    }

    /// `frame CHILD = how`, the child and parent as (upper, `.kane`).
    fn orient(
        &mut self,
        out: &mut Output,
        k: usize,
        child: (String, String),
        parent: (String, String),
        how: String,
        used: &[&K],
    ) {
        let mut n = needs(used);
        n.push(parent.1.clone());
        out.put(k, format!("frame {} = {how}", child.1), vec![child.1], n);
        self.parent.insert(child.0, parent.0);
    }

    /// `SIMPROT(A, B, axis, angle)`: B in A, or A in B by minus the angle
    /// when B is the one already oriented.
    pub fn simprot(&mut self, out: &mut Output, s: &Scope, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let [a, b, axis, angle] = args else {
            return Err(Located::new(
                pos,
                "SIMPROT takes a frame, a frame, an axis and an angle",
            ));
        };
        let (a, b) = (s.frame_of(a)?, s.frame_of(b)?);
        let axis_k = match axis {
            Expr::Num(n, _) => basis(n).map(|c| K::Name(c.to_string())),
            Expr::Neg(inner) => match &**inner {
                Expr::Num(n, _) => basis(n).map(|c| K::negated(K::Axis(a.1.clone(), c))),
                _ => None,
            },
            _ => None,
        };
        let axis_k = match axis_k {
            Some(x) => x,
            None => s.expr(axis, Rates::Replaced)?,
        };
        let angle_k = s.expr(angle, Rates::Replaced)?;
        if !self.is_oriented(s, &b.0) {
            let how = format!("rotate({}, {axis_k}, {angle_k})", a.1);
            self.orient(out, k, b, a, how, &[&axis_k, &angle_k]);
        } else if !self.is_oriented(s, &a.0) {
            // B in A by +angle is A in B by -angle about the same axis.
            let axis_b = match &axis_k {
                K::Neg(x) => K::negated(rename_frame((**x).clone(), &b.1)),
                x => x.clone(),
            };
            let back = K::negated(angle_k.clone());
            let how = format!("rotate({}, {axis_b}, {back})", b.1);
            self.orient(out, k, a, b, how, &[&axis_b, &angle_k]);
        } else {
            return Err(Located::new(
                pos,
                format!("both `{}` and `{}` are oriented already", a.1, b.1),
            ));
        }
        Ok(())
    }

    /// `DIRCOS(A, B, BODYijk or SPACEijk, q1, q2, q3)`.
    pub fn dircos(&mut self, out: &mut Output, s: &Scope, k: usize, args: &[Expr], pos: Pos) -> Result<(), Located> {
        let [a, b, Expr::Name(seq, 0, spos), q1, q2, q3] = args else {
            return Err(Located::new(
                pos,
                "DIRCOS is translated as DIRCOS(A, B, BODYijk or SPACEijk, q1, q2, q3)",
            ));
        };
        let (a, b) = (s.frame_of(a)?, s.frame_of(b)?);
        let up = seq.to_ascii_uppercase();
        let (kind, digits) = if let Some(d) = up.strip_prefix("BODY") {
            ("body", d)
        } else if let Some(d) = up.strip_prefix("SPACE") {
            ("space", d)
        } else {
            return Err(Located::new(*spos, format!("`{seq}` is not BODYijk or SPACEijk")));
        };
        let axes: Option<String> = digits.chars().map(|c| basis(&c.to_string())).collect();
        let axes = axes
            .filter(|s| s.len() == 3 && s.as_bytes()[0] != s.as_bytes()[1] && s.as_bytes()[1] != s.as_bytes()[2])
            .ok_or_else(|| Located::new(*spos, format!("`{seq}` is not one of the 12 rotation sequences")))?;
        if self.is_oriented(s, &b.0) {
            return Err(Located::new(pos, format!("`{}` is oriented already", b.1)));
        }
        let r = Rates::Replaced;
        let qs = [s.expr(q1, r)?, s.expr(q2, r)?, s.expr(q3, r)?];
        let how = format!("{kind}_{axes}({}, {})", a.1, list(&qs));
        self.orient(out, k, b, a, how, &[&qs[0], &qs[1], &qs[2]]);
        Ok(())
    }

    /// `N_A = [...]`: A's direction cosines in N, row by row.
    pub fn direction_cosines(
        &mut self,
        out: &mut Output,
        s: &Scope,
        k: usize,
        (name, npos): (&str, Pos),
        rows: &[Vec<Expr>],
        pos: Pos,
    ) -> Result<(), Located> {
        let Some((a, b)) = s.names.split(name, Role::is_frame, Role::is_frame) else {
            return Err(Located::new(
                npos,
                "a matrix is translated only as direction cosines `N_A = [...]`",
            ));
        };
        if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
            return Err(Located::new(pos, "direction cosines are a 3 by 3 matrix"));
        }
        let a = s.frame_of(&Expr::Name(a, 0, pos))?;
        let b = s.frame_of(&Expr::Name(b, 0, pos))?;
        if self.is_oriented(s, &b.0) {
            return Err(Located::new(npos, format!("`{}` is oriented already", b.1)));
        }
        let cs: Vec<K> = rows
            .iter()
            .flatten()
            .map(|e| s.expr(e, Rates::Replaced))
            .collect::<Result<_, _>>()?;
        let how = format!("dcm({}, {})", a.1, list(&cs));
        let refs: Vec<&K> = cs.iter().collect();
        self.orient(out, k, b, a, how, &refs);
        Ok(())
    }

    /// `W_A_B> = w`: `.kane` gives a frame's angular velocity in its
    /// parent, so one of the two must be the other's parent.
    pub fn angular_velocity(
        &self,
        out: &mut Output,
        s: &Scope,
        k: usize,
        (a, b): (String, String),
        w: K,
        pos: Pos,
    ) -> Result<(), Located> {
        let (ua, ub) = (a.to_ascii_uppercase(), b.to_ascii_uppercase());
        let (child, w) = if self.parent.get(&ua) == Some(&ub) {
            (a, w)
        } else if self.parent.get(&ub) == Some(&ua) {
            (b, K::negated(w))
        } else {
            return Err(Located::new(
                pos,
                "an angular velocity between frames neither of which is oriented in the other",
            ));
        };
        let c = s.names.kane(&child).expect("a frame");
        let mut used = needs(&[&w]);
        used.push(c.clone());
        out.put(k, format!("angular_velocity {c} = {w}"), Vec::new(), used);
        Ok(())
    }

    /// Fixes the frames never oriented in the Newtonian frame.
    pub fn finish(&self, out: &mut Output, s: &Scope) {
        let Some(n) = &s.names.newtonian else { return };
        for (up, key) in &self.declared {
            if !self.is_oriented(s, up) {
                let f = s.names.kane(up).expect("declared");
                out.put(
                    *key,
                    format!("frame {f} = rotate({n}, z, 0)  # not oriented in the AUTOLEV file: fixed in {n}"),
                    vec![f],
                    vec![n.clone()],
                );
            }
        }
    }
}

/// `x`, `y` or `z` for AUTOLEV's axis number.
fn basis(n: &str) -> Option<char> {
    match n {
        "1" => Some('x'),
        "2" => Some('y'),
        "3" => Some('z'),
        _ => None,
    }
}

fn rename_frame(k: K, to: &str) -> K {
    match k {
        K::Axis(_, c) => K::Axis(to.to_owned(), c),
        other => other,
    }
}

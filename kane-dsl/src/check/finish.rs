//! Whole-model checks once every statement is read: kinematics for every
//! coordinate, constraint counts, dependent states, unused names.

use super::{Checker, Entity};
use crate::diag::Diagnostic;
use crate::model::*;
use crate::source::Span;

impl Checker {
    pub(super) fn finish(&mut self, default_name: &str) {
        self.model.name = match self.model_name.take() {
            Some((n, _)) => n,
            None => default_name.to_owned(),
        };
        if self.model.frames.is_empty() {
            let at = Span::new(self.root, 0..0);
            self.error(
                Diagnostic::error("no-newtonian", at, "the model has no Newtonian frame")
                    .label("expected `newtonian N` in this file")
                    .help("every model needs an inertial frame: `newtonian N`"),
            );
        }
        self.check_kinematics();
        self.check_counts();
        self.check_dependent();
        // With errors, an unused name is more likely an echo of one of them
        // (a skipped line's uses) than a real leftover.
        if !self.diags.iter().any(Diagnostic::is_error) {
            self.warn_unused();
        }
    }

    /// For counts that differ where a coordinate or speed was written
    /// `Q{2}`: AUTOLEV's `Q{2}` declares `Q1` and `Q2`, ours `Q2` alone.
    fn family_of_one_hint(&self) -> Option<String> {
        let (base, last) = self.family_of_one.as_ref()?;
        Some(format!(
            "`{base}{{{last}}}` declares only `{base}{last}`; for `{base}1` to `{base}{last}` (AUTOLEV's `{base}{{{last}}}`) write `{base}{{1:{last}}}`"
        ))
    }

    fn check_kinematics(&mut self) {
        let nq = self.model.coordinates.len();
        let nu = self.model.speeds.len();
        let kin = std::mem::take(&mut self.model.kinematics);
        if kin.is_empty() {
            // A refused declaration has its own error; a count off by it is a follow-on.
            if nq != nu && !self.states_refused {
                let (what, extra, span) = if nq > nu {
                    (
                        "coordinate",
                        &self.model.coordinates[nu],
                        self.model.coordinates[nu].span,
                    )
                } else {
                    ("speed", &self.model.speeds[nq], self.model.speeds[nq].span)
                };
                let name = extra.name.clone();
                let msg = if what == "coordinate" {
                    format!("coordinate `{name}` has no kinematical equation")
                } else {
                    format!("speed `{name}` is paired with no coordinate")
                };
                let help = self.family_of_one_hint().unwrap_or_else(|| {
                    "the default `q' = u` pairs coordinates and speeds in order; declare as many of each, or write `kinematics` equations".to_owned()
                });
                self.error(
                    Diagnostic::error("no-kinematics", span, msg)
                        .label(format!("{} but {}", count(nq, "coordinate"), count(nu, "speed")))
                        .help(help),
                );
            }
            return;
        }
        let rates = kin.iter().filter(|(k, _)| matches!(k, Kinematic::Rate(..))).count();
        if rates != 0 && rates != kin.len() {
            let span = kin
                .iter()
                .find(|(k, _)| matches!(k, Kinematic::Speed(..)))
                .map(|(_, s)| *s)
                .expect("a speed definition exists");
            self.error(
                Diagnostic::error("bad-kinematics", span, "kinematics mix `q' = ...` and `u = ...` forms")
                    .label("a speed definition")
                    .help("use one form for the whole model"),
            );
            self.model.kinematics = kin;
            return;
        }
        let mut seen: Vec<Option<Span>> = vec![None; if rates > 0 { nq } else { nu }];
        for (k, span) in &kin {
            let (i, what, name) = match k {
                Kinematic::Rate(i, _) => (*i, "coordinate", &self.model.coordinates[*i].name),
                Kinematic::Speed(i, _) => (*i, "speed", &self.model.speeds[*i].name),
            };
            if let Some(first) = seen[i] {
                let d = Diagnostic::error(
                    "duplicate",
                    *span,
                    format!("{what} `{name}` has two kinematical equations"),
                )
                .label("again here")
                .also(first, "first here");
                self.error(d);
            } else {
                seen[i] = Some(*span);
            }
        }
        if rates > 0 {
            for (i, s) in seen.iter().enumerate() {
                if s.is_none() {
                    let c = &self.model.coordinates[i];
                    let d = Diagnostic::error(
                        "no-kinematics",
                        c.span,
                        format!("coordinate `{}` has no kinematical equation", c.name),
                    )
                    .label("declared here")
                    .help(format!("add `kinematics {}' = ...`", c.name));
                    self.error(d);
                }
            }
        } else {
            if nq != nu {
                let span = kin[0].1;
                self.error(
                    Diagnostic::error(
                        "no-kinematics",
                        span,
                        format!("{} defined for {}", count(nu, "speed"), count(nq, "coordinate")),
                    )
                    .label("speed definitions")
                    .help("defining speeds from rates needs as many speeds as coordinates"),
                );
            }
            for (i, s) in seen.iter().enumerate() {
                if s.is_none() {
                    let u = &self.model.speeds[i];
                    let d = Diagnostic::error("no-kinematics", u.span, format!("speed `{}` has no definition", u.name))
                        .label("declared here")
                        .help(format!(
                            "add `kinematics {} = ...` in terms of coordinate rates",
                            u.name
                        ));
                    self.error(d);
                }
            }
        }
        self.model.kinematics = kin;
    }

    fn check_counts(&mut self) {
        let nu = self.model.speeds.len();
        let rows: Vec<(String, Span)> = self
            .model
            .constraints
            .iter()
            .map(|c| (c.name.clone(), c.span))
            .chain(self.model.prescribed.iter().map(|p| (p.name.clone(), p.span)))
            .collect();
        if rows.len() > nu {
            let (name, span) = &rows[nu];
            self.error(
                Diagnostic::error(
                    "too-many-constraints",
                    *span,
                    format!("{} but only {}", count(rows.len(), "constraint"), count(nu, "speed")),
                )
                .label(format!("`{name}` is one too many"))
                .help("each constraint removes a degree of freedom; there can be no more constraints than speeds"),
            );
        }
    }

    fn check_dependent(&mut self) {
        // Constraints that failed to check would make the counts misleading.
        if self.model.dependent.is_empty() || self.diags.iter().any(Diagnostic::is_error) {
            return;
        }
        let n_config = self
            .model
            .constraints
            .iter()
            .filter(|c| c.kind == ConstraintKind::Configuration)
            .count()
            + self.model.prescribed.len();
        let n_rows = self.model.constraints.len() + self.model.prescribed.len();
        let dq = self
            .model
            .dependent
            .iter()
            .filter(|s| matches!(s, State::Coordinate(_)))
            .count();
        let du = self.model.dependent.len() - dq;
        let span = self
            .model
            .constraints
            .first()
            .map(|c| c.span)
            .unwrap_or(Span::new(self.root, 0..0));
        if dq != n_config || du != n_rows {
            self.error(
                Diagnostic::error("dependent-count", span, format!(
                    "{dq} dependent coordinates and {du} dependent speeds, for {n_config} configuration constraints and {n_rows} constraints in all"
                ))
                .label("the constraints")
                .help("declare one dependent coordinate per configuration constraint and one dependent speed per constraint (a configuration constraint also fixes a speed)"),
            );
        }
    }

    fn warn_unused(&mut self) {
        let mut unused: Vec<(Span, String, &'static str)> = self
            .names
            .iter()
            .filter(|(_, d)| !d.used)
            .filter_map(|(name, d)| {
                let what = match d.entity {
                    Entity::Constant(_) => "constant",
                    Entity::Input(_) => "input",
                    Entity::External(_) => "external function",
                    Entity::Frame(_) => "frame",
                    Entity::Point(_) => "point",
                    Entity::Let(_) => "intermediate variable",
                    _ => return None,
                };
                Some((d.span, name.clone(), what))
            })
            .collect();
        unused.sort_by_key(|(s, n, _)| (s.file, s.start, n.len(), n.clone()));
        // Members of one family share their declaration: one warning each.
        let mut k = 0;
        while k < unused.len() {
            let (span, ref name, what) = unused[k];
            let same = unused[k..].iter().take_while(|u| u.0 == span).count();
            let message = if same == 1 {
                format!("{what} `{name}` is never used")
            } else {
                format!(
                    "{same} {what}s, `{name}` to `{}`, are never used",
                    unused[k + same - 1].1
                )
            };
            self.diags.push(
                Diagnostic::warning("unused", span, message)
                    .label("declared here")
                    .help("remove it, or use it"),
            );
            k += same;
        }
    }
}

/// `1 speed`, `2 speeds`.
fn count(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

//! The readable equations listing (`kane eom`).
//!
//! Subterms used more than once are printed once, as `$3fa2c = ...`, and
//! by name afterwards (the model's intermediate variables by their own
//! names, `let z = ...`): printed as trees, the equations of a 16-link
//! chain run to gigabytes, while the DAG they share is small. Entries are
//! indexed from 0, as the generated code indexes them (`M[2,1]` is
//! `m[(2, 1)]`).

use super::kane::{ConstraintKind, Equations};
use crate::expr::{Expr, shared_listing};
use std::fmt;

impl fmt::Display for Equations {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.speeds.len();
        let mut roots: Vec<Expr> = self.kinematics.clone();
        roots.extend(&self.fr);
        roots.extend(&self.fr_star);
        for (r, row) in self.mass_matrix.iter().enumerate() {
            roots.extend(&row[r..]);
        }
        roots.extend(&self.forcing);
        for k in 0..self.constraints.len() {
            roots.push(self.constraints[k].expr);
            roots.extend(&self.constraint_matrix[k]);
            roots.push(self.constraint_bias[k]);
            roots.push(self.constraint_rhs[k]);
        }
        let listing = shared_listing(&roots, &self.labels, &self.decimals);
        let mut text = listing.roots.iter();
        let mut next = || text.next().expect("one string per root").as_str();

        let names = |xs: &[crate::Symbol]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ");
        writeln!(f, "coordinates: {}", names(&self.coordinates))?;
        writeln!(f, "speeds: {}", names(&self.speeds))?;
        if !listing.terms.is_empty() {
            writeln!(f, "\nshared terms:")?;
            for (name, def) in &listing.terms {
                // The model's own names are its `let` statements.
                let kind = if name.starts_with('$') { "" } else { "let " };
                writeln!(f, "  {kind}{name} = {def}")?;
            }
        }
        writeln!(f, "\nkinematical differential equations:")?;
        for q in &self.coordinates {
            writeln!(f, "  {q}' = {}", next())?;
        }
        writeln!(f, "\nKane's equations, F_r + F_r* = 0:")?;
        let fr: Vec<&str> = (0..n).map(|_| next()).collect();
        let fr_star: Vec<&str> = (0..n).map(|_| next()).collect();
        for r in 0..n {
            writeln!(f, "  F[{r}] = {}\n  F*[{r}] = {}", fr[r], fr_star[r])?;
        }
        writeln!(f, "\nmass matrix M (M u' = f + A^T lambda), upper triangle:")?;
        let mut any = false;
        for (r, row) in self.mass_matrix.iter().enumerate() {
            for (s, e) in row.iter().enumerate().skip(r) {
                let t = next();
                if !e.is_zero() {
                    writeln!(f, "  M[{r},{s}] = {t}")?;
                    any = true;
                }
            }
        }
        if !any {
            writeln!(f, "  (every entry is zero: the model has no mass that moves)")?;
        }
        writeln!(f, "\nforcing f:")?;
        for r in 0..n {
            writeln!(f, "  f[{r}] = {}", next())?;
        }
        if !self.constraints.is_empty() {
            writeln!(f, "\nconstraints (A u + b = 0, A u' = c), multiplier per row:")?;
            for (k, c) in self.constraints.iter().enumerate() {
                let kind = match c.kind {
                    ConstraintKind::Motion => "motion",
                    ConstraintKind::Configuration => "configuration",
                };
                writeln!(f, "  {} ({kind}): {} = 0", c.multiplier, next())?;
                for (s, e) in self.constraint_matrix[k].iter().enumerate() {
                    let t = next();
                    if !e.is_zero() {
                        writeln!(f, "    A[{k},{s}] = {t}")?;
                    }
                }
                writeln!(f, "    b[{k}] = {}", next())?;
                writeln!(f, "    c[{k}] = {}", next())?;
            }
        }
        Ok(())
    }
}

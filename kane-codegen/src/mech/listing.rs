//! The readable equations listing (`kane eom`).

use super::kane::{ConstraintKind, Equations};
use std::fmt;

impl fmt::Display for Equations {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names = |xs: &[crate::Symbol]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ");
        writeln!(f, "coordinates: {}", names(&self.coordinates))?;
        writeln!(f, "speeds: {}", names(&self.speeds))?;
        writeln!(f, "\nkinematical differential equations:")?;
        for (q, k) in self.coordinates.iter().zip(&self.kinematics) {
            writeln!(f, "  {q}' = {k}")?;
        }
        writeln!(f, "\nKane's equations, F_r + F_r* = 0:")?;
        for (r, (a, b)) in self.fr.iter().zip(&self.fr_star).enumerate() {
            writeln!(f, "  F{0} = {a}\n  F{0}* = {b}", r + 1)?;
        }
        writeln!(f, "\nmass matrix M (M u' = f + A^T lambda), upper triangle:")?;
        for (r, row) in self.mass_matrix.iter().enumerate() {
            for (s, e) in row.iter().enumerate().skip(r) {
                if !e.is_zero() {
                    writeln!(f, "  M[{},{}] = {e}", r + 1, s + 1)?;
                }
            }
        }
        writeln!(f, "\nforcing f:")?;
        for (r, e) in self.forcing.iter().enumerate() {
            writeln!(f, "  f[{}] = {e}", r + 1)?;
        }
        if !self.constraints.is_empty() {
            writeln!(f, "\nconstraints (A u + b = 0, A u' = c), multiplier per row:")?;
            for (k, c) in self.constraints.iter().enumerate() {
                let kind = match c.kind {
                    ConstraintKind::Motion => "motion",
                    ConstraintKind::Configuration => "configuration",
                };
                writeln!(f, "  {} ({kind}): {} = 0", c.multiplier, c.expr)?;
                for (s, e) in self.constraint_matrix[k].iter().enumerate() {
                    if !e.is_zero() {
                        writeln!(f, "    A[{},{}] = {e}", k + 1, s + 1)?;
                    }
                }
                writeln!(f, "    b[{}] = {}", k + 1, self.constraint_bias[k])?;
                writeln!(f, "    c[{}] = {}", k + 1, self.constraint_rhs[k])?;
            }
        }
        Ok(())
    }
}

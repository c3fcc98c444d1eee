//! Positions and orientations are functions of the coordinates, time and
//! constants: the engine differentiates them in time, and a speed, a rate,
//! an input or a velocity inside one has no place there (an input has no
//! derivative at all). Reported where it is written, not later in the
//! derivation.

use super::Checker;
use crate::diag::Diagnostic;
use crate::model::{Expr, ExprKind, Orientation, Quantity, Whole};

/// What in an expression is not configuration: its span and a description.
pub(super) fn motion(c: &Checker, e: &Expr) -> Option<(crate::Span, String)> {
    let here = |what: String| Some((e.span, what));
    match &e.kind {
        ExprKind::Quantity(Quantity::Speed(i)) => here(format!("`{}` is a speed", c.model.speeds[*i].name)),
        ExprKind::Quantity(Quantity::Input(i)) => here(format!("`{}` is an input", c.model.inputs[*i].name)),
        ExprKind::Rate(i) => here(format!("`{}'` is a rate", c.model.coordinates[*i].name)),
        ExprKind::Vel(_) | ExprKind::Acc(_) | ExprKind::Omega(..) | ExprKind::Alpha(..) => {
            here("this is a velocity or an acceleration".to_owned())
        }
        ExprKind::Whole(w) if *w != Whole::PotentialEnergy => here(format!("`{}` depends on velocities", w.call())),
        ExprKind::Whole(_) => None,
        ExprKind::Let(i) => {
            let why = c.lets[*i].moving.as_ref()?;
            here(format!("{why}, in `{}`", c.model.lets[*i].name))
        }
        ExprKind::Num(_) | ExprKind::Pi | ExprKind::Time | ExprKind::Quantity(_) => None,
        ExprKind::Basis(..) | ExprKind::Pos(..) => None,
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dt(a, _) | ExprKind::Dimensioned(a, _) => {
            motion(c, a)
        }
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => motion(c, a).or_else(|| motion(c, b)),
        ExprKind::Chain(a, rest) => motion(c, a).or_else(|| rest.iter().find_map(|(_, x)| motion(c, x))),
        ExprKind::Builtin(_, args) | ExprKind::External(_, args) => args.iter().find_map(|x| motion(c, x)),
    }
}

impl Checker {
    /// Reports the first part of `e`, part of `what` (`the position of P`),
    /// that is not configuration; true when there is none.
    pub(super) fn configuration(&mut self, e: &Expr, what: &str) -> bool {
        let Some((span, why)) = motion(self, e) else {
            return true;
        };
        self.error(
            Diagnostic::error("not-configuration", span, format!("{what} depends on motion: {why}"))
                .label("not a coordinate, constant or time")
                .help(
                    "positions and orientations are functions of coordinates, time and constants; \
                     speeds enter through the kinematical equations, inputs through loads",
                ),
        );
        false
    }

    /// [`configuration`](Self::configuration) for every angle or entry of an orientation.
    pub(super) fn configuration_of(&mut self, o: &Orientation, what: &str) -> bool {
        match o {
            Orientation::Newtonian => true,
            Orientation::Simple { axis, angle, .. } => {
                self.configuration(axis, what) && self.configuration(angle, what)
            }
            Orientation::Sequence { angles, .. } => angles.iter().all(|a| self.configuration(a, what)),
            Orientation::Dcm { dcm, .. } => dcm.iter().all(|a| self.configuration(a, what)),
        }
    }
}

//! The engine differentiates constraints, given velocities and angular
//! velocities, and kinematical equations in time (to the acceleration
//! level), and an input has no time derivative: it is held between steps.
//! An input inside one is refused where it is written, not reported
//! later at `newtonian N` while the equations are formed.

use super::Checker;
use crate::Span;
use crate::diag::Diagnostic;
use crate::model::{Expr, ExprKind, Quantity};

/// The first input in an expression, lets included: its span and a
/// description.
pub(super) fn input(c: &Checker, e: &Expr) -> Option<(Span, String)> {
    let here = |what: String| Some((e.span, what));
    match &e.kind {
        ExprKind::Quantity(Quantity::Input(i)) => here(format!("`{}` is an input", c.model.inputs[*i].name)),
        ExprKind::Let(i) => {
            let why = c.lets[*i].input.as_ref()?;
            here(format!("{why}, in `{}`", c.model.lets[*i].name))
        }
        ExprKind::Neg(a) | ExprKind::Mag(a) | ExprKind::Unit(a) | ExprKind::Dt(a, _) | ExprKind::Dimensioned(a, _) => {
            input(c, a)
        }
        ExprKind::Pow(a, b) | ExprKind::Dot(a, b) | ExprKind::Cross(a, b) => input(c, a).or_else(|| input(c, b)),
        ExprKind::Chain(a, rest) => input(c, a).or_else(|| rest.iter().find_map(|(_, x)| input(c, x))),
        ExprKind::Builtin(_, args) | ExprKind::External(_, args) => args.iter().find_map(|x| input(c, x)),
        _ => None,
    }
}

impl Checker {
    /// Reports an input inside `e`, which is `what` (`a constraint`). The
    /// statement is kept, so that no count it is part of (kinematical
    /// equations, dependent states) reports a follow-on error.
    pub(super) fn refuse_inputs(&mut self, e: &Expr, what: &str) {
        let Some((span, why)) = input(self, e) else {
            return;
        };
        self.error(
            Diagnostic::error(
                "input-derivative",
                span,
                format!("{what} cannot depend on an input: {why}"),
            )
            .label("an input has no time derivative")
            .help(
                "constraints, velocities, angular velocities and kinematical equations are differentiated \
                     in time, and an input is held between steps; an input acts through a force or torque, \
                     and a motion given in time is `prescribe name: q = f(t)`",
            ),
        );
    }
}

//! A built model's functions as tapes: the kinematical equations, `M` and
//! `f`, the constraints at each level, the position constraints with their
//! Jacobian, the outputs, the energy and the regularity checks of `W`,
//! each CSE'd from the same expressions as the generated module's function
//! of the same name.

use super::Tape;
use crate::Error;
use crate::cse::Program;
use crate::diff::diff;
use crate::emit::holonomic;
use crate::expr::{Expr, Symbol};
use crate::model::Built;
use std::ops::Range;

/// Where each kind of symbol sits in a tape's inputs: time, then the
/// constants, coordinates, speeds, inputs and speeds' rates.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Time's slot.
    pub t: usize,
    /// The constants' slots, in the order of [`Built::constants`].
    pub constants: Range<usize>,
    /// The coordinates' slots.
    pub q: Range<usize>,
    /// The speeds' slots.
    pub u: Range<usize>,
    /// The inputs' slots.
    pub r: Range<usize>,
    /// The speeds' rates' slots (read by outputs only).
    pub udot: Range<usize>,
}

impl Layout {
    fn of(b: &Built) -> Layout {
        let eq = &b.equations;
        let mut at = 1;
        let mut next = |n: usize| {
            at += n;
            at - n..at
        };
        Layout {
            t: 0,
            constants: next(b.constants.len()),
            q: next(eq.coordinates.len()),
            u: next(eq.speeds.len()),
            r: next(b.inputs.len()),
            udot: next(eq.speeds.len()),
        }
    }

    /// The number of input slots.
    pub fn len(&self) -> usize {
        self.udot.end
    }

    /// Whether there are none (never: time has one).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The slot of each symbol of `b`.
    fn slot(&self, b: &Built, s: Symbol) -> Option<usize> {
        let eq = &b.equations;
        let find = |syms: &[Symbol], range: &Range<usize>| syms.iter().position(|&x| x == s).map(|i| range.start + i);
        if s == b.time {
            return Some(self.t);
        }
        let rates: Vec<Symbol> = eq.speeds.iter().filter_map(|u| u.rate()).collect();
        find(&b.constants, &self.constants)
            .or_else(|| find(&eq.coordinates, &self.q))
            .or_else(|| find(&eq.speeds, &self.u))
            .or_else(|| find(&b.inputs, &self.r))
            .or_else(|| find(&rates, &self.udot))
    }
}

/// A block of `W` whose regularity depends on the state.
#[derive(Clone, Debug)]
pub struct Check {
    /// The speeds whose definitions form it, for the error.
    pub speeds: Vec<String>,
    /// `tol²` of `det² > tol² scale`.
    pub threshold: f64,
}

/// The model's functions compiled for a given symbol [`Layout`].
#[derive(Clone, Debug)]
pub struct Compiled {
    /// Where the symbols sit in every tape's inputs.
    pub layout: Layout,
    /// Position-level constraints `g(q, t) = 0` (the first rows of the
    /// constraints).
    pub nh: usize,
    /// `q'`.
    pub kinematics: Tape,
    /// `M` (row-major) then `f`.
    pub mass_forcing: Tape,
    /// `A` (row-major) then `c` of `A u' = c`.
    pub acceleration_constraints: Tape,
    /// `A` (row-major) then `b` of `A u + b = 0`.
    pub velocity_constraints: Tape,
    /// `g`, then `∂g/∂q` (row-major).
    pub position_constraints: Tape,
    /// The outputs, vectors as three components.
    pub outputs: Tape,
    /// `(T, V)`: the kinetic energy and the potential of gravity and springs.
    pub energy: Tape,
    /// `(det, scale)` of each checked block of `W`.
    pub kinematic_checks: Tape,
    /// The blocks checked.
    pub checks: Vec<Check>,
}

impl Compiled {
    /// Compiles every function of `b`; a model that calls external
    /// functions (host code) is refused.
    pub fn new(b: &Built) -> Result<Compiled, Error> {
        let layout = Layout::of(b);
        let eq = &b.equations;
        let tape = |exprs: &[Expr]| Tape::compile(&Program::new(exprs), layout.len(), |s| layout.slot(b, s));
        let flat = |m: &[Vec<Expr>]| m.iter().flatten().copied().collect::<Vec<Expr>>();
        let with = |mut m: Vec<Expr>, v: &[Expr]| {
            m.extend_from_slice(v);
            m
        };
        let g = holonomic(b);
        let mut position = g.clone();
        for gi in &g {
            position.extend(eq.coordinates.iter().map(|&qj| diff(*gi, qj)));
        }
        let outputs: Vec<Expr> = b.outputs.iter().flat_map(|o| o.values.iter().copied()).collect();
        let checks: Vec<Expr> = eq.kinematic_checks.iter().flat_map(|c| [c.det, c.scale]).collect();
        Ok(Compiled {
            nh: g.len(),
            kinematics: tape(&eq.kinematics)?,
            mass_forcing: tape(&with(flat(&eq.mass_matrix), &eq.forcing))?,
            acceleration_constraints: tape(&with(flat(&eq.constraint_matrix), &eq.constraint_rhs))?,
            velocity_constraints: tape(&with(flat(&eq.constraint_matrix), &eq.constraint_bias))?,
            position_constraints: tape(&position)?,
            outputs: tape(&outputs)?,
            energy: tape(&[eq.kinetic_energy, b.potential_energy])?,
            kinematic_checks: tape(&checks)?,
            checks: eq
                .kinematic_checks
                .iter()
                .map(|c| Check {
                    speeds: c.rows.iter().map(|&r| eq.speeds[r].name()).collect(),
                    threshold: c.threshold(),
                })
                .collect(),
            layout,
        })
    }
}

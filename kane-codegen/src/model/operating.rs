//! Consistent states of a built model: values for every symbol from
//! defaults and overrides, dependent coordinates solved from the
//! configuration constraints and dependent speeds from the motion
//! constraints.

use super::Built;
use crate::Error;
use crate::diff::diff;
use crate::eval::{Env, Values, WithHost, eval, eval_many};
use crate::expr::{Expr, Symbol};
use crate::linearize::{Partition, pick_dependent};
use crate::mech::ConstraintKind;
use nalgebra::{DMatrix, DVector};

/// Newton iterations allowed for the configuration constraints.
const MAX_NEWTON: usize = 50;

impl Built {
    /// Every named symbol of the model: constants, coordinates, speeds,
    /// inputs and time.
    pub fn symbols(&self) -> impl Iterator<Item = Symbol> + '_ {
        self.constants
            .iter()
            .chain(&self.equations.coordinates)
            .chain(&self.equations.speeds)
            .chain(&self.inputs)
            .copied()
            .chain([self.time])
    }

    /// Values for every symbol: constants take `overrides` or their
    /// defaults (computed in declaration order, so a default follows the
    /// constants it is written in), states take `overrides`, their
    /// `initial` value or 0, inputs and time take `overrides` or 0. An
    /// override of an unknown name is an error that names it.
    pub fn bind(&self, overrides: &[(String, f64)]) -> Result<Values, Error> {
        for (name, _) in overrides {
            if !self.symbols().any(|s| s.name() == *name) {
                return Err(Error::Model(format!(
                    "`{name}` is not a constant, coordinate, speed or input of `{}`",
                    self.name
                )));
            }
        }
        let given = |s: Symbol| overrides.iter().rev().find(|(n, _)| *n == s.name()).map(|x| x.1);
        let mut v = Values::new();
        for (&c, default) in self.constants.iter().zip(&self.defaults) {
            let x = match (given(c), default) {
                (Some(x), _) => x,
                (None, Some(d)) => eval(*d, &v)?,
                (None, None) => {
                    return Err(Error::Model(format!(
                        "constant `{c}` has no default value; give one with `--set {c}=VALUE` or a parameter file"
                    )));
                }
            };
            v.set(c, x);
        }
        let mut states = Values::new();
        for (s, e) in &self.initial {
            states.set(*s, eval(*e, &v)?);
        }
        for s in self.symbols().skip(self.constants.len()) {
            let x = given(s).or_else(|| states.0.get(&s).copied()).unwrap_or(0.0);
            v.set(s, x);
        }
        Ok(v)
    }

    /// A consistent state: [`Built::bind`] the overrides, choose the
    /// dependent states, and [`Built::make_consistent`]. `host` supplies
    /// the external functions (any [`Values`] table if there are none).
    pub fn state(&self, overrides: &[(String, f64)], host: &dyn Env) -> Result<(Values, Partition), Error> {
        let mut values = self.bind(overrides)?;
        let part = self.partition(&values, host)?;
        self.make_consistent(&mut values, &part, host)?;
        Ok((values, part))
    }

    /// The outputs at `values`, with the speeds' derivatives `udot` (for
    /// outputs that involve accelerations): one value per scalar output,
    /// three components per vector output.
    pub fn evaluate_outputs(&self, values: &Values, udot: &[f64], host: &dyn Env) -> Result<Vec<Vec<f64>>, Error> {
        let mut with_rates = values.clone();
        for (&u, &a) in self.equations.speeds.iter().zip(udot) {
            with_rates.set(u.rate().expect("speeds have rates"), a);
        }
        let env = WithHost {
            values: &with_rates,
            host,
        };
        self.outputs.iter().map(|o| eval_many(&o.values, &env)).collect()
    }

    /// The dependent coordinates and speeds: as declared, or chosen by
    /// pivoting on the constraint Jacobians at `values`.
    pub fn partition(&self, values: &Values, host: &dyn Env) -> Result<Partition, Error> {
        let values = &WithHost { values, host };
        let eq = &self.equations;
        let holo = self.configuration_constraints();
        let mut part = self.partition.clone();
        if part.dependent_coordinates.is_empty() && !holo.is_empty() {
            let jac = self.jacobian(&holo, &eq.coordinates, values)?;
            part.dependent_coordinates = pick_dependent(&jac, holo.len())?
                .into_iter()
                .map(|i| eq.coordinates[i])
                .collect();
        }
        if part.dependent_speeds.is_empty() && !eq.constraints.is_empty() {
            let a = self.constraint_matrix(values)?;
            part.dependent_speeds = pick_dependent(&a, eq.constraints.len())?
                .into_iter()
                .map(|i| eq.speeds[i])
                .collect();
        }
        Ok(part)
    }

    /// The independent speeds, in the order of the speeds.
    pub fn independent_speeds(&self, part: &Partition) -> Vec<Symbol> {
        self.equations
            .speeds
            .iter()
            .copied()
            .filter(|u| !part.dependent_speeds.contains(u))
            .collect()
    }

    fn configuration_constraints(&self) -> Vec<Expr> {
        self.equations
            .constraints
            .iter()
            .filter(|c| c.kind == ConstraintKind::Configuration)
            .map(|c| c.expr)
            .collect()
    }

    fn jacobian(&self, fs: &[Expr], xs: &[Symbol], values: &dyn Env) -> Result<DMatrix<f64>, Error> {
        let d: Vec<Expr> = fs.iter().flat_map(|&f| xs.iter().map(move |&x| diff(f, x))).collect();
        Ok(DMatrix::from_row_slice(fs.len(), xs.len(), &eval_many(&d, values)?))
    }

    fn constraint_matrix(&self, values: &dyn Env) -> Result<DMatrix<f64>, Error> {
        let eq = &self.equations;
        let a: Vec<Expr> = eq.constraint_matrix.iter().flatten().copied().collect();
        Ok(DMatrix::from_row_slice(
            eq.constraints.len(),
            eq.speeds.len(),
            &eval_many(&a, values)?,
        ))
    }

    /// Makes `values` satisfy the constraints: solves the configuration
    /// constraints for the dependent coordinates by Newton's method from
    /// their current values, then the velocity constraints `A u + b = 0`
    /// for the dependent speeds.
    pub fn make_consistent(&self, values: &mut Values, part: &Partition, host: &dyn Env) -> Result<(), Error> {
        let eq = &self.equations;
        let holo = self.configuration_constraints();
        let dq = &part.dependent_coordinates;
        if !holo.is_empty() {
            let mut converged = false;
            let mut residual = f64::INFINITY;
            for _ in 0..MAX_NEWTON {
                let g = DVector::from_vec(eval_many(&holo, &WithHost { values, host })?);
                residual = g.amax();
                if residual < 1e-14 {
                    converged = true;
                    break;
                }
                let j = self.jacobian(&holo, dq, &WithHost { values, host })?;
                let step = j.lu().solve(&(-g)).ok_or_else(|| {
                    Error::Model("the configuration constraints are singular in the dependent coordinates".into())
                })?;
                for (k, &q) in dq.iter().enumerate() {
                    let x = values.0[&q] + step[k];
                    values.set(q, x);
                }
                if step.amax() < 1e-15 {
                    converged = true;
                    break;
                }
            }
            if !converged {
                return Err(Error::Model(format!(
                    "the configuration constraints have no solution near the given coordinates (residual {residual:e}); set the dependent coordinates closer to a solution"
                )));
            }
        }
        let m = eq.constraints.len();
        if m == 0 {
            return Ok(());
        }
        let env = WithHost { values, host };
        let a = self.constraint_matrix(&env)?;
        let b = DVector::from_vec(eval_many(&eq.constraint_bias, &env)?);
        let dep: Vec<usize> = part
            .dependent_speeds
            .iter()
            .map(|u| {
                eq.speeds
                    .iter()
                    .position(|x| x == u)
                    .expect("dependent speeds are speeds")
            })
            .collect();
        let mut rhs = -b;
        for (j, &u) in eq.speeds.iter().enumerate() {
            if !dep.contains(&j) {
                rhs -= a.column(j) * values.0[&u];
            }
        }
        let ad = DMatrix::from_fn(m, dep.len(), |r, c| a[(r, dep[c])]);
        let sol = ad
            .lu()
            .solve(&rhs)
            .ok_or_else(|| Error::Model("the velocity constraints are singular in the dependent speeds".into()))?;
        for (k, &j) in dep.iter().enumerate() {
            values.set(eq.speeds[j], sol[k]);
        }
        Ok(())
    }
}

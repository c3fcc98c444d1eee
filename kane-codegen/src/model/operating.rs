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
use crate::mech::{ConstraintKind, rank};
use nalgebra::{DMatrix, DVector};

/// Newton iterations allowed for the configuration constraints.
const MAX_NEWTON: usize = 50;

/// A last Newton step at least this fraction of the one before is linear
/// convergence. At a regular root the ratio falls quadratically (1e-3,
/// then 1e-7...); at a root where the Jacobian is singular (a constraint
/// whose gradient vanishes where it holds) it stays near 1/2.
const LINEAR_CONVERGENCE: f64 = 0.25;

/// Steps below this (relative to the coordinates, or to 1) are rounding,
/// whose ratios mean nothing.
const ROUNDING_STEP: f64 = 1e-12;

const CONFIGURATION_JACOBIAN: &str = "the configuration constraints' Jacobian ∂g/∂q";
const CONSTRAINT_MATRIX: &str = "the constraint matrix A";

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
            rank::check(&jac, &self.configuration_names(), CONFIGURATION_JACOBIAN)?;
            part.dependent_coordinates = pick_dependent(&jac, holo.len())?
                .into_iter()
                .map(|i| eq.coordinates[i])
                .collect();
        }
        if part.dependent_speeds.is_empty() && !eq.constraints.is_empty() {
            let a = self.constraint_matrix(values)?;
            rank::check(&a, &self.multipliers(), CONSTRAINT_MATRIX)?;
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

    /// Newton's method on the configuration constraints `holo` for the
    /// dependent coordinates. A root reached only linearly is one where the
    /// Jacobian is singular, however small the residual: the error names
    /// the constraints along its weakest direction.
    fn solve_configuration(
        &self,
        holo: &[Expr],
        values: &mut Values,
        part: &Partition,
        host: &dyn Env,
    ) -> Result<(), Error> {
        let dq = &part.dependent_coordinates;
        let mut residual = f64::INFINITY;
        let mut steps: Vec<f64> = Vec::new();
        for _ in 0..MAX_NEWTON {
            let g = DVector::from_vec(eval_many(holo, &WithHost { values, host })?);
            residual = g.amax();
            if residual < 1e-14 {
                if let [.., before, last] = steps[..] {
                    let size = dq.iter().map(|q| values.0[q].abs()).fold(1.0, f64::max);
                    if last > ROUNDING_STEP * size && last > LINEAR_CONVERGENCE * before {
                        let j = self.jacobian(holo, dq, &WithHost { values, host })?;
                        let names = self.configuration_names();
                        let weak: Vec<&str> = rank::weakest_rows(&j).into_iter().map(|r| names[r]).collect();
                        let what = if weak.len() == 1 {
                            format!(
                                "constraint {} has a vanishing gradient where it holds",
                                rank::listed(&weak)
                            )
                        } else {
                            format!(
                                "constraints {} are redundant or tangent where they hold",
                                rank::listed(&weak)
                            )
                        };
                        return Err(Error::Model(format!(
                            "the configuration {what}: the Jacobian is singular there \
                             (Newton's method converged only linearly, by steps of {before:.1e} then {last:.1e})"
                        )));
                    }
                }
                return Ok(());
            }
            let j = self.jacobian(holo, dq, &WithHost { values, host })?;
            let step = j.clone().lu().solve(&(-g)).ok_or_else(|| {
                let names = self.configuration_names();
                let weak: Vec<&str> = rank::weakest_rows(&j).into_iter().map(|r| names[r]).collect();
                Error::Model(format!(
                    "the configuration constraints are singular in the dependent coordinates at the given \
                     coordinates, along {}; set the coordinates elsewhere or declare other dependent ones",
                    rank::listed(&weak)
                ))
            })?;
            for (k, &q) in dq.iter().enumerate() {
                let x = values.0[&q] + step[k];
                values.set(q, x);
            }
            steps.push(step.amax());
            if step.amax() < 1e-15 {
                return Ok(());
            }
        }
        Err(Error::Model(format!(
            "the configuration constraints have no solution near the given coordinates (residual {residual:e}); set the dependent coordinates closer to a solution"
        )))
    }

    /// The multipliers' names, one per constraint row.
    fn multipliers(&self) -> Vec<&str> {
        self.equations
            .constraints
            .iter()
            .map(|c| c.multiplier.as_str())
            .collect()
    }

    /// The configuration constraints' multipliers, in the order of
    /// [`Built::configuration_constraints`].
    fn configuration_names(&self) -> Vec<&str> {
        self.equations
            .constraints
            .iter()
            .filter(|c| c.kind == ConstraintKind::Configuration)
            .map(|c| c.multiplier.as_str())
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
    /// for the dependent speeds. Fails, naming the constraints, where their
    /// Jacobian is rank-deficient at the solution (see [`rank`]).
    pub fn make_consistent(&self, values: &mut Values, part: &Partition, host: &dyn Env) -> Result<(), Error> {
        let eq = &self.equations;
        let holo = self.configuration_constraints();
        if !holo.is_empty() {
            self.solve_configuration(&holo, values, part, host)?;
            let jac = self.jacobian(&holo, &eq.coordinates, &WithHost { values, host })?;
            rank::check(&jac, &self.configuration_names(), CONFIGURATION_JACOBIAN)?;
        }
        let m = eq.constraints.len();
        if m == 0 {
            return Ok(());
        }
        let env = WithHost { values, host };
        let a = self.constraint_matrix(&env)?;
        rank::check(&a, &self.multipliers(), CONSTRAINT_MATRIX)?;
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

#[cfg(test)]
mod tests {
    use crate::eval::Values;
    use crate::model::{Built, build};

    /// A particle at `(x, y, z)` under gravity along `-N.y`, with `rest`
    /// (constraints, `dependent`, `initial`) appended.
    fn particle(rest: &str) -> Built {
        let text = format!(
            "constant R = 1, g = 9.81\ncoordinate x, y, z\nspeed vx, vy, vz\nnewtonian N\n\
             point P = No + x*N.x + y*N.y + z*N.z\nparticle P mass 1\ngravity = -g*N.y\n{rest}"
        );
        let checked = kane_dsl::check_text("particle.kane", &text);
        assert_eq!(checked.errors().count(), 0, "{}", checked.render());
        build(checked.model.as_ref().expect("a model")).expect("builds")
    }

    fn state_error(b: &Built) -> String {
        b.state(&[], &Values::new())
            .map(|_| ())
            .expect_err("rank-deficient")
            .to_string()
    }

    #[test]
    fn tangent_circles_are_named_not_solved_with_huge_multipliers() {
        // Circles about (0, 0) and (0, 2R) touch at (0, R). Newton's method
        // creeps towards the touching point only linearly.
        let b = particle(
            "point C = No + 2*R*N.y\nconstraint lower: mag(pos(P, No)) = R\nconstraint upper: mag(pos(P, C)) = R\n\
             dependent x, y, vx, vy\ninitial x = 0.1\ninitial y = 1.01\n",
        );
        let e = state_error(&b);
        assert!(e.contains("`lower` and `upper` are redundant or tangent"), "{e}");
        assert!(e.contains("converged only linearly"), "{e}");
    }

    #[test]
    fn a_vanishing_gradient_is_named() {
        let b =
            particle("constraint ring: (dot(pos(P, No), pos(P, No)) - R^2)^2 = 0\ndependent y, vy\ninitial y = -1.1\n");
        let e = state_error(&b);
        assert!(e.contains("constraint `ring` has a vanishing gradient"), "{e}");
    }

    #[test]
    fn a_repeated_constraint_is_named_by_the_rank_test() {
        let b = particle(
            "constraint floor: dot(pos(P, No), N.y) = 0\nconstraint floor_again: 2*dot(pos(P, No), N.y) = 0\n",
        );
        let e = state_error(&b);
        assert!(e.contains("`floor` and `floor_again` are redundant or tangent"), "{e}");
        assert!(e.contains("rank-deficient at relative tolerance"), "{e}");
    }

    #[test]
    fn crossing_constraints_are_regular() {
        // The same circles moved apart cross at 60 degrees: a consistent
        // state, with a finite normal force.
        let b = particle(
            "point C = No + R*N.y\nconstraint lower: mag(pos(P, No)) = R\nconstraint upper: mag(pos(P, C)) = R\n\
             dependent x, y, vx, vy\ninitial x = 0.8\ninitial y = 0.6\n",
        );
        let (v, _) = b.state(&[], &Values::new()).expect("a consistent state");
        let ev = b.equations.evaluate(&v).expect("evaluates");
        assert!(ev.multipliers.amax() < 100.0, "{}", ev.multipliers);
    }
}

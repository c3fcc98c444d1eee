//! What a generated model is to the runtime: a right-hand side with
//! multipliers, constraint residuals, and a projection onto the
//! constraints.

use crate::{ProjectError, SolveError};

/// The largest constraint violations of a state, in the constraints' own
/// units: position level (configuration constraints and prescribed
/// motions, `g(q, t)`) and velocity level (every row of `A u + b`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Residuals {
    /// `max |g|`.
    pub position: f64,
    /// `max |A u + b|`.
    pub velocity: f64,
}

impl Residuals {
    /// The largest magnitudes of `position` and `velocity`.
    pub fn of(position: &[f64], velocity: &[f64]) -> Residuals {
        let max = |xs: &[f64]| xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        Residuals {
            position: max(position),
            velocity: max(velocity),
        }
    }

    /// The larger of the two.
    pub fn max(&self) -> f64 {
        self.position.max(self.velocity)
    }
}

/// A model of `NX` states with `NC` constraint rows and `NR` inputs. Every
/// module `kane` generates has a `Model` implementing it.
pub trait Dynamics<const NX: usize, const NC: usize, const NR: usize> {
    /// `x'` and the multipliers `λ` at `(t, x)` with inputs `r`.
    fn rhs(&self, t: f64, x: &[f64; NX], r: &[f64; NR]) -> Result<([f64; NX], [f64; NC]), SolveError>;

    /// How far `x` is from satisfying the constraints.
    fn residuals(&self, t: f64, x: &[f64; NX], r: &[f64; NR]) -> Residuals;

    /// Moves `x` onto the constraints: the coordinates by Gauss-Newton
    /// steps of least change onto `g(q, t) = 0`, then the speeds by the
    /// least kinetic-energy change onto `A u + b = 0`, each until its
    /// residual is at most `tol`. Returns the residuals left.
    fn project(&self, t: f64, x: &mut [f64; NX], r: &[f64; NR], tol: f64) -> Result<Residuals, ProjectError>;
}

/// What the simulation driver runs: a right-hand side with multipliers,
/// residuals and a projection on states `X`, multipliers `L` and inputs `R`.
/// Every [`Dynamics`] model is one on arrays; a model whose sizes are known
/// only at run time implements it on vectors.
pub trait System<X, L, R> {
    /// [`Dynamics::rhs`].
    fn rhs(&self, t: f64, x: &X, r: &R) -> Result<(X, L), SolveError>;

    /// [`Dynamics::residuals`].
    fn residuals(&self, t: f64, x: &X, r: &R) -> Residuals;

    /// [`Dynamics::project`].
    fn project(&self, t: f64, x: &mut X, r: &R, tol: f64) -> Result<Residuals, ProjectError>;
}

impl<const NX: usize, const NC: usize, const NR: usize, D: Dynamics<NX, NC, NR> + ?Sized>
    System<[f64; NX], [f64; NC], [f64; NR]> for D
{
    fn rhs(&self, t: f64, x: &[f64; NX], r: &[f64; NR]) -> Result<([f64; NX], [f64; NC]), SolveError> {
        Dynamics::rhs(self, t, x, r)
    }

    fn residuals(&self, t: f64, x: &[f64; NX], r: &[f64; NR]) -> Residuals {
        Dynamics::residuals(self, t, x, r)
    }

    fn project(&self, t: f64, x: &mut [f64; NX], r: &[f64; NR], tol: f64) -> Result<Residuals, ProjectError> {
        Dynamics::project(self, t, x, r, tol)
    }
}

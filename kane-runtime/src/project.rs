//! Projection of a drifted state back onto the constraints.

use crate::dynamics::Residuals;
use crate::solve::{SolveError, solve};
use nalgebra::{Const, DimMin, SMatrix, SVector};
use std::fmt;

/// Why a state could not be projected onto the constraints.
#[derive(Clone, Debug, PartialEq)]
pub enum ProjectError {
    /// The constraint Jacobian (or, for the speeds, the mass and constraint
    /// matrices) is singular: redundant constraints or a singular pose.
    Singular,
    /// Newton's method on the position constraints did not reach the
    /// tolerance.
    NoConvergence {
        /// The largest position residual left.
        residual: f64,
    },
}

impl fmt::Display for ProjectError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProjectError::Singular => write!(
                f,
                "the constraint Jacobian is singular, so the state cannot be projected"
            ),
            ProjectError::NoConvergence { residual } => {
                write!(
                    f,
                    "projecting onto the position constraints left a residual of {residual:e}"
                )
            }
        }
    }
}

impl std::error::Error for ProjectError {}

/// Newton iterations allowed for the position constraints: a step's drift
/// is tiny, so more than a few means the pose is near a singularity.
pub(crate) const MAX_ITERATIONS: usize = 10;

impl From<SolveError> for ProjectError {
    fn from(_: SolveError) -> ProjectError {
        ProjectError::Singular
    }
}

/// Projects `(q, u)` onto the constraints. `position` gives the position
/// constraints `g(q)` (`NH` of them) and their Jacobian; `velocity` gives
/// the mass matrix and `A`, `b` of `A u + b = 0` at `(q, u)`.
///
/// The coordinates take Gauss-Newton steps of least Euclidean change,
/// `Δq = Jᵀ μ` with `J Δq = -g`; the speeds then take the change of least
/// kinetic energy, `M Δu = Aᵀ μ` with `A Δu = -(A u + b)`, which is the
/// constrained solve with zero forcing. `NQH` is `NQ + NH` and `NUC` is
/// `NU + NC`.
pub fn project<const NQ: usize, const NU: usize, const NH: usize, const NC: usize, const NQH: usize, const NUC: usize>(
    position: impl Fn(&[f64; NQ]) -> ([f64; NH], SMatrix<f64, NH, NQ>),
    velocity: impl Fn(&[f64; NQ], &[f64; NU]) -> (SMatrix<f64, NU, NU>, SMatrix<f64, NC, NU>, SVector<f64, NC>),
    q: &mut [f64; NQ],
    u: &mut [f64; NU],
    tol: f64,
) -> Result<Residuals, ProjectError>
where
    Const<NQH>: DimMin<Const<NQH>, Output = Const<NQH>>,
    Const<NUC>: DimMin<Const<NUC>, Output = Const<NUC>>,
{
    let max = |xs: &[f64]| xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut position_residual = 0.0;
    for iteration in 0..=MAX_ITERATIONS {
        let (g, jac) = position(q);
        position_residual = max(&g);
        if position_residual <= tol {
            break;
        }
        if iteration == MAX_ITERATIONS || !position_residual.is_finite() {
            return Err(ProjectError::NoConvergence {
                residual: position_residual,
            });
        }
        let (dq, _) = solve::<NQ, NH, NQH>(
            &SMatrix::identity(),
            &SVector::zeros(),
            &jac,
            &-SVector::<f64, NH>::from(g),
        )?;
        for (qi, d) in q.iter_mut().zip(dq.iter()) {
            *qi += d;
        }
    }
    let (m, a, b) = velocity(q, u);
    let residual = a * SVector::<f64, NU>::from(*u) + b;
    let mut velocity_residual = residual.amax();
    if velocity_residual > tol {
        let (du, _) = solve::<NU, NC, NUC>(&m, &SVector::zeros(), &a, &-residual)?;
        for (ui, d) in u.iter_mut().zip(du.iter()) {
            *ui += d;
        }
        velocity_residual = (a * SVector::<f64, NU>::from(*u) + b).amax();
    }
    Ok(Residuals {
        position: position_residual,
        velocity: velocity_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit-mass particle on the unit circle, state (x, y, vx, vy):
    /// g = (x² + y² - 1) / 2, and the velocity row is (x, y).
    #[test]
    fn a_particle_returns_to_its_circle_and_loses_its_radial_speed() {
        let position = |q: &[f64; 2]| {
            (
                [(q[0] * q[0] + q[1] * q[1] - 1.0) / 2.0],
                SMatrix::<f64, 1, 2>::new(q[0], q[1]),
            )
        };
        let velocity = |q: &[f64; 2], _: &[f64; 2]| {
            (
                SMatrix::<f64, 2, 2>::identity(),
                SMatrix::<f64, 1, 2>::new(q[0], q[1]),
                SVector::<f64, 1>::zeros(),
            )
        };
        let (mut q, mut u) = ([1.01, 0.02], [0.05, 1.0]);
        let r = project::<2, 2, 1, 1, 3, 3>(position, velocity, &mut q, &mut u, 1e-13).expect("projects");
        assert!((q[0].hypot(q[1]) - 1.0).abs() < 1e-13, "{q:?}");
        assert!((q[0] * u[0] + q[1] * u[1]).abs() < 1e-13, "{u:?}");
        assert!(r.max() <= 1e-13);
        // The least-change step keeps the angle of the drifted point.
        assert!((q[1].atan2(q[0]) - 0.02f64.atan2(1.01)).abs() < 1e-12);
    }

    #[test]
    fn a_singular_jacobian_is_an_error() {
        let position = |_: &[f64; 1]| ([1.0], SMatrix::<f64, 1, 1>::zeros());
        let velocity = |_: &[f64; 1], _: &[f64; 1]| {
            (
                SMatrix::<f64, 1, 1>::identity(),
                SMatrix::<f64, 1, 1>::zeros(),
                SVector::<f64, 1>::zeros(),
            )
        };
        let (mut q, mut u) = ([0.0], [0.0]);
        assert_eq!(
            project::<1, 1, 1, 1, 2, 2>(position, velocity, &mut q, &mut u, 1e-12),
            Err(ProjectError::Singular)
        );
    }
}

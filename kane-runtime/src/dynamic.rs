//! The constrained solve and the projection onto the constraints on
//! matrices sized at run time, for a model read from its file. They take
//! the same steps as [`solve`](crate::solve()) and [`project`](crate::project()) (range space
//! first, the augmented LU when `M` is only semi-definite; Gauss-Newton of
//! least change for the coordinates, least kinetic energy for the speeds),
//! with nalgebra's factorisations: the fixed-size ones are written out
//! because nalgebra's went through dynamic views, which a dynamic model
//! pays anyway.

use crate::dynamics::Residuals;
use crate::project::{MAX_ITERATIONS, ProjectError};
use crate::solve::SolveError;
use nalgebra::{DMatrix, DVector};

/// Solves `M u' = f + Aᵀ λ`, `A u' = c` for `u'` and `λ`.
pub fn solve_dynamic(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    a: &DMatrix<f64>,
    c: &DVector<f64>,
) -> Result<(DVector<f64>, DVector<f64>), SolveError> {
    let (nu, nc) = (f.len(), c.len());
    if m.shape() != (nu, nu) || a.shape() != (nc, nu) {
        return Err(SolveError::Size);
    }
    let finite = |ud: &DVector<f64>, l: &DVector<f64>| ud.iter().chain(l.iter()).all(|v| v.is_finite());
    if let Some((ud, l)) = range_space(m, f, a, c)
        && finite(&ud, &l)
    {
        return Ok((ud, l));
    }
    let mut s = DMatrix::<f64>::zeros(nu + nc, nu + nc);
    s.view_mut((0, 0), (nu, nu)).copy_from(m);
    s.view_mut((0, nu), (nu, nc)).copy_from(&-a.transpose());
    s.view_mut((nu, 0), (nc, nu)).copy_from(a);
    let rhs = DVector::from_iterator(nu + nc, f.iter().chain(c.iter()).copied());
    let x = s.lu().solve(&rhs).ok_or(SolveError::Singular)?;
    let (ud, l) = (x.rows(0, nu).into_owned(), x.rows(nu, nc).into_owned());
    if finite(&ud, &l) {
        Ok((ud, l))
    } else {
        Err(SolveError::Singular)
    }
}

/// `u' = M⁻¹ (f + Aᵀ λ)` with `(A M⁻¹ Aᵀ) λ = c - A M⁻¹ f`, or `None` if
/// `M` or the Schur complement is not positive definite.
fn range_space(
    m: &DMatrix<f64>,
    f: &DVector<f64>,
    a: &DMatrix<f64>,
    c: &DVector<f64>,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let l = m.clone().cholesky()?;
    let free = l.solve(f);
    if c.is_empty() {
        return Some((free, DVector::zeros(0)));
    }
    let m_at = l.solve(&a.transpose());
    let schur = (a * &m_at).cholesky()?;
    let lambda = schur.solve(&(c - a * &free));
    Some((free + m_at * &lambda, lambda))
}

/// Projects `(q, u)` onto the constraints, as [`project`](crate::project()) does:
/// `position` gives `g(q)` and its Jacobian, `velocity` the mass matrix
/// and `A`, `b` of `A u + b = 0`.
pub fn project_dynamic(
    position: impl Fn(&[f64]) -> (DVector<f64>, DMatrix<f64>),
    velocity: impl Fn(&[f64], &[f64]) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>),
    q: &mut [f64],
    u: &mut [f64],
    tol: f64,
) -> Result<Residuals, ProjectError> {
    let mut position_residual = 0.0;
    for iteration in 0..=MAX_ITERATIONS {
        let (g, jac) = position(q);
        position_residual = g.amax();
        if position_residual <= tol {
            break;
        }
        if iteration == MAX_ITERATIONS || !position_residual.is_finite() {
            return Err(ProjectError::NoConvergence {
                residual: position_residual,
            });
        }
        let n = q.len();
        let (dq, _) = solve_dynamic(&DMatrix::identity(n, n), &DVector::zeros(n), &jac, &-g)?;
        for (qi, d) in q.iter_mut().zip(dq.iter()) {
            *qi += d;
        }
    }
    let (m, a, b) = velocity(q, u);
    let residual = &a * DVector::from_column_slice(u) + &b;
    let mut velocity_residual = residual.amax();
    if velocity_residual > tol {
        let (du, _) = solve_dynamic(&m, &DVector::zeros(u.len()), &a, &-residual)?;
        for (ui, d) in u.iter_mut().zip(du.iter()) {
            *ui += d;
        }
        velocity_residual = (a * DVector::from_column_slice(u) + b).amax();
    }
    Ok(Residuals {
        position: position_residual,
        velocity: velocity_residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{project, solve};
    use nalgebra::{SMatrix, SVector};

    #[test]
    fn the_dynamic_solve_matches_the_fixed_size_one() {
        // The knee's sizes, 12 speeds and 6 constraints, with M = GᵀG + I.
        let mut next = crate::test_random::uniform(777);
        let mut entry = |_: usize, _: usize| next();
        let g = SMatrix::<f64, 12, 12>::from_fn(&mut entry);
        let m = g.transpose() * g + SMatrix::<f64, 12, 12>::identity();
        let f = SVector::<f64, 12>::from_fn(&mut entry);
        let a = SMatrix::<f64, 6, 12>::from_fn(&mut entry);
        let c = SVector::<f64, 6>::from_fn(&mut entry);
        let (u1, l1) = solve::<12, 6, 18>(&m, &f, &a, &c).expect("solves");
        let (u2, l2) = solve_dynamic(
            &DMatrix::from_column_slice(12, 12, m.as_slice()),
            &DVector::from_column_slice(f.as_slice()),
            &DMatrix::from_column_slice(6, 12, a.as_slice()),
            &DVector::from_column_slice(c.as_slice()),
        )
        .expect("solves");
        assert!((DVector::from_column_slice(u1.as_slice()) - &u2).amax() < 1e-11 * u2.amax());
        assert!((DVector::from_column_slice(l1.as_slice()) - &l2).amax() < 1e-11 * l2.amax());
    }

    #[test]
    fn a_massless_coordinate_and_redundant_constraints_are_handled_as_fixed_size() {
        // M = diag(1, 0) held by u2' = u1': the augmented LU solves it.
        let (ud, l) = solve_dynamic(
            &DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
            &DVector::from_row_slice(&[2.0, 0.0]),
            &DMatrix::from_row_slice(1, 2, &[1.0, -1.0]),
            &DVector::zeros(1),
        )
        .expect("solves");
        assert!((ud[0] - 2.0).abs() < 1e-15 && (ud[1] - 2.0).abs() < 1e-15 && l[0].abs() < 1e-15);
        let redundant = solve_dynamic(
            &DMatrix::identity(1, 1),
            &DVector::zeros(1),
            &DMatrix::from_row_slice(2, 1, &[1.0, 1.0]),
            &DVector::zeros(2),
        );
        assert_eq!(redundant, Err(SolveError::Singular));
        let wrong = solve_dynamic(
            &DMatrix::identity(2, 2),
            &DVector::zeros(1),
            &DMatrix::zeros(0, 1),
            &DVector::zeros(0),
        );
        assert_eq!(wrong, Err(SolveError::Size));
    }

    #[test]
    fn the_dynamic_projection_matches_the_fixed_size_one() {
        // A unit-mass particle drifted off the unit circle.
        let position = |q: &[f64]| {
            (
                DVector::from_row_slice(&[(q[0] * q[0] + q[1] * q[1] - 1.0) / 2.0]),
                DMatrix::from_row_slice(1, 2, &[q[0], q[1]]),
            )
        };
        let velocity = |q: &[f64], _: &[f64]| {
            (
                DMatrix::identity(2, 2),
                DMatrix::from_row_slice(1, 2, &[q[0], q[1]]),
                DVector::zeros(1),
            )
        };
        let (mut q, mut u) = ([1.01, 0.02], [0.05, 1.0]);
        let r = project_dynamic(position, velocity, &mut q, &mut u, 1e-13).expect("projects");
        let (mut qs, mut us) = ([1.01, 0.02], [0.05, 1.0]);
        let rs = project::<2, 2, 1, 1, 3, 3>(
            |q: &[f64; 2]| {
                (
                    [(q[0] * q[0] + q[1] * q[1] - 1.0) / 2.0],
                    SMatrix::<f64, 1, 2>::new(q[0], q[1]),
                )
            },
            |q: &[f64; 2], _: &[f64; 2]| {
                (
                    SMatrix::<f64, 2, 2>::identity(),
                    SMatrix::<f64, 1, 2>::new(q[0], q[1]),
                    SVector::<f64, 1>::zeros(),
                )
            },
            &mut qs,
            &mut us,
            1e-13,
        )
        .expect("projects");
        assert!((q[0].hypot(q[1]) - 1.0).abs() < 1e-13 && (q[0] * u[0] + q[1] * u[1]).abs() < 1e-13);
        for i in 0..2 {
            assert!(
                (q[i] - qs[i]).abs() < 1e-15 && (u[i] - us[i]).abs() < 1e-15,
                "{q:?} {qs:?}"
            );
        }
        assert!(r.max() <= 1e-13 && rs.max() <= 1e-13);
    }
}

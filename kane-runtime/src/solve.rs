//! The constrained solve of each step: `M u' = f + Aᵀ λ`, `A u' = c`.

use nalgebra::{Const, DimMin, SMatrix, SVector};
use std::fmt;

/// Why the accelerations could not be found.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// The augmented matrix `[M -Aᵀ; A 0]` is singular: a mass matrix that
    /// is not positive definite, or redundant constraints.
    Singular,
    /// `NA` is not `NU + NC` (a generated-code bug, reported rather than
    /// trusted).
    Size,
    /// The speeds' definitions `u = W(q) q' + b` do not determine `q'`
    /// here: the named block of `W` is singular to working precision.
    SingularKinematics(&'static str),
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::Singular => {
                write!(
                    f,
                    "the mass and constraint matrices are singular (redundant constraints or a massless speed)"
                )
            }
            SolveError::Size => write!(f, "the augmented system's size is not NU + NC"),
            SolveError::SingularKinematics(block) => write!(
                f,
                "the kinematical equations are singular at this state: {block} do not determine the coordinates' rates"
            ),
        }
    }
}

impl std::error::Error for SolveError {}

/// Solves `M u' = f + Aᵀ λ`, `A u' = c` for the speeds' derivatives `u'`
/// and the multipliers `λ` (the constraint forces). `NA` must be
/// `NU + NC`.
///
/// The mass matrix of a physical model is symmetric positive definite, so
/// the solve first tries the range-space method: a Cholesky factorisation
/// of `M`, then one of the (small) Schur complement `A M⁻¹ Aᵀ` for `λ`.
/// That is several times cheaper than factorising the whole augmented
/// matrix. A model whose `M` is only semi-definite (a massless coordinate
/// held by a constraint) falls back to an LU of the augmented matrix.
pub fn solve<const NU: usize, const NC: usize, const NA: usize>(
    m: &SMatrix<f64, NU, NU>,
    f: &SVector<f64, NU>,
    a: &SMatrix<f64, NC, NU>,
    c: &SVector<f64, NC>,
) -> Result<(SVector<f64, NU>, SVector<f64, NC>), SolveError>
where
    Const<NA>: DimMin<Const<NA>, Output = Const<NA>>,
{
    if NA != NU + NC {
        return Err(SolveError::Size);
    }
    let finite = |ud: &SVector<f64, NU>, l: &SVector<f64, NC>| ud.iter().chain(l.iter()).all(|v| v.is_finite());
    if let Some((ud, l)) = range_space(m, f, a, c)
        && finite(&ud, &l)
    {
        return Ok((ud, l));
    }
    let (ud, l) = augmented::<NU, NC, NA>(m, f, a, c)?;
    if finite(&ud, &l) {
        Ok((ud, l))
    } else {
        Err(SolveError::Singular)
    }
}

/// `u' = M⁻¹ (f + Aᵀ λ)` with `(A M⁻¹ Aᵀ) λ = c - A M⁻¹ f`, or `None` if
/// `M` or the Schur complement is not positive definite.
///
/// With `M = L Lᵀ`, `B = L⁻¹ Aᵀ` and `y = L⁻¹ f`, the Schur complement is
/// `Bᵀ B`, its right-hand side `c - Bᵀ y`, and `u' = L⁻ᵀ (y + B λ)`: one
/// forward solve per column of `Aᵀ` and a single backward solve, where
/// solving with `M` itself would take both for every column.
fn range_space<const NU: usize, const NC: usize>(
    m: &SMatrix<f64, NU, NU>,
    f: &SVector<f64, NU>,
    a: &SMatrix<f64, NC, NU>,
    c: &SVector<f64, NC>,
) -> Option<(SVector<f64, NU>, SVector<f64, NC>)> {
    let l = cholesky(m)?;
    let mut y = *f;
    forward(&l, &mut y);
    if NC == 0 {
        backward(&l, &mut y);
        return Some((y, SVector::zeros()));
    }
    let mut b = a.transpose();
    forward(&l, &mut b);
    let bt = b.transpose();
    let schur = cholesky(&(bt * b))?;
    let mut lambda = c - bt * y;
    forward(&schur, &mut lambda);
    backward(&schur, &mut lambda);
    let mut ud = y + b * lambda;
    backward(&l, &mut ud);
    Some((ud, lambda))
}

// The factorisation and the triangular solves are written out for fixed
// sizes: nalgebra's go through dynamically sized views, which on the knee's
// 12 speeds and 6 constraints took a third of the whole right-hand side.

/// A Cholesky factor with the reciprocals of its diagonal, so that the
/// factorisation and the solves multiply where they would divide: one
/// division per row instead of one per entry, as SymPy-C's reference
/// solve (`benches/reference/nlink.py`) does.
struct Factor<const N: usize> {
    l: SMatrix<f64, N, N>,
    inv: [f64; N],
}

/// The lower Cholesky factor `L` of `m = L Lᵀ` (only `m`'s lower triangle
/// is read), or `None` if `m` is not positive definite.
fn cholesky<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<Factor<N>> {
    let mut l = SMatrix::<f64, N, N>::zeros();
    let mut inv = [0.0; N];
    for j in 0..N {
        let d = m[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        // A NaN is refused with the non-positive.
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        inv[j] = 1.0 / d;
        for i in j + 1..N {
            l[(i, j)] = (m[(i, j)] - (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum::<f64>()) * inv[j];
        }
    }
    Some(Factor { l, inv })
}

/// `b ← L⁻¹ b`, column by column.
fn forward<const N: usize, const K: usize>(f: &Factor<N>, b: &mut SMatrix<f64, N, K>) {
    let l = &f.l;
    for col in 0..K {
        for i in 0..N {
            b[(i, col)] = (b[(i, col)] - (0..i).map(|k| l[(i, k)] * b[(k, col)]).sum::<f64>()) * f.inv[i];
        }
    }
}

/// `y ← L⁻ᵀ y`.
fn backward<const N: usize>(f: &Factor<N>, y: &mut SVector<f64, N>) {
    let l = &f.l;
    for i in (0..N).rev() {
        y[i] = (y[i] - (i + 1..N).map(|k| l[(k, i)] * y[k]).sum::<f64>()) * f.inv[i];
    }
}

/// The augmented system `[M -Aᵀ; A 0] (u', λ) = (f, c)` by LU.
fn augmented<const NU: usize, const NC: usize, const NA: usize>(
    m: &SMatrix<f64, NU, NU>,
    f: &SVector<f64, NU>,
    a: &SMatrix<f64, NC, NU>,
    c: &SVector<f64, NC>,
) -> Result<(SVector<f64, NU>, SVector<f64, NC>), SolveError>
where
    Const<NA>: DimMin<Const<NA>, Output = Const<NA>>,
{
    let mut s = SMatrix::<f64, NA, NA>::zeros();
    let mut rhs = SVector::<f64, NA>::zeros();
    for i in 0..NU {
        for j in 0..NU {
            s[(i, j)] = m[(i, j)];
        }
        for k in 0..NC {
            s[(i, NU + k)] = -a[(k, i)];
            s[(NU + k, i)] = a[(k, i)];
        }
        rhs[i] = f[i];
    }
    for k in 0..NC {
        rhs[NU + k] = c[k];
    }
    let x = s.lu().solve(&rhs).ok_or(SolveError::Singular)?;
    Ok((
        SVector::<f64, NU>::from_fn(|i, _| x[i]),
        SVector::<f64, NC>::from_fn(|k, _| x[NU + k]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_particle_on_a_rail_gets_the_rail_force() {
        // Unit mass in the plane, gravity -9.81 in y, held at y = 0:
        // the rail pushes up with 9.81 and nothing accelerates vertically.
        let m = SMatrix::<f64, 2, 2>::identity();
        let f = SVector::<f64, 2>::new(1.0, -9.81);
        let a = SMatrix::<f64, 1, 2>::new(0.0, 1.0);
        let c = SVector::<f64, 1>::zeros();
        let (ud, l) = solve::<2, 1, 3>(&m, &f, &a, &c).expect("solves");
        assert!((ud[0] - 1.0).abs() < 1e-15 && ud[1].abs() < 1e-15);
        assert!((l[0] - 9.81).abs() < 1e-15);
    }

    #[test]
    fn a_massless_coordinate_held_by_a_constraint_falls_back_to_lu() {
        // M = diag(1, 0): the second speed has no inertia, but the
        // constraint u2' = u1' fixes it, so the augmented system is regular.
        let m = SMatrix::<f64, 2, 2>::new(1.0, 0.0, 0.0, 0.0);
        let f = SVector::<f64, 2>::new(2.0, 0.0);
        let a = SMatrix::<f64, 1, 2>::new(1.0, -1.0);
        let c = SVector::<f64, 1>::zeros();
        let (ud, l) = solve::<2, 1, 3>(&m, &f, &a, &c).expect("solves");
        // Row 2: 0 = 0 + (-1) λ, so λ = 0 and u1' = f1 = 2 = u2'.
        assert!((ud[0] - 2.0).abs() < 1e-15 && (ud[1] - 2.0).abs() < 1e-15 && l[0].abs() < 1e-15);
    }

    #[test]
    fn the_range_space_and_augmented_solves_agree() {
        let m = SMatrix::<f64, 3, 3>::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let f = SVector::<f64, 3>::new(1.0, -2.0, 0.5);
        let a = SMatrix::<f64, 2, 3>::new(1.0, 0.3, -0.2, 0.0, 1.0, 0.7);
        let c = SVector::<f64, 2>::new(0.1, -0.4);
        let (u1, l1) = range_space(&m, &f, &a, &c).expect("positive definite");
        let (u2, l2) = augmented::<3, 2, 5>(&m, &f, &a, &c).expect("regular");
        assert!((u1 - u2).amax() < 1e-14 && (l1 - l2).amax() < 1e-14);
    }

    #[test]
    fn the_range_space_solve_matches_lu_at_the_knees_size() {
        // 12 speeds and 6 constraints, as the extension leg has; M = GᵀG + I
        // is positive definite with entries of mixed sign and size.
        let mut next = crate::test_random::uniform(12345);
        let mut entry = |_: usize, _: usize| next();
        let g = SMatrix::<f64, 12, 12>::from_fn(&mut entry);
        let m = g.transpose() * g + SMatrix::<f64, 12, 12>::identity();
        let f = SVector::<f64, 12>::from_fn(&mut entry) * 3.0;
        let a = SMatrix::<f64, 6, 12>::from_fn(&mut entry);
        let c = SVector::<f64, 6>::from_fn(&mut entry);
        let (u1, l1) = range_space(&m, &f, &a, &c).expect("positive definite");
        let (u2, l2) = augmented::<12, 6, 18>(&m, &f, &a, &c).expect("regular");
        assert!((u1 - u2).amax() < 1e-10 * u2.amax(), "{u1} {u2}");
        assert!((l1 - l2).amax() < 1e-10 * l2.amax(), "{l1} {l2}");
        // And it solves the system it was given.
        assert!((m * u1 - f - a.transpose() * l1).amax() < 1e-11 * f.amax());
        assert!((a * u1 - c).amax() < 1e-12);
        let l = cholesky(&m).expect("positive definite").l;
        assert!((l * l.transpose() - m).amax() < 1e-13 * m.amax());
    }

    #[test]
    fn an_indefinite_mass_matrix_has_no_cholesky_factor() {
        let m = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        assert!(cholesky(&m).is_none());
        assert!(cholesky(&SMatrix::<f64, 1, 1>::new(f64::NAN)).is_none());
    }

    #[test]
    fn redundant_constraints_are_an_error() {
        let m = SMatrix::<f64, 1, 1>::identity();
        let f = SVector::<f64, 1>::zeros();
        let a = SMatrix::<f64, 2, 1>::new(1.0, 1.0);
        let c = SVector::<f64, 2>::zeros();
        assert_eq!(solve::<1, 2, 3>(&m, &f, &a, &c), Err(SolveError::Singular));
        assert_eq!(solve::<1, 2, 4>(&m, &f, &a, &c), Err(SolveError::Size));
    }
}

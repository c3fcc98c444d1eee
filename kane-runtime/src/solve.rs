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
        }
    }
}

impl std::error::Error for SolveError {}

/// Solves the augmented system by LU for the speeds' derivatives `u'` and
/// the multipliers `λ` (the constraint forces). `NA` must be `NU + NC`.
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
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::Singular);
    }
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
    fn redundant_constraints_are_an_error() {
        let m = SMatrix::<f64, 1, 1>::identity();
        let f = SVector::<f64, 1>::zeros();
        let a = SMatrix::<f64, 2, 1>::new(1.0, 1.0);
        let c = SVector::<f64, 2>::zeros();
        assert_eq!(solve::<1, 2, 3>(&m, &f, &a, &c), Err(SolveError::Singular));
        assert_eq!(solve::<1, 2, 4>(&m, &f, &a, &c), Err(SolveError::Size));
    }
}

//! LU factorisation with partial pivoting, written out: the implicit
//! integrator solves with its two Newton matrices several times a step, and
//! nalgebra's triangular solves go through dynamically sized views (see
//! `solve.rs` for the same finding on the Cholesky factor). Generic over
//! nalgebra's dimension, so that a size fixed at compile time keeps its
//! storage on the stack and its loops' bounds constant.

use nalgebra::allocator::Allocator;
use nalgebra::{ComplexField, DefaultAllocator, Dim, OMatrix, OVector, U1};

/// `P A = L U` of a square matrix, real or complex: of the leading `n × n`
/// block of its `D × D` storage, so that a system reduced to fewer
/// unknowns than the integrator's states (see `radau.rs`) keeps the same
/// storage.
#[derive(Clone, Debug)]
pub(crate) struct Lu<T: ComplexField<RealField = f64> + Copy, D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// `L` strictly below the diagonal (its diagonal is ones), `U` on and
    /// above it.
    lu: OMatrix<T, D, D>,
    /// Row `k` of `P A` is row `rows[k]` of `A`.
    rows: OVector<usize, D>,
    /// The size of the factorised block.
    n: usize,
}

impl<T: ComplexField<RealField = f64> + Copy, D: Dim> Lu<T, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// The factors of `a`'s leading `n × n` block (the rest of `a` is
    /// ignored), pivoting on the entry of largest |re| + |im| in each
    /// column, as LAPACK and nalgebra do. A singular block still has
    /// factors, with a zero on `U`'s diagonal that [`Lu::solve`] refuses.
    pub(crate) fn new(mut a: OMatrix<T, D, D>, n: usize) -> Self {
        let (size, _) = a.shape_generic();
        assert!(n <= size.value(), "a block of {n} rows in a matrix of {}", size.value());
        let mut rows = OVector::<usize, D>::from_fn_generic(size, U1, |i, _| i);
        for k in 0..n {
            let mut p = k;
            for i in k + 1..n {
                if a[(i, k)].norm1() > a[(p, k)].norm1() {
                    p = i;
                }
            }
            if p != k {
                a.swap_rows(k, p);
                rows.swap_rows(k, p);
            }
            let pivot = a[(k, k)];
            if pivot == T::zero() {
                continue;
            }
            let inverse = T::one() / pivot;
            for i in k + 1..n {
                a[(i, k)] *= inverse;
            }
            // Column by column: nalgebra stores columns contiguously.
            for j in k + 1..n {
                let akj = a[(k, j)];
                for i in k + 1..n {
                    let lik = a[(i, k)];
                    a[(i, j)] -= lik * akj;
                }
            }
        }
        Lu { lu: a, rows, n }
    }

    /// `x` with `A x = b`, or `None` if `A` is singular (for a leading
    /// block, `b`'s and `x`'s first `n` entries; `x`'s others are zero).
    pub(crate) fn solve(&self, b: &OVector<T, D>) -> Option<OVector<T, D>> {
        let (lu, n) = (&self.lu, self.n);
        let mut x =
            OVector::<T, D>::from_fn_generic(
                b.shape_generic().0,
                U1,
                |i, _| {
                    if i < n { b[self.rows[i]] } else { T::zero() }
                },
            );
        for j in 0..n {
            let xj = x[j];
            for i in j + 1..n {
                x[i] -= lu[(i, j)] * xj;
            }
        }
        for j in (0..n).rev() {
            let d = lu[(j, j)];
            if d == T::zero() {
                return None;
            }
            x[j] /= d;
            let xj = x[j];
            for i in 0..j {
                x[i] -= lu[(i, j)] * xj;
            }
        }
        Some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_random::uniform as entries;
    use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector};

    #[test]
    fn a_real_solve_matches_nalgebras_and_its_residual_is_rounding() {
        let mut next = entries(7);
        let a = SMatrix::<f64, 24, 24>::from_fn(|_, _| next());
        let b = SVector::<f64, 24>::from_fn(|_, _| next());
        let x = Lu::new(a, 24).solve(&b).expect("a random matrix is regular");
        let reference = a.lu().solve(&b).expect("regular");
        assert!(
            (x - reference).amax() <= 1e-12 * reference.amax(),
            "{}",
            (x - reference).amax()
        );
        assert!((a * x - b).amax() <= 1e-13 * a.amax() * x.amax());
    }

    #[test]
    fn a_complex_solve_matches_nalgebras_and_its_residual_is_rounding() {
        let mut next = entries(11);
        let a = SMatrix::<Complex<f64>, 24, 24>::from_fn(|_, _| Complex::new(next(), next()));
        let b = SVector::<Complex<f64>, 24>::from_fn(|_, _| Complex::new(next(), next()));
        let x = Lu::new(a, 24).solve(&b).expect("a random matrix is regular");
        let reference = a.lu().solve(&b).expect("regular");
        let size = |v: &SVector<Complex<f64>, 24>| v.iter().map(|c| c.norm()).fold(0.0, f64::max);
        assert!(size(&(x - reference)) <= 1e-12 * size(&reference));
        assert!(size(&(a * x - b)) <= 1e-13 * 24.0 * size(&x));
    }

    #[test]
    fn a_leading_block_is_solved_as_if_alone() {
        // Garbage outside the 10 × 10 block, which a solve must not read.
        let mut next = entries(13);
        let a = SMatrix::<f64, 24, 24>::from_fn(|_, _| next());
        let b = SVector::<f64, 24>::from_fn(|_, _| next());
        let x = Lu::new(a, 10).solve(&b).expect("a random block is regular");
        let block = a.fixed_view::<10, 10>(0, 0).into_owned();
        let reference = block.lu().solve(&b.fixed_rows::<10>(0).into_owned()).expect("regular");
        assert!((x.fixed_rows::<10>(0) - reference).amax() <= 1e-12 * reference.amax());
        assert!(x.rows(10, 14).iter().all(|&v| v == 0.0));
    }

    #[test]
    fn a_row_exchange_is_needed_and_made() {
        // A zero in the first pivot position: without pivoting, a division by zero.
        let a = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0);
        let b = SVector::<f64, 3>::new(3.0, 2.0, 4.0);
        let x = Lu::new(a, 3).solve(&b).expect("regular");
        assert!((x - SVector::<f64, 3>::new(1.0, 1.0, 1.0)).amax() <= 1e-15);
    }

    #[test]
    fn a_singular_matrix_has_no_solution() {
        let a = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(Lu::new(a, 3).solve(&SVector::<f64, 3>::new(1.0, 2.0, 3.0)).is_none());
    }

    #[test]
    fn a_run_time_size_factorises_as_the_fixed_one_does() {
        // The same arithmetic in the same order: equal to the last bit.
        let mut next = entries(17);
        let a = SMatrix::<f64, 12, 12>::from_fn(|_, _| next());
        let b = SVector::<f64, 12>::from_fn(|_, _| next());
        let fixed = Lu::new(a, 9).solve(&b).expect("regular");
        let dynamic = Lu::new(DMatrix::from_column_slice(12, 12, a.as_slice()), 9)
            .solve(&DVector::from_column_slice(b.as_slice()))
            .expect("regular");
        assert_eq!(fixed.as_slice(), dynamic.as_slice());
        let block = a.fixed_view::<9, 9>(0, 0).into_owned();
        let reference = block.lu().solve(&b.fixed_rows::<9>(0).into_owned()).expect("regular");
        assert!((dynamic.rows(0, 9) - reference).amax() <= 1e-12 * reference.amax());
    }
}

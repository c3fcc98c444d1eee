//! Eigenvalues of a real square matrix that always return.
//!
//! `nalgebra`'s `complex_eigenvalues` iterates without a cap, loops for
//! ever on a non-finite entry, and loses the small eigenvalues of a matrix
//! whose entries span many orders of magnitude (a state matrix with a
//! kinematic `1` beside `g/l = 1e300`): its QR iteration is backward stable
//! only relative to the largest entry. Here the matrix is first balanced
//! (a diagonal similarity by powers of two, exact, as LAPACK's `dgebal`
//! does, so that each row and column have comparable size), then scaled by
//! a power of two to entries of order one, and only then reduced to Schur
//! form with a capped number of iterations.

use crate::Error;
use nalgebra::{Complex, DMatrix, Schur};

/// Sweeps of balancing allowed; each sweep changes the scales by powers of
/// two and a sweep that changes nothing ends it, so this only guards
/// against cycling.
const MAX_BALANCE_SWEEPS: usize = 64;

/// The eigenvalues of `a`, in the order of the Schur form's diagonal. An
/// empty matrix has none. Fails on a non-finite entry, if the QR iteration
/// does not converge, or if an eigenvalue is beyond the range of `f64`.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, Error> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "eigenvalues of a non-square matrix");
    if n == 0 {
        return Ok(Vec::new());
    }
    if a.iter().any(|x| !x.is_finite()) {
        return Err(Error::Model("the matrix has a non-finite entry".into()));
    }
    let mut m = a.clone();
    balance(&mut m);
    let scale = power_of_two_near(m.amax());
    m /= scale;
    // LAPACK's `dhseqr` allows 30 iterations per eigenvalue, at least 300.
    let max_iter = 30 * n.max(10);
    let schur = Schur::try_new(m, f64::EPSILON, max_iter)
        .ok_or_else(|| Error::Model(format!("the eigenvalue iteration did not converge in {max_iter} steps")))?;
    let (_, t) = schur.unpack();
    let eig: Vec<Complex<f64>> = diagonal_blocks(&t).into_iter().map(|z| z * scale).collect();
    if eig.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Model(
            "an eigenvalue is beyond the range of f64 (larger than 1.8e308)".into(),
        ));
    }
    Ok(eig)
}

/// Balances `m` in place by `D⁻¹ m D` with `D` diagonal powers of two
/// (Parlett and Reinsch), measuring rows and columns by their largest
/// off-diagonal entry so that nothing overflows, even near `f64::MAX`.
fn balance(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for _ in 0..MAX_BALANCE_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let off = |x: &mut dyn Iterator<Item = (usize, f64)>| {
                x.filter(|&(k, _)| k != i).fold(0.0f64, |s, (_, v)| s.max(v.abs()))
            };
            let c = off(&mut m.column(i).iter().copied().enumerate());
            let r = off(&mut m.row(i).iter().copied().enumerate());
            if c == 0.0 || r == 0.0 {
                continue;
            }
            // The power of two f with c f ≈ r / f, at most 2^±512 a step so
            // that f itself is finite; later sweeps take the rest.
            let k = ((r.log2() - c.log2()) / 2.0).round().clamp(-512.0, 512.0) as i32;
            let f = 2f64.powi(k);
            // As LAPACK: only a clear improvement, so that the sweeps end.
            if k != 0 && c * f + r / f < 0.95 * (c + r) {
                m.column_mut(i).scale_mut(f);
                m.row_mut(i).unscale_mut(f);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// The power of two at or below `x` (1 for 0), so that dividing by it is
/// exact and brings the largest entry into `[1, 2)`; its exponent is kept
/// within the normal range so that it is neither infinite nor zero.
fn power_of_two_near(x: f64) -> f64 {
    if x == 0.0 {
        return 1.0;
    }
    2f64.powi(x.log2().floor().clamp(-1022.0, 1023.0) as i32)
}

/// The eigenvalues of a quasi-triangular Schur factor: its 1×1 blocks and
/// the pairs of its 2×2 blocks. `nalgebra`'s own version takes the square
/// root of minus the discriminant, which is NaN for a 2×2 block whose
/// discriminant rounds positive.
fn diagonal_blocks(t: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if k + 1 == n || t[(k + 1, k)] == 0.0 {
            out.push(Complex::new(t[(k, k)], 0.0));
            k += 1;
            continue;
        }
        let (a, b, c, d) = (t[(k, k)], t[(k, k + 1)], t[(k + 1, k)], t[(k + 1, k + 1)]);
        let mean = (a + d) / 2.0;
        let half = (a - d) / 2.0;
        let disc = half * half + b * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            out.push(Complex::new(mean - s, 0.0));
            out.push(Complex::new(mean + s, 0.0));
        } else {
            let s = (-disc).sqrt();
            out.push(Complex::new(mean, -s));
            out.push(Complex::new(mean, s));
        }
        k += 2;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::eigenvalues;
    use nalgebra::{Complex, DMatrix};

    fn sorted(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
        let mut e = eigenvalues(a).expect("eigenvalues");
        e.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        e
    }

    fn close(x: f64, y: f64, rel: f64) {
        assert!((x - y).abs() <= rel * y.abs().max(f64::MIN_POSITIVE), "{x} vs {y}");
    }

    /// The state matrix of a pendulum with `g/l = w2`: eigenvalues `±i√w2`.
    fn pendulum(w2: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w2, 0.0])
    }

    /// Two coupled pendulums (the double pendulum's pattern): the identity
    /// beside a stiffness block of size `k`.
    fn chain(k: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0,
                0.0,
                1.0,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                -2.0 * k,
                k,
                0.0,
                0.0, //
                2.0 * k,
                -2.0 * k,
                0.0,
                0.0,
            ],
        )
    }

    #[test]
    fn the_empty_matrix_has_no_eigenvalues() {
        assert!(eigenvalues(&DMatrix::zeros(0, 0)).expect("empty").is_empty());
    }

    #[test]
    fn non_finite_entries_are_an_error_not_a_hang() {
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let err = eigenvalues(&chain(x)).expect_err("non-finite");
            assert!(err.to_string().contains("non-finite"), "{err}");
        }
    }

    #[test]
    fn huge_and_tiny_scales_keep_every_eigenvalue() {
        // The eigenvalues of `chain(k)` are ±i√((2 ± √2) k).
        for k in [1e-300, 1e-150, 1.0, 1e150, 1e300, 8e307] {
            let e = sorted(&chain(k));
            let (slow, fast) = (((2.0 - 2f64.sqrt()) * k).sqrt(), ((2.0 + 2f64.sqrt()) * k).sqrt());
            let im: Vec<f64> = e.iter().map(|z| z.im).collect();
            for z in &e {
                assert!(z.re.abs() <= 1e-12 * fast, "k = {k}: {e:?}");
            }
            let mut want = [-fast, -slow, slow, fast];
            want.sort_by(f64::total_cmp);
            let mut got = im.clone();
            got.sort_by(f64::total_cmp);
            for (g, w) in got.iter().zip(want) {
                close(*g, w, 1e-12);
            }
        }
        for w2 in [1e-308, 1e308] {
            let e = sorted(&pendulum(w2));
            close(e[1].im, w2.sqrt(), 1e-14);
        }
    }

    #[test]
    fn an_eigenvalue_beyond_f64_is_an_error() {
        // The eigenvalues are 0 and −3e308: the matrix is finite, its
        // spectrum is not.
        let a = DMatrix::from_row_slice(2, 2, &[-1.5e308, -1.5e308, -1.5e308, -1.5e308]);
        let err = eigenvalues(&a).expect_err("overflow");
        assert!(err.to_string().contains("beyond the range"), "{err}");
    }

    #[test]
    fn real_pairs_from_two_by_two_blocks_are_not_nan() {
        // A saddle: ±3, and a rotation: ±2i, coupled.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 1.0, 0.5, 0.0, //
                9.0, 0.0, 0.0, 0.25, //
                0.0, 0.0, 0.0, 1.0, //
                0.0, 0.0, -4.0, 0.0,
            ],
        );
        let e = sorted(&a);
        let want = [(-3.0, 0.0), (0.0, -2.0), (0.0, 2.0), (3.0, 0.0)];
        for (z, (re, im)) in e.iter().zip(want) {
            assert!((z.re - re).abs() < 1e-12 && (z.im - im).abs() < 1e-12, "{e:?}");
        }
    }
}

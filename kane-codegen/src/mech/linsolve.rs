//! Symbolic solution of small linear systems (kinematical differential
//! equations in general form, dependent quantities).

use crate::Error;
use crate::expr::Expr;

/// Solves `a x = b` by Gaussian elimination, pivoting on the first entry
/// that is not structurally zero (numeric pivots preferred, since they keep
/// expressions small). Fails if the matrix is structurally singular.
pub fn solve(mut a: Vec<Vec<Expr>>, mut b: Vec<Expr>) -> Result<Vec<Expr>, Error> {
    let n = b.len();
    if a.len() != n || a.iter().any(|r| r.len() != n) {
        return Err(Error::Model(format!(
            "a linear system needs a square matrix; got {} equations",
            n
        )));
    }
    for col in 0..n {
        let candidates = col..n;
        let pivot = candidates
            .clone()
            .find(|&r| a[r][col].as_number().is_some_and(|x| !x.is_zero()))
            .or_else(|| candidates.clone().find(|&r| !a[r][col].is_zero()))
            .ok_or_else(|| Error::Model(format!("the linear system is singular in unknown {}", col + 1)))?;
        a.swap(col, pivot);
        b.swap(col, pivot);
        let inv = a[col][col].recip();
        for r in 0..n {
            if r == col || a[r][col].is_zero() {
                continue;
            }
            let factor = a[r][col] * inv;
            for k in col..n {
                a[r][k] = a[r][k] - factor * a[col][k];
            }
            b[r] = b[r] - factor * b[col];
        }
    }
    Ok((0..n).map(|i| b[i] / a[i][i]).collect())
}

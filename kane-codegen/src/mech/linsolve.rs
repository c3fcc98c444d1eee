//! Symbolic solution of small linear systems (kinematical differential
//! equations in general form).

use crate::Error;
use crate::eval::{Env, eval};
use crate::expr::{Expr, SymKind, Symbol};

/// The configuration pivots are judged at: every coordinate zero, every
/// other symbol one. A symbolic pivot that vanishes there (such as `sin q`
/// where `cos q` would do) would make the solution singular at the
/// reference pose, so such pivots are avoided.
struct Reference;

impl Env for Reference {
    fn symbol(&self, s: Symbol) -> Option<f64> {
        Some(if s.kind() == SymKind::Coordinate { 0.0 } else { 1.0 })
    }
}

fn pivot_score(e: Expr) -> (u8, f64) {
    if e.is_zero() {
        return (0, 0.0);
    }
    if let Some(n) = e.as_number() {
        return (3, n.to_f64().abs());
    }
    match eval(e, &Reference) {
        Ok(v) if v.is_finite() && v.abs() > 1e-9 => (2, v.abs()),
        _ => (1, 0.0),
    }
}

/// Solves `a x = b` by Gauss-Jordan elimination. Pivots are chosen among the
/// entries that are not structurally zero: numbers first (they keep
/// expressions small), then expressions largest in magnitude at the
/// reference pose (all coordinates zero), then any. Fails if the matrix is
/// structurally singular.
pub fn solve(mut a: Vec<Vec<Expr>>, mut b: Vec<Expr>) -> Result<Vec<Expr>, Error> {
    let n = b.len();
    if a.len() != n || a.iter().any(|r| r.len() != n) {
        return Err(Error::Model(format!(
            "a linear system needs a square matrix; got {n} equations"
        )));
    }
    for col in 0..n {
        let (pivot, score) = (col..n)
            .map(|r| (r, pivot_score(a[r][col])))
            .max_by(|x, y| {
                x.1.partial_cmp(&y.1)
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(y.0.cmp(&x.0))
            })
            .expect("non-empty range");
        if score.0 == 0 {
            return Err(Error::Model(format!(
                "the linear system is singular in unknown {}",
                col + 1
            )));
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let inv = a[col][col].recip();
        for r in 0..n {
            if r == col || a[r][col].is_zero() {
                continue;
            }
            let factor = a[r][col] * inv;
            let pivot_row = a[col].clone();
            for (x, p) in a[r].iter_mut().zip(pivot_row).skip(col) {
                *x -= factor * p;
            }
            let sub = factor * b[col];
            b[r] -= sub;
        }
    }
    Ok((0..n).map(|i| b[i] / a[i][i]).collect())
}

//! The numerical rank of a constraint Jacobian, and which constraints a
//! deficiency involves.
//!
//! Redundant constraints (the same condition twice) and tangent ones (two
//! surfaces that touch where they are evaluated) make the rows of `A`
//! linearly dependent; the constrained solve then still "succeeds", with
//! multipliers of 1e7 and more that mean nothing. The test is an SVD of `A`
//! with each row scaled to unit length, so that how a constraint is written
//! (`x = 0` or `1000*x = 0`, metres or millimetres) does not change the
//! verdict, against a relative tolerance.

use crate::Error;
use nalgebra::DMatrix;

/// Singular values of the row-normalised Jacobian at or below this are a
/// deficiency. States come from a Newton solve to `|g| < 1e-14`, and near a
/// tangency `g` grows quadratically with the distance from it, so a tangent
/// pair is only resolved to about `√1e-14 = 1e-7` in the angle between the
/// gradients: the tolerance sits a decade above that. A regular model at a
/// state this close to degenerate has multipliers amplified a million-fold.
pub const RELATIVE_TOLERANCE: f64 = 1e-6;

/// A cap on the SVD's iterations (it converges in a few per singular
/// value); a matrix that does not converge gets no verdict rather than a
/// hang.
const MAX_SVD_ITERATIONS: usize = 1000;

/// A left singular vector's entries below this fraction of its largest do
/// not implicate their row.
const INVOLVED: f64 = 1e-3;

/// The rows of `a` (m × n, m ≤ n) involved in a rank deficiency: the rows
/// that are zero, and the rows that carry a left singular vector whose
/// singular value is at most [`RELATIVE_TOLERANCE`] once every row has unit
/// length. Empty if the rows are independent, and for a non-finite `a`.
pub fn dependent_rows(a: &DMatrix<f64>) -> Vec<usize> {
    // A non-finite entry is the solve's to report; nalgebra's SVD would
    // not return on it.
    if a.iter().any(|x| !x.is_finite()) {
        return Vec::new();
    }
    let mut unit = a.clone();
    let mut rows = Vec::new();
    for (r, mut row) in unit.row_iter_mut().enumerate() {
        let n = row.norm();
        if n == 0.0 {
            rows.push(r);
        } else {
            row /= n;
        }
    }
    if !rows.is_empty() || a.nrows() == 0 {
        return rows;
    }
    // More rows than columns are dependent however they are arranged.
    if a.nrows() > a.ncols() {
        return (0..a.nrows()).collect();
    }
    let Some(svd) = unit.try_svd(true, false, f64::EPSILON, MAX_SVD_ITERATIONS) else {
        return Vec::new();
    };
    let u = svd.u.expect("asked for U");
    for (k, &s) in svd.singular_values.iter().enumerate() {
        if s > RELATIVE_TOLERANCE {
            continue;
        }
        let col = u.column(k);
        let peak = col.amax();
        rows.extend((0..a.nrows()).filter(|&r| col[r].abs() > INVOLVED * peak));
    }
    rows.sort_unstable();
    rows.dedup();
    rows
}

/// The rows that the weakest direction of `a` involves: those carrying the
/// left singular vector of the smallest singular value, without
/// normalising the rows. For a solve that has shown itself singular some
/// other way (a Newton iteration converging only linearly), where the rows'
/// own scale is all there is to go by.
pub fn weakest_rows(a: &DMatrix<f64>) -> Vec<usize> {
    if a.nrows() == 0 || a.iter().any(|x| !x.is_finite()) {
        return Vec::new();
    }
    let Some(svd) = a.clone().try_svd(true, false, f64::EPSILON, MAX_SVD_ITERATIONS) else {
        return Vec::new();
    };
    let u = svd.u.expect("asked for U");
    let k = svd.singular_values.imin();
    let col = u.column(k);
    let peak = col.amax();
    (0..a.nrows()).filter(|&r| col[r].abs() > INVOLVED * peak).collect()
}

/// `` `a` ``, `` `a` and `b` ``, `` `a`, `b` and `c` ``.
pub fn listed(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

/// Fails, naming the constraints involved (`names`, one per row of `a`),
/// if the rows of `a` are numerically dependent; `what` says which
/// Jacobian it is.
pub fn check(a: &DMatrix<f64>, names: &[&str], what: &str) -> Result<(), Error> {
    let rows = dependent_rows(a);
    if rows.is_empty() {
        return Ok(());
    }
    let involved: Vec<&str> = rows.iter().map(|&r| names[r]).collect();
    let (verb, fix) = if involved.len() == 1 {
        (
            "has a vanishing gradient",
            "write it so that its gradient does not vanish where it holds",
        )
    } else {
        (
            "are redundant or tangent",
            "remove the redundant one, or evaluate where the constraints cross rather than touch",
        )
    };
    Err(Error::Model(format!(
        "the constraint{} {} {verb} at this state ({what} is rank-deficient at relative tolerance \
         {RELATIVE_TOLERANCE:e}): {fix}",
        if involved.len() == 1 { "" } else { "s" },
        listed(&involved),
    )))
}

#[cfg(test)]
mod tests {
    use super::{check, dependent_rows, listed, weakest_rows};
    use nalgebra::DMatrix;

    #[test]
    fn independent_rows_pass_whatever_their_scale() {
        let a = DMatrix::from_row_slice(2, 3, &[1e-9, 0.0, 0.0, 0.0, 1e9, 1.0]);
        assert!(dependent_rows(&a).is_empty());
        assert!(dependent_rows(&DMatrix::zeros(0, 4)).is_empty());
    }

    #[test]
    fn a_scaled_copy_and_a_near_tangent_pair_are_found() {
        // Row 2 is twice row 0; row 1 is independent.
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 0.0, 0.0, 1.0, 2.0, 4.0, 0.0]);
        assert_eq!(dependent_rows(&a), vec![0, 2]);
        // Two unit gradients 1e-7 rad apart (two circles that touch, as
        // Newton's method leaves them): dependent. 1e-4 rad apart: not.
        let pair = |e: f64| DMatrix::from_row_slice(2, 2, &[e, 1.0, e, -1.0]);
        assert_eq!(dependent_rows(&pair(1e-7)), vec![0, 1]);
        assert!(dependent_rows(&pair(1e-4)).is_empty());
    }

    #[test]
    fn more_rows_than_columns_are_all_dependent() {
        let a = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        assert_eq!(dependent_rows(&a), vec![0, 1, 2]);
    }

    #[test]
    fn a_zero_row_is_found_alone() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(dependent_rows(&a), vec![1]);
    }

    #[test]
    fn the_weakest_direction_names_its_rows() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2e-7]);
        assert_eq!(weakest_rows(&a), vec![1]);
    }

    #[test]
    fn the_error_names_the_constraints() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -3.0, 0.0]);
        let err = check(&a, &["floor", "wall", "wall_again"], "the constraint matrix A").expect_err("redundant");
        let msg = err.to_string();
        assert!(
            msg.contains("constraints `wall` and `wall_again` are redundant"),
            "{msg}"
        );
        assert!(!msg.contains("floor"), "{msg}");
        assert_eq!(listed(&["a", "b", "c"]), "`a`, `b` and `c`");
    }
}

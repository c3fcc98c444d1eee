//! Symbolic solution of the kinematical equations in general form,
//! `W(q) q' = r`, exact wherever `W` is regular.
//!
//! Gaussian elimination on symbolic entries divides by pivots such as
//! `cos q` that vanish at states where `W` is regular, and nothing
//! simplifies the spurious factor away. So the system is split by its
//! structure alone into irreducible diagonal blocks (a block-triangular
//! form), solved in order, and each block by its adjugate over its
//! determinant. `det W` is the product of the blocks' determinants, so
//! every division is by a quantity that vanishes only where `W` is
//! singular. Each symbolic block also yields a [`Check`] that the
//! evaluator and the generated code apply at run time.

use crate::Error;
use crate::expr::{Expr, Number};
use rustc_hash::FxHashMap;

/// The largest symbolic block solved by its adjugate: its minors number
/// `C(2n, n)` (12,870 at 8), so larger blocks would swamp the derivation.
pub const MAX_SYMBOLIC_BLOCK: usize = 8;

/// The regularity test of one symbolic diagonal block `B` of `W`, rows
/// `R`, judged against those rows of `W` whole.
///
/// By Hadamard's inequality and the means' inequality, `|det B| <= Π_i |B_i|
/// <= (|W_R|_F² / n)^(n/2)`, with equality for orthogonal rows of equal
/// norm (a rotation's). The ratio is unchanged by scaling `W`, and it falls
/// to rounding where `W` is singular to working precision, including where
/// a whole row vanishes (a gimbal lock often looks so). Per-row scaling
/// would hide that, so the rows share one scale.
#[derive(Clone, Debug)]
pub struct Check {
    /// The block's rows: indices of the speeds whose definitions they are.
    pub rows: Vec<usize>,
    /// `det B`.
    pub det: Expr,
    /// `(|W_R|_F² / n)^n`, the square of the bound.
    pub scale: Expr,
}

impl Check {
    /// `tol²` in `(det B)² > tol² scale`, with `tol` eight roundings per row.
    pub fn threshold(&self) -> f64 {
        let tol = 8.0 * self.rows.len() as f64 * f64::EPSILON;
        tol * tol
    }

    /// Whether the block is regular, given the values of `det` and `scale`:
    /// false where it is singular to working precision (a zero, not-a-number
    /// or infinite value included).
    pub fn regular(&self, det: f64, scale: f64) -> bool {
        det * det > self.threshold() * scale
    }
}

/// The solution of `W x = r`, with the run-time checks its blocks need.
pub struct Solution {
    /// `x`.
    pub x: Vec<Expr>,
    /// One check for every block whose determinant is not a nonzero number.
    pub checks: Vec<Check>,
}

/// Solves `a x = b`. Fails if `a` is structurally singular, numerically
/// singular in a block of numbers, or has a coupled symbolic block larger
/// than [`MAX_SYMBOLIC_BLOCK`].
pub fn solve(a: Vec<Vec<Expr>>, b: Vec<Expr>) -> Result<Solution, Error> {
    let n = b.len();
    if a.len() != n || a.iter().any(|r| r.len() != n) {
        return Err(Error::Model(format!(
            "a linear system needs a square matrix; got {n} equations"
        )));
    }
    let matched = match_rows(&a)?;
    let mut x: Vec<Option<Expr>> = vec![None; n];
    let mut checks = Vec::new();
    for cols in blocks(&a, &matched) {
        let rows: Vec<usize> = cols.iter().map(|&c| matched[c]).collect();
        let rhs: Vec<Expr> = rows
            .iter()
            .map(|&r| {
                let known = (0..n).filter_map(|c| x[c].map(|xc| a[r][c] * xc));
                b[r] - known.sum::<Expr>()
            })
            .collect();
        let block: Vec<Vec<Expr>> = rows.iter().map(|&r| cols.iter().map(|&c| a[r][c]).collect()).collect();
        let solved = if block.iter().flatten().all(|e| e.as_number().is_some()) {
            numeric(block, rhs, &rows)?
        } else {
            let full_rows: Vec<&[Expr]> = rows.iter().map(|&r| a[r].as_slice()).collect();
            let (xs, check) = symbolic(&block, &rhs, &full_rows, rows)?;
            checks.extend(check);
            xs
        };
        for (&c, v) in cols.iter().zip(solved) {
            x[c] = Some(v);
        }
    }
    Ok(Solution {
        x: x.into_iter().map(|v| v.expect("every unknown is in a block")).collect(),
        checks,
    })
}

/// A row for every column with a structurally nonzero entry (a perfect
/// matching, by augmenting paths), or the error naming an unknown no
/// equation can determine.
fn match_rows(a: &[Vec<Expr>]) -> Result<Vec<usize>, Error> {
    let n = a.len();
    let mut row_of: Vec<Option<usize>> = vec![None; n];
    let mut col_of: Vec<Option<usize>> = vec![None; n];
    for col in 0..n {
        let mut seen = vec![false; n];
        // Depth-first search for an augmenting path, with an explicit stack
        // of (column, next row to try) so no input recurses deeply.
        let mut stack = vec![(col, 0usize)];
        let mut path: Vec<(usize, usize)> = Vec::new();
        let mut found = false;
        while let Some(&mut (c, ref mut next)) = stack.last_mut() {
            let candidate = (*next..n).find(|&r| !seen[r] && !a[r][c].is_zero());
            let Some(r) = candidate else {
                stack.pop();
                path.pop();
                continue;
            };
            *next = r + 1;
            seen[r] = true;
            path.push((c, r));
            match col_of[r] {
                None => {
                    found = true;
                    break;
                }
                Some(owner) => stack.push((owner, 0)),
            }
        }
        if !found {
            return Err(Error::Model(format!(
                "the speed definitions cannot determine the rate of coordinate {}: W is singular",
                col + 1
            )));
        }
        for (c, r) in path {
            row_of[c] = Some(r);
            col_of[r] = Some(c);
        }
    }
    Ok(row_of.into_iter().map(|r| r.expect("matched")).collect())
}

/// The irreducible diagonal blocks, as sets of columns in the order they
/// can be solved: the strongly connected components (Tarjan's algorithm,
/// iterative) of the graph with an edge from column `j` to column `k` when
/// `j`'s matched row involves `k`. Tarjan's algorithm completes a component
/// only after every component it reaches, which is the solving order.
fn blocks(a: &[Vec<Expr>], matched: &[usize]) -> Vec<Vec<usize>> {
    let n = a.len();
    let succ: Vec<Vec<usize>> = (0..n)
        .map(|j| (0..n).filter(|&k| k != j && !a[matched[j]][k].is_zero()).collect())
        .collect();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut counter = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut work = vec![(root, 0usize)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut next)) = work.last_mut() {
            if let Some(&w) = succ[v].get(*next) {
                *next += 1;
                if index[w] == usize::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    work.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            work.pop();
            if let Some(&(parent, _)) = work.last() {
                low[parent] = low[parent].min(low[v]);
            }
            if low[v] == index[v] {
                let mut comp = Vec::new();
                while let Some(w) = stack.pop() {
                    on_stack[w] = false;
                    comp.push(w);
                    if w == v {
                        break;
                    }
                }
                comp.sort_unstable();
                out.push(comp);
            }
        }
    }
    out
}

/// Gauss-Jordan elimination on a block of numbers, pivoting on the largest
/// magnitude: exact for rationals, and no symbolic pivot can vanish.
fn numeric(mut a: Vec<Vec<Expr>>, mut b: Vec<Expr>, rows: &[usize]) -> Result<Vec<Expr>, Error> {
    let n = b.len();
    let magnitude = |e: Expr| e.as_number().map_or(0.0, |x: Number| x.to_f64().abs());
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| magnitude(a[i][col]).total_cmp(&magnitude(a[j][col])).then(j.cmp(&i)))
            .expect("non-empty range");
        if a[pivot][col].is_zero() {
            return Err(singular_numbers(rows));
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

fn singular_numbers(rows: &[usize]) -> Error {
    let list: Vec<String> = rows.iter().map(|r| (r + 1).to_string()).collect();
    Error::Model(format!(
        "the speed definitions {} have constant coefficients that are linearly dependent: W is singular",
        list.join(", ")
    ))
}

/// A symbolic block by Cramer's rule: `x = adj(B) r / det B`, with the
/// minors shared between the cofactors, and the block's regularity check
/// unless its determinant is a nonzero number.
fn symbolic(
    block: &[Vec<Expr>],
    rhs: &[Expr],
    full_rows: &[&[Expr]],
    rows: Vec<usize>,
) -> Result<(Vec<Expr>, Option<Check>), Error> {
    let n = block.len();
    if n > MAX_SYMBOLIC_BLOCK {
        return Err(Error::Model(format!(
            "the speed definitions couple {n} coordinates through coefficients that depend on the state; \
             at most {MAX_SYMBOLIC_BLOCK} can be solved together: define the speeds so that W is block-triangular"
        )));
    }
    let mut minors = Minors {
        b: block,
        memo: FxHashMap::default(),
    };
    let all = (1u32 << n) - 1;
    let cofactor = |m: &mut Minors, i: usize, j: usize| {
        let sign = if (i + j).is_multiple_of(2) { 1 } else { -1 };
        m.det(all & !(1 << i), all & !(1 << j)) * sign
    };
    let det = minors.det(all, all);
    if det.is_zero() {
        return Err(Error::Model(format!(
            "the speed definitions {} are linearly dependent: W is singular",
            rows.iter().map(|r| (r + 1).to_string()).collect::<Vec<_>>().join(", ")
        )));
    }
    let inv = det.recip();
    let x: Vec<Expr> = (0..n)
        .map(|j| {
            let num: Expr = (0..n)
                .filter(|&i| !rhs[i].is_zero())
                .map(|i| cofactor(&mut minors, i, j) * rhs[i])
                .sum();
            num * inv
        })
        .collect();
    let check = match det.as_number() {
        Some(_) => None,
        None => Some(Check {
            rows: {
                let mut sorted = rows;
                sorted.sort_unstable();
                sorted
            },
            det,
            scale: (full_rows
                .iter()
                .flat_map(|row| row.iter().map(|&e| e * e))
                .sum::<Expr>()
                * Expr::rational(1, n as i64))
            .powi(n as i64),
        }),
    };
    Ok((x, check))
}

/// Determinants of square sub-blocks, memoised by their row and column
/// sets, each expanded along its first row.
struct Minors<'a> {
    b: &'a [Vec<Expr>],
    memo: FxHashMap<(u32, u32), Expr>,
}

impl Minors<'_> {
    fn det(&mut self, rows: u32, cols: u32) -> Expr {
        if rows == 0 {
            return Expr::one();
        }
        if let Some(&d) = self.memo.get(&(rows, cols)) {
            return d;
        }
        let r = rows.trailing_zeros() as usize;
        let mut terms = Vec::new();
        let mut position = 0usize;
        for c in 0..self.b.len() {
            if cols & (1 << c) == 0 {
                continue;
            }
            let entry = self.b[r][c];
            if !entry.is_zero() {
                let sub = self.det(rows & !(1 << r), cols & !(1 << c));
                let sign = if position.is_multiple_of(2) { 1 } else { -1 };
                terms.push(entry * sub * sign);
            }
            position += 1;
        }
        let d: Expr = terms.into_iter().sum();
        self.memo.insert((rows, cols), d);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{Values, eval};
    use crate::expr::{SymKind, Symbol};

    fn q(name: &str) -> Expr {
        Expr::sym(Symbol::new(name, SymKind::Coordinate))
    }

    #[test]
    fn a_rotation_block_divides_by_its_determinant_only() {
        let th = q("th");
        let (c, s) = (th.cos(), th.sin());
        let r = [q("r1"), q("r2")];
        let sol = solve(vec![vec![c, s], vec![-s, c]], r.to_vec()).expect("regular");
        let mut v = Values::new();
        v.set(th.as_symbol().expect("a symbol"), std::f64::consts::FRAC_PI_2);
        v.set(r[0].as_symbol().expect("a symbol"), 0.3);
        v.set(r[1].as_symbol().expect("a symbol"), -0.7);
        // At θ = π/2, W = [[0, 1], [-1, 0]]: x = (0.7, 0.3).
        let x: Vec<f64> = sol.x.iter().map(|&e| eval(e, &v).expect("finite")).collect();
        assert!((x[0] - 0.7).abs() < 1e-15 && (x[1] - 0.3).abs() < 1e-15, "{x:?}");
        // det = cos² + sin², which the builder folds to 1: nothing to check.
        assert!(sol.checks.is_empty());
    }

    #[test]
    fn a_triangular_system_needs_no_check_and_no_division_by_a_state() {
        let (a, b) = (q("a"), q("b"));
        let sol = solve(
            vec![vec![Expr::one(), Expr::zero()], vec![Expr::one(), Expr::int(2)]],
            vec![a, b],
        )
        .expect("regular");
        assert!(sol.checks.is_empty());
        assert_eq!(sol.x[0], a);
        assert_eq!(sol.x[1], (b - a) * Expr::rational(1, 2));
    }

    #[test]
    fn blocks_come_in_solving_order() {
        // Row 0 involves unknowns 0 and 2, row 1 only 1, row 2 unknowns 1 and 2.
        let z = Expr::zero;
        let t = q("t0");
        let a = vec![
            vec![t, z(), t.cos()],
            vec![z(), Expr::one(), z()],
            vec![z(), t, Expr::one()],
        ];
        let matched = match_rows(&a).expect("matched");
        assert_eq!(blocks(&a, &matched), vec![vec![1], vec![2], vec![0]]);
    }

    #[test]
    fn singular_structure_and_dependent_numbers_are_errors() {
        let (z, one) = (Expr::zero(), Expr::one());
        assert!(solve(vec![vec![one, z], vec![one, z]], vec![one, one]).is_err());
        let two = Expr::int(2);
        assert!(solve(vec![vec![one, two], vec![two, Expr::int(4)]], vec![one, one]).is_err());
    }

    #[test]
    fn a_singular_symbolic_block_fails_its_check() {
        let th = q("th2");
        // Triangular, so `sin th` is a block of its own; its row's whole
        // norm, `(sin² th + 1)^½`, is the scale it is judged against.
        let sol = solve(
            vec![vec![th.sin(), Expr::one()], vec![Expr::zero(), Expr::one()]],
            vec![q("r"), q("s")],
        )
        .expect("structurally regular");
        let check = &sol.checks[0];
        let mut v = Values::new();
        v.set(th.as_symbol().expect("a symbol"), 0.0);
        let (d, s) = (eval(check.det, &v).expect("det"), eval(check.scale, &v).expect("scale"));
        assert!(!check.regular(d, s));
        v.set(th.as_symbol().expect("a symbol"), std::f64::consts::PI);
        let (d, s) = (eval(check.det, &v).expect("det"), eval(check.scale, &v).expect("scale"));
        assert!(
            !check.regular(d, s),
            "sin(π) = 1.2e-16 is singular to working precision"
        );
    }
}

//! Linearization of the constrained equations about an operating point.
//!
//! The state is split into independent and dependent coordinates and speeds.
//! Dependent coordinates follow the configuration constraints `g(q) = 0`,
//! dependent speeds follow `A u + b = 0`; the reduced equations in the
//! independent states are differentiated through those implicit relations
//! (as SymPy's `Linearizer` does), with every partial derivative taken
//! symbolically and only the final linear algebra done in numbers at the
//! operating point. The operating point may move (steady rolling): speeds
//! need not be zero and `u'` need not vanish there.

use crate::Error;
use crate::diff::diff;
use crate::eval::{Env, eval_many};
use crate::expr::{Expr, Symbol};
use crate::mech::{ConstraintKind, Equations, solve_augmented};
use nalgebra::Complex;
use nalgebra::{DMatrix, DVector};

/// Which coordinates and speeds are dependent. Empty lists choose them
/// automatically by column pivoting on the constraint Jacobians.
#[derive(Clone, Debug, Default)]
pub struct Partition {
    /// Dependent coordinates, one per configuration constraint.
    pub dependent_coordinates: Vec<Symbol>,
    /// Dependent speeds, one per constraint row.
    pub dependent_speeds: Vec<Symbol>,
}

/// `x' = A x + B r` in the independent states.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// State names: independent coordinates, then independent speeds.
    pub states: Vec<Symbol>,
    /// Inputs, in the order of `B`'s columns.
    pub inputs: Vec<Symbol>,
    /// The state matrix.
    pub a: DMatrix<f64>,
    /// The input matrix.
    pub b: DMatrix<f64>,
}

impl Linearization {
    /// The eigenvalues of `A`.
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        self.a.clone().complex_eigenvalues().iter().copied().collect()
    }

    /// The sub-system of the named states only (rows and columns of `A`,
    /// rows of `B`), for states that the others do not feed back into, such
    /// as a bicycle's lean and steer. Fails on an unknown name.
    pub fn keep(&self, names: &[Symbol]) -> Result<Linearization, Error> {
        let idx = names
            .iter()
            .map(|s| {
                self.states
                    .iter()
                    .position(|x| x == s)
                    .ok_or_else(|| Error::Model(format!("`{s}` is not an independent state")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let k = idx.len();
        Ok(Linearization {
            states: names.to_vec(),
            inputs: self.inputs.clone(),
            a: DMatrix::from_fn(k, k, |i, j| self.a[(idx[i], idx[j])]),
            b: DMatrix::from_fn(k, self.b.ncols(), |i, j| self.b[(idx[i], j)]),
        })
    }
}

/// Columns of `m` (rows × cols) to treat as dependent: `count` of them by
/// greedy pivoting on the largest remaining entry, skipping `avoid` where it
/// can.
pub(crate) fn pick_dependent(m: &DMatrix<f64>, count: usize) -> Result<Vec<usize>, Error> {
    let mut work = m.clone();
    let mut chosen = Vec::new();
    for row in 0..count {
        let (col, val) = (0..work.ncols())
            .filter(|c| !chosen.contains(c))
            .map(|c| (c, work[(row, c)].abs()))
            .fold((usize::MAX, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        if col == usize::MAX || val < 1e-12 {
            return Err(Error::Model(
                "the constraints are redundant at the operating point".into(),
            ));
        }
        let p = work[(row, col)];
        for r in row + 1..work.nrows() {
            let factor = work[(r, col)] / p;
            for c in 0..work.ncols() {
                work[(r, c)] -= factor * work[(row, c)];
            }
        }
        chosen.push(col);
    }
    chosen.sort_unstable();
    Ok(chosen)
}

fn indices(all: &[Symbol], chosen: &[Symbol], what: &str) -> Result<Vec<usize>, Error> {
    chosen
        .iter()
        .map(|s| {
            all.iter()
                .position(|x| x == s)
                .ok_or_else(|| Error::Model(format!("`{s}` is not a {what}")))
        })
        .collect()
}

/// The basis `P` with `δx = P δx_i` for `J δx = 0`, independent columns
/// `ind`, dependent columns `dep`: identity rows for `ind`, `-J_d⁻¹ J_i`
/// rows for `dep`.
fn null_basis(j: &DMatrix<f64>, ind: &[usize], dep: &[usize]) -> Result<DMatrix<f64>, Error> {
    let n = ind.len() + dep.len();
    if dep.is_empty() {
        return Ok(DMatrix::identity(n, n));
    }
    let jd = DMatrix::from_fn(dep.len(), dep.len(), |r, c| j[(r, dep[c])]);
    let ji = DMatrix::from_fn(dep.len(), ind.len(), |r, c| j[(r, ind[c])]);
    let sol = jd
        .lu()
        .solve(&(-ji))
        .ok_or_else(|| Error::Model("the dependent block of the constraints is singular".into()))?;
    let mut p = DMatrix::zeros(n, ind.len());
    for (k, &i) in ind.iter().enumerate() {
        p[(i, k)] = 1.0;
    }
    for (k, &d) in dep.iter().enumerate() {
        p.row_mut(d).copy_from(&sol.row(k));
    }
    Ok(p)
}

/// Linearizes `eq` about the operating point `env` with respect to the
/// independent states and the `inputs`.
pub fn linearize(eq: &Equations, env: &dyn Env, inputs: &[Symbol], part: &Partition) -> Result<Linearization, Error> {
    eq.check_kinematics(env)?;
    let (nq, nu, nr) = (eq.coordinates.len(), eq.speeds.len(), inputs.len());
    let holo: Vec<usize> = (0..eq.constraints.len())
        .filter(|&i| eq.constraints[i].kind == ConstraintKind::Configuration)
        .collect();
    let m = eq.constraints.len();
    let vars: Vec<Symbol> = eq.coordinates.iter().chain(&eq.speeds).chain(inputs).copied().collect();
    let nv = vars.len();

    // Expressions whose values and partials are needed: M, f, A, c, b, q', g.
    let mut base: Vec<Expr> = eq.mass_matrix.iter().flatten().copied().collect();
    base.extend(&eq.forcing);
    base.extend(eq.constraint_matrix.iter().flatten());
    base.extend(&eq.constraint_rhs);
    base.extend(&eq.constraint_bias);
    base.extend(&eq.kinematics);
    base.extend(holo.iter().map(|&i| eq.constraints[i].expr));
    let mut all = base.clone();
    for &x in &vars {
        all.extend(base.iter().map(|&e| diff(e, x)));
    }
    let vals = eval_many(&all, env)?;
    let nb = base.len();
    let block = |k: usize| &vals[k * nb..(k + 1) * nb];

    // Unpack one block (values or a partial) into its pieces.
    struct Parts {
        mm: DMatrix<f64>,
        f: DVector<f64>,
        a: DMatrix<f64>,
        c: DVector<f64>,
        b: DVector<f64>,
        k: DVector<f64>,
        g: DVector<f64>,
    }
    let unpack = |v: &[f64]| {
        let mut o = 0;
        let mut take = |k: usize| {
            o += k;
            &v[o - k..o]
        };
        Parts {
            mm: DMatrix::from_row_slice(nu, nu, take(nu * nu)),
            f: DVector::from_row_slice(take(nu)),
            a: DMatrix::from_row_slice(m, nu, take(m * nu)),
            c: DVector::from_row_slice(take(m)),
            b: DVector::from_row_slice(take(m)),
            k: DVector::from_row_slice(take(nq)),
            g: DVector::from_row_slice(take(holo.len())),
        }
    };
    let p0 = unpack(block(0));
    let dp: Vec<Parts> = (0..nv).map(|k| unpack(block(k + 1))).collect();
    let (udot, lambda) = solve_augmented(&p0.mm, &p0.f, &p0.a, &p0.c)?;
    let u0 = DVector::from_iterator(nu, eq.speeds.iter().map(|&u| env.symbol(u).unwrap_or(0.0)));

    // Full Jacobians of q' and u' in (q, u, r).
    let mut kx = DMatrix::zeros(nq, nv);
    let mut phix = DMatrix::zeros(nu, nv);
    let n_aug = nu + m;
    let mut s = DMatrix::zeros(n_aug, n_aug);
    s.view_mut((0, 0), (nu, nu)).copy_from(&p0.mm);
    s.view_mut((0, nu), (nu, m)).copy_from(&(-p0.a.transpose()));
    s.view_mut((nu, 0), (m, nu)).copy_from(&p0.a);
    let lu = s.lu();
    for (k, d) in dp.iter().enumerate() {
        kx.set_column(k, &d.k);
        let mut rhs = DVector::zeros(n_aug);
        rhs.rows_mut(0, nu)
            .copy_from(&(&d.f - &d.mm * &udot + d.a.transpose() * &lambda));
        rhs.rows_mut(nu, m).copy_from(&(&d.c - &d.a * &udot));
        let x = lu
            .solve(&rhs)
            .ok_or_else(|| Error::Model("the augmented matrix is singular at the operating point".into()))?;
        phix.set_column(k, &x.rows(0, nu));
    }

    // Configuration constraints: δq = Pq δq_i.
    let gq = DMatrix::from_fn(holo.len(), nq, |r, c| dp[c].g[r]);
    let dep_q = if part.dependent_coordinates.is_empty() {
        pick_dependent(&gq, holo.len())?
    } else {
        indices(&eq.coordinates, &part.dependent_coordinates, "coordinate")?
    };
    if dep_q.len() != holo.len() {
        return Err(Error::Model(format!(
            "{} configuration constraint(s) need as many dependent coordinates, got {}",
            holo.len(),
            dep_q.len()
        )));
    }
    let ind_q: Vec<usize> = (0..nq).filter(|i| !dep_q.contains(i)).collect();
    let pq = null_basis(&gq, &ind_q, &dep_q)?;

    // Velocity constraints: δu = Pu δu_i + R δq.
    let dep_u = if part.dependent_speeds.is_empty() {
        pick_dependent(&p0.a, m)?
    } else {
        indices(&eq.speeds, &part.dependent_speeds, "speed")?
    };
    if dep_u.len() != m {
        return Err(Error::Model(format!(
            "{m} constraint row(s) need as many dependent speeds, got {}",
            dep_u.len()
        )));
    }
    let ind_u: Vec<usize> = (0..nu).filter(|i| !dep_u.contains(i)).collect();
    let pu = null_basis(&p0.a, &ind_u, &dep_u)?;
    // ∂(A u + b)/∂q, then R = -[0; A_d⁻¹ N].
    let nmat = DMatrix::from_fn(m, nq, |r, c| (dp[c].a.row(r) * &u0)[0] + dp[c].b[r]);
    let ad = DMatrix::from_fn(m, m, |r, c| p0.a[(r, dep_u[c])]);
    let mut rmat = DMatrix::zeros(nu, nq);
    if m > 0 {
        let sol = ad
            .lu()
            .solve(&nmat)
            .ok_or_else(|| Error::Model("the dependent speeds' block is singular".into()))?;
        for (k, &d) in dep_u.iter().enumerate() {
            rmat.row_mut(d).copy_from(&(-sol.row(k)));
        }
    }

    let cols = |mat: &DMatrix<f64>, start: usize, len: usize| mat.columns(start, len).into_owned();
    let (kq, ku, phiq, phiu, phir) = (
        cols(&kx, 0, nq),
        cols(&kx, nq, nu),
        cols(&phix, 0, nq),
        cols(&phix, nq, nu),
        cols(&phix, nq + nu, nr),
    );
    let dq_dqi = &pq;
    let du_dqi = &rmat * &pq;
    let rows = |mat: DMatrix<f64>, idx: &[usize]| DMatrix::from_fn(idx.len(), mat.ncols(), |r, c| mat[(idx[r], c)]);
    let top_q = rows(&kq * dq_dqi + &ku * &du_dqi, &ind_q);
    let top_u = rows(&ku * &pu, &ind_q);
    let bot_q = rows(&phiq * dq_dqi + &phiu * &du_dqi, &ind_u);
    let bot_u = rows(&phiu * &pu, &ind_u);
    let (ni, nui) = (ind_q.len(), ind_u.len());
    let mut a = DMatrix::zeros(ni + nui, ni + nui);
    a.view_mut((0, 0), (ni, ni)).copy_from(&top_q);
    a.view_mut((0, ni), (ni, nui)).copy_from(&top_u);
    a.view_mut((ni, 0), (nui, ni)).copy_from(&bot_q);
    a.view_mut((ni, ni), (nui, nui)).copy_from(&bot_u);
    let mut b = DMatrix::zeros(ni + nui, nr);
    b.view_mut((ni, 0), (nui, nr)).copy_from(&rows(phir, &ind_u));
    let states = ind_q
        .iter()
        .map(|&i| eq.coordinates[i])
        .chain(ind_u.iter().map(|&i| eq.speeds[i]))
        .collect();
    Ok(Linearization {
        states,
        inputs: inputs.to_vec(),
        a,
        b,
    })
}

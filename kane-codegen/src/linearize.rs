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
use crate::expr::{Expr, SymKind, Symbol};
use crate::mech::{ConstraintKind, Equations, rank, solve_augmented};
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
    /// The states' derivatives at the operating point, `x'`: zero at an
    /// equilibrium, non-zero coordinates' rates in a steady motion.
    pub rates: DVector<f64>,
}

/// An acceleration is taken as zero when it is at most this fraction of the
/// size of the terms it balances (see [`Linearization::unbalanced`]).
const EQUILIBRIUM_TOLERANCE: f64 = 1e-8;

impl Linearization {
    /// The eigenvalues of `A` (none for a model without independent
    /// states); see [`crate::eigen::eigenvalues`].
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, Error> {
        crate::eigen::eigenvalues(&self.a)
    }

    /// The independent speeds whose acceleration is not zero at the
    /// operating point `values`, with it: the linearization is then about a
    /// state the system is leaving, not an equilibrium or a steady motion.
    /// Zero is relative to the size of the terms in play, `|A_ij| max(|x_j|,
    /// 1)` over all of `A` (a speed's own row can be all but zero, as a
    /// bicycle's rolling wheel's is, leaving nothing to compare its rounding
    /// with), so that the rounding in `g sin π` is not motion however large
    /// `g` is.
    pub fn unbalanced(&self, values: &dyn Env) -> Vec<(Symbol, f64)> {
        let size: Vec<f64> = self
            .states
            .iter()
            .map(|&s| values.symbol(s).unwrap_or(0.0).abs().max(1.0))
            .collect();
        let n = size.len();
        let terms = (0..n * n).fold(0.0f64, |m, k| m.max(self.a[(k / n, k % n)].abs() * size[k % n]));
        (0..n)
            .filter(|&i| self.states[i].kind() == SymKind::Speed && self.rates[i].abs() > EQUILIBRIUM_TOLERANCE * terms)
            .map(|i| (self.states[i], self.rates[i]))
            .collect()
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
            rates: DVector::from_fn(k, |i, _| self.rates[idx[i]]),
        })
    }
}

/// Columns of `m` (rows × cols) to treat as dependent: `count` of them by
/// greedy pivoting on the largest remaining entry. A pivot is judged
/// against its row as given, so a constraint's units (metres or
/// millimetres) do not decide it.
pub(crate) fn pick_dependent(m: &DMatrix<f64>, count: usize) -> Result<Vec<usize>, Error> {
    let mut work = m.clone();
    let mut chosen = Vec::new();
    for row in 0..count {
        let scale = m.row(row).amax();
        let (col, val) = (0..work.ncols())
            .filter(|c| !chosen.contains(c))
            .map(|c| (c, work[(row, c)].abs()))
            .fold((usize::MAX, 0.0), |best, x| if x.1 > best.1 { x } else { best });
        let pivots = val > 1e-12 * scale;
        if col == usize::MAX || !pivots {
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
    let multipliers: Vec<&str> = eq.constraints.iter().map(|c| c.multiplier.as_str()).collect();
    rank::check(&p0.a, &multipliers, "the constraint matrix A")?;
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
    let holo_names: Vec<&str> = holo.iter().map(|&i| multipliers[i]).collect();
    rank::check(&gq, &holo_names, "the configuration constraints' Jacobian ∂g/∂q")?;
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
    let states: Vec<Symbol> = ind_q
        .iter()
        .map(|&i| eq.coordinates[i])
        .chain(ind_u.iter().map(|&i| eq.speeds[i]))
        .collect();
    finite("A", &a, &states, &states)?;
    finite("B", &b, &states, inputs)?;
    let rates = DVector::from_iterator(
        ni + nui,
        ind_q.iter().map(|&i| p0.k[i]).chain(ind_u.iter().map(|&i| udot[i])),
    );
    Ok(Linearization {
        states,
        inputs: inputs.to_vec(),
        a,
        b,
        rates,
    })
}

/// Fails, naming the entries (by state and input), if `m` has a
/// non-finite one: the model overflows `f64` at the operating point, and an
/// eigenvalue solve would only spread the NaN.
fn finite(what: &str, m: &DMatrix<f64>, rows: &[Symbol], cols: &[Symbol]) -> Result<(), Error> {
    /// Entries named in the message; the rest are counted.
    const SHOWN: usize = 6;
    let bad: Vec<String> = (0..m.nrows())
        .flat_map(|r| (0..m.ncols()).map(move |c| (r, c)))
        .filter(|&(r, c)| !m[(r, c)].is_finite())
        .map(|(r, c)| format!("{what}[{}, {}] = {}", rows[r], cols[c], m[(r, c)]))
        .collect();
    if bad.is_empty() {
        return Ok(());
    }
    let more = bad.len().saturating_sub(SHOWN);
    let tail = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    Err(Error::Model(format!(
        "the linearization is not finite: {}{tail} (the model overflows f64 at this operating point)",
        bad[..bad.len().min(SHOWN)].join(", ")
    )))
}

#[cfg(test)]
mod tests {
    use super::{linearize, pick_dependent};
    use nalgebra::DMatrix;

    #[test]
    fn dependent_columns_are_picked_whatever_the_rows_scale() {
        for scale in [1e-20, 1.0, 1e20] {
            let m = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 0.0, 1.0, 3.0]) * scale;
            assert_eq!(pick_dependent(&m, 2).expect("independent rows"), vec![1, 2], "{scale}");
            let dup = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 2.0, 4.0, 0.0]) * scale;
            assert!(pick_dependent(&dup, 2).is_err(), "{scale}");
        }
    }
    use crate::eval::Values;
    use crate::model::{Built, build};

    /// A pendulum of length `l` under `g`, with `rest` appended.
    fn pendulum(rest: &str) -> Built {
        let text = format!(
            "constant l = 1, g = 9.81\ncoordinate q\nspeed u\nnewtonian N\nframe A = rotate(N, z, q)\n\
             point P = No - l*A.y\nparticle P mass 1\ngravity = -g*N.y\n{rest}"
        );
        let checked = kane_dsl::check_text("pendulum.kane", &text);
        assert_eq!(checked.errors().count(), 0, "{}", checked.render());
        build(checked.model.as_ref().expect("a model")).expect("builds")
    }

    fn at(b: &Built, set: &[(&str, f64)]) -> (Values, Result<super::Linearization, crate::Error>) {
        let set: Vec<(String, f64)> = set.iter().map(|&(n, x)| (n.to_owned(), x)).collect();
        let (v, part) = b.state(&set, &Values::new()).expect("a state");
        let l = linearize(&b.equations, &v, &b.inputs, &part);
        (v, l)
    }

    #[test]
    fn accelerating_speeds_are_reported_with_their_acceleration() {
        let b = pendulum("");
        let (v, l) = at(&b, &[("q", 0.5)]);
        let bad = l.expect("linearizes").unbalanced(&v);
        assert_eq!(bad.len(), 1);
        assert_eq!(bad[0].0.name(), "u");
        assert!((bad[0].1 + 9.81 * 0.5f64.sin()).abs() < 1e-12, "{bad:?}");
        // Hanging down, or balanced on top with a huge g: rounding only.
        for set in [vec![("q", 0.0)], vec![("q", std::f64::consts::PI), ("g", 1e300)]] {
            let (v, l) = at(&b, &set);
            assert!(l.expect("linearizes").unbalanced(&v).is_empty(), "{set:?}");
        }
    }

    #[test]
    fn an_overflowing_state_matrix_names_its_entries() {
        // −g/l overflows f64.
        let (_, l) = at(&pendulum(""), &[("g", 1e308), ("l", 0.01)]);
        let e = l.expect_err("not finite").to_string();
        assert!(e.contains("A[u, q] = -inf"), "{e}");
    }

    #[test]
    fn a_model_without_independent_states_has_an_empty_linearization() {
        let (_, l) = at(&pendulum("prescribe drive: q = 0.3\n"), &[]);
        let l = l.expect("linearizes");
        assert!(l.states.is_empty());
        assert_eq!(l.a.shape(), (0, 0));
        assert!(l.eigenvalues().expect("none").is_empty());
    }
}

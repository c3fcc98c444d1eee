//! Radau IIA of order 5: the three-stage implicit collocation method of
//! Hairer and Wanner's RADAU5 (Solving ODEs II, IV.8), with step-size
//! control, a simplified Newton iteration and a finite-difference
//! Jacobian kept across steps while the iteration still contracts fast.
//!
//! A light body held by stiff, damped tissues has fast decaying modes that
//! bound an explicit method's step by stability rather than accuracy. Radau
//! IIA is L-stable, so those modes are damped at any step, and being of
//! order 5 it needs no more steps than Dormand-Prince where accuracy, not
//! stability, sets them. Its cost per step is three right-hand sides per
//! Newton iteration and two LU factorisations, one real and one complex, of
//! `N × N` matrices (smaller for a second-order system, below) whenever the
//! step or the Jacobian changes.
//!
//! The stages `Z_k = y(t + c_k h) - y(t)` solve `Z = h (A ⊗ I) F(Z)`. In the
//! variables `W = (T⁻¹ ⊗ I) Z`, where `T⁻¹ A⁻¹ T` is `γ` and the 2 × 2 block
//! `[[α, -β], [β, α]]`, the Newton matrix splits into `γ/h - J` (real) and
//! `(α + iβ)/h - J` (complex).
//!
//! A mechanical system's first rates are often its speeds (`q' = u`), so
//! those rows of `J` are known, and each Newton system can be solved on the
//! speeds (and any further states) alone, as RADAU5 does for its "special
//! structure" (`M1`, `M2`): with the shift `s`, `(s I - J) d = r` gives
//! `d_q = (r_q + d_u) / s` and, for the other rows `o`,
//! `(s I - J_oo - J_oq P / s) d_o = r_o + J_oq r_q / s`, where `P` takes
//! `d_o` to its speeds. For the leg's 12 coordinates and 12 speeds that is
//! a 12 × 12 system in place of 24 × 24: a quarter of the work per solve,
//! an eighth per factorisation. The solution is the same up to the Newton
//! tolerance: the reduced solve takes the `q` rows exactly, where the full
//! one takes them from finite differences, a few parts in 10⁸ off.
//!
//! One implementation serves both kinds of state: [`Radau`] is generic
//! over nalgebra's dimension, [`Radau5`] is it on a size fixed at compile
//! time (`Const<N>`: its matrices on the stack, for generated models'
//! arrays) and [`DynRadau5`] on a size known at run time (`Dyn`: for a
//! model read from its file).

use nalgebra::allocator::Allocator;
use nalgebra::{Complex, ComplexField, Const, DefaultAllocator, Dim, Dyn, OMatrix, OVector, U1};

use super::lu::Lu;

use super::{Method, Rejection, StepError, Tolerance, checked, first_step};
use crate::{SizedState, State};

/// The collocation nodes `c₁`, `c₂` (`c₃ = 1`): `(4 ∓ √6)/10`.
const C1: f64 = 0.155_051_025_721_682_2;
const C2: f64 = 0.644_948_974_278_317_8;
/// The real eigenvalue `γ` of `A⁻¹` and its complex pair `α ± iβ`.
const GAMMA: f64 = 3.637_834_252_744_496;
const ALPHA: f64 = 2.681_082_873_627_752;
const BETA: f64 = 3.050_430_199_247_410_6;
/// `T` (its last row is `(t31, 1, 0)`) and `T⁻¹`.
const T: [[f64; 3]; 3] = [
    [
        9.123_239_487_089_294e-2,
        -1.412_552_950_209_542e-1,
        -3.002_919_410_514_742_4e-2,
    ],
    [
        2.417_179_327_071_07e-1,
        2.041_293_522_937_999_3e-1,
        3.829_421_127_572_619e-1,
    ],
    [9.660_481_826_150_93e-1, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [
        4.325_579_890_063_155,
        3.391_992_518_158_098_7e-1,
        5.417_705_399_358_749e-1,
    ],
    [
        -4.178_718_591_551_905,
        -3.276_828_207_610_624e-1,
        4.766_235_545_005_504_5e-1,
    ],
    [
        -5.028_726_349_457_869e-1,
        2.571_926_949_855_605,
        -5.960_392_048_282_249e-1,
    ],
];
/// The error estimate's weights: `-(13 + 7√6)/3`, `(-13 + 7√6)/3`, `-1/3`.
const DD: [f64; 3] = [-10.048_809_399_827_416, 1.382_142_733_160_749, -1.0 / 3.0];

/// Newton iterations before a step is given up as not converging.
const NEWTON_ITERATIONS: usize = 7;
/// The step-size controller's safety factor and its bounds on `h_new / h`.
const SAFETY: f64 = 0.9;
const GROW_MAX: f64 = 8.0;
const SHRINK_MAX: f64 = 0.2;
/// A new step within this factor above the old keeps the old one, and with
/// it the factorisations.
const KEEP_STEP: f64 = 1.2;

/// The Radau IIA method of order 5 with error control, on states of
/// nalgebra's dimension `D`: see [`Radau5`] and [`DynRadau5`].
#[derive(Clone, Debug)]
pub struct Radau<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// The tolerances, as for [`super::Dopri5`] (converted internally, as
    /// RADAU5 does, so that they mean about the same accuracy).
    pub tol: Tolerance,
    /// The Jacobian is kept for the next step while the Newton iteration
    /// contracts by this factor or better (RADAU5's `θ`; 0.001 there, larger
    /// where a Jacobian costs many right-hand sides).
    pub keep_jacobian: f64,
    /// The next step to try (chosen from the first derivative if `None`).
    pub h: Option<f64>,
    /// The number of states.
    size: D,
    /// The number `m` of leading states whose rates are the `m` states after
    /// them (`q' = u`); zero when the system has no such structure.
    second_order: usize,
    jacobian: Option<OMatrix<f64, D, D>>,
    factors: Option<Factors<D>>,
    last: Option<Accepted<D>>,
    /// `θ / (1 - θ)` of the last Newton iteration's contraction `θ`, which
    /// bounds the error the iteration leaves (RADAU5's `faccon`).
    convergence: f64,
    rejected: usize,
    jacobians: usize,
    iterations: usize,
}

/// Radau IIA of order 5 on `N` states, a size fixed at compile time.
pub type Radau5<const N: usize> = Radau<Const<N>>;

/// Radau IIA of order 5 on a number of states known only at run time.
pub type DynRadau5 = Radau<Dyn>;

/// Three stage vectors (or the collocation polynomial's coefficients).
type Stages<D> = [OVector<f64, D>; 3];

/// The Newton matrices' LU factorisations for step `h`: of the whole
/// matrices, or, for a second-order system, of the reduced ones (module
/// docs).
#[derive(Clone, Debug)]
struct Factors<D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    h: f64,
    real: Lu<f64, D>,
    complex: Lu<Complex<f64>, D>,
    /// The leading states whose rates are the next ones (none: zero).
    m: usize,
    /// The Jacobian, whose columns of those states couple them into the
    /// other rows.
    jacobian: OMatrix<f64, D, D>,
}

impl<D: Dim> Factors<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// `d` with `(γ/h - J) d = r`.
    fn solve_real(&self, r: &OVector<f64, D>) -> Option<OVector<f64, D>> {
        self.solve(&self.real, GAMMA / self.h, r)
    }

    /// `d` with `((α + iβ)/h - J) d = r`.
    fn solve_complex(&self, r: &OVector<Complex<f64>, D>) -> Option<OVector<Complex<f64>, D>> {
        self.solve(&self.complex, Complex::new(ALPHA / self.h, BETA / self.h), r)
    }

    /// `d` with `(s - J) d = r`, where `lu` factorises that matrix, or its
    /// reduction for a second-order system.
    fn solve<T: ComplexField<RealField = f64> + Copy>(
        &self,
        lu: &Lu<T, D>,
        s: T,
        r: &OVector<T, D>,
    ) -> Option<OVector<T, D>> {
        let m = self.m;
        if m == 0 {
            return lu.solve(r);
        }
        let size = r.shape_generic().0;
        let (all, inverse) = (size.value(), T::one() / s);
        let n = all - m;
        // `J_oq r_q`, a column of J at a time (nalgebra stores columns).
        let mut coupled = OVector::<T, D>::zeros_generic(size, U1);
        let columns = self.jacobian.as_slice();
        // Through slices: nalgebra's element iterators are generic over
        // strides, and three times slower here.
        for k in 0..m {
            let rk = r[k];
            let column = &columns[k * all + m..(k + 1) * all];
            for (c, j) in coupled.as_mut_slice().iter_mut().zip(column) {
                *c += rk.scale(*j);
            }
        }
        let mut reduced = OVector::<T, D>::zeros_generic(size, U1);
        for i in 0..n {
            reduced[i] = r[m + i] + coupled[i] * inverse;
        }
        let y = lu.solve(&reduced)?;
        Some(OVector::<T, D>::from_fn_generic(size, U1, |i, _| {
            if i < m { (r[i] + y[i]) * inverse } else { y[i - m] }
        }))
    }
}

/// `s - J` for the shift `s`, or its reduction to the states after the
/// first `m` (in the leading `N - m` rows and columns).
fn newton_matrix<T: ComplexField<RealField = f64> + Copy, D: Dim>(
    jacobian: &OMatrix<f64, D, D>,
    s: T,
    m: usize,
) -> OMatrix<T, D, D>
where
    DefaultAllocator: Allocator<D, D>,
{
    let (size, _) = jacobian.shape_generic();
    let n = size.value() - m;
    let inverse = T::one() / s;
    OMatrix::<T, D, D>::from_fn_generic(size, size, |r, c| {
        if r >= n || c >= n {
            return T::zero();
        }
        let diagonal = if r == c { s } else { T::zero() };
        let coupled = if c < m {
            T::from_real(jacobian[(m + r, c)]) * inverse
        } else {
            T::zero()
        };
        diagonal - T::from_real(jacobian[(m + r, m + c)]) - coupled
    })
}

/// What the last accepted step leaves for the next: its length, the
/// collocation polynomial's coefficients (for the next Newton iteration's
/// starting values), and its error (for the predictive step control).
#[derive(Clone, Debug)]
struct Accepted<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    h: f64,
    polynomial: Stages<D>,
    error: f64,
}

/// How a Newton iteration ended.
enum Newton<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// The stages, the iterations taken and the last contraction factor.
    Converged {
        z: Stages<D>,
        iterations: usize,
        contraction: f64,
    },
    /// Converging too slowly for the step: retry with the step times this.
    Slow(f64),
    /// Diverging, or a singular matrix: retry with half the step.
    Diverged,
}

/// A step being tried: from `(t, x)`, where the derivative is `dx`, over
/// `h`, with errors measured against `scale` and the Newton iteration
/// stopped at `fnewt`.
struct Try<'a, S, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    t: f64,
    x: &'a S,
    dx: &'a S,
    h: f64,
    scale: OVector<f64, D>,
    fnewt: f64,
    /// Whether an earlier try of this step failed.
    retried: bool,
}

/// `x + z`, a state of `x`'s kind.
fn shifted<S: State, D: Dim>(x: &S, z: &OVector<f64, D>) -> S
where
    DefaultAllocator: Allocator<D>,
{
    let mut y = x.clone();
    for (yi, zi) in y.as_mut().iter_mut().zip(z.as_slice()) {
        *yi += zi;
    }
    y
}

impl<const N: usize> Radau5<N> {
    /// The method on `N` states with tolerances `tol`, keeping its Jacobian
    /// while the Newton iteration contracts by `keep_jacobian` or better.
    pub fn new(tol: Tolerance, keep_jacobian: f64) -> Self {
        Radau::sized(Const::<N>, tol, keep_jacobian)
    }
}

impl DynRadau5 {
    /// The method on `n` states with tolerances `tol`, keeping its Jacobian
    /// while the Newton iteration contracts by `keep_jacobian` or better.
    pub fn new(n: usize, tol: Tolerance, keep_jacobian: f64) -> Self {
        Radau::sized(Dyn(n), tol, keep_jacobian)
    }
}

impl<D: Dim> Radau<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    fn sized(size: D, tol: Tolerance, keep_jacobian: f64) -> Self {
        Radau {
            tol,
            keep_jacobian,
            h: None,
            size,
            second_order: 0,
            jacobian: None,
            factors: None,
            last: None,
            convergence: 1.0,
            rejected: 0,
            jacobians: 0,
            iterations: 0,
        }
    }

    /// The method for a system whose first `m` rates are its next `m`
    /// states, `x_i' = x_(m+i)` (a mechanical system's `q' = u`): its Newton
    /// systems are solved on the last `N - m` unknowns (module docs). The
    /// rates must be exactly those states; the method does not check.
    ///
    /// # Panics
    ///
    /// If `2 m > N`.
    pub fn second_order(mut self, m: usize) -> Self {
        let n = self.size.value();
        assert!(2 * m <= n, "{m} coordinates and {m} speeds in {n} states");
        self.second_order = m;
        self
    }

    /// Steps rejected so far, as [`Method::rejected`] counts them (named
    /// here too, for a method whose state type is not yet known).
    pub fn rejected(&self) -> usize {
        self.rejected
    }

    /// How many Jacobians have been evaluated (each costs `N` right-hand sides).
    pub fn jacobians(&self) -> usize {
        self.jacobians
    }

    /// How many Newton iterations have been taken (each costs three
    /// right-hand sides), in accepted and rejected steps alike; not those
    /// of exact steps, which leave the method as it was.
    pub fn newton_iterations(&self) -> usize {
        self.iterations
    }

    /// A vector of the method's size from its entries.
    fn vector<T: nalgebra::Scalar>(&self, mut entry: impl FnMut(usize) -> T) -> OVector<T, D> {
        OVector::<T, D>::from_fn_generic(self.size, U1, |i, _| entry(i))
    }

    /// RADAU5's relative tolerance `0.1 rtol^(2/3)`, and the ratio to it
    /// of the given one, in which the absolute ones are scaled too: its
    /// error estimate is of a lower order than the solution.
    fn converted(&self) -> (f64, f64) {
        let rtol = 0.1 * self.tol.rtol.powf(2.0 / 3.0);
        (rtol, rtol / self.tol.rtol)
    }

    /// The Jacobian at `(t, x)`, where `f` is `dx`, by forward differences
    /// (RADAU5's increments, `√(ε max(10⁻⁵, |x_j|))`).
    fn evaluate<S: State, E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
    ) -> Result<(), StepError<E>> {
        let n = self.size.value();
        let mut jacobian = OMatrix::<f64, D, D>::zeros_generic(self.size, self.size);
        let rate = dx.as_ref();
        for j in 0..n {
            let d = (f64::EPSILON * x.as_ref()[j].abs().max(1e-5)).sqrt();
            let mut y = x.clone();
            y.as_mut()[j] += d;
            let fy = checked(f, t, &y)?;
            for (i, fi) in fy.as_ref().iter().enumerate() {
                jacobian[(i, j)] = (fi - rate[i]) / d;
            }
        }
        self.jacobian = Some(jacobian);
        self.factors = None;
        self.jacobians += 1;
        Ok(())
    }

    /// The factorisations for step `h`, reused when they were made for it
    /// (to rounding: a step cut to land on a control instant differs from
    /// the last such step in its last bits).
    fn factorise(&mut self, h: f64) {
        if self.factors.as_ref().is_some_and(|f| (f.h - h).abs() <= 1e-9 * h) {
            return;
        }
        let j = self.jacobian.clone().expect("a Jacobian before the factorisations");
        let (m, n) = (self.second_order, self.size.value() - self.second_order);
        let real = Lu::new(newton_matrix(&j, GAMMA / h, m), n);
        let complex = Lu::new(newton_matrix(&j, Complex::new(ALPHA / h, BETA / h), m), n);
        self.factors = Some(Factors {
            h,
            real,
            complex,
            m,
            jacobian: j,
        });
    }

    /// The simplified Newton iteration for the stages of step `s`.
    fn newton<S: State, E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        s: &Try<'_, S, D>,
    ) -> Result<Newton<D>, StepError<E>> {
        let (t, x, h) = (s.t, s.x, s.h);
        let n = self.size.value();
        let factors = self.factors.as_ref().expect("factorised before the iteration");
        let (fac1, shift) = (GAMMA / h, Complex::new(ALPHA / h, BETA / h));
        let Some(mut w) = self.starting_values(h, s.dx.as_ref(), factors) else {
            return Ok(Newton::Diverged);
        };
        let mut z = transform(&T, &w);
        self.convergence = self.convergence.max(f64::EPSILON).powf(0.8);
        let mut contraction = self.keep_jacobian;
        let (mut previous, mut previous_ratio) = (0.0, 0.0);
        for iteration in 1..=NEWTON_ITERATIONS {
            self.iterations += 1;
            let mut rate = |k: usize, c: f64| checked(f, t + c * h, &shifted(x, &z[k]));
            let stage_rates = [rate(0, C1)?, rate(1, C2)?, rate(2, 1.0)?];
            let g = transform(&TI, &stage_rates.each_ref().map(|r| self.vector(|i| r.as_ref()[i])));
            let real = self.vector(|i| g[0][i] - fac1 * w[0][i]);
            let complex = self.vector(|i| Complex::new(g[1][i], g[2][i]) - shift * Complex::new(w[1][i], w[2][i]));
            let (Some(d_real), Some(d_complex)) = (factors.solve_real(&real), factors.solve_complex(&complex)) else {
                return Ok(Newton::Diverged);
            };
            let size = (0..n)
                .map(|i| (d_real[i].powi(2) + d_complex[i].re.powi(2) + d_complex[i].im.powi(2)) / s.scale[i].powi(2))
                .sum::<f64>();
            let size = (size / (3 * n) as f64).sqrt();
            if iteration > 1 && iteration < NEWTON_ITERATIONS {
                let ratio = size / previous;
                contraction = if iteration == 2 {
                    ratio
                } else {
                    (ratio * previous_ratio).sqrt()
                };
                previous_ratio = ratio;
                if contraction >= 0.99 {
                    return Ok(Newton::Diverged);
                }
                // The error left after the iterations still allowed.
                self.convergence = contraction / (1.0 - contraction);
                let left = NEWTON_ITERATIONS - 1 - iteration;
                let predicted = self.convergence * size * contraction.powi(left as i32) / s.fnewt;
                if predicted >= 1.0 {
                    let q = predicted.clamp(1e-4, 20.0);
                    return Ok(Newton::Slow(0.8 * q.powf(-1.0 / (4.0 + left as f64))));
                }
            }
            previous = size.max(f64::EPSILON);
            for i in 0..n {
                w[0][i] += d_real[i];
                w[1][i] += d_complex[i].re;
                w[2][i] += d_complex[i].im;
            }
            z = transform(&T, &w);
            if self.convergence * size <= s.fnewt {
                return Ok(Newton::Converged {
                    z,
                    iterations: iteration,
                    contraction,
                });
            }
        }
        Ok(Newton::Diverged)
    }

    /// The transformed stages' starting values for a step from a state
    /// where the derivative is `dx`: the last step's collocation polynomial
    /// continued over the new step (zero on the first), and the linear
    /// response to a jump of the derivative where the step starts.
    ///
    /// The polynomial's slope at its end is the derivative there (its last
    /// node is the step's end), so a difference from `dx` is a jump: an input
    /// a controller changed between the steps. Extrapolated, the stages
    /// miss it, and the Newton iteration takes one more round of three
    /// right-hand sides to find it. With the jump `δ` taken as the same
    /// at every stage, the stages' linearised equations
    /// `(A⁻¹/h ⊗ I - I ⊗ J) δZ = 1 ⊗ δ` give its response through the Newton
    /// matrices already factorised, at no right-hand side: the stiff
    /// components settle towards their new rest, the others ramp. `None`
    /// when a solve fails.
    fn starting_values(&self, h: f64, dx: &[f64], factors: &Factors<D>) -> Option<Stages<D>> {
        let Some(last) = &self.last else {
            return Some(std::array::from_fn(|_| self.vector(|_| 0.0)));
        };
        let p = &last.polynomial;
        let q = h / last.h;
        let continued = |s: f64, i: usize| s * (p[0][i] + (s - (C2 - 1.0)) * (p[1][i] + (s - (C1 - 1.0)) * p[2][i]));
        let z = [C1 * q, C2 * q, q].map(|s| self.vector(|i| continued(s, i)));
        let mut w = transform(&TI, &z);
        let jump = self.vector(|i| {
            let slope = (p[0][i] - (C2 - 1.0) * (p[1][i] - (C1 - 1.0) * p[2][i])) / last.h;
            dx[i] - slope
        });
        let weights = TI.map(|row| row.iter().sum::<f64>());
        let real = factors.solve_real(&(&jump * weights[0]))?;
        let complex = factors.solve_complex(&jump.map(|d| Complex::new(weights[1] * d, weights[2] * d)))?;
        for i in 0..self.size.value() {
            w[0][i] += real[i];
            w[1][i] += complex[i].re;
            w[2][i] += complex[i].im;
        }
        Some(w)
    }

    /// The scaled error of step `s` with stages `z`, which RADAU5 filters
    /// through the real Newton matrix so that stiff components do not
    /// inflate it; estimated again through one more right-hand side when
    /// that fails on a first or a retried step.
    fn error<S: State, E>(
        &self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        s: &Try<'_, S, D>,
        z: &Stages<D>,
    ) -> Result<f64, StepError<E>> {
        let n = self.size.value();
        let factors = self.factors.as_ref().expect("factorised before the estimate");
        let weighted = self.vector(|i| (DD[0] * z[0][i] + DD[1] * z[1][i] + DD[2] * z[2][i]) / s.h);
        let filtered = |rate: &[f64]| factors.solve_real(&self.vector(|i| rate[i] + weighted[i]));
        let norm = |e: &OVector<f64, D>| {
            let sum = (0..n).map(|i| (e[i] / s.scale[i]).powi(2)).sum::<f64>();
            (sum / n.max(1) as f64).sqrt().max(1e-10)
        };
        let Some(e) = filtered(s.dx.as_ref()) else {
            return Ok(f64::INFINITY);
        };
        let err = norm(&e);
        if err < 1.0 || !(s.retried || self.last.is_none()) {
            return Ok(err);
        }
        let y = shifted(s.x, &e);
        Ok(filtered(checked(f, s.t, &y)?.as_ref()).map_or(f64::INFINITY, |e| norm(&e)))
    }
}

/// `(M ⊗ I) v` for the three stage vectors `v`.
fn transform<D: Dim>(m: &[[f64; 3]; 3], v: &Stages<D>) -> Stages<D>
where
    DefaultAllocator: Allocator<D>,
{
    let size = v[0].shape_generic().0;
    std::array::from_fn(|r| {
        OVector::<f64, D>::from_fn_generic(size, U1, |i, _| {
            m[r][0] * v[0][i] + m[r][1] * v[1][i] + m[r][2] * v[2][i]
        })
    })
}

/// The collocation polynomial's coefficients from accepted stages `z`
/// (RADAU5's continuous output, used here for the next starting values).
fn polynomial<D: Dim>(z: &Stages<D>) -> Stages<D>
where
    DefaultAllocator: Allocator<D>,
{
    let mut p = z.clone();
    for i in 0..z[0].len() {
        p[0][i] = (z[1][i] - z[2][i]) / (C2 - 1.0);
        let ak = (z[0][i] - z[1][i]) / (C1 - C2);
        let third = (ak - z[0][i] / C1) / C2;
        p[1][i] = (ak - p[0][i]) / (C1 - 1.0);
        p[2][i] = p[1][i] - third;
    }
    p
}

/// On arrays for [`Radau5`], on vectors for [`DynRadau5`].
///
/// # Panics
///
/// If a vector's length is not the method's size.
impl<D: Dim, S: SizedState<D>> Method<S> for Radau<D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
        t_max: f64,
    ) -> Result<(f64, S), StepError<E>> {
        let n = self.size.value();
        assert_eq!(x.as_ref().len(), n, "a state of {} for Radau5 on {n}", x.as_ref().len());
        debug_assert!(
            self.tol.speeds_from == usize::MAX || self.tol.speeds_from <= n,
            "the speeds start past the state"
        );
        let (rtol, ratio) = self.converted();
        let fnewt = (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt()));
        let scale = self.vector(|i| self.tol.atol_of(i) * ratio + rtol * x.as_ref()[i].abs());
        let mut proposal = self.h.unwrap_or_else(|| first_step(&self.tol, x.as_ref(), dx.as_ref()));
        let (mut fresh, mut retried) = (false, false);
        let mut why = None;
        loop {
            if proposal < self.tol.min_step {
                return Err(StepError::StepUnderflow {
                    t,
                    state: x.as_ref().to_vec(),
                    h: proposal,
                    last: why,
                });
            }
            // The span to t_max in equal steps no longer than the proposal,
            // rather than full steps and then a sliver.
            let pieces = ((t_max - t) / proposal).ceil().max(1.0);
            let cut = pieces == 1.0;
            let h = (t_max - t) / pieces;
            if self.jacobian.is_none() {
                self.evaluate(f, t, x, dx).map_err(|e| e.at_start(t, x.as_ref()))?;
                fresh = true;
            }
            self.factorise(h);
            let attempt = Try {
                t,
                x,
                dx,
                h,
                scale: scale.clone(),
                fnewt,
                retried,
            };
            let retry = |this: &mut Self, factor: f64| {
                this.rejected += 1;
                // A failure with an old Jacobian may be the Jacobian's.
                if !fresh {
                    this.jacobian = None;
                }
                h * factor
            };
            // A Newton iterate far off can make the right-hand side fail
            // (the constrained solve singular at 1e16° of flexion): that is
            // a step too long, not the end of the run.
            let tried = match self.newton(f, &attempt) {
                Ok(Newton::Converged {
                    z,
                    iterations,
                    contraction,
                }) => match self.error(f, &attempt, &z) {
                    Ok(err) => Ok((z, iterations, contraction, err)),
                    Err(e) => Err((e.into_rejection(), 0.5)),
                },
                Ok(Newton::Slow(factor)) => Err((Ok(Rejection::Newton), factor)),
                Ok(Newton::Diverged) => Err((Ok(Rejection::Newton), 0.5)),
                Err(e) => Err((e.into_rejection(), 0.5)),
            };
            let (z, iterations, contraction, err) = match tried {
                Ok(tried) => tried,
                Err((rejection, factor)) => {
                    why = Some(rejection.map_err(|e| e.at_start(t, x.as_ref()))?);
                    proposal = retry(self, factor);
                    retried = true;
                    continue;
                }
            };
            let safety =
                SAFETY.min(SAFETY * (1 + 2 * NEWTON_ITERATIONS) as f64 / (iterations + 2 * NEWTON_ITERATIONS) as f64);
            let mut shrink = (err.powf(0.25) / safety).clamp(1.0 / GROW_MAX, 1.0 / SHRINK_MAX);
            if err >= 1.0 {
                why = Some(Rejection::Error);
                proposal = if self.last.is_none() { h * 0.1 } else { h / shrink };
                // The Jacobian costs N right-hand sides and only filters the
                // estimate, so it is kept (RADAU5 renews it here).
                self.rejected += 1;
                retried = true;
                continue;
            }
            // Gustafsson's predictive control, from the last accepted step.
            if let Some(last) = &self.last {
                let predicted = (last.h / h) * (err * err / last.error).powf(0.25) / SAFETY;
                shrink = shrink.max(predicted.clamp(1.0 / GROW_MAX, 1.0 / SHRINK_MAX));
            }
            let mut next = h / shrink;
            if retried {
                next = next.min(h);
            }
            let keep = contraction <= self.keep_jacobian;
            if keep && (1.0..=KEEP_STEP).contains(&(next / h)) {
                next = h;
            }
            if !keep {
                self.jacobian = None;
            }
            // A step cut short to land on t_max says little about the step
            // the solution allows: keep the larger proposal.
            self.h = Some(if cut { next.max(proposal) } else { next });
            self.last = Some(Accepted {
                h,
                polynomial: polynomial(&z),
                error: err.max(1e-2),
            });
            let y = shifted(x, &z[2]);
            return Ok((if cut { t_max } else { t + h }, y));
        }
    }

    fn step_exact<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
        h: f64,
    ) -> Result<S, StepError<E>> {
        // An implicit step is only as good as its Newton iteration, so the
        // span is covered by controlled steps, leaving the method as it was.
        let saved = self.clone();
        let (mut s, mut y, mut dy) = (t, x.clone(), dx.clone());
        let result = loop {
            match self.step(f, s, &y, &dy, t + h) {
                Ok((next, z)) if next >= t + h => break Ok(z),
                Ok((next, z)) => match checked(f, next, &z) {
                    Ok(rate) => (s, y, dy) = (next, z, rate),
                    Err(e) => break Err(e),
                },
                Err(e) => break Err(e),
            }
        };
        *self = saved;
        result
    }

    fn rejected(&self) -> usize {
        Radau::rejected(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Dopri5;

    fn tol(rtol: f64) -> Tolerance {
        Tolerance::uniform(rtol, rtol * 1e-2, 1e-12)
    }

    #[test]
    fn the_constants_diagonalise_the_inverse_of_radau_iia_5() {
        let s6 = 6f64.sqrt();
        let a = nalgebra::Matrix3::new(
            (88.0 - 7.0 * s6) / 360.0,
            (296.0 - 169.0 * s6) / 1800.0,
            (-2.0 + 3.0 * s6) / 225.0,
            (296.0 + 169.0 * s6) / 1800.0,
            (88.0 + 7.0 * s6) / 360.0,
            (-2.0 - 3.0 * s6) / 225.0,
            (16.0 - s6) / 36.0,
            (16.0 + s6) / 36.0,
            1.0 / 9.0,
        );
        let t = nalgebra::Matrix3::from_fn(|r, c| T[r][c]);
        let ti = nalgebra::Matrix3::from_fn(|r, c| TI[r][c]);
        let block = nalgebra::Matrix3::new(GAMMA, 0.0, 0.0, 0.0, ALPHA, -BETA, 0.0, BETA, ALPHA);
        assert!((ti * t - nalgebra::Matrix3::identity()).amax() < 1e-14);
        assert!((ti * a.try_inverse().expect("invertible") * t - block).amax() < 1e-12);
        assert!((C1 - (4.0 - s6) / 10.0).abs() < 1e-16 && (C2 - (4.0 + s6) / 10.0).abs() < 1e-16);
        assert!((DD[0] + (13.0 + 7.0 * s6) / 3.0).abs() < 1e-14 && (DD[1] - (-13.0 + 7.0 * s6) / 3.0).abs() < 1e-14);
    }

    /// A nonlinear, non-autonomous pair: `y₀' = -y₀² + sin 3t`, `y₁' = y₀ - y₁ cos t`.
    fn forced(t: f64, y: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([-y[0] * y[0] + (3.0 * t).sin(), y[0] - y[1] * t.cos()])
    }

    fn integrate<const N: usize>(
        method: &mut impl Method<[f64; N]>,
        f: &mut impl FnMut(f64, &[f64; N]) -> Result<[f64; N], ()>,
        y0: [f64; N],
        t_end: f64,
    ) -> ([f64; N], usize) {
        let (mut t, mut y, mut steps) = (0.0, y0, 0);
        while t < t_end {
            let dy = f(t, &y).expect("finite");
            (t, y) = method.step(f, t, &y, &dy, t_end).expect("steps");
            steps += 1;
        }
        (y, steps)
    }

    #[test]
    fn meets_its_tolerance_on_a_smooth_problem() {
        let (exact, _) = integrate(&mut Dopri5::new(tol(1e-12)), &mut forced, [1.0, 0.0], 3.0);
        for rtol in [1e-4, 1e-6, 1e-8] {
            let (y, _) = integrate(&mut Radau5::new(tol(rtol), 0.001), &mut forced, [1.0, 0.0], 3.0);
            let err = (y[0] - exact[0]).hypot(y[1] - exact[1]);
            assert!(err < rtol, "rtol {rtol}: error {err}");
        }
    }

    #[test]
    fn one_step_has_fifth_order_accuracy() {
        // Radau IIA's local error is O(h⁶) for the solution (order 5): one
        // step, its stages solved to rounding, without error control.
        let one = |h: f64| {
            let mut f = |_: f64, y: &[f64; 2]| Ok::<_, ()>([y[1], -y[0]]);
            let (x, dx) = ([1.0, 0.0], [0.0, -1.0]);
            let mut method = Radau5::<2>::new(tol(1e-13), 0.001);
            method.evaluate(&mut f, 0.0, &x, &dx).expect("finite");
            method.factorise(h);
            let attempt = Try {
                t: 0.0,
                x: &x,
                dx: &dx,
                h,
                scale: nalgebra::SVector::from_element(1e-15),
                fnewt: 1e-3,
                retried: false,
            };
            let Ok(Newton::Converged { z, .. }) = method.newton(&mut f, &attempt) else {
                panic!("the iteration converges on a linear problem");
            };
            (x[0] + z[2][0] - h.cos()).abs()
        };
        let ratio = one(0.2) / one(0.1);
        assert!((ratio - 64.0).abs() < 10.0, "local error ratio {ratio}");
    }

    /// Prothero-Robinson: `y' = λ (y - cos t) - sin t`, solution `cos t`,
    /// with `λ = -10⁶`, far stiffer than the solution's own time scale.
    fn stiff(t: f64, y: &[f64; 1]) -> Result<[f64; 1], ()> {
        Ok([-1e6 * (y[0] - t.cos()) - t.sin()])
    }

    #[test]
    fn a_stiff_problem_takes_steps_set_by_accuracy_not_stability() {
        let mut method = Radau5::new(tol(1e-6), 0.001);
        let (y, steps) = integrate(&mut method, &mut stiff, [1.0], 2.0);
        assert!((y[0] - 2f64.cos()).abs() < 1e-6, "error {}", y[0] - 2f64.cos());
        // An explicit method needs steps below 3.3e-6 here: 600,000 of them.
        assert!(steps < 40, "{steps} steps");
    }

    /// Van der Pol with `μ = 1000` (Hairer and Wanner's stiff test): the
    /// solution jumps between slow branches in relaxation oscillations.
    fn van_der_pol(_: f64, y: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) * 1e6])
    }

    #[test]
    fn van_der_pol_agrees_with_a_tight_run_in_few_steps() {
        // y₁ here is μ times the usual, so the problem is the scaled
        // y₀' = y₁, ε y₁' = (1 - y₀²) y₁ - y₀ with ε = 10⁻⁶.
        let y0 = [2.0, -0.66];
        let (reference, _) = integrate(&mut Radau5::new(tol(1e-11), 0.001), &mut van_der_pol, y0, 0.5);
        let mut method = Radau5::new(tol(1e-5), 0.1);
        let (y, steps) = integrate(&mut method, &mut van_der_pol, y0, 0.5);
        assert!((y[0] - reference[0]).abs() < 1e-4, "{y:?} against {reference:?}");
        assert!(steps < 60, "{steps} steps");
        assert!(
            method.jacobians() < steps,
            "{} Jacobians in {steps} steps",
            method.jacobians()
        );
    }

    /// A coordinate on a stiff, lightly damped spring (ω = 1000 rad/s,
    /// ζ = 0.05) that follows `10⁻³ sin t`, started 10 µm off: its speed
    /// rings a thousand times larger than its position does.
    fn ringing(t: f64, y: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([y[1], -1e6 * (y[0] - 1e-3 * t.sin()) - 100.0 * y[1]])
    }

    #[test]
    fn a_speed_tolerance_in_proportion_saves_steps_and_keeps_the_coordinate() {
        let y0 = [1e-5, 0.0];
        let (reference, _) = integrate(&mut Radau5::new(tol(1e-11), 0.001), &mut ringing, y0, 0.3);
        let uniform = Tolerance::uniform(1e-6, 1e-8, 1e-12);
        let (y, steps) = integrate(&mut Radau5::new(uniform.clone(), 0.001), &mut ringing, y0, 0.3);
        // The speed held to ω times the coordinate's tolerance: the same
        // accuracy in the spring's force as in its damper's.
        let split = uniform.clone().with_speeds(1, 1e-5);
        assert_eq!((split.atol_of(0), split.atol_of(1)), (1e-8, 1e-5));
        let (z, fewer) = integrate(&mut Radau5::new(split.clone(), 0.001), &mut ringing, y0, 0.3);
        for (name, v) in [("uniform", y[0]), ("split", z[0])] {
            // Both within 1.4e-12 of it; the tolerance is 1e-8.
            assert!((v - reference[0]).abs() < 1e-10, "{name}: {v} against {}", reference[0]);
        }
        assert!(2 * fewer < steps, "{fewer} steps against {steps}");
        // Dormand-Prince reads the same tolerances: 153 steps instead of
        // 365, the coordinate's global error 3.4e-8 (1.0e-10 with one
        // tolerance), its local error held to the 1e-8.
        let (_, steps) = integrate(&mut Dopri5::new(uniform), &mut ringing, y0, 0.3);
        let (z, fewer) = integrate(&mut Dopri5::new(split), &mut ringing, y0, 0.3);
        assert!((z[0] - reference[0]).abs() < 1e-7, "{} against {}", z[0], reference[0]);
        assert!(2 * fewer < steps, "Dormand-Prince: {fewer} steps against {steps}");
    }

    #[test]
    fn a_components_own_tolerance_takes_the_place_of_the_shared_one() {
        let y0 = [1e-5, 0.0];
        let uniform = Tolerance::uniform(1e-6, 1e-8, 1e-12);
        let split = uniform.clone().with_speeds(1, 1e-5);
        let own = uniform.clone().with_own([(1, 1e-5)]);
        // An own tolerance outranks the speeds' one.
        let undone = split.clone().with_own([(1, 1e-8)]);
        assert_eq!([own.atol_of(0), own.atol_of(1), undone.atol_of(1)], [1e-8, 1e-5, 1e-8]);
        let run = |t: &Tolerance| {
            let radau = integrate(&mut Radau5::new(t.clone(), 0.001), &mut ringing, y0, 0.3);
            let dopri = integrate(&mut Dopri5::new(t.clone()), &mut ringing, y0, 0.3);
            (radau, dopri)
        };
        assert_eq!(run(&own), run(&split));
        assert_eq!(run(&undone), run(&uniform));
        assert_ne!(run(&own), run(&uniform));
    }

    #[test]
    fn a_jump_of_the_input_between_steps_costs_no_extra_newton_iteration() {
        // A first-order lag driven by an input that a controller changes
        // every millisecond, each step ending on an update (one step each).
        // From starting values that answer the jump, one Newton iteration
        // per step (223 in 204 steps); from the continued polynomial alone,
        // the first iteration's correction is the jump's response, far
        // above the tolerance, and a second is often needed (357).
        let input = std::cell::Cell::new(0.0);
        let mut f = |_: f64, y: &[f64; 2]| Ok::<_, ()>([-10.0 * y[0] + input.get(), y[0]]);
        let mut method = Radau5::new(tol(1e-8), 0.1);
        let (mut t, mut y) = (0.0, [0.0, 0.0]);
        let mut steps = 0;
        for k in 1..=200 {
            input.set((k as f64).sin());
            let t_max = k as f64 * 1e-3;
            while t < t_max {
                let dy = f(t, &y).expect("finite");
                (t, y) = method.step(&mut f, t, &y, &dy, t_max).expect("steps");
                steps += 1;
            }
        }
        assert!(
            method.newton_iterations() < steps + steps / 5,
            "{} iterations in {steps} steps",
            method.newton_iterations()
        );
    }

    /// A stiff oscillator (ω = 1000 rad/s) driven through a first-order
    /// lag: `x' = v`, `v' = -10⁶ x - 50 v + w`, `w' = -20 (w - sin 5t)`, so
    /// one coordinate, one speed and one further state.
    fn lagged(t: f64, y: &[f64; 3]) -> Result<[f64; 3], ()> {
        Ok([y[1], -1e6 * y[0] - 50.0 * y[1] + y[2], -20.0 * (y[2] - (5.0 * t).sin())])
    }

    /// Two coordinates on stiff, coupled, asymmetric springs, the first
    /// driven through the lag of `lagged`: two coordinates, two speeds, one
    /// further state.
    fn coupled(t: f64, y: &[f64; 5]) -> Result<[f64; 5], ()> {
        Ok([
            y[2],
            y[3],
            -1e6 * y[0] + 2e5 * y[1] - 40.0 * y[2] + y[4],
            3e5 * y[0] - 5e5 * y[1] - 30.0 * y[3],
            -20.0 * (y[4] - (5.0 * t).sin()),
        ])
    }

    #[test]
    fn a_second_order_system_solved_on_its_speeds_takes_the_same_steps() {
        fn both<const N: usize>(
            f: &mut impl FnMut(f64, &[f64; N]) -> Result<[f64; N], ()>,
            m: usize,
            y0: [f64; N],
            t_end: f64,
        ) {
            let mut full = Radau5::new(tol(1e-6), 0.1);
            let mut reduced = Radau5::new(tol(1e-6), 0.1).second_order(m);
            let (y, steps) = integrate(&mut full, f, y0, t_end);
            let (z, reduced_steps) = integrate(&mut reduced, f, y0, t_end);
            assert_eq!(steps, reduced_steps);
            assert_eq!(full.newton_iterations(), reduced.newton_iterations());
            assert_eq!(full.jacobians(), reduced.jacobians());
            for i in 0..N {
                assert!(
                    (y[i] - z[i]).abs() <= 1e-9 * y[i].abs().max(1e-6),
                    "state {i}: {} against {}",
                    z[i],
                    y[i]
                );
            }
        }
        both(&mut van_der_pol, 1, [2.0, -0.66], 0.5);
        both(&mut ringing, 1, [1e-5, 0.0], 0.3);
        both(&mut lagged, 1, [1e-6, 0.0, 0.0], 0.5);
        both(&mut coupled, 2, [1e-6, -2e-6, 0.0, 0.0, 0.0], 0.5);
    }

    #[test]
    fn a_run_time_size_takes_the_fixed_sizes_steps_to_the_last_bit() {
        // The same arithmetic in the same order on vectors as on arrays:
        // the same steps, iterations, Jacobians and states, bit for bit.
        fn both<const N: usize>(f: fn(f64, &[f64; N]) -> Result<[f64; N], ()>, m: usize, y0: [f64; N], t_end: f64) {
            let mut fixed = Radau5::new(tol(1e-6), 0.1).second_order(m);
            let (y, steps) = integrate(&mut fixed, &mut { f }, y0, t_end);
            let mut vector = |t: f64, x: &Vec<f64>| f(t, &x[..].try_into().expect("N states")).map(Vec::from);
            let mut dynamic = DynRadau5::new(N, tol(1e-6), 0.1).second_order(m);
            let (mut t, mut z, mut dynamic_steps) = (0.0, y0.to_vec(), 0);
            while t < t_end {
                let dz = vector(t, &z).expect("finite");
                (t, z) = dynamic.step(&mut vector, t, &z, &dz, t_end).expect("steps");
                dynamic_steps += 1;
            }
            assert_eq!(steps, dynamic_steps);
            assert_eq!(fixed.newton_iterations(), dynamic.newton_iterations());
            assert_eq!(fixed.jacobians(), dynamic.jacobians());
            assert_eq!(fixed.rejected(), dynamic.rejected());
            assert_eq!(y.to_vec(), z);
        }
        both(van_der_pol, 0, [2.0, -0.66], 0.5);
        both(coupled, 2, [1e-6, -2e-6, 0.0, 0.0, 0.0], 0.5);
        both(forced, 0, [1.0, 0.0], 3.0);
    }

    #[test]
    #[should_panic(expected = "a state of 3 for Radau5 on 2")]
    fn a_vector_of_another_size_is_refused() {
        let mut f = |_: f64, x: &Vec<f64>| Ok::<_, ()>(x.clone());
        let x = vec![1.0, 2.0, 3.0];
        let _ = DynRadau5::new(2, tol(1e-6), 0.1).step(&mut f, 0.0, &x, &x, 1.0);
    }

    #[test]
    #[should_panic(expected = "2 coordinates and 2 speeds in 3 states")]
    fn a_second_order_split_wider_than_the_state_is_refused() {
        let _ = Radau5::<3>::new(tol(1e-6), 0.1).second_order(2);
    }

    #[test]
    fn steps_land_on_t_max_and_exact_steps_leave_the_method_unchanged() {
        let mut method = Radau5::new(tol(1e-6), 0.001);
        let (y, _) = integrate(&mut method, &mut forced, [1.0, 0.0], 0.37);
        let before = method.h;
        let dy = forced(0.37, &y).expect("finite");
        let z = method.step_exact(&mut forced, 0.37, &y, &dy, 0.05).expect("steps");
        assert_eq!(method.h, before);
        let (reference, _) = integrate(&mut Dopri5::new(tol(1e-12)), &mut forced, [1.0, 0.0], 0.42);
        assert!((z[0] - reference[0]).abs() < 1e-5, "{z:?} against {reference:?}");
    }
}

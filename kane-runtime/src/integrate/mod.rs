//! Integrators behind one trait: fixed-step RK4, adaptive Dormand-Prince
//! 5(4) with error control, and the implicit Radau IIA method [`Radau5`]
//! for stiff models.
//!
//! A [`Method`] steps any [`State`]: the arrays of generated models, whose
//! sizes are constants, and the vectors of a model interpreted from its
//! file, whose sizes are known only at run time. RK4 and Dormand-Prince are
//! written once for both; Radau, whose matrices take nalgebra's dimension,
//! once for both as well ([`Radau5`] on arrays, [`DynRadau5`] on vectors).
//! [`Integrator`] is a method on arrays of one size.

use crate::State;
use std::fmt;
use std::sync::Arc;

mod lu;
mod radau;

pub use radau::{DynRadau5, Radau, Radau5};

/// Why an integration stopped early. Each carries the time and the state
/// where the failed step started, the last good one (a trial state inside
/// a step may be far off: a diverging Newton iterate of Radau reached 1e16°
/// of flexion), so that a caller can report and keep what it already has.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError<E> {
    /// The right-hand side failed.
    Rhs {
        /// When.
        t: f64,
        /// The last good state.
        state: Vec<f64>,
        /// Why.
        error: E,
    },
    /// A derivative or a new state was not finite.
    NonFinite {
        /// When.
        t: f64,
        /// The last finite state.
        state: Vec<f64>,
    },
    /// The adaptive step fell below the smallest step allowed: the
    /// integration diverged.
    StepUnderflow {
        /// When.
        t: f64,
        /// The last good state.
        state: Vec<f64>,
        /// The step that was needed.
        h: f64,
        /// Why the last step tried was rejected.
        last: Option<Rejection<E>>,
    },
}

/// Why an adaptive method rejected a step it tried.
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection<E> {
    /// The error estimate was above the tolerance.
    Error,
    /// Radau's Newton iteration did not converge.
    Newton,
    /// The right-hand side failed at a trial state inside the step.
    Rhs(E),
    /// A trial state's derivative was not finite.
    NonFinite,
}

impl<E: fmt::Display> fmt::Display for Rejection<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::Error => write!(f, "the error estimate stayed above the tolerance"),
            Rejection::Newton => write!(f, "the Newton iteration did not converge"),
            Rejection::Rhs(e) => write!(f, "at a trial state inside the step, {e}"),
            Rejection::NonFinite => write!(f, "a trial state's derivative was not finite"),
        }
    }
}

impl<E> StepError<E> {
    /// The same failure reported at the start `(t, x)` of the step it
    /// happened in, the last good state.
    fn at_start(self, t: f64, x: &[f64]) -> Self {
        let state = x.to_vec();
        match self {
            StepError::Rhs { error, .. } => StepError::Rhs { t, state, error },
            StepError::NonFinite { .. } => StepError::NonFinite { t, state },
            StepError::StepUnderflow { h, last, .. } => StepError::StepUnderflow { t, state, h, last },
        }
    }

    /// A failure at a trial state as the rejection of the step tried; a
    /// step that fell below the smallest allowed stays a failure.
    fn into_rejection(self) -> Result<Rejection<E>, Self> {
        match self {
            StepError::Rhs { error, .. } => Ok(Rejection::Rhs(error)),
            StepError::NonFinite { .. } => Ok(Rejection::NonFinite),
            e @ StepError::StepUnderflow { .. } => Err(e),
        }
    }
}

impl<E: fmt::Display> fmt::Display for StepError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::Rhs { t, state, error } => write!(f, "at t = {t}: {error} (state {state:?})"),
            StepError::NonFinite { t, state } => {
                write!(f, "at t = {t}: the state is no longer finite (last state {state:?})")
            }
            StepError::StepUnderflow { t, state, h, last } => {
                write!(f, "at t = {t}: the step size fell to {h:e}")?;
                if let Some(why) = last {
                    write!(f, " ({why})")?;
                }
                write!(f, " (state {state:?})")
            }
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for StepError<E> {}

fn axpy<S: State>(x: &S, h: f64, terms: &[(f64, &S)]) -> S {
    let mut y = x.clone();
    for (i, yi) in y.as_mut().iter_mut().enumerate() {
        *yi += h * terms.iter().map(|(c, k)| c * k.as_ref()[i]).sum::<f64>();
    }
    y
}

/// `f(t, y)`, with a failure or a non-finite derivative turned into a
/// [`StepError`] that records where it happened.
fn checked<S: State, E>(f: &mut impl FnMut(f64, &S) -> Result<S, E>, t: f64, y: &S) -> Result<S, StepError<E>> {
    let k = f(t, y).map_err(|error| StepError::Rhs {
        t,
        state: y.as_ref().to_vec(),
        error,
    })?;
    if k.as_ref().iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(StepError::NonFinite {
            t,
            state: y.as_ref().to_vec(),
        })
    }
}

/// One step of a one-step method on states `S`. The caller supplies
/// `dx = f(t, x)`, which it has anyway (it reports the multipliers there),
/// so the first stage is never computed twice.
pub trait Method<S> {
    /// Advances from `(t, x)` by one step that ends at or before `t_max`,
    /// returning the new time (exactly `t_max` when the step was cut to
    /// reach it) and state.
    fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
        t_max: f64,
    ) -> Result<(f64, S), StepError<E>>;

    /// One step of exactly `h` with no error control, for finding where an
    /// event happened inside a step already accepted.
    fn step_exact<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
        h: f64,
    ) -> Result<S, StepError<E>>;

    /// Steps rejected by error control so far.
    fn rejected(&self) -> usize {
        0
    }
}

/// A [`Method`] on states of `N` components in an array, as generated
/// models have them: every method on arrays is one. To choose a method at
/// run time, implement [`Method`] on `[f64; N]` for an enum of them.
pub trait Integrator<const N: usize>: Method<[f64; N]> {}

impl<const N: usize, M: Method<[f64; N]>> Integrator<N> for M {}

/// What is left of a step to `t_max` below which a fixed step stretches to
/// reach it, relative to the times: a few roundings.
const SLIVER: f64 = 1e-12;

/// The classical fourth-order Runge-Kutta method with a fixed step (cut
/// short only to land on `t_max`).
#[derive(Clone, Copy, Debug)]
pub struct Rk4 {
    /// The step.
    pub h: f64,
}

impl<S: State> Method<S> for Rk4 {
    fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        dx: &S,
        t_max: f64,
    ) -> Result<(f64, S), StepError<E>> {
        // A step that ends within rounding of t_max lands on it: sampling
        // every 0.004 s with steps of 1e-3 s would otherwise leave a sliver
        // of 1e-18 s at every other instant, a step of its own.
        let sliver = SLIVER * t_max.abs().max(self.h);
        let (end, h) = if self.h >= t_max - t - sliver {
            (t_max, t_max - t)
        } else {
            (t + self.h, self.h)
        };
        let y = Method::step_exact(self, f, t, x, dx, h).map_err(|e| e.at_start(t, x.as_ref()))?;
        Ok((end, y))
    }

    fn step_exact<E>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E>,
        t: f64,
        x: &S,
        k1: &S,
        h: f64,
    ) -> Result<S, StepError<E>> {
        let k2 = checked(f, t + h / 2.0, &axpy(x, h / 2.0, &[(1.0, k1)]))?;
        let k3 = checked(f, t + h / 2.0, &axpy(x, h / 2.0, &[(1.0, &k2)]))?;
        let k4 = checked(f, t + h, &axpy(x, h, &[(1.0, &k3)]))?;
        Ok(axpy(x, h / 6.0, &[(1.0, k1), (2.0, &k2), (2.0, &k3), (1.0, &k4)]))
    }
}

/// Tolerances of the adaptive integrator.
#[derive(Clone, Debug)]
pub struct Tolerance {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance of each component before `speeds_from`.
    pub atol: f64,
    /// Absolute tolerance of each component from `speeds_from` on.
    pub speed_atol: f64,
    /// The first of the components held to `speed_atol`: in a mechanical
    /// state `[q, u]`, the first generalised speed. A light body on stiff,
    /// damped tissues has speeds that ring far more than its coordinates
    /// move, and one absolute tolerance in metres and metres per second
    /// alike holds its steps to resolving the speeds' ringing.
    pub speeds_from: usize,
    /// Components held to absolute tolerances of their own, `(index,
    /// atol)`, in place of `atol` or `speed_atol`.
    pub own: Arc<[(usize, f64)]>,
    /// The smallest step allowed before giving up.
    pub min_step: f64,
}

impl Tolerance {
    /// One absolute tolerance for every component.
    pub fn uniform(rtol: f64, atol: f64, min_step: f64) -> Tolerance {
        Tolerance {
            rtol,
            atol,
            speed_atol: atol,
            speeds_from: usize::MAX,
            own: Arc::new([]),
            min_step,
        }
    }

    /// The same, with the components from `speeds_from` on held to `speed_atol`.
    pub fn with_speeds(self, speeds_from: usize, speed_atol: f64) -> Tolerance {
        Tolerance {
            speed_atol,
            speeds_from,
            ..self
        }
    }

    /// The same, with each component `i` of `own`'s `(i, atol)` held to
    /// its own absolute tolerance (the last given, if one is given twice).
    pub fn with_own(self, own: impl IntoIterator<Item = (usize, f64)>) -> Tolerance {
        Tolerance {
            own: own.into_iter().collect(),
            ..self
        }
    }

    /// The absolute tolerance of component `i`.
    pub fn atol_of(&self, i: usize) -> f64 {
        if let Some((_, atol)) = self.own.iter().rev().find(|(k, _)| *k == i) {
            *atol
        } else if i < self.speeds_from {
            self.atol
        } else {
            self.speed_atol
        }
    }

    /// The error scale of component `i` of size `x`: `atol + rtol |x|`.
    fn scale(&self, i: usize, x: f64) -> f64 {
        self.atol_of(i) + self.rtol * x.abs()
    }
}

/// A first step from the sizes of the state and its derivative (Hairer,
/// Nørsett & Wanner, Solving ODEs I, II.4).
fn first_step(tol: &Tolerance, x: &[f64], dx: &[f64]) -> f64 {
    let norm = |v: &[f64]| {
        let s: f64 = v
            .iter()
            .zip(x)
            .enumerate()
            .map(|(i, (v, x))| (v / tol.scale(i, *x)).powi(2))
            .sum();
        (s / v.len().max(1) as f64).sqrt()
    };
    let (d0, d1) = (norm(x), norm(dx));
    if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 }
}

// Dormand-Prince 5(4) tableau.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [1.0 / 5.0];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The adaptive Dormand-Prince 5(4) method (fifth-order solution, fourth-
/// order error estimate, the method of MATLAB's `ode45`), with the usual
/// step-size control on the root-mean-square scaled error. Written here
/// rather than wrapped: the well-kept crates integrate dynamic vectors or
/// own the time loop, and the driver needs to cut steps at control and
/// sampling instants and re-take part of a step to locate events.
#[derive(Clone, Debug)]
pub struct Dopri5 {
    /// The tolerances.
    pub tol: Tolerance,
    /// The next step to try (chosen from the first derivative if `None`).
    pub h: Option<f64>,
    rejected: usize,
}

impl Dopri5 {
    /// The method with tolerances `tol`.
    pub fn new(tol: Tolerance) -> Dopri5 {
        Dopri5 {
            tol,
            h: None,
            rejected: 0,
        }
    }

    /// The fifth-order solution after `h` and the scaled error estimate.
    fn attempt<S: State, E2>(
        &self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E2>,
        t: f64,
        x: &S,
        k1: &S,
        h: f64,
    ) -> Result<(S, f64), StepError<E2>> {
        let k2 = checked(f, t + C[1] * h, &axpy(x, h, &[(A2[0], k1)]))?;
        let k3 = checked(f, t + C[2] * h, &axpy(x, h, &[(A3[0], k1), (A3[1], &k2)]))?;
        let k4 = checked(f, t + C[3] * h, &axpy(x, h, &[(A4[0], k1), (A4[1], &k2), (A4[2], &k3)]))?;
        let k5 = checked(
            f,
            t + C[4] * h,
            &axpy(x, h, &[(A5[0], k1), (A5[1], &k2), (A5[2], &k3), (A5[3], &k4)]),
        )?;
        let k6 = checked(
            f,
            t + C[5] * h,
            &axpy(
                x,
                h,
                &[(A6[0], k1), (A6[1], &k2), (A6[2], &k3), (A6[3], &k4), (A6[4], &k5)],
            ),
        )?;
        let next = axpy(x, h, &[(B[0], k1), (B[2], &k3), (B[3], &k4), (B[4], &k5), (B[5], &k6)]);
        let k7 = checked(f, t + h, &next)?;
        let ks = [k1, &k2, &k3, &k4, &k5, &k6, &k7].map(|k| k.as_ref());
        let (x0, x1) = (x.as_ref(), next.as_ref());
        let n = x0.len();
        let sum = (0..n)
            .map(|i| {
                let e = h * (0..7).map(|s| E[s] * ks[s][i]).sum::<f64>();
                let scale = self.tol.scale(i, x0[i].abs().max(x1[i].abs()));
                (e / scale).powi(2)
            })
            .sum::<f64>();
        Ok((next, (sum / n.max(1) as f64).sqrt()))
    }
}

impl<S: State> Method<S> for Dopri5 {
    fn step<E2>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E2>,
        t: f64,
        x: &S,
        dx: &S,
        t_max: f64,
    ) -> Result<(f64, S), StepError<E2>> {
        let mut proposal = self.h.unwrap_or_else(|| first_step(&self.tol, x.as_ref(), dx.as_ref()));
        loop {
            let cut = proposal >= t_max - t;
            let h = if cut { t_max - t } else { proposal };
            // A trial state that fails is a step too long, not the end.
            let (next, err, why) = match self.attempt(f, t, x, dx, h) {
                Ok((next, err)) => (next, err, Rejection::Error),
                Err(e) => (
                    x.clone(),
                    f64::INFINITY,
                    e.into_rejection().map_err(|e| e.at_start(t, x.as_ref()))?,
                ),
            };
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                // A step cut short to land on t_max says little about the
                // step the solution allows: keep the larger proposal.
                let grown = h * factor;
                self.h = Some(if cut { grown.max(proposal) } else { grown });
                return Ok((if cut { t_max } else { t + h }, next));
            }
            self.rejected += 1;
            proposal = h * factor;
            if proposal < self.tol.min_step {
                return Err(StepError::StepUnderflow {
                    t,
                    state: x.as_ref().to_vec(),
                    h: proposal,
                    last: Some(why),
                });
            }
        }
    }

    fn step_exact<E2>(
        &mut self,
        f: &mut impl FnMut(f64, &S) -> Result<S, E2>,
        t: f64,
        x: &S,
        dx: &S,
        h: f64,
    ) -> Result<S, StepError<E2>> {
        Ok(self.attempt(f, t, x, dx, h)?.0)
    }

    fn rejected(&self) -> usize {
        self.rejected
    }
}

#[cfg(test)]
mod tests {
    use super::{Dopri5, Integrator, Method, Radau5, Rejection, Rk4, StepError, Tolerance};

    fn oscillator(_: f64, x: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([x[1], -x[0]])
    }

    /// Integrates the oscillator from (1, 0) to `t_end` with `method`.
    fn run(method: &mut impl Integrator<2>, t_end: f64) -> Result<[f64; 2], StepError<()>> {
        let (mut t, mut x) = (0.0, [1.0, 0.0]);
        while t < t_end {
            let dx = oscillator(t, &x).expect("finite");
            (t, x) = method.step(&mut oscillator, t, &x, &dx, t_end)?;
        }
        Ok(x)
    }

    #[test]
    fn rk4_lands_on_instants_its_steps_miss_by_rounding() {
        // 0.004 is not four steps of 1e-3 in binary: without stretching,
        // some instants would take a fifth step of about 1e-18 s.
        let (mut t, mut x, mut steps) = (0.0, [1.0, 0.0], 0);
        for k in 1..=250 {
            let t_max = k as f64 * 0.004;
            while t < t_max {
                let dx = oscillator(t, &x).expect("finite");
                (t, x) = Rk4 { h: 1e-3 }.step(&mut oscillator, t, &x, &dx, t_max).expect("steps");
                steps += 1;
            }
            assert_eq!(t, t_max);
        }
        assert_eq!(steps, 1000);
        assert!((x[0] - 1f64.cos()).abs() < 1e-12, "{x:?}");
    }

    #[test]
    fn rk4_has_fourth_order_error() {
        let err = |h: f64| (run(&mut Rk4 { h }, 1.0).expect("runs")[0] - 1f64.cos()).abs();
        let ratio = err(0.01) / err(0.005);
        assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
    }

    #[test]
    fn steps_land_on_t_max() {
        let x = [1.0, 0.0];
        let dx = oscillator(0.0, &x).expect("finite");
        let (t, _) = Rk4 { h: 0.3 }.step(&mut oscillator, 0.0, &x, &dx, 0.1).expect("steps");
        assert_eq!(t, 0.1);
        let mut method = Dopri5::new(Tolerance::uniform(1e-6, 1e-9, 1e-12));
        let (mut t, mut y) = (0.0, x);
        while t < 1e-2 {
            let dy = oscillator(t, &y).expect("finite");
            (t, y) = method.step(&mut oscillator, t, &y, &dy, 1e-2).expect("steps");
        }
        assert_eq!(t, 1e-2);
    }

    #[test]
    fn dopri5_meets_its_tolerance_and_has_fifth_order_steps() {
        let tol = Tolerance::uniform(1e-10, 1e-12, 1e-12);
        let x = run(&mut Dopri5::new(tol.clone()), 10.0).expect("runs");
        assert!((x[0] - 10f64.cos()).abs() < 1e-8 && (x[1] + 10f64.sin()).abs() < 1e-8);
        let one = |h: f64| {
            let x = [1.0, 0.0];
            let dx = oscillator(0.0, &x).expect("finite");
            let y = Dopri5::new(tol.clone())
                .step_exact(&mut oscillator, 0.0, &x, &dx, h)
                .expect("steps");
            (y[0] - h.cos()).abs()
        };
        // Local error O(h⁶).
        let ratio = one(0.2) / one(0.1);
        assert!((ratio - 64.0).abs() < 8.0, "local error ratio {ratio}");
    }

    #[test]
    fn failures_say_when() {
        let mut blow_up = |t: f64, x: &[f64; 1]| if t > 0.5 { Err("boom") } else { Ok([x[0]]) };
        let (mut t, mut x) = (0.0, [1.0]);
        let err = loop {
            match (Rk4 { h: 0.1 }).step(&mut blow_up, t, &x, &x.clone(), 1.0) {
                Ok(next) => (t, x) = next,
                Err(e) => break e,
            }
        };
        match err {
            // Reported where the failing step started, the last good state.
            StepError::Rhs { t, error, .. } => assert!(t > 0.45 && t <= 0.5 + 1e-12 && error == "boom"),
            other => panic!("{other:?}"),
        }
        let mut nan = |_: f64, _: &[f64; 1]| Ok::<_, ()>([f64::NAN]);
        assert!(matches!(
            Rk4 { h: 0.1 }.step(&mut nan, 0.0, &[1.0], &[1.0], 1.0),
            Err(StepError::NonFinite { .. })
        ));
    }

    #[test]
    fn a_stiff_blow_up_underflows_the_step() {
        let mut f = |_: f64, x: &[f64; 1]| Ok::<_, ()>([x[0] * x[0]]);
        let mut method = Dopri5::new(Tolerance::uniform(1e-8, 1e-8, 1e-9));
        // x' = x² from 1 blows up at t = 1.
        let (mut t, mut x) = (0.0, [1.0]);
        let err = loop {
            let dx = [x[0] * x[0]];
            match method.step(&mut f, t, &x, &dx, 2.0) {
                Ok(next) => (t, x) = next,
                Err(e) => break e,
            }
        };
        match err {
            StepError::StepUnderflow { t, .. } | StepError::NonFinite { t, .. } => {
                assert!((t - 1.0).abs() < 1e-2, "failed at {t}")
            }
            other => panic!("{other:?}"),
        }
    }

    /// x' = x² from 1 (x = 1/(1 - t)) with a right-hand side that fails
    /// past x = 1.5, which the solution reaches at t = 1/3.
    fn walled(_: f64, x: &[f64; 1]) -> Result<[f64; 1], &'static str> {
        if x[0] > 1.5 {
            Err("past the wall")
        } else {
            Ok([x[0] * x[0]])
        }
    }

    /// Steps `method` on [`walled`] until it fails.
    fn until_the_wall(method: &mut impl Integrator<1>) -> StepError<&'static str> {
        let (mut t, mut x) = (0.0, [1.0]);
        loop {
            let dx = walled(t, &x).expect("accepted states are before the wall");
            match method.step(&mut walled, t, &x, &dx, 2.0) {
                Ok(next) => (t, x) = next,
                Err(e) => return e,
            }
        }
    }

    #[test]
    fn a_failing_trial_state_shrinks_the_step_and_the_collapse_is_reported_before_it() {
        let tol = Tolerance::uniform(1e-6, 1e-8, 1e-10);
        for (name, err) in [
            ("dopri5", until_the_wall(&mut Dopri5::new(tol.clone()))),
            ("radau5", until_the_wall(&mut Radau5::new(tol, 0.001))),
        ] {
            // Dopri5's steps shrink until the step size collapses; Radau's
            // Jacobian, by differences, steps over the wall from the last
            // good state. Both are reported there, not beyond the wall.
            let (t, state) = match &err {
                StepError::StepUnderflow { t, state, h, last } => {
                    assert!(*h < 1e-10, "{name}: {h}");
                    assert_eq!(*last, Some(Rejection::Rhs("past the wall")), "{name}");
                    (t, state)
                }
                StepError::Rhs { t, state, error } if name == "radau5" => {
                    assert_eq!(*error, "past the wall");
                    (t, state)
                }
                other => panic!("{name}: {other:?}"),
            };
            assert!((t - 1.0 / 3.0).abs() < 1e-3, "{name}: at {t}");
            assert!(state[0] <= 1.5, "{name}: the last good state, {state:?}");
            assert!(err.to_string().contains("past the wall"), "{err}");
        }
    }

    #[test]
    fn radau_steps_past_newton_iterates_the_right_hand_side_refuses() {
        // x' = -50 (x - cos t) - sin t, x = cos t, refusing states more
        // than 1e-3 off it: a first step of 1 s sends the Newton iterates
        // beyond that, which is a step too long, not a failure.
        let mut picky = |t: f64, x: &[f64; 1]| {
            if (x[0] - t.cos()).abs() > 1e-3 {
                Err("off the solution")
            } else {
                Ok([-50.0 * (x[0] - t.cos()) - t.sin()])
            }
        };
        let mut method = Radau5::new(Tolerance::uniform(1e-6, 1e-8, 1e-12), 0.001);
        method.h = Some(1.0);
        let (mut t, mut x) = (0.0, [1.0]);
        while t < 2.0 {
            let dx = picky(t, &x).expect("accepted states are on the solution");
            (t, x) = method.step(&mut picky, t, &x, &dx, 2.0).expect("steps");
        }
        assert!((x[0] - 2f64.cos()).abs() < 1e-5, "{x:?}");
        assert!(method.rejected() > 0, "the long first step was rejected");
    }
}

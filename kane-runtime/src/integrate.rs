//! Integrators: fixed-step RK4 and adaptive Dormand-Prince 5(4) with error
//! control, on fixed-size states.

use std::fmt;

/// Why an integration stopped early. Each carries the time and the state
/// reached, so that a caller can report and keep what it already has.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError<E> {
    /// The right-hand side failed.
    Rhs {
        /// When.
        t: f64,
        /// The state there.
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
    /// The adaptive step fell below the smallest step allowed.
    StepUnderflow {
        /// When.
        t: f64,
        /// The state there.
        state: Vec<f64>,
        /// The step that was needed.
        h: f64,
    },
}

impl<E: fmt::Display> fmt::Display for StepError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::Rhs { t, state, error } => write!(f, "at t = {t}: {error} (state {state:?})"),
            StepError::NonFinite { t, state } => {
                write!(f, "at t = {t}: the state is no longer finite (last state {state:?})")
            }
            StepError::StepUnderflow { t, state, h } => {
                write!(f, "at t = {t}: the step size fell to {h:e} (state {state:?})")
            }
        }
    }
}

impl<E: fmt::Debug + fmt::Display> std::error::Error for StepError<E> {}

fn axpy<const N: usize>(x: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    std::array::from_fn(|i| x[i] + h * terms.iter().map(|(c, k)| c * k[i]).sum::<f64>())
}

/// `f(t, y)`, with a failure or a non-finite derivative turned into a
/// [`StepError`] that records where it happened.
fn checked<const N: usize, E>(
    f: &mut impl FnMut(f64, &[f64; N]) -> Result<[f64; N], E>,
    t: f64,
    y: &[f64; N],
) -> Result<[f64; N], StepError<E>> {
    let k = f(t, y).map_err(|error| StepError::Rhs {
        t,
        state: y.to_vec(),
        error,
    })?;
    if k.iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(StepError::NonFinite { t, state: y.to_vec() })
    }
}

/// `steps` classical Runge-Kutta steps of size `h` from `(t0, x0)`;
/// `observe` sees every state, the first included. Returns the last state.
pub fn rk4<const N: usize, E>(
    mut f: impl FnMut(f64, &[f64; N]) -> Result<[f64; N], E>,
    t0: f64,
    x0: [f64; N],
    h: f64,
    steps: usize,
    mut observe: impl FnMut(f64, &[f64; N]),
) -> Result<[f64; N], StepError<E>> {
    let mut x = x0;
    let mut call = |t: f64, y: &[f64; N]| checked(&mut f, t, y);
    observe(t0, &x);
    for n in 0..steps {
        let t = t0 + n as f64 * h;
        let k1 = call(t, &x)?;
        let k2 = call(t + h / 2.0, &axpy(&x, h / 2.0, &[(1.0, &k1)]))?;
        let k3 = call(t + h / 2.0, &axpy(&x, h / 2.0, &[(1.0, &k2)]))?;
        let k4 = call(t + h, &axpy(&x, h, &[(1.0, &k3)]))?;
        x = axpy(&x, h / 6.0, &[(1.0, &k1), (2.0, &k2), (2.0, &k3), (1.0, &k4)]);
        observe(t + h, &x);
    }
    Ok(x)
}

/// Tolerances of the adaptive integrator.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Relative tolerance per component.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: f64,
    /// The smallest step allowed before giving up.
    pub min_step: f64,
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

/// Integrates from `(t0, x0)` to `t_end` with Dormand-Prince 5(4) and step
/// control; `observe` sees every accepted step (the first state included).
/// Returns the state at `t_end`.
pub fn dopri5<const N: usize, E2>(
    mut f: impl FnMut(f64, &[f64; N]) -> Result<[f64; N], E2>,
    t0: f64,
    x0: [f64; N],
    t_end: f64,
    tol: Tolerance,
    mut observe: impl FnMut(f64, &[f64; N]),
) -> Result<[f64; N], StepError<E2>> {
    let mut call = |t: f64, y: &[f64; N]| checked(&mut f, t, y);
    let (mut t, mut x) = (t0, x0);
    observe(t, &x);
    let mut h = ((t_end - t0) / 100.0).min(1e-3).max(tol.min_step);
    let mut k1 = call(t, &x)?;
    while t < t_end {
        h = h.min(t_end - t);
        let k2 = call(t + C[1] * h, &axpy(&x, h, &[(A2[0], &k1)]))?;
        let k3 = call(t + C[2] * h, &axpy(&x, h, &[(A3[0], &k1), (A3[1], &k2)]))?;
        let k4 = call(t + C[3] * h, &axpy(&x, h, &[(A4[0], &k1), (A4[1], &k2), (A4[2], &k3)]))?;
        let k5 = call(
            t + C[4] * h,
            &axpy(&x, h, &[(A5[0], &k1), (A5[1], &k2), (A5[2], &k3), (A5[3], &k4)]),
        )?;
        let k6 = call(
            t + C[5] * h,
            &axpy(
                &x,
                h,
                &[(A6[0], &k1), (A6[1], &k2), (A6[2], &k3), (A6[3], &k4), (A6[4], &k5)],
            ),
        )?;
        let next = axpy(
            &x,
            h,
            &[(B[0], &k1), (B[2], &k3), (B[3], &k4), (B[4], &k5), (B[5], &k6)],
        );
        let k7 = call(t + h, &next)?;
        let ks = [&k1, &k2, &k3, &k4, &k5, &k6, &k7];
        let err = (0..N)
            .map(|i| {
                let e = h * (0..7).map(|s| E[s] * ks[s][i]).sum::<f64>();
                let scale = tol.atol + tol.rtol * x[i].abs().max(next[i].abs());
                (e / scale).powi(2)
            })
            .sum::<f64>();
        // The root-mean-square error, scaled by the tolerances.
        let err = if N == 0 { 0.0 } else { (err / N as f64).sqrt() };
        if err <= 1.0 {
            t += h;
            x = next;
            k1 = k7;
            observe(t, &x);
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h *= factor;
        if h < tol.min_step && t < t_end {
            return Err(StepError::StepUnderflow {
                t,
                state: x.to_vec(),
                h,
            });
        }
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(_: f64, x: &[f64; 2]) -> Result<[f64; 2], ()> {
        Ok([x[1], -x[0]])
    }

    #[test]
    fn rk4_has_fourth_order_error() {
        let run = |h: f64| {
            let x = rk4(oscillator, 0.0, [1.0, 0.0], h, (1.0 / h).round() as usize, |_, _| {}).expect("runs");
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = run(0.01) / run(0.005);
        assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
    }

    #[test]
    fn dopri5_meets_its_tolerance() {
        let tol = Tolerance {
            rtol: 1e-10,
            atol: 1e-12,
            min_step: 1e-12,
        };
        let x = dopri5(oscillator, 0.0, [1.0, 0.0], 10.0, tol, |_, _| {}).expect("runs");
        assert!((x[0] - 10f64.cos()).abs() < 1e-8 && (x[1] + 10f64.sin()).abs() < 1e-8);
    }

    #[test]
    fn failures_say_when() {
        let blow_up = |t: f64, x: &[f64; 1]| if t > 0.5 { Err("boom") } else { Ok([x[0]]) };
        match rk4(blow_up, 0.0, [1.0], 0.1, 10, |_, _| {}) {
            Err(StepError::Rhs { t, error, .. }) => assert!(t > 0.5 && error == "boom"),
            other => panic!("{other:?}"),
        }
        let nan = |_: f64, _: &[f64; 1]| Ok::<_, ()>([f64::NAN]);
        assert!(matches!(
            rk4(nan, 0.0, [1.0], 0.1, 3, |_, _| {}),
            Err(StepError::NonFinite { .. })
        ));
    }
}

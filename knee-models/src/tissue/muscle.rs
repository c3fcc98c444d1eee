//! Muscle element forces: quadriceps from the controller's Q_T and the
//! muscle factors (seed eq 1.21), hamstring co-contraction from flexion.

use std::collections::BTreeMap;

use crate::params::Muscle;

/// The quadriceps drive: Q_T and the four factors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadDrive {
    /// Q_T, N.
    pub qt: f64,
    /// Each muscle's factor, in the order of [`Muscle::ALL`] (an array, not
    /// a map: the leg builds a drive at every right-hand side).
    pub factors: [f64; 4],
}

impl QuadDrive {
    /// The drive of `qt` with the factors of `factors` (a missing muscle
    /// carries no force).
    pub fn new(qt: f64, factors: &BTreeMap<Muscle, f64>) -> Self {
        QuadDrive {
            qt,
            factors: Muscle::ALL.map(|m| factors.get(&m).copied().unwrap_or(0.0)),
        }
    }

    /// Muscle force = factor × Q_T, N.
    pub fn muscle_force(&self, m: Muscle) -> f64 {
        self.factors[m.index()] * self.qt
    }

    /// Q_TOT = Q_T (Q_VL + Q_VI + Q_RF + Q_VM), N.
    pub fn total(&self) -> f64 {
        Muscle::ALL.iter().map(|m| self.muscle_force(*m)).sum()
    }

    /// The force of one of a muscle's `elements` equal elements, N. The
    /// muscle's force is shared, so the elements of all four muscles add up to Q_TOT.
    pub fn element_force(&self, m: Muscle, elements: usize) -> f64 {
        if elements == 0 {
            0.0
        } else {
            self.muscle_force(m) / elements as f64
        }
    }
}

/// Total hamstring co-contraction force against flexion: piecewise linear
/// through breakpoints, held constant outside them.
#[derive(Debug, Clone, PartialEq)]
pub struct CoContraction {
    /// Flexion breakpoints, rad, increasing.
    pub flexion: Vec<f64>,
    /// Total force at each, N.
    pub force: Vec<f64>,
}

impl CoContraction {
    /// The total force at flexion `theta` (rad), N.
    pub fn total(&self, theta: f64) -> f64 {
        let (x, y) = (&self.flexion, &self.force);
        if theta.is_nan() {
            // A diverged state: passed on for the integrator to report, where
            // the search below would index before the first breakpoint.
            return f64::NAN;
        }
        match (x.first(), x.last()) {
            (Some(&x0), Some(&xn)) => {
                if theta <= x0 {
                    y[0]
                } else if theta >= xn {
                    y[y.len() - 1]
                } else {
                    let j = x.partition_point(|&v| v <= theta);
                    let t = (theta - x[j - 1]) / (x[j] - x[j - 1]);
                    y[j - 1] + t * (y[j] - y[j - 1])
                }
            }
            _ => 0.0,
        }
    }
}

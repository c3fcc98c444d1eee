//! Small rules shared by the parameter files.

use super::error::{Invalid, KeyPath};

/// Collects broken rules while a file's value is walked.
#[derive(Debug, Default)]
pub struct Checker {
    /// The rules broken so far.
    pub errors: Vec<Invalid>,
}

impl Checker {
    /// Records a broken rule.
    pub fn fail(&mut self, key: KeyPath, message: impl Into<String>) {
        self.errors.push(Invalid::new(key, message));
    }

    /// `v` must be finite.
    pub fn finite(&mut self, key: KeyPath, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(key, format!("must be a finite number, got {v}"));
            false
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(&mut self, key: KeyPath, v: f64) {
        if self.finite(key.clone(), v) && v <= 0.0 {
            self.fail(key, format!("must be positive, got {v}"));
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&mut self, key: KeyPath, v: f64) {
        if self.finite(key.clone(), v) && v < 0.0 {
            self.fail(key, format!("must not be negative, got {v}"));
        }
    }

    /// `v` must lie in `[lo, hi]`.
    pub fn within(&mut self, key: KeyPath, v: f64, lo: f64, hi: f64) {
        if self.finite(key.clone(), v) && !(lo..=hi).contains(&v) {
            self.fail(key, format!("must lie in [{lo}, {hi}], got {v}"));
        }
    }

    /// Every component finite.
    pub fn finite3(&mut self, key: KeyPath, v: [f64; 3]) {
        if v.iter().any(|c| !c.is_finite()) {
            self.fail(key, format!("components must be finite, got {v:?}"));
        }
    }

    /// A unit vector, to 1e-6: axes are written out, so a typo shows as a wrong norm.
    pub fn unit3(&mut self, key: KeyPath, v: [f64; 3]) {
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !n.is_finite() || (n - 1.0).abs() > 1e-6 {
            self.fail(key, format!("must be a unit vector, got {v:?} (norm {n})"));
        }
    }
}

//! A muscle's passive fibre tension along its path, with a rigid tendon
//! and constant-thickness pennation (as OpenSim's equilibrium muscles):
//! the fibre runs at angle α with l_f sin α = l_opt sin α_opt, and its
//! projection on the tendon, l_f cos α, is the path length less the
//! tendon's. The tension along the path is F_max f(l_f / l_opt) cos α.

use super::fibre_curve::FibreForceLength;

/// One muscle's passive fibre, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveFibre {
    /// Maximum isometric force, N.
    pub max_force: f64,
    /// Optimal fibre length, m.
    pub optimal_length: f64,
    /// The fibres' constant thickness l_opt sin α_opt, m.
    pub height: f64,
    /// The element's path length at which the fibre's projection on the
    /// tendon is zero, m: the tendon slack length plus whatever part of
    /// the source's path the element's path leaves out (or less what it adds).
    pub tendon_path: f64,
    /// The normalised force–length curve.
    pub curve: FibreForceLength,
}

/// The fibre's state at one path length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FibreState {
    /// Fibre length over the optimal length.
    pub normalised_length: f64,
    /// cos α, the pennation's projection on the tendon.
    pub cos_pennation: f64,
    /// Tension along the path, N.
    pub tension: f64,
}

impl PassiveFibre {
    /// The fibre at element path length `length` (m). A path no longer
    /// than the tendon leaves the fibre no projection: no tension. (A NaN
    /// length, a diverged state, gives a NaN tension for the integrator to report.)
    pub fn at(&self, length: f64) -> FibreState {
        let along = length - self.tendon_path;
        if along <= 0.0 {
            return FibreState {
                normalised_length: self.height / self.optimal_length,
                cos_pennation: 0.0,
                tension: 0.0,
            };
        }
        let fibre = along.hypot(self.height);
        let lambda = fibre / self.optimal_length;
        let cos = along / fibre;
        FibreState {
            normalised_length: lambda,
            cos_pennation: cos,
            tension: self.max_force * self.curve.eval(lambda).0 * cos,
        }
    }

    /// The tension along the path at `length`, N.
    pub fn tension(&self, length: f64) -> f64 {
        self.at(length).tension
    }
}

//! The seed's flexion controller (eqs 1.22-1.25) and patella stabiliser
//! (eq 1.26), run by the runtime's discrete control hook.
//!
//! Every period h the flexion error `e = θ - θ_des`, its rate and the
//! flexion acceleration error `ae = θ'' - θ''_des` update Q_T:
//! `Q_T += h (Kp e + Ki ∫e + Kd de/dt + Kfa ae)`. The seed adds the bracket
//! once per period with gains per period; scaling by h makes the gains
//! rates (N/s per rad, ...) so that changing the period does not retune them.
//! The error rate is the state's own `θ' - θ'_des`, not a difference of
//! samples, and `θ''` is the right-hand side's, as the seed's
//! flexion-acceleration feedback uses the femur's angular acceleration,
//! passed through a first-order low-pass filter (`acceleration_filter`):
//! the instantaneous acceleration carries the fast, lightly damped modes of
//! the leg's stiff tissues (the cruciates taking up load at terminal
//! extension ring at some 50 Hz), which the feedback would otherwise excite.

use super::leg::ND;
use crate::model::extension::{NQ, State};
use crate::params::ControllerFile;
use crate::params::controller::{FlexionGains, PatellaStabiliser};

/// A constant-rate flexion motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Flexion at t = 0, rad.
    pub start: f64,
    /// Flexion rate, rad/s (negative for extension).
    pub rate: f64,
    /// Time the motion starts, s: before it the desired flexion is held at `start`.
    pub hold: f64,
}

impl Motion {
    /// The desired flexion and its rate at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        if t < self.hold {
            (self.start, 0.0)
        } else {
            (self.start + self.rate * (t - self.hold), self.rate)
        }
    }
}

/// Q_TOT beyond which the controller is taken to have saturated, BW: well
/// above the largest quadriceps force the seed reports for any run (7.06 BW,
/// in a deep knee bend), so a Q_TOT above it means the motion cannot be followed.
pub const SATURATION_BW: f64 = 10.0;

/// The controller's memory between updates.
#[derive(Debug, Clone)]
pub struct FlexionController {
    gains: FlexionGains,
    stabiliser: PatellaStabiliser,
    factor_range: (f64, f64),
    motion: Motion,
    /// The drive held until the next update.
    pub drive: [f64; ND],
    integral: f64,
    last_t: Option<f64>,
    tilt: [Option<f64>; 2],
    body_weight: f64,
    /// The filtered flexion acceleration, rad/s².
    acceleration: Option<f64>,
}

/// Where VL and VM are in the drive array (Q_T, then the factors VL, VI,
/// RF, VM).
pub const VL: usize = 1;
/// See [`VL`].
pub const VM: usize = 4;

impl FlexionController {
    /// A controller following `motion` from `drive`, with the gains of
    /// `file`; Q_TOT above [`SATURATION_BW`] × `body_weight` fails it.
    pub fn new(file: &ControllerFile, motion: Motion, drive: [f64; ND], body_weight: f64) -> Self {
        FlexionController {
            gains: file.flexion.clone(),
            stabiliser: file.patella.clone(),
            factor_range: (file.quadriceps.min, file.quadriceps.max),
            motion,
            drive,
            integral: 0.0,
            last_t: None,
            tilt: [None; 2],
            body_weight,
            acceleration: None,
        }
    }

    /// The motion followed.
    pub fn motion(&self) -> Motion {
        self.motion
    }

    /// The update at time `t` from state `x` and its derivative `dx`:
    /// the new drive, or why the controller gives up.
    pub fn update(&mut self, t: f64, x: &[f64], dx: &[f64]) -> Result<[f64; ND], String> {
        let s = State::from_array(&std::array::from_fn(|i| x[i]));
        let (desired, desired_rate) = self.motion.at(t);
        let e = s.flexion - desired;
        let rate_error = s.flexion_rate - desired_rate;
        let h = match self.last_t.replace(t) {
            Some(last) => t - last,
            None => 0.0,
        };
        let acceleration_error = self.filter_acceleration(dx[NQ], h);
        self.integral += e * h;
        let g = &self.gains;
        self.drive[0] += h * (g.kp * e + g.ki * self.integral + g.kd * rate_error + g.kfa * acceleration_error);
        if self.drive[0] < 0.0 {
            // A muscle only pulls; the integral keeps winding down in this case,
            // so cap it too (anti-windup).
            self.drive[0] = 0.0;
            self.integral = self.integral.min(0.0);
        }
        let total = self.drive[0] * self.drive[1..].iter().sum::<f64>() / self.body_weight;
        if total > SATURATION_BW {
            return Err(format!(
                "the quadriceps saturated: Q_TOT {total:.1} BW at {:.2}° flexion, {:.2}° from the desired",
                s.flexion.to_degrees(),
                e.to_degrees()
            ));
        }
        self.stabilise(s.patella_tilt);
        Ok(self.drive)
    }

    /// The flexion acceleration `a` through the low-pass filter, `h` after
    /// its last input (backward Euler, stable for any period); the first
    /// input passes unchanged.
    fn filter_acceleration(&mut self, a: f64, h: f64) -> f64 {
        let tau = self.gains.acceleration_filter;
        let filtered = match self.acceleration {
            Some(last) if tau > 0.0 => last + (a - last) * h / (tau + h),
            _ => a,
        };
        self.acceleration = Some(filtered);
        filtered
    }

    /// Eq 1.26: the tilt change since the last update shifts force
    /// between VL and VM, with a constant extra step while the tilt keeps
    /// changing the same way.
    fn stabilise(&mut self, tilt: f64) {
        let [previous, before] = self.tilt;
        self.tilt = [Some(tilt), previous];
        let Some(previous) = previous else { return };
        let change = tilt - previous;
        let mut shift = self.stabiliser.gain * change;
        if let Some(before) = before
            && (previous - before) * change > 0.0
        {
            shift += self.stabiliser.step * change.signum();
        }
        let (lo, hi) = self.factor_range;
        // The seed names only "the appropriate muscle". In this model VL turns
        // the patella towards negative tilt and VM towards positive (their
        // moments about the patella's superior axis at every rest state of the
        // normal knee; `tests/extension/control.rs` checks it), so a growing
        // tilt is answered by more of the muscle that turns it back.
        self.drive[VL] = (self.drive[VL] + shift).clamp(lo, hi);
        self.drive[VM] = (self.drive[VM] - shift).clamp(lo, hi);
    }
}

//! The controller file: flexion PID with acceleration feedback (seed eqs
//! 1.22-1.25), quadriceps factors (eq 1.21) and the patella stabiliser (eq 1.26).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::check::Checker;
use super::error::{Invalid, KeyPath, ParamError};
use super::load::{Validate, load};
use super::tissues::Muscle;

/// A controller parameter file (`data/controller/*.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// Flexion controller.
    pub flexion: FlexionGains,
    /// Quadriceps muscle factors.
    pub quadriceps: QuadFactors,
    /// Patella tilt stabiliser.
    pub patella: PatellaStabiliser,
    /// The PID gains a start's relaxation holds the flexion with, where
    /// they are not the run's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation: Option<HoldGains>,
}

/// The gains of a PID that holds the flexion: `Q_T += Kp e + Ki ∫e + Kd de/dt`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldGains {
    /// N per rad.
    pub kp: f64,
    /// N per rad s.
    pub ki: f64,
    /// N s per rad.
    pub kd: f64,
}

/// Gains of `Q_T += Kp e + Ki ∫e + Kd de/dt + Kfa ae`, with e in rad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexionGains {
    /// Control period h, s.
    pub period: f64,
    /// N per rad.
    pub kp: f64,
    /// N per rad s.
    pub ki: f64,
    /// N s per rad.
    pub kd: f64,
    /// N s² per rad.
    pub kfa: f64,
    /// Time constant of the first-order low-pass filter the flexion
    /// acceleration passes through before `kfa` multiplies it, s; 0 feeds
    /// it back unfiltered.
    #[serde(default)]
    pub acceleration_filter: f64,
    /// Q_T at the start, N.
    pub initial_qt: f64,
}

/// Per-muscle factors: muscle force = factor × Q_T.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadFactors {
    /// Starting factor of each muscle.
    pub factors: BTreeMap<Muscle, f64>,
    /// Lowest factor the stabiliser may set.
    pub min: f64,
    /// Highest factor the stabiliser may set.
    pub max: f64,
}

/// The patella stabiliser that adjusts the VL and VM factors from the tilt change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatellaStabiliser {
    /// Factor change per rad of tilt change between control steps.
    pub gain: f64,
    /// The gain of a design, by its geometry file's stem (`medial_pivot`),
    /// in place of `gain`: the seed tuned each design's by hand, and
    /// `knee tune --write` sets one by a sweep.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub gain_of: BTreeMap<String, f64>,
    /// Constant factor change while the tilt keeps growing in one direction.
    pub step: f64,
}

impl PatellaStabiliser {
    /// The gain for the design whose geometry file's stem is `design`.
    pub fn gain_for(&self, design: &str) -> f64 {
        self.gain_of.get(design).copied().unwrap_or(self.gain)
    }
}

impl ControllerFile {
    /// Reads and checks a controller file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ParamError> {
        load(path)
    }

    /// Q_TOT / Q_T = Σ factors (eq 1.21).
    pub fn factor_sum(&self) -> f64 {
        self.quadriceps.factors.values().sum()
    }
}

impl Validate for ControllerFile {
    fn validate(&self) -> Vec<Invalid> {
        let mut c = Checker::default();
        let f = KeyPath::root().key("flexion");
        c.positive(f.key("period"), self.flexion.period);
        for (k, v) in [
            ("kp", self.flexion.kp),
            ("ki", self.flexion.ki),
            ("kd", self.flexion.kd),
            ("kfa", self.flexion.kfa),
        ] {
            // The seed's gains are all positive so that a lagging flexion raises Q_T.
            c.non_negative(f.key(k), v);
        }
        c.non_negative(f.key("acceleration_filter"), self.flexion.acceleration_filter);
        c.non_negative(f.key("initial_qt"), self.flexion.initial_qt);
        let q = KeyPath::root().key("quadriceps");
        c.positive(q.key("min"), self.quadriceps.min);
        if c.finite(q.key("max"), self.quadriceps.max) && self.quadriceps.max < self.quadriceps.min {
            c.fail(q.key("max"), format!("must be at least min = {}", self.quadriceps.min));
        }
        for m in Muscle::ALL {
            match self.quadriceps.factors.get(&m) {
                Some(v) => c.within(
                    q.key("factors").key(&m.to_string()),
                    *v,
                    self.quadriceps.min,
                    self.quadriceps.max,
                ),
                None => c.fail(q.key("factors").key(&m.to_string()), "missing muscle factor"),
            }
        }
        let p = KeyPath::root().key("patella");
        c.non_negative(p.key("gain"), self.patella.gain);
        for (design, gain) in &self.patella.gain_of {
            c.non_negative(p.key("gain_of").key(design), *gain);
        }
        c.non_negative(p.key("step"), self.patella.step);
        if let Some(r) = &self.relaxation {
            let k = KeyPath::root().key("relaxation");
            for (key, v) in [("kp", r.kp), ("ki", r.ki), ("kd", r.kd)] {
                c.non_negative(k.key(key), v);
            }
        }
        c.errors
    }
}

//! The simulation file: which activity, its flexion range and rate, and the integrator settings.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::check::Checker;
use super::error::{Invalid, KeyPath, ParamError};
use super::load::{Validate, load};

/// The activity simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activity {
    /// Model 1: seated, non-weight-bearing active extension.
    Extension,
    /// Model 2: weight-bearing deep knee bend.
    DeepKneeBend,
}

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Fixed-step RK4 with step `step`.
    Rk4,
    /// Dormand-Prince 5(4) with `rtol`, `atol`, `min_step`.
    Dopri5,
    /// Radau IIA of order 5 (implicit, for stiff models) with `rtol`,
    /// `atol`, `min_step`.
    Radau5,
}

impl Activity {
    /// The stem of the activity's shipped files (`simulation/STEM.toml`,
    /// `controller/STEM.toml`, `reference/STEM.toml`).
    pub fn stem(self) -> &'static str {
        match self {
            Activity::Extension => "extension",
            Activity::DeepKneeBend => "deep_knee_bend",
        }
    }
}

impl Method {
    /// The name a simulation file gives it.
    pub fn name(self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dopri5 => "dopri5",
            Method::Radau5 => "radau5",
        }
    }
}

/// A simulation parameter file (`data/simulation/*.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationFile {
    /// The activity and its motion.
    pub activity: ActivitySettings,
    /// The integrator and the run driver.
    pub integrator: IntegratorSettings,
    /// The motions a weight-bearing activity prescribes; the deep knee
    /// bend needs them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prescribed: Option<PrescribedMotion>,
    /// What the search for a rest state may spend.
    #[serde(default)]
    pub start: StartBudget,
}

/// What the search for one rest state (a run's start, a row of a sweep)
/// may spend before it gives up with the best residual it reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartBudget {
    /// Newton and pseudo-transient iterations.
    pub max_iterations: usize,
    /// Wall time, s.
    pub max_seconds: f64,
}

impl Default for StartBudget {
    /// Far beyond what the shipped designs' starts take, of the extension
    /// and of the bend, found or not: at most 1,327 iterations and 0.5 s
    /// (2026-12-24); near enough that a start that has lost its way says
    /// so within two minutes.
    fn default() -> Self {
        StartBudget {
            max_iterations: 50_000,
            max_seconds: 120.0,
        }
    }
}

/// Prescribed motions as polynomials in knee flexion (radians to radians,
/// or to metres for the hip's path; the constant term first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedMotion {
    /// The tibia's forward lean from vertical.
    pub tibia_lean: Vec<f64>,
    /// The tibia's adduction after the lean.
    pub tibia_adduction: Vec<f64>,
    /// The tibia's axial turn after lean and adduction, positive internal.
    pub tibia_rotation: Vec<f64>,
    /// The trunk's forward lean from vertical.
    pub trunk_lean: Vec<f64>,
    /// The femoral head's mediolateral path, m, from where the start
    /// places it.
    pub hip_ml: Vec<f64>,
    /// How the foot is turned on the ground at the start.
    #[serde(default)]
    pub foot_turn: FootTurn,
}

/// How the foot is turned on the ground at the start of a weight-bearing
/// activity.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FootTurn {
    /// As `tibia_rotation` says.
    #[default]
    Given,
    /// `tibia_rotation` plus the constant turn that starts the hip in
    /// neutral rotation (the thigh facing the way the trunk does).
    HipNeutral,
}

impl PrescribedMotion {
    /// Every motion with its key.
    pub fn named(&self) -> [(&'static str, &[f64]); 5] {
        [
            ("tibia_lean", &self.tibia_lean),
            ("tibia_adduction", &self.tibia_adduction),
            ("tibia_rotation", &self.tibia_rotation),
            ("trunk_lean", &self.trunk_lean),
            ("hip_ml", &self.hip_ml),
        ]
    }
}

/// The knee flexions a motion may start or end at, degrees: slight
/// hyperextension to deep flexion.
pub const FLEXION_RANGE_DEG: [f64; 2] = [-10.0, 160.0];

/// The desired motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivitySettings {
    /// Which model.
    pub model: Activity,
    /// Knee flexion at the start, degrees.
    pub start_flexion_deg: f64,
    /// Knee flexion at which the run stops, degrees.
    pub end_flexion_deg: f64,
    /// Desired constant flexion rate magnitude, degrees per second.
    pub flexion_rate_deg_s: f64,
    /// Fraction of the superincumbent body weight carried by the modelled knee (deep knee bend only).
    pub load_share: f64,
}

/// Integrator and driver settings (see the runtime's `Simulation`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSettings {
    /// Which integrator.
    pub method: Method,
    /// RK4 step, s.
    pub step: f64,
    /// Relative tolerance of the adaptive methods.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive methods on the coordinates (m, rad).
    pub atol: f64,
    /// Absolute tolerance on the speeds (m/s, rad/s); `atol` when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_atol: Option<f64>,
    /// Absolute tolerances of the adaptive methods on single coordinates or
    /// speeds, by the model's names, in place of `atol` or `speed_atol`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub atol_of: BTreeMap<String, f64>,
    /// Smallest step of the adaptive methods, s.
    pub min_step: f64,
    /// Sampling interval of the output, s.
    pub sample_every: f64,
    /// Projection tolerance onto the constraints.
    pub project_tol: f64,
    /// Largest constraint residual tolerated before the run fails.
    pub max_residual: f64,
    /// Safety stop, s.
    pub max_time: f64,
}

impl SimulationFile {
    /// Reads and checks a simulation file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ParamError> {
        load(path)
    }

    /// The time the desired motion takes at the desired rate, s.
    pub fn motion_time(&self) -> f64 {
        let a = &self.activity;
        (a.end_flexion_deg - a.start_flexion_deg).abs() / a.flexion_rate_deg_s
    }
}

impl Validate for SimulationFile {
    fn validate(&self) -> Vec<Invalid> {
        let mut c = Checker::default();
        let a = KeyPath::root().key("activity");
        let [lo, hi] = FLEXION_RANGE_DEG;
        c.within(a.key("start_flexion_deg"), self.activity.start_flexion_deg, lo, hi);
        c.within(a.key("end_flexion_deg"), self.activity.end_flexion_deg, lo, hi);
        c.positive(a.key("flexion_rate_deg_s"), self.activity.flexion_rate_deg_s);
        c.within(a.key("load_share"), self.activity.load_share, 0.0, 1.0);
        let i = KeyPath::root().key("integrator");
        let s = &self.integrator;
        for (k, v) in [
            ("step", s.step),
            ("rtol", s.rtol),
            ("atol", s.atol),
            ("min_step", s.min_step),
            ("sample_every", s.sample_every),
            ("project_tol", s.project_tol),
            ("max_residual", s.max_residual),
            ("max_time", s.max_time),
        ] {
            c.positive(i.key(k), v);
        }
        if let Some(v) = s.speed_atol {
            c.positive(i.key("speed_atol"), v);
        }
        for (name, v) in &s.atol_of {
            c.positive(i.key("atol_of").key(name), *v);
        }
        let start = KeyPath::root().key("start");
        if self.start.max_iterations == 0 {
            c.fail(start.key("max_iterations"), "must be at least 1");
        }
        c.positive(start.key("max_seconds"), self.start.max_seconds);
        let p = KeyPath::root().key("prescribed");
        match &self.prescribed {
            Some(m) => {
                for (k, v) in m.named() {
                    if v.is_empty() {
                        c.fail(p.key(k), "needs at least one coefficient");
                    }
                    for (i, x) in v.iter().enumerate() {
                        c.finite(p.key(k).index(i), *x);
                    }
                }
            }
            None if self.activity.model == Activity::DeepKneeBend => {
                c.fail(
                    p,
                    "is needed by the deep knee bend (tibia_lean, tibia_adduction, tibia_rotation, trunk_lean, hip_ml)",
                );
            }
            None => {}
        }
        if self.integrator.max_time < self.motion_time() {
            c.fail(
                i.key("max_time"),
                format!("is shorter than the motion, {} s", self.motion_time()),
            );
        }
        c.errors
    }
}

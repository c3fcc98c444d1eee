//! Rescaling a subject and its tissues to another height and body weight.
//!
//! The rule, with `r_L = height' / height` and `r_m = weight' / weight`:
//! lengths (mass centres, frame origins, attachment points) × r_L; masses ×
//! r_m; inertias × r_m r_L²; ligament stiffness and preload × r_L^e with e
//! the tissue file's `stiffness_scale_exponent` (2: cross-section). Slack
//! lengths follow the geometry because reference strains are unchanged.
//! Hamstring forces are in body weights and muscle factors are
//! dimensionless, so neither changes.

use super::subject::Subject;
use super::tissues::TissueFile;

/// The factors a rescale applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleFactors {
    /// Length ratio r_L.
    pub length: f64,
    /// Mass ratio r_m.
    pub mass: f64,
}

impl ScaleFactors {
    /// From `subject` to a subject of `height` (m) and `body_weight` (N).
    pub fn between(subject: &Subject, height: f64, body_weight: f64) -> Self {
        Self {
            length: height / subject.subject.height,
            mass: body_weight / subject.subject.body_weight,
        }
    }

    /// The inertia factor r_m r_L².
    pub fn inertia(&self) -> f64 {
        self.mass * self.length * self.length
    }
}

impl Subject {
    /// This subject rescaled to `height` (m) and `body_weight` (N).
    pub fn scaled(&self, height: f64, body_weight: f64) -> Subject {
        let f = ScaleFactors::between(self, height, body_weight);
        let mut s = self.clone();
        s.subject.height = height;
        s.subject.body_weight = body_weight;
        for seg in s.body.values_mut() {
            seg.mass *= f.mass;
            seg.com = seg.com.map(|v| v * f.length);
            seg.origin_at_reference = seg.origin_at_reference.map(|v| v * f.length);
            for i in seg.inertia.values_mut() {
                *i = i.map(|v| v * f.inertia());
            }
        }
        let j = &mut s.joints;
        for p in [&mut j.ankle_in_tibia, &mut j.hip_in_femur, &mut j.hip_in_pelvis] {
            *p = p.map(|v| v * f.length);
        }
        s
    }
}

impl TissueFile {
    /// These tissues with every length × `length_ratio`. Because points are
    /// stored in source units times a named factor, only the factors change;
    /// the stiffness follows through `stiffness_scale_exponent`.
    pub fn scaled(&self, length_ratio: f64) -> TissueFile {
        let mut t = self.clone();
        for v in t.source_scale.values_mut() {
            *v *= length_ratio;
        }
        t
    }
}

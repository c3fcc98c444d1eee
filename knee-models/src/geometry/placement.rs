//! Where a representative design sits on the subject's bones.
//!
//! A description draws its femoral component on the joint line, each
//! condyle's lowest point at full extension over its compartment's centre,
//! and its insert on that line. How far that is from the knee it replaces
//! decides the ligaments' tension: a component whose posterior condyles
//! stand 7 mm behind the native ones stretches the collaterals and the PCL
//! in flexion, as an oversized or posteriorised femoral component does in
//! surgery. [`PlacementDims`] moves each condyle and each compartment;
//! [`restoring_shift`] is the shift that puts a condyle's distal (0°) and
//! posterior (90°) lowest points on the native condyle's, as a measured
//! resection or kinematic alignment restores them. `knee implant balance`
//! adds to it the gap balancing a surgeon does (`extension::gap_balance`).

use serde::Deserialize;

use super::Path;
use super::representative::Condyle;
use crate::params::{Invalid, KeyPath};

/// How far a placement may move a part (mm): a component placed further
/// than this from its drawing is a different design.
pub const MAX_SHIFT_MM: f64 = 20.0;

/// A description's `[placement]` (mm): each condyle's path moved by
/// `[anterior, proximal]`, each compartment's surface raised, with where the
/// numbers come from. The inserts are not moved anteroposteriorly: a tibial
/// component is placed on the tibia, centred on its plateau.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementDims {
    /// How the numbers were found.
    pub source: String,
    /// The medial condyle's shift, `[anterior, proximal]`, femoral frame.
    #[serde(deserialize_with = "crate::params::vector::exact")]
    pub femur_medial_mm: [f64; 2],
    /// The lateral condyle's shift.
    #[serde(deserialize_with = "crate::params::vector::exact")]
    pub femur_lateral_mm: [f64; 2],
    /// How far the medial compartment's surface is raised.
    pub tibia_medial_mm: f64,
    /// How far the lateral compartment's surface is raised.
    pub tibia_lateral_mm: f64,
}

impl PlacementDims {
    /// The placement's errors, keyed under `at`.
    pub fn check(&self, at: &KeyPath) -> Vec<Invalid> {
        let shifts = [
            ("femur_medial_mm", self.femur_medial_mm[0]),
            ("femur_medial_mm", self.femur_medial_mm[1]),
            ("femur_lateral_mm", self.femur_lateral_mm[0]),
            ("femur_lateral_mm", self.femur_lateral_mm[1]),
            ("tibia_medial_mm", self.tibia_medial_mm),
            ("tibia_lateral_mm", self.tibia_lateral_mm),
        ];
        let mut errors: Vec<Invalid> = shifts
            .iter()
            .filter(|(_, v)| !(v.is_finite() && v.abs() <= MAX_SHIFT_MM))
            .map(|(key, v)| Invalid::new(at.key(key), format!("{v} is not a shift within ±{MAX_SHIFT_MM} mm")))
            .collect();
        if self.source.trim().is_empty() {
            errors.push(Invalid::new(
                at.key("source"),
                "is empty: say how the shifts were found",
            ));
        }
        errors
    }

    /// Writes the placement into a description's `[placement]` table,
    /// adding it where there is none; the comments of keys already there
    /// are kept.
    pub fn write_into(&self, doc: &mut toml_edit::DocumentMut) {
        if !doc.get("placement").is_some_and(toml_edit::Item::is_table) {
            doc["placement"] = toml_edit::table();
        }
        let Some(table) = doc["placement"].as_table_mut() else {
            unreachable!("`placement` was just made a table")
        };
        let pair = |v: [f64; 2]| toml_edit::Value::Array(v.into_iter().collect());
        let values = [
            ("source", toml_edit::Value::from(self.source.as_str())),
            ("femur_medial_mm", pair(self.femur_medial_mm)),
            ("femur_lateral_mm", pair(self.femur_lateral_mm)),
            ("tibia_medial_mm", toml_edit::Value::from(self.tibia_medial_mm)),
            ("tibia_lateral_mm", toml_edit::Value::from(self.tibia_lateral_mm)),
        ];
        for (key, mut value) in values {
            if let Some(old) = table.get(key).and_then(toml_edit::Item::as_value) {
                *value.decor_mut() = old.decor().clone();
            }
            table[key] = toml_edit::Item::Value(value);
        }
    }
}

/// The tibia's down direction in the femoral frame at flexion `theta` (rad),
/// the direction a femoral path's lowest points are measured along.
fn down(theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [-s, -c]
}

/// How far `condyle`'s lowest point at flexion `theta` (rad) stands beyond
/// `native`'s along the tibia's down direction (m): positive where the
/// component would push the tibia further from the femur than the native
/// condyle does.
pub fn proud(condyle: &Condyle, native: &impl Path, theta: f64) -> f64 {
    let p = condyle.point(theta);
    let n = native.point(&[], theta);
    let d = down(theta);
    (p[0] - n[0]) * d[0] + (p[1] - n[1]) * d[1]
}

/// The shift `[anterior, proximal]` (m) that puts `condyle`'s lowest points
/// at full extension and at 90° on `native`'s: moved by `s`, a lowest point
/// at θ stands `s · d(θ)` further out, so the shift is the condyle's
/// proudness at 90° along AP and at 0° proximally.
pub fn restoring_shift(condyle: &Condyle, native: &impl Path) -> [f64; 2] {
    [
        proud(condyle, native, std::f64::consts::FRAC_PI_2),
        proud(condyle, native, 0.0),
    ]
}

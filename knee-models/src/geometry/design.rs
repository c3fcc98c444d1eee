//! Implant designs: the `[design]` block of a geometry file.
//!
//! The `[design]` block says what a file is (a design fitted to real meshes, or a
//! representative one built from published dimensions and descriptions), where
//! its numbers come from and which ligament groups the design keeps, so that a
//! model assembling the knee removes the resected ligaments from the file rather
//! than from a remembered list:
//!
//! ```toml
//! [design]
//! name = "Natural Knee II, congruent insert (CPE)"
//! label = "representative"              # or "fitted"
//! source = "seed Fig. 32; knee-data.md §7.2 ranges"
//! frames = "femur_distal_r (K) and tibia_proximal_r (T) of Lenhart 2015, unscaled"
//! retained_ligaments = ["PT_lateral", "PT_medial", "MCL", "LCL", "PCL", "MPFL", "LPFL"]
//! removed_ligaments = ["ACL"]
//! patella_button_thickness = 0.010      # m
//! patella_button_diameter = 0.035       # m
//! ```
//!
//! The ligament names are the tissue file's groups; the loader checks only that
//! no group is listed twice (a model checks them against its tissue file).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::params::tissues::StrainPose;
use crate::params::{Invalid, KeyPath};

/// What a geometry file's design is, as written under `[design]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignDef {
    /// The design's name.
    pub name: String,
    /// `"fitted"` (surfaces and paths fitted to real meshes) or `"representative"`
    /// (built from published dimensions and descriptions, not the manufacturer's CAD).
    pub label: String,
    /// Where the numbers come from.
    pub source: String,
    /// The frames the surfaces and paths are in (documentation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<String>,
    /// The ligament groups the design keeps (the tissue file's group names).
    pub retained_ligaments: Vec<String>,
    /// The ligament groups removed at surgery.
    pub removed_ligaments: Vec<String>,
    /// The patellar button's thickness, back face to apex (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patella_button_thickness: Option<f64>,
    /// The patellar button's diameter (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patella_button_diameter: Option<f64>,
    /// Where the tibia sits at the start of the seated extension, from in
    /// vivo data: the pose the start's relaxation begins from and, where the
    /// tissue file says so, the one its reference strains are measured at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extension_start: Option<StartPose>,
    /// The patella's settings for this design, in place of the subject's and
    /// the controller's (`[design.patella]`, see [`PatellaSettings`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub patella: Option<PatellaSettings>,
    /// The deep knee bend's settings for this design (`[design.bend]`, see
    /// [`BendSettings`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend: Option<BendSettings>,
}

/// A design's own settings for the deep knee bend.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendSettings {
    /// Why the design does not take the tissue file's.
    pub source: String,
    /// Where the bend measures the tissue file's reference strains of the
    /// ligaments between femur and tibia, in place of the tissue file's
    /// `strain_pose`: `"start"` is the leg's standing rest
    /// ([`crate::bend::slack`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strain_pose: Option<StrainPose>,
    /// The flexion the bend starts from, degrees, in place of the
    /// simulation file's `start_flexion_deg`: for a design whose leg has no
    /// standing rest there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_flexion_deg: Option<f64>,
}

/// A design's own patellar settings: each given key replaces the subject's
/// (`kinematics.patella_flexion`) or the controller file's (`patella.gain`,
/// `patella.step`) for this design's extension, where they were tuned; its
/// bend keeps the subject's in vivo patellar flexion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatellaSettings {
    /// Why the design does not take the subject's and controller's.
    pub source: String,
    /// Patella flexion as a polynomial in knee flexion (rad, constant term first).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexion: Option<Vec<f64>>,
    /// The tilt stabiliser's gain in the extension (factor change per rad
    /// of tilt change).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stabiliser_gain: Option<f64>,
    /// The tilt stabiliser's constant step in the extension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stabiliser_step: Option<f64>,
}

/// A tibial pose at one flexion, as fluoroscopy reports it: the medial
/// tibiofemoral contact's AP position on the tibia, and either the lateral
/// contact's or the tibia's axial rotation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Knee flexion, degrees.
    pub flexion_deg: f64,
    /// The medial contact's AP position on the tibia, mm (+ anterior), as a
    /// run reports it (`ap_medial_mm`).
    pub medial_ap_mm: f64,
    /// The lateral contact's, likewise (`ap_lateral_mm`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_ap_mm: Option<f64>,
    /// The tibia's internal rotation, degrees (`tibia_rotation_deg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation_deg: Option<f64>,
    /// Where the numbers come from.
    pub source: String,
}

/// The labels a design may carry.
pub const LABELS: [&str; 2] = ["fitted", "representative"];

impl DesignDef {
    /// Checks the block, written at `at` (`design`); on failure the first
    /// broken rule, at its key.
    pub fn check(&self, at: &KeyPath) -> Result<(), Invalid> {
        let fail = |key: KeyPath, message: String| Err(Invalid::new(key, message));
        if !LABELS.contains(&self.label.as_str()) {
            return fail(
                at.key("label"),
                format!("`{}` is not one of \"fitted\", \"representative\"", self.label),
            );
        }
        let mut seen = BTreeMap::new();
        for (key, list) in [
            ("retained_ligaments", &self.retained_ligaments),
            ("removed_ligaments", &self.removed_ligaments),
        ] {
            for (i, name) in list.iter().enumerate() {
                if name.trim().is_empty() {
                    return fail(at.key(key).index(i), "is empty".into());
                }
                if let Some(first) = seen.insert(name.as_str(), key) {
                    return fail(at.key(key).index(i), format!("`{name}` is also listed in `{first}`"));
                }
            }
        }
        for (key, v) in [
            ("patella_button_thickness", self.patella_button_thickness),
            ("patella_button_diameter", self.patella_button_diameter),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return fail(at.key(key), format!("{v} is not a positive length (m)"));
            }
        }
        if let Some(p) = &self.extension_start {
            let at = at.key("extension_start");
            if p.lateral_ap_mm.is_some() == p.rotation_deg.is_some() {
                return fail(at, "needs exactly one of `lateral_ap_mm` and `rotation_deg`".into());
            }
            for (key, v) in [
                ("flexion_deg", Some(p.flexion_deg)),
                ("medial_ap_mm", Some(p.medial_ap_mm)),
                ("lateral_ap_mm", p.lateral_ap_mm),
                ("rotation_deg", p.rotation_deg),
            ] {
                let Some(v) = v else { continue };
                if !v.is_finite() {
                    return fail(at.key(key), format!("{v} is not a finite number"));
                }
            }
            if !(0.0..=150.0).contains(&p.flexion_deg) {
                return fail(
                    at.key("flexion_deg"),
                    format!("{} is outside 0-150 degrees", p.flexion_deg),
                );
            }
        }
        if let Some(p) = &self.patella {
            let at = at.key("patella");
            if p.source.trim().is_empty() {
                return fail(at.key("source"), "is empty: say why the design has its own".into());
            }
            if let Some(f) = &p.flexion
                && (f.is_empty() || f.iter().any(|v| !v.is_finite()))
            {
                return fail(at.key("flexion"), format!("{f:?} is not a polynomial's coefficients"));
            }
            for (key, v) in [
                ("stabiliser_gain", p.stabiliser_gain),
                ("stabiliser_step", p.stabiliser_step),
            ] {
                if let Some(v) = v
                    && !(v.is_finite() && v >= 0.0)
                {
                    return fail(at.key(key), format!("{v} must not be negative"));
                }
            }
        }
        if let Some(b) = &self.bend {
            let at = at.key("bend");
            if b.source.trim().is_empty() {
                return fail(at.key("source"), "is empty: say why the design has its own".into());
            }
            if let Some(v) = b.start_flexion_deg
                && !(0.0..=150.0).contains(&v)
            {
                return fail(at.key("start_flexion_deg"), format!("{v} is outside 0-150 degrees"));
            }
        }
        Ok(())
    }

    /// Whether the design keeps the ligament group `name`.
    pub fn keeps(&self, name: &str) -> bool {
        self.retained_ligaments.iter().any(|n| n == name)
    }
}

//! The bodies that parameters and tissue attachments are given in.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A rigid body of the knee models. Each has a frame with `x` anterior,
/// `y` superior and `z` lateral (right leg); at the reference pose (upright,
/// knee extended) all four frames are parallel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Body {
    /// Trunk and pelvis, one body.
    #[serde(rename = "PELVIS")]
    Pelvis,
    /// The femur; its frame's origin is the knee reference point.
    #[serde(rename = "FEMUR")]
    Femur,
    /// The patella; its frame's origin is the patella's mass centre.
    #[serde(rename = "PAT")]
    Pat,
    /// Tibia and fibula (and the foot's mass when no FOOT body is modelled).
    #[serde(rename = "TIBIA")]
    Tibia,
}

impl Body {
    /// All bodies, in index order.
    pub const ALL: [Body; 4] = [Body::Pelvis, Body::Femur, Body::Pat, Body::Tibia];

    /// The position of this body in [`Body::ALL`], for per-body arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in parameter files and `.kane` models.
    pub fn name(self) -> &'static str {
        match self {
            Body::Pelvis => "PELVIS",
            Body::Femur => "FEMUR",
            Body::Pat => "PAT",
            Body::Tibia => "TIBIA",
        }
    }
}

impl fmt::Display for Body {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

//! The units and axis convention a file declares, checked on load.

use serde::{Deserialize, Serialize};

use super::check::Checker;
use super::error::KeyPath;

/// The axis convention every file must state, word for word.
pub const FRAME_CONVENTION: &str = "right leg; x anterior, y superior, z lateral";

/// A file's declared units. Only SI is accepted: the files are read by
/// people as well as by the loader, so a unit is written out rather than implied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Units {
    /// Must be "m".
    pub length: String,
    /// Must be "kg".
    pub mass: String,
    /// Must be "N".
    pub force: String,
}

impl Units {
    pub(crate) fn check(&self, c: &mut Checker, key: &KeyPath) {
        for (name, got, want) in [
            ("length", &self.length, "m"),
            ("mass", &self.mass, "kg"),
            ("force", &self.force, "N"),
        ] {
            if got != want {
                c.fail(key.key(name), format!("must be \"{want}\", got \"{got}\""));
            }
        }
    }
}

/// The length unit of a point set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Metres.
    #[serde(rename = "m")]
    Metre,
    /// Millimetres (converted to metres on load).
    #[serde(rename = "mm")]
    Millimetre,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn to_metres(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Millimetre => 1e-3,
        }
    }
}

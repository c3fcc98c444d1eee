//! Published values to set a run's figures against (`data/reference/*.toml`):
//! the seed's own model results and measurements (in vivo, cadaver), each at
//! a flexion or as an extreme without one, each with its source.

use serde::{Deserialize, Serialize};

use super::check::Checker;
use super::error::{Invalid, KeyPath};
use super::load::Validate;

/// A file of reference values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceFile {
    /// The values.
    pub value: Vec<ReferenceValue>,
}

/// One published value of one quantity for one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceValue {
    /// The design: a shipped geometry file's name (`normal`, `medial_pivot`).
    pub design: String,
    /// The run's column it is a value of (`quad_total_bw`).
    pub column: String,
    /// The flexion it is given at, degrees; absent for a value given at no
    /// particular flexion (a maximum).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexion_deg: Option<f64>,
    /// A single value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// A range (a mean ± SD, or a span of subjects), lowest first.
    #[serde(
        default,
        deserialize_with = "super::vector::exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub range: Option<[f64; 2]>,
    /// What it is.
    pub kind: ReferenceKind,
    /// Where it comes from (the seed's section or figure, or a paper).
    pub source: String,
}

/// What kind of value a reference is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// The seed's model result.
    SeedModel,
    /// A measurement in living subjects.
    InVivo,
    /// A measurement in cadaver knees.
    Cadaver,
}

impl ReferenceKind {
    /// The legend's words for it.
    pub fn label(self) -> &'static str {
        match self {
            ReferenceKind::SeedModel => "seed model",
            ReferenceKind::InVivo => "in vivo",
            ReferenceKind::Cadaver => "cadaver",
        }
    }
}

impl ReferenceValue {
    /// Its lowest and highest value (the same for a single value).
    pub fn bounds(&self) -> [f64; 2] {
        match (self.value, self.range) {
            (Some(v), _) => [v, v],
            (None, Some(r)) => r,
            (None, None) => [f64::NAN; 2],
        }
    }
}

impl Validate for ReferenceFile {
    fn validate(&self) -> Vec<Invalid> {
        let mut c = Checker::default();
        for (i, v) in self.value.iter().enumerate() {
            let k = KeyPath::root().key("value").index(i);
            match (v.value, v.range) {
                (Some(x), None) => {
                    c.finite(k.key("value"), x);
                }
                (None, Some([lo, hi])) => {
                    if c.finite(k.key("range").index(0), lo) && c.finite(k.key("range").index(1), hi) && lo > hi {
                        c.fail(k.key("range"), format!("the lowest, {lo}, is above the highest, {hi}"));
                    }
                }
                _ => c.fail(k, "needs exactly one of `value` and `range`"),
            }
            if let Some(f) = v.flexion_deg {
                c.within(
                    KeyPath::root().key("value").index(i).key("flexion_deg"),
                    f,
                    -10.0,
                    150.0,
                );
            }
        }
        c.errors
    }
}

//! The tissue file: ligament bundles and muscle elements, with their
//! attachment points in named body frames.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::body::Body;
use super::check::Checker;
use super::error::{Invalid, KeyPath, ParamError};
use super::load::{Validate, load};
use super::units::{FRAME_CONVENTION, LengthUnit};
use crate::tissue::fibre_curve::FibreForceLength;

/// A tissue parameter file (`data/tissues/*.toml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TissueFile {
    /// The axis convention (checked against [`FRAME_CONVENTION`]).
    pub frames: String,
    /// Named geometric scale factors from the source anatomy to this subject.
    /// Every point is multiplied by the factor its set names (about its body's origin).
    pub source_scale: BTreeMap<String, f64>,
    /// Ligament stiffness and preload are multiplied by `s^exponent`, with `s`
    /// the bundle's scale factor (2: force capacity goes with cross-section).
    pub stiffness_scale_exponent: f64,
    /// Constants of the ligament force law shared by every bundle.
    pub ligament_law: LigamentLaw,
    /// The pose every `reference_strain` is measured at.
    #[serde(default)]
    pub strain_pose: StrainPose,
    /// Constant preload of each ligament group, N (before scaling).
    pub preload: BTreeMap<String, f64>,
    /// Ligament bundles.
    pub ligament: Vec<LigamentBundle>,
    /// Whether the quadriceps' passive fibre tension (each muscle's
    /// `passive`) acts; off, their force is the controller's drive alone.
    #[serde(default)]
    pub quadriceps_passive: bool,
    /// Quadriceps muscles.
    pub quadriceps: Vec<QuadMuscle>,
    /// Hamstring co-contraction.
    pub hamstrings: Hamstrings,
}

/// Where the ligaments' reference strains are measured, and so where their
/// slack lengths are set: L0 = L / (1 + ε_ref) with L the length there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StrainPose {
    /// The subject's upright reference pose, knee extended (Lenhart 2015's).
    #[default]
    Reference,
    /// The pose the activity starts from, as the implant file's design gives
    /// it from in vivo data (the seed: "a slack length, determined using a
    /// reference strain, is calculated using the initial length of the
    /// ligament during a particular exercise").
    Start,
}

/// Constants of the ligament force law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LigamentLaw {
    /// ε1: the toe region spans 0 < ε ≤ 2 ε1.
    pub toe_strain: f64,
    /// τ, s: damping force τ k dε/dt with k per unit strain, i.e. c = τ k / L0 in F = c dL/dt.
    pub damping_time: f64,
    /// Strain over which preload and damping phase in after the element becomes taut (0: a step, as the seed).
    pub ramp_strain: f64,
}

/// A point fixed in a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Attachment {
    /// The body the point is fixed in; `point` is in that body's frame.
    pub body: Body,
    /// Coordinates in the set's `units`, before scaling.
    #[serde(deserialize_with = "super::vector::exact")]
    pub point: [f64; 3],
    /// A scale factor for this point other than the set's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<String>,
}

/// When a via point is in the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Engage {
    /// Always.
    Always,
    /// While knee flexion exceeds `flexion_deg` (the seed's quadriceps wrapping).
    Flexion,
    /// While the straight line would pass behind the via point, that is, when
    /// its closest point to the via point lies on the side opposite `normal`.
    Normal,
}

/// A frictionless via point the path may pass through.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViaSpec {
    /// The body the via point is fixed in.
    pub body: Body,
    /// Coordinates in the set's `units`, before scaling.
    #[serde(deserialize_with = "super::vector::exact")]
    pub point: [f64; 3],
    /// A scale factor other than the set's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<String>,
    /// The engagement rule.
    pub engage: Engage,
    /// Knee flexion beyond which the via point engages, degrees (rule `flexion`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexion_deg: Option<f64>,
    /// Outward normal of the wrapped surface at the via point, in the via body's frame (rule `normal`).
    #[serde(
        default,
        deserialize_with = "super::vector::exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub normal: Option<[f64; 3]>,
    /// A unit vector in the via body's frame: the via is then the line through
    /// `point` along it (a wrapping cylinder's generator), crossed where the path is shortest.
    #[serde(
        default,
        deserialize_with = "super::vector::exact_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub axis: Option<[f64; 3]>,
}

/// A ligament bundle, modelled as `elements` equal spring-dampers in parallel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LigamentBundle {
    /// Unique name.
    pub name: String,
    /// The preload group (a key of `preload`).
    pub group: String,
    /// Number of elements the bundle is split into.
    pub elements: usize,
    /// Bundle stiffness k, N per unit strain, before scaling; each element gets k / elements.
    pub stiffness: f64,
    /// Strain at the file's `strain_pose`; gives L0 = L / (1 + ε_ref).
    pub reference_strain: f64,
    /// Units of every point of this bundle.
    pub units: LengthUnit,
    /// The `source_scale` factor of this bundle's points and stiffness.
    pub scale: String,
    /// First attachment.
    pub origin: Attachment,
    /// Second attachment.
    pub insertion: Attachment,
    /// A via point the bundle wraps over.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub via: Option<ViaSpec>,
    /// One entry per element when the elements are distinct sub-bundles;
    /// without it the elements share the bundle's points, stiffness and strain equally.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split: Option<Vec<SubBundle>>,
}

/// One element of a bundle split into sub-bundles: its own points (on the
/// bundle's bodies), stiffness and reference strain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SubBundle {
    /// The source strands it aggregates (for the reader).
    pub strands: String,
    /// Stiffness per unit strain, N, before scaling; the sub-bundles' sum is the bundle's.
    pub stiffness: f64,
    /// Strain at the file's `strain_pose`.
    pub reference_strain: f64,
    /// Origin point on the bundle's origin body, in the bundle's units.
    #[serde(deserialize_with = "super::vector::exact")]
    pub origin: [f64; 3],
    /// Insertion point on the bundle's insertion body.
    #[serde(deserialize_with = "super::vector::exact")]
    pub insertion: [f64; 3],
}

/// The four quadriceps muscles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Muscle {
    /// Vastus lateralis.
    VL,
    /// Vastus intermedius.
    VI,
    /// Rectus femoris.
    RF,
    /// Vastus medialis.
    VM,
}

impl Muscle {
    /// All four, in the order of eq 1.21.
    pub const ALL: [Muscle; 4] = [Muscle::VL, Muscle::VI, Muscle::RF, Muscle::VM];

    /// Its place in [`Muscle::ALL`].
    pub fn index(self) -> usize {
        match self {
            Muscle::VL => 0,
            Muscle::VI => 1,
            Muscle::RF => 2,
            Muscle::VM => 3,
        }
    }
}

impl fmt::Display for Muscle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// A quadriceps muscle: `elements` equal force elements from origin to
/// insertion, fanned across the insertion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadMuscle {
    /// Which muscle.
    pub muscle: Muscle,
    /// Number of elements.
    pub elements: usize,
    /// Units of every point.
    pub units: LengthUnit,
    /// Default `source_scale` factor of the points.
    pub scale: String,
    /// Origin (effective: the last path point before the patella).
    pub origin: Attachment,
    /// Insertion, the centre of the fan.
    pub insertion: Attachment,
    /// Spacing between neighbouring elements' insertions and via points; the same
    /// offset is taken in each point's own body frame (they are parallel at the reference pose).
    #[serde(deserialize_with = "super::vector::exact")]
    pub fan: [f64; 3],
    /// Wrapping over the femur.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub via: Option<ViaSpec>,
    /// The source model's musculotendon parameters, for the passive fibre tension.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive: Option<PassiveFibreSpec>,
}

/// A muscle's parameters in the source model (OpenSim's
/// `Millard2012EquilibriumMuscle` and its `FiberForceLengthCurve`), before
/// scaling, and the source's musculotendon length at the reference pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassiveFibreSpec {
    /// N; scaled as the ligaments' stiffness, by the muscle's `scale` factor
    /// to `stiffness_scale_exponent`.
    pub max_isometric_force: f64,
    /// m (source), scaled by `length_scale`.
    pub optimal_fiber_length: f64,
    /// m (source), scaled by `length_scale`.
    pub tendon_slack_length: f64,
    /// rad.
    pub pennation_angle_at_optimal: f64,
    /// Fibre strain where the passive force begins.
    pub strain_at_zero_force: f64,
    /// Fibre strain at one maximum isometric force.
    pub strain_at_one_norm_force: f64,
    /// The source's whole musculotendon path length at the reference pose,
    /// m (source), scaled by `length_scale`: the fibre's length is referred
    /// to it, since the element's path may leave out fixed parts of the source's.
    pub reference_length: f64,
    /// The `source_scale` factor of the lengths.
    pub length_scale: String,
}

/// Which side a hamstring element is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Semimembranosus, semitendinosus.
    Medial,
    /// Biceps femoris.
    Lateral,
}

/// Hamstring co-contraction: a total force as a function of flexion, shared equally by the elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hamstrings {
    /// Knee flexion breakpoints, degrees, increasing.
    pub flexion_deg: Vec<f64>,
    /// Total hamstring force at each breakpoint, in body weights.
    pub force_bw: Vec<f64>,
    /// The elements.
    pub element: Vec<HamstringElement>,
}

/// One hamstring element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HamstringElement {
    /// Unique name.
    pub name: String,
    /// Medial or lateral.
    pub side: Side,
    /// Units of the points.
    pub units: LengthUnit,
    /// `source_scale` factor of the points.
    pub scale: String,
    /// Proximal attachment.
    pub origin: Attachment,
    /// Tibial attachment.
    pub insertion: Attachment,
}

impl TissueFile {
    /// Reads and checks a tissue file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ParamError> {
        load(path)
    }

    /// The factor a point uses: its own `scale`, else its set's.
    pub fn factor(&self, own: Option<&str>, set: &str) -> f64 {
        self.source_scale.get(own.unwrap_or(set)).copied().unwrap_or(1.0)
    }
}

/// The most elements a bundle or a muscle is split into: each is a force
/// in every evaluation of the model, and a few per bundle already follow
/// its fibres; a count past this is a typo (one of 1e18 would exhaust memory).
pub const MAX_ELEMENTS: usize = 64;

fn check_elements(c: &mut Checker, key: KeyPath, n: usize) {
    if !(1..=MAX_ELEMENTS).contains(&n) {
        c.fail(key, format!("must be 1 to {MAX_ELEMENTS}, got {n}"));
    }
}

fn check_scale(c: &mut Checker, names: &BTreeMap<String, f64>, key: KeyPath, name: &str) {
    if !names.contains_key(name) {
        c.fail(key, format!("`{name}` is not a key of `source_scale`"));
    }
}

fn check_attachment(c: &mut Checker, f: &TissueFile, key: KeyPath, a: &Attachment) {
    c.finite3(key.key("point"), a.point);
    if let Some(s) = &a.scale {
        check_scale(c, &f.source_scale, key.key("scale"), s);
    }
}

fn check_via(c: &mut Checker, f: &TissueFile, key: KeyPath, v: &ViaSpec) {
    c.finite3(key.key("point"), v.point);
    if let Some(s) = &v.scale {
        check_scale(c, &f.source_scale, key.key("scale"), s);
    }
    match v.engage {
        Engage::Always => {}
        Engage::Flexion => match v.flexion_deg {
            Some(t) => c.within(key.key("flexion_deg"), t, -30.0, 180.0),
            None => c.fail(key.key("flexion_deg"), "needed with engage = \"flexion\""),
        },
        Engage::Normal => match v.normal {
            Some(n) => c.unit3(key.key("normal"), n),
            None => c.fail(key.key("normal"), "needed with engage = \"normal\""),
        },
    }
    if let Some(a) = v.axis {
        c.unit3(key.key("axis"), a);
    }
}

fn check_passive(c: &mut Checker, f: &TissueFile, key: KeyPath, p: &PassiveFibreSpec) {
    c.non_negative(key.key("max_isometric_force"), p.max_isometric_force);
    c.positive(key.key("optimal_fiber_length"), p.optimal_fiber_length);
    c.non_negative(key.key("tendon_slack_length"), p.tendon_slack_length);
    // At 90 degrees the fibres would lie across the tendon and pull nothing along it.
    c.within(
        key.key("pennation_angle_at_optimal"),
        p.pennation_angle_at_optimal,
        0.0,
        1.5,
    );
    c.within(key.key("strain_at_zero_force"), p.strain_at_zero_force, -0.5, 1.0);
    if c.finite(key.key("strain_at_one_norm_force"), p.strain_at_one_norm_force)
        && let Err(e) = FibreForceLength::new(p.strain_at_zero_force, p.strain_at_one_norm_force)
    {
        c.fail(key.key("strain_at_one_norm_force"), e.to_string());
    }
    if c.finite(key.key("reference_length"), p.reference_length) && p.reference_length <= p.tendon_slack_length {
        c.fail(
            key.key("reference_length"),
            format!(
                "must exceed tendon_slack_length = {}: the fibre needs a length at the reference pose",
                p.tendon_slack_length
            ),
        );
    }
    check_scale(c, &f.source_scale, key.key("length_scale"), &p.length_scale);
}

impl Validate for TissueFile {
    fn validate(&self) -> Vec<Invalid> {
        let mut c = Checker::default();
        let root = KeyPath::root();
        if self.frames != FRAME_CONVENTION {
            c.fail(
                root.key("frames"),
                format!("must be \"{FRAME_CONVENTION}\", got \"{}\"", self.frames),
            );
        }
        for (k, v) in &self.source_scale {
            c.positive(root.key("source_scale").key(k), *v);
        }
        c.within(
            root.key("stiffness_scale_exponent"),
            self.stiffness_scale_exponent,
            0.0,
            3.0,
        );
        let law = root.key("ligament_law");
        c.positive(law.key("toe_strain"), self.ligament_law.toe_strain);
        // Ligament damping times are milliseconds; beyond a second the start
        // search stalls and near 1e300 the forces overflow.
        c.within(law.key("damping_time"), self.ligament_law.damping_time, 0.0, 1.0);
        c.non_negative(law.key("ramp_strain"), self.ligament_law.ramp_strain);
        for (g, p) in &self.preload {
            c.non_negative(root.key("preload").key(g), *p);
        }
        let mut names = BTreeSet::new();
        for (i, b) in self.ligament.iter().enumerate() {
            let k = root.key("ligament").index(i);
            if !names.insert(b.name.as_str()) {
                c.fail(k.key("name"), format!("bundle `{}` is defined twice", b.name));
            }
            if !self.preload.contains_key(&b.group) {
                c.fail(k.key("group"), format!("`{}` is not a key of `preload`", b.group));
            }
            check_elements(&mut c, k.key("elements"), b.elements);
            c.non_negative(k.key("stiffness"), b.stiffness);
            c.within(k.key("reference_strain"), b.reference_strain, -0.5, 0.5);
            check_scale(&mut c, &self.source_scale, k.key("scale"), &b.scale);
            check_attachment(&mut c, self, k.key("origin"), &b.origin);
            check_attachment(&mut c, self, k.key("insertion"), &b.insertion);
            if b.origin.body == b.insertion.body {
                c.fail(
                    k.key("insertion").key("body"),
                    "a ligament must join two different bodies",
                );
            }
            if let Some(v) = &b.via {
                check_via(&mut c, self, k.key("via"), v);
            }
            if let Some(split) = &b.split {
                if split.len() != b.elements {
                    c.fail(
                        k.key("split"),
                        format!("has {} entries for {} elements", split.len(), b.elements),
                    );
                }
                for (j, sb) in split.iter().enumerate() {
                    let ks = k.key("split").index(j);
                    c.non_negative(ks.key("stiffness"), sb.stiffness);
                    c.within(ks.key("reference_strain"), sb.reference_strain, -0.5, 0.5);
                    c.finite3(ks.key("origin"), sb.origin);
                    c.finite3(ks.key("insertion"), sb.insertion);
                }
                let sum: f64 = split.iter().map(|sb| sb.stiffness).sum();
                if (sum - b.stiffness).abs() > 1e-6 * b.stiffness.abs().max(1.0) {
                    c.fail(
                        k.key("split"),
                        format!("stiffnesses add up to {sum}, not the bundle's {}", b.stiffness),
                    );
                }
            }
        }
        // A misspelt group would otherwise be a preload nothing carries
        // (checked after the bundles, whose own misspelt group says more).
        for g in self.preload.keys() {
            if !self.ligament.iter().any(|b| &b.group == g) {
                c.fail(
                    root.key("preload").key(g),
                    format!("no ligament bundle is in group `{g}`"),
                );
            }
        }
        let mut seen = BTreeSet::new();
        for (i, q) in self.quadriceps.iter().enumerate() {
            let k = root.key("quadriceps").index(i);
            if !seen.insert(q.muscle) {
                c.fail(k.key("muscle"), format!("muscle {} is defined twice", q.muscle));
            }
            check_elements(&mut c, k.key("elements"), q.elements);
            check_scale(&mut c, &self.source_scale, k.key("scale"), &q.scale);
            check_attachment(&mut c, self, k.key("origin"), &q.origin);
            check_attachment(&mut c, self, k.key("insertion"), &q.insertion);
            c.finite3(k.key("fan"), q.fan);
            if let Some(v) = &q.via {
                check_via(&mut c, self, k.key("via"), v);
            }
            if let Some(p) = &q.passive {
                check_passive(&mut c, self, k.key("passive"), p);
            } else if self.quadriceps_passive {
                c.fail(k.key("passive"), "needed with quadriceps_passive = true");
            }
        }
        let h = &self.hamstrings;
        let hk = root.key("hamstrings");
        if h.flexion_deg.is_empty() || h.flexion_deg.len() != h.force_bw.len() {
            c.fail(
                hk.key("force_bw"),
                "needs one value per `flexion_deg` breakpoint, at least one",
            );
        }
        for (i, f) in h.flexion_deg.iter().enumerate() {
            c.within(hk.key("flexion_deg").index(i), *f, -30.0, 180.0);
        }
        // A NaN compares false either way: the finite check above catches it.
        if h.flexion_deg.windows(2).any(|w| w[1] <= w[0]) {
            c.fail(hk.key("flexion_deg"), "breakpoints must increase");
        }
        for (i, f) in h.force_bw.iter().enumerate() {
            c.within(hk.key("force_bw").index(i), *f, 0.0, 1.0);
        }
        for (i, e) in h.element.iter().enumerate() {
            let k = hk.key("element").index(i);
            check_scale(&mut c, &self.source_scale, k.key("scale"), &e.scale);
            check_attachment(&mut c, self, k.key("origin"), &e.origin);
            check_attachment(&mut c, self, k.key("insertion"), &e.insertion);
            if e.insertion.body != Body::Tibia {
                c.fail(k.key("insertion").key("body"), "hamstrings insert on the TIBIA");
            }
        }
        c.errors
    }
}

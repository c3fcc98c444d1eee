//! Every tissue element of a subject, built from the parameter files, and
//! their loads at one instant.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::fibre_curve::FibreForceLength;
use super::kinematics::{Anchor, BodyStates, Frames};
use super::ligament::{LigamentForce, LigamentLaw};
use super::muscle::{CoContraction, QuadDrive};
use super::passive::PassiveFibre;
use super::path::{Path, PathState, Role, Via, WrapRule};
use crate::params::tissues::{Attachment, Engage, PassiveFibreSpec, Side, StrainPose, TissueFile, ViaSpec};
use crate::params::{Body, ControllerFile, Muscle, Subject};

/// What kind of element, and what sets its tension.
#[derive(Debug, Clone, PartialEq)]
pub enum ElementKind {
    /// A ligament spring-damper.
    Ligament {
        /// The bundle it belongs to.
        bundle: String,
        /// The preload group.
        group: String,
        /// Its force law.
        law: LigamentLaw,
    },
    /// A quadriceps element.
    Quadriceps {
        /// Its muscle.
        muscle: Muscle,
        /// How many elements share the muscle's force.
        of: usize,
        /// The muscle's passive fibre at this element's path, when on; the
        /// element carries its share of the tension.
        passive: Option<PassiveFibre>,
    },
    /// A hamstring element.
    Hamstring {
        /// Medial or lateral.
        side: Side,
    },
}

/// One force element: a name, a path and a rule for its tension.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Unique name, such as `sMCL.1` or `VL.3`.
    pub name: String,
    /// Its path.
    pub path: Path,
    /// What it is.
    pub kind: ElementKind,
}

/// A force at a point of a body (on a via line, where the path crosses it
/// at this instant); the model takes the body resultants of these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Index of the element in [`TissueSet::elements`].
    pub element: usize,
    /// Which point of the element's path.
    pub role: Role,
    /// The body the point is fixed in.
    pub body: Body,
    /// The point, in the body's frame, m.
    pub point: Vector3<f64>,
    /// Where the point is at this instant, N position, m.
    pub position: Vector3<f64>,
    /// The force, N components, N.
    pub force: Vector3<f64>,
}

impl PointLoad {
    /// The same load with its force times `tension`.
    pub fn scaled(self, tension: f64) -> PointLoad {
        PointLoad {
            force: tension * self.force,
            ..self
        }
    }
}

/// One element's state at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementReport {
    /// Tension, N.
    pub tension: f64,
    /// Path length, m.
    pub length: f64,
    /// dL/dt, m/s.
    pub rate: f64,
    /// Strain, for ligaments.
    pub strain: Option<f64>,
    /// The ligament force's parts, for ligaments.
    pub ligament: Option<LigamentForce>,
    /// Whether the via point is engaged.
    pub wrapped: bool,
}

/// The tissues' output at an instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TissueLoads {
    /// One report per element, in element order.
    pub reports: Vec<ElementReport>,
    /// Two or three loads per element with non-zero tension.
    pub loads: Vec<PointLoad>,
}

/// What the muscles are told at an instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// Quadriceps Q_T and factors.
    pub quadriceps: QuadDrive,
}

impl Drive {
    /// The starting drive from a controller file.
    pub fn from_controller(c: &ControllerFile) -> Self {
        Self {
            quadriceps: QuadDrive::new(c.flexion.initial_qt, &c.quadriceps.factors),
        }
    }
}

/// Every tissue element of a subject.
#[derive(Debug, Clone, PartialEq)]
pub struct TissueSet {
    /// The elements.
    pub elements: Vec<Element>,
    /// Hamstring total force against flexion.
    pub hamstrings: CoContraction,
    /// The subject's reference pose (all frames parallel), body to N with N = FEMUR there.
    pub reference: [Isometry3<f64>; 4],
}

/// A tissue file that cannot be built into elements.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A ligament has zero length where its strain is measured, so it has no slack length.
    #[error("ligament bundle `{0}` has zero length in the pose its strains are measured at")]
    ZeroLength(String),
    /// The strains are measured at the start pose, which only a model can place.
    #[error(
        "the reference strains are measured at the start pose (strain_pose = \"start\"), which only a model with its contact geometry can place"
    )]
    NeedsStartPose,
    /// The subject lacks a body the tissues need for the reference pose.
    #[error("the subject has no body {0}")]
    MissingBody(Body),
    /// A muscle's passive fibre curve cannot be built.
    #[error("muscle {0}'s passive fibre: {1}")]
    Curve(Muscle, super::fibre_curve::CurveError),
}

fn anchor(t: &TissueFile, a: &Attachment, set_scale: &str, units: f64) -> Anchor {
    let s = t.factor(a.scale.as_deref(), set_scale) * units;
    Anchor {
        body: a.body,
        point: Vector3::from(a.point) * s,
    }
}

fn via(t: &TissueFile, v: &ViaSpec, set_scale: &str, units: f64, offset: Vector3<f64>) -> Via {
    let s = t.factor(v.scale.as_deref(), set_scale) * units;
    let rule = match v.engage {
        Engage::Always => WrapRule::Always,
        Engage::Flexion => WrapRule::FlexionAbove(v.flexion_deg.unwrap_or(0.0) * PI / 180.0),
        Engage::Normal => WrapRule::Behind(Vector3::from(v.normal.unwrap_or([0.0, 0.0, 0.0]))),
    };
    Via {
        anchor: Anchor {
            body: v.body,
            point: Vector3::from(v.point) * s + offset,
        },
        rule,
        axis: v.axis.map(Vector3::from),
    }
}

/// The passive fibre of `spec` for an element of path length `reference`
/// (m) at the subject's reference pose, in a muscle of scale `set_scale`.
/// The source's musculotendon length there, scaled, is the element's: so
/// the fibre lengthens with the element's path from the source's fibre
/// length at that pose, whatever fixed part of the source's path the
/// element leaves out.
fn passive_fibre(
    t: &TissueFile,
    spec: &PassiveFibreSpec,
    set_scale: &str,
    reference: f64,
) -> Result<PassiveFibre, super::fibre_curve::CurveError> {
    let s = t.factor(Some(&spec.length_scale), set_scale);
    let force_scale = t.factor(None, set_scale).powf(t.stiffness_scale_exponent);
    let optimal_length = spec.optimal_fiber_length * s;
    let fibre_along_at_reference = (spec.reference_length - spec.tendon_slack_length) * s;
    Ok(PassiveFibre {
        max_force: spec.max_isometric_force * force_scale,
        optimal_length,
        height: optimal_length * spec.pennation_angle_at_optimal.sin(),
        tendon_path: reference - fibre_along_at_reference,
        curve: FibreForceLength::new(spec.strain_at_zero_force, spec.strain_at_one_norm_force)?,
    })
}

impl TissueSet {
    /// The reference pose of `subject`: every frame parallel to FEMUR, placed at its `origin_at_reference`.
    pub fn reference_pose(subject: &Subject) -> Result<[Isometry3<f64>; 4], BuildError> {
        let mut poses = [Isometry3::identity(); 4];
        for b in Body::ALL {
            let seg = subject.segment(b).ok_or(BuildError::MissingBody(b))?;
            poses[b.index()] = Isometry3::from_parts(Translation3::from(seg.origin()), UnitQuaternion::identity());
        }
        Ok(poses)
    }

    /// Builds the elements of `tissues` for `subject` with the slack lengths
    /// set at the subject's reference pose: [`build_at`](Self::build_at)
    /// there. A file whose strains are measured at the start pose is refused:
    /// only a model knows that pose.
    pub fn build(tissues: &TissueFile, subject: &Subject) -> Result<Self, BuildError> {
        if tissues.strain_pose != StrainPose::Reference {
            return Err(BuildError::NeedsStartPose);
        }
        let reference = Self::reference_pose(subject)?;
        Self::build_at(tissues, subject, &BodyStates::at_rest(reference, 0.0))
    }

    /// Builds the elements of `tissues` for `subject`: points scaled, slack
    /// lengths from the reference strains along each path in `strain_pose`
    /// (wrapped if the via point engages there), each element's stiffness
    /// its sub-bundle's (or an equal share of the bundle's), each group's
    /// preload shared equally by the group's elements.
    pub fn build_at(tissues: &TissueFile, subject: &Subject, strain_pose: &BodyStates) -> Result<Self, BuildError> {
        let reference = Self::reference_pose(subject)?;
        let law = &tissues.ligament_law;
        let mut group_elements: BTreeMap<&str, usize> = BTreeMap::new();
        for b in &tissues.ligament {
            *group_elements.entry(b.group.as_str()).or_default() += b.elements;
        }
        let mut elements = Vec::new();
        for b in &tissues.ligament {
            let u = b.units.to_metres();
            let force_scale = tissues.factor(None, &b.scale).powf(tissues.stiffness_scale_exponent);
            let preload = tissues.preload.get(&b.group).copied().unwrap_or(0.0) * force_scale
                / group_elements[b.group.as_str()] as f64;
            let bundle_path = Path {
                origin: anchor(tissues, &b.origin, &b.scale, u),
                insertion: anchor(tissues, &b.insertion, &b.scale, u),
                via: b.via.as_ref().map(|v| via(tissues, v, &b.scale, u, Vector3::zeros())),
            };
            for e in 0..b.elements {
                let (path, stiffness, reference_strain) = match b.split.as_ref().and_then(|s| s.get(e)) {
                    Some(sb) => {
                        let mut p = bundle_path;
                        p.origin.point =
                            Vector3::from(sb.origin) * tissues.factor(b.origin.scale.as_deref(), &b.scale) * u;
                        p.insertion.point =
                            Vector3::from(sb.insertion) * tissues.factor(b.insertion.scale.as_deref(), &b.scale) * u;
                        (p, sb.stiffness, sb.reference_strain)
                    }
                    None => (bundle_path, b.stiffness / b.elements as f64, b.reference_strain),
                };
                let l_ref = path.state(strain_pose).length;
                if l_ref <= 0.0 {
                    return Err(BuildError::ZeroLength(b.name.clone()));
                }
                let l0 = LigamentLaw::slack_from_reference(l_ref, reference_strain);
                // The file's stiffness is per unit strain; the force law's is per metre of stretch.
                let k = stiffness * force_scale / l0;
                let element_law = LigamentLaw {
                    stiffness: k,
                    slack_length: l0,
                    toe_strain: law.toe_strain,
                    damping: law.damping_time * k,
                    preload,
                    ramp_strain: law.ramp_strain,
                };
                elements.push(Element {
                    name: format!("{}.{}", b.name, e + 1),
                    path,
                    kind: ElementKind::Ligament {
                        bundle: b.name.clone(),
                        group: b.group.clone(),
                        law: element_law,
                    },
                });
            }
        }
        let at_reference = BodyStates::at_rest(reference, 0.0);
        for q in &tissues.quadriceps {
            let u = q.units.to_metres();
            let fan_scale = tissues.factor(q.insertion.scale.as_deref(), &q.scale) * u;
            for e in 0..q.elements {
                let offset = Vector3::from(q.fan) * fan_scale * (e as f64 - (q.elements as f64 - 1.0) / 2.0);
                let mut insertion = anchor(tissues, &q.insertion, &q.scale, u);
                insertion.point += offset;
                let path = Path {
                    origin: anchor(tissues, &q.origin, &q.scale, u),
                    insertion,
                    via: q.via.as_ref().map(|v| via(tissues, v, &q.scale, u, offset)),
                };
                let passive = match (&q.passive, tissues.quadriceps_passive) {
                    (Some(spec), true) => Some(
                        passive_fibre(tissues, spec, &q.scale, path.state(&at_reference).length)
                            .map_err(|err| BuildError::Curve(q.muscle, err))?,
                    ),
                    _ => None,
                };
                elements.push(Element {
                    name: format!("{}.{}", q.muscle, e + 1),
                    path,
                    kind: ElementKind::Quadriceps {
                        muscle: q.muscle,
                        of: q.elements,
                        passive,
                    },
                });
            }
        }
        for h in &tissues.hamstrings.element {
            let u = h.units.to_metres();
            let path = Path::straight(
                anchor(tissues, &h.origin, &h.scale, u),
                anchor(tissues, &h.insertion, &h.scale, u),
            );
            elements.push(Element {
                name: h.name.clone(),
                path,
                kind: ElementKind::Hamstring { side: h.side },
            });
        }
        let hamstrings = CoContraction {
            flexion: tissues.hamstrings.flexion_deg.iter().map(|d| d * PI / 180.0).collect(),
            force: tissues
                .hamstrings
                .force_bw
                .iter()
                .map(|f| f * subject.subject.body_weight)
                .collect(),
        };
        Ok(Self {
            elements,
            hamstrings,
            reference,
        })
    }

    /// The element named `name`.
    pub fn element(&self, name: &str) -> Option<(usize, &Element)> {
        self.elements.iter().enumerate().find(|(_, e)| e.name == name)
    }

    /// Every element's tension and loads in `states` under `drive`.
    pub fn evaluate(&self, states: &BodyStates, drive: &Drive) -> TissueLoads {
        let n = self.elements.len();
        let mut out = TissueLoads {
            reports: Vec::with_capacity(n),
            // At most three loads per element: never a reallocation.
            loads: Vec::with_capacity(3 * n),
        };
        self.each_element(states, drive, Slack::Visited, |idx, e, p, t, ligament| {
            let tension = t.total();
            out.reports.push(ElementReport {
                tension,
                length: p.length,
                rate: p.rate,
                strain: ligament.map(|f| f.strain),
                ligament,
                wrapped: p.wrapped,
            });
            if tension != 0.0 {
                unit_loads(idx, &e.path, p, |l| out.loads.push(l.scaled(tension)));
            }
        });
        out
    }

    /// The loads of [`evaluate`](Self::evaluate) alone, without its reports
    /// or its vectors: what the equations of motion need at every
    /// right-hand side. Each goes with the muscle whose drive it is in
    /// proportion to, or `None` for a tension the state alone sets (a
    /// quadriceps element's passive tension comes apart from its drive).
    pub fn each_load(&self, states: &BodyStates, drive: &Drive, mut sink: impl FnMut(PointLoad, Option<Muscle>)) {
        self.each_element(states, drive, Slack::Skipped, |idx, e, p, t, _| {
            for (tension, muscle) in [(t.state, None), (t.driven, t.muscle)] {
                if tension != 0.0 {
                    unit_loads(idx, &e.path, p, |l| sink(l.scaled(tension), muscle));
                }
            }
        });
    }

    /// Each element's index, path state, tension and (for a ligament) the
    /// parts of its force, in `states` under `drive`; the ligaments no longer
    /// than their slack length only when `slack` asks for them.
    fn each_element(
        &self,
        states: &BodyStates,
        drive: &Drive,
        slack: Slack,
        mut visit: impl FnMut(usize, &Element, &PathState, Tension, Option<LigamentForce>),
    ) {
        let frames = Frames::new(states);
        let hamstring = self.hamstring_tension(states.flexion);
        for (idx, e) in self.elements.iter().enumerate() {
            let shape = e.path.shape_in(&frames);
            if let (Slack::Skipped, ElementKind::Ligament { law, .. }) = (slack, &e.kind)
                && shape.length <= law.slack_length
            {
                continue;
            }
            let p = shape.state(&frames);
            let (tension, ligament) = match &e.kind {
                ElementKind::Ligament { law, .. } => {
                    let f = law.force(p.length, p.rate);
                    (Tension::of_state(f.force), Some(f))
                }
                ElementKind::Quadriceps { muscle, of, passive } => (
                    Tension {
                        state: passive.map_or(0.0, |f| f.tension(p.length) / *of as f64),
                        driven: drive.quadriceps.element_force(*muscle, *of),
                        muscle: Some(*muscle),
                    },
                    None,
                ),
                ElementKind::Hamstring { .. } => (Tension::of_state(hamstring), None),
            };
            visit(idx, e, &p, tension, ligament);
        }
    }

    /// Each hamstring element's tension at `flexion`: an equal share of the
    /// co-contraction (unused, and not finite, when there are none).
    fn hamstring_tension(&self, flexion: f64) -> f64 {
        let n = self
            .elements
            .iter()
            .filter(|e| matches!(e.kind, ElementKind::Hamstring { .. }))
            .count();
        self.hamstrings.total(flexion) / n as f64
    }
}

/// An element's tension at an instant, N, in its two parts.
#[derive(Debug, Clone, Copy)]
struct Tension {
    /// What the state sets (a ligament's, the hamstrings', a quadriceps
    /// element's passive fibre).
    state: f64,
    /// What the muscle's drive sets.
    driven: f64,
    /// The muscle whose drive `driven` is.
    muscle: Option<Muscle>,
}

impl Tension {
    fn of_state(state: f64) -> Self {
        Tension {
            state,
            driven: 0.0,
            muscle: None,
        }
    }

    fn total(&self) -> f64 {
        self.state + self.driven
    }
}

/// Whether [`TissueSet::each_element`] visits the slack ligaments, whose
/// tension is zero whatever their rate ([`LigamentLaw::force`]): a right-hand side, which needs only
/// the loads, skips their velocities (about a quarter of the elements in a
/// run are slack at any instant).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slack {
    Visited,
    Skipped,
}

/// Hands `sink` each load a unit tension in element `element` with `path`
/// puts on the bodies in path state `p`: at the origin and the insertion,
/// and where the path crosses its via when wrapped.
pub(crate) fn unit_loads(element: usize, path: &Path, p: &PathState, mut sink: impl FnMut(PointLoad)) {
    let at = [Some(path.origin), p.crossing, Some(path.insertion)];
    for (k, role) in [Role::Origin, Role::Via, Role::Insertion].into_iter().enumerate() {
        if let Some(a) = at[k] {
            sink(PointLoad {
                element,
                role,
                body: a.body,
                point: a.point,
                position: p.positions[k],
                force: p.unit_forces[k],
            });
        }
    }
}

impl TissueLoads {
    /// The resultant force (N) and moment about N's origin (N m) on `body`, N components.
    pub fn resultant(&self, body: Body, states: &BodyStates) -> (Vector3<f64>, Vector3<f64>) {
        self.loads
            .iter()
            .filter(|l| l.body == body)
            .fold((Vector3::zeros(), Vector3::zeros()), |(f, m), l| {
                let r = states.position(Anchor {
                    body: l.body,
                    point: l.point,
                });
                (f + l.force, m + r.cross(&l.force))
            })
    }
}

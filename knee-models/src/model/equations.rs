//! The knee's equations of motion, whichever generated model an activity
//! names, behind one interface.
//!
//! Every knee model includes `knee_state.kane` and declares its constraints
//! in one order, so their states, constraint rows and the first outputs (the
//! contact points) mean the same; the constants below fail the build if a
//! model drifts from that. They differ in what the ground holds (the femur
//! in the extension, the ankle in the deep knee bend), in their constants and
//! in which bodies take tissue loads.

use std::sync::LazyLock;

use kane_runtime::nalgebra::{SMatrix, SVector};
use kane_runtime::{Dynamics, ProjectError, Residuals, SolveError};
use nalgebra::{Isometry3, Vector3};

use super::bend_host::{BendHost, Prescribed};
use super::tissue_inputs::{Placed, Wrenches, relative_to};
use super::{ImplantHost, dkb, extension};
use crate::params::Body;
use crate::tissue::{BodyState, BodyStates};

pub use extension::{NC, NH, NQ, NU, NX, State, split};

/// No tissue load on any body.
pub const NO_LOADS: Wrenches = [[Vector3::new(0.0, 0.0, 0.0); 2]; 4];

/// The index of `name` in `names`, evaluated when the crate compiles: a
/// model that drops or renames it fails the build rather than be misread.
pub const fn index_of(names: &[&str], name: &str) -> usize {
    let mut i = 0;
    while i < names.len() {
        if str_eq(names[i], name) {
            return i;
        }
        i += 1;
    }
    panic!("a knee model lacks a name the host code reads")
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const _: () = {
    assert!(dkb::NQ == NQ && dkb::NU == NU && dkb::NC == NC && dkb::NH == NH);
    let mut i = 0;
    while i < NC {
        assert!(str_eq(dkb::MULTIPLIERS[i], extension::MULTIPLIERS[i]));
        i += 1;
    }
    let mut i = 0;
    while i < NQ {
        assert!(str_eq(dkb::COORDINATES[i], extension::COORDINATES[i]));
        i += 1;
    }
    let mut i = 0;
    while i < CONTACT_OUTPUTS {
        assert!(str_eq(dkb::OUTPUTS[i], extension::OUTPUTS[i]));
        i += 1;
    }
};

/// The contact points' components, the first outputs of every knee model
/// (`knee_joint.kane`): medial and lateral tibiofemoral, then patellofemoral.
pub const CONTACT_OUTPUTS: usize = 12;

/// A knee model's equations with its constants.
#[derive(Debug, Clone)]
pub enum Equations {
    /// The seated extension (`extension.kane`): the femur is the ground.
    Extension(extension::Params),
    /// The deep knee bend (`dkb.kane`): the ankle is on the ground. Its
    /// constants are boxed, being twice the extension's.
    Bend(Box<dkb::Params>, Prescribed),
}

/// The constants of the tibia and the patella, which every knee model has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KneeConstants {
    /// Tibia mass, kg, and principal inertias, kg m².
    pub tibia: (f64, Vector3<f64>),
    /// Patella mass, kg, and principal inertias, kg m².
    pub patella: (f64, Vector3<f64>),
    /// The tibial surfaces' reference point in the tibia frame, m.
    pub tibref: Vector3<f64>,
    /// The trochlea's reference point in the femur frame, m.
    pub femref: Vector3<f64>,
}

/// Both models' constants of the tibia and the patella, which they share
/// by including `knee_state.kane`.
macro_rules! knee_constants {
    ($($params:ty),*) => {$(
        impl From<&$params> for KneeConstants {
            fn from(p: &$params) -> Self {
                KneeConstants {
                    tibia: (p.m_tibia, Vector3::new(p.Ixx_tibia, p.Iyy_tibia, p.Izz_tibia)),
                    patella: (p.m_patella, Vector3::new(p.Ixx_patella, p.Iyy_patella, p.Izz_patella)),
                    tibref: Vector3::new(p.tibref_x, p.tibref_y, p.tibref_z),
                    femref: Vector3::new(p.femref_x, p.femref_y, p.femref_z),
                }
            }
        }
    )*};
}

knee_constants!(extension::Params, dkb::Params);

impl Equations {
    /// The constants every knee model shares.
    pub fn knee(&self) -> KneeConstants {
        match self {
            Equations::Extension(p) => p.into(),
            Equations::Bend(p, _) => p.as_ref().into(),
        }
    }

    /// The extension's constants, when these are the extension's equations.
    pub fn extension(&self) -> Option<&extension::Params> {
        match self {
            Equations::Extension(p) => Some(p),
            Equations::Bend(..) => None,
        }
    }

    /// The deep knee bend's constants, when these are its equations.
    pub fn bend(&self) -> Option<&dkb::Params> {
        match self {
            Equations::Extension(_) => None,
            Equations::Bend(p, _) => Some(p),
        }
    }

    /// `x'` and the multipliers at `x` under tissue loads `w`.
    pub fn rhs(
        &self,
        host: &ImplantHost,
        t: f64,
        x: &[f64; NX],
        w: &Wrenches,
    ) -> Result<([f64; NX], [f64; NC]), SolveError> {
        match self {
            Equations::Extension(p) => extension::rhs(p, host, t, x, &EXTENSION_SLOTS.fill(w)),
            Equations::Bend(p, pre) => dkb::rhs(p, &BendHost::new(host, pre), t, x, &BEND_SLOTS.fill(w)),
        }
    }

    /// The position-level constraints' residuals and Jacobian at `q`.
    pub fn position_constraints(&self, host: &ImplantHost, t: f64, q: &[f64; NQ]) -> ([f64; NH], SMatrix<f64, NH, NQ>) {
        match self {
            Equations::Extension(p) => extension::position_constraints(p, host, t, q),
            Equations::Bend(p, pre) => dkb::position_constraints(p, &BendHost::new(host, pre), t, q),
        }
    }

    /// `A` and `b` of the velocity constraints `A u + b = 0` at `(q, u)`.
    pub fn velocity_constraints(
        &self,
        host: &ImplantHost,
        t: f64,
        q: &[f64; NQ],
        u: &[f64; NU],
    ) -> (SMatrix<f64, NC, NU>, SVector<f64, NC>) {
        match self {
            Equations::Extension(p) => {
                let (a, b, _) = extension::constraints(p, host, t, q, u, &[0.0; extension::NR]);
                (a, b)
            }
            Equations::Bend(p, pre) => {
                let (a, b, _) = dkb::constraints(p, &BendHost::new(host, pre), t, q, u, &[0.0; dkb::NR]);
                (a, b)
            }
        }
    }

    /// Every output at `(q, u, u')` under tissue loads `w`, in the order of
    /// [`Equations::output_names`]; the first [`CONTACT_OUTPUTS`] are the
    /// contact points.
    pub fn outputs(
        &self,
        host: &ImplantHost,
        t: f64,
        q: &[f64; NQ],
        u: &[f64; NU],
        udot: &[f64; NU],
        w: &Wrenches,
    ) -> Vec<f64> {
        match self {
            Equations::Extension(p) => extension::outputs(p, host, t, q, u, udot, &EXTENSION_SLOTS.fill(w)).to_vec(),
            Equations::Bend(p, pre) => {
                dkb::outputs(p, &BendHost::new(host, pre), t, q, u, udot, &BEND_SLOTS.fill(w)).to_vec()
            }
        }
    }

    /// The outputs' names (`tf_medial_contact.x in T`, ...).
    pub fn output_names(&self) -> &'static [&'static str] {
        match self {
            Equations::Extension(_) => &extension::OUTPUTS,
            Equations::Bend(..) => &dkb::OUTPUTS,
        }
    }

    /// How far `x` is from satisfying the constraints.
    pub fn residuals(&self, host: &ImplantHost, t: f64, x: &[f64; NX]) -> Residuals {
        match self {
            Equations::Extension(p) => extension::Model { params: p, host }.residuals(t, x, &[0.0; extension::NR]),
            Equations::Bend(p, pre) => dkb::Model {
                params: p,
                host: &BendHost::new(host, pre),
            }
            .residuals(t, x, &[0.0; dkb::NR]),
        }
    }

    /// Moves `x` onto the constraints, to `tol`.
    pub fn project(&self, host: &ImplantHost, t: f64, x: &mut [f64; NX], tol: f64) -> Result<Residuals, ProjectError> {
        match self {
            Equations::Extension(p) => extension::Model { params: p, host }.project(t, x, &[0.0; extension::NR], tol),
            Equations::Bend(p, pre) => dkb::Model {
                params: p,
                host: &BendHost::new(host, pre),
            }
            .project(t, x, &[0.0; dkb::NR], tol),
        }
    }

    /// The bodies' poses and velocities relative to the femur (components
    /// in its frame) at `x`, from the generated models' frame and point
    /// motions: the tibia and the patella where the coordinates put them,
    /// the femur at its `reference` pose, and the pelvis at its `reference`
    /// pose, or in the deep knee bend turned with the trunk.
    pub fn body_states(&self, host: &ImplantHost, x: &[f64; NX], reference: &[Isometry3<f64>; 4]) -> BodyStates {
        let (q, u) = split(x);
        let mut states = BodyStates::at_rest(*reference, q[extension::coordinate::flexion]);
        let mut place = |body: Body, state: BodyState| *states.get_mut(body) = state;
        // A frame's and a point's motion from generated module `$m`, at rest
        // inputs: the modules' types differ, their calls do not.
        macro_rules! placed {
            ($m:ident, $p:expr, $host:expr) => {
                |f, o| -> Placed {
                    let r = &[0.0; $m::NR];
                    (
                        $m::frame_motion($p, $host, 0.0, &q, &u, r, f),
                        $m::point_motion($p, $host, 0.0, &q, &u, r, o),
                    )
                }
            };
        }
        match self {
            Equations::Extension(p) => {
                use extension::{Frame, Point};
                let at = placed!(extension, p, host);
                place_knee(
                    &mut place,
                    &at(Frame::F, Point::FO),
                    [at(Frame::T, Point::TO), at(Frame::P, Point::PO)],
                );
            }
            Equations::Bend(p, pre) => {
                use dkb::{Frame, Point};
                let host = &BendHost::new(host, pre);
                let at = placed!(dkb, p, host);
                let femur = at(Frame::F, Point::FO);
                place_knee(&mut place, &femur, [at(Frame::T, Point::TO), at(Frame::P, Point::PO)]);
                // The trunk's frame is the pelvis's reference orientation
                // turned by the trunk's motion relative to the femur.
                let mut pelvis = relative_to(&femur, &at(Frame::PV, Point::PVO));
                pelvis.pose.rotation *= reference[Body::Pelvis.index()].rotation;
                place(Body::Pelvis, pelvis);
            }
        }
        states
    }
}

/// Places the tibia and the patella, whose frames and origins are
/// `[tibia, patella]`, relative to the femur placed at `femur`.
fn place_knee(place: &mut impl FnMut(Body, BodyState), femur: &Placed, [tibia, patella]: [Placed; 2]) {
    place(Body::Tibia, relative_to(femur, &tibia));
    place(Body::Pat, relative_to(femur, &patella));
}

/// Where a model takes each body's resultant: per body (in the order of
/// [`Body::ALL`]), the force's then the torque's three input slots, or
/// `None` for a body the model holds fixed to the ground, on which loads do
/// no work.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSlots([Option<[[usize; 3]; 2]>; 4]);

/// The resultant inputs' names stem per body: `F_tibia_x`, `M_tibia_x`, ...
fn stem(body: Body) -> &'static str {
    match body {
        Body::Pelvis => "pelvis",
        Body::Femur => "femur",
        Body::Pat => "patella",
        Body::Tibia => "tibia",
    }
}

impl InputSlots {
    /// The slots of a model whose inputs are named `inputs`.
    pub fn new(inputs: &[&str]) -> Self {
        InputSlots(Body::ALL.map(|body| {
            let find = |kind: &str, axis: &str| {
                let name = format!("{kind}_{}_{axis}", stem(body));
                inputs.iter().position(|n| *n == name)
            };
            let force = ["x", "y", "z"].map(|a| find("F", a));
            let torque = ["x", "y", "z"].map(|a| find("M", a));
            match (force, torque) {
                ([Some(a), Some(b), Some(c)], [Some(d), Some(e), Some(f)]) => Some([[a, b, c], [d, e, f]]),
                _ => None,
            }
        }))
    }

    /// The model's inputs of resultants `w`.
    pub fn fill<const NR: usize>(&self, w: &Wrenches) -> [f64; NR] {
        let mut r = [0.0; NR];
        for (wrench, slot) in w.iter().zip(&self.0) {
            if let Some(slot) = slot {
                for (v, s) in wrench.iter().zip(slot) {
                    for a in 0..3 {
                        r[s[a]] = v[a];
                    }
                }
            }
        }
        r
    }
}

static EXTENSION_SLOTS: LazyLock<InputSlots> = LazyLock::new(|| InputSlots::new(&extension::INPUTS));
static BEND_SLOTS: LazyLock<InputSlots> = LazyLock::new(|| InputSlots::new(&dkb::INPUTS));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_leaves_only_its_grounded_bodies_without_inputs() {
        let moving = |s: &InputSlots| Body::ALL.map(|b| s.0[b.index()].is_some());
        // PELVIS, FEMUR, PAT, TIBIA.
        assert_eq!(moving(&EXTENSION_SLOTS), [false, false, true, true]);
        assert_eq!(moving(&BEND_SLOTS), [true, true, true, true]);
    }

    #[test]
    fn the_generated_indices_point_at_their_names() {
        assert_eq!(extension::MULTIPLIERS[extension::multiplier::tf_medial], "tf_medial");
        assert_eq!(dkb::MULTIPLIERS[dkb::multiplier::ml], "ml");
        assert_eq!(dkb::COORDINATES[dkb::coordinate::patella_z], "patella_z");
        assert_eq!(dkb::SPEEDS[dkb::speed::rotation_rate], "rotation_rate");
        assert_eq!(dkb::INPUTS[dkb::input::M_pelvis_z], "M_pelvis_z");
        assert_eq!(dkb::OUTPUTS[dkb::output::hip + 2], "hip.z in N");
        assert_eq!(dkb::OUTPUTS[dkb::output::pelvis_omega], "pelvis_omega.x in F");
    }

    #[test]
    fn names_are_found_where_the_model_lists_them() {
        for (i, name) in dkb::MULTIPLIERS.iter().enumerate() {
            assert_eq!(index_of(&dkb::MULTIPLIERS, name), i);
        }
    }
}

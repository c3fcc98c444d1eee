//! From a knee model's state to the tissue code's body states relative to
//! the femur, and from the tissue loads back to resultants per body.
//!
//! The models take tissue forces as one resultant force and torque per
//! moving body (about its origin, components in the femur frame): the
//! generalized forces of any set of point loads on a rigid body depend only
//! on that resultant, and six inputs per body stay six whatever the tissue
//! topology, so adding a ligament changes no equation.

use super::extension::{NX, State};
use crate::params::Body;
use crate::tissue::{BodyState, BodyStates, PointLoad};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The tibia's and the patella's orientation and angular velocity relative to the femur from
/// the model's `body_zxy` sequences (the tibia's `(-flexion, adduction,
/// rotation)`, the patella's `(-patella_flexion, patella_spin, patella_tilt)`) and their
/// rates: `R = Rz(a) Rx(b) Ry(c)` and `ω = a' z + Rz(a) b' x + Rz(a) Rx(b) c' y`.
fn zxy(angles: [f64; 3], rates: [f64; 3]) -> (Rotation3<f64>, Vector3<f64>) {
    let [(sa, ca), (sb, cb), (sc, cc)] = angles.map(f64::sin_cos);
    // Rz(a) Rx(b) Ry(c) multiplied out; its middle column is Rz(a) Rx(b) y.
    let rotation = Matrix3::new(
        ca * cc - sa * sb * sc,
        -sa * cb,
        ca * sc + sa * sb * cc,
        sa * cc + ca * sb * sc,
        ca * cb,
        sa * sc - ca * sb * cc,
        -cb * sc,
        sb,
        cb * cc,
    );
    let omega = Vector3::new(0.0, 0.0, rates[0]) + Vector3::new(ca, sa, 0.0) * rates[1] + rotation.column(1) * rates[2];
    (Rotation3::from_matrix_unchecked(rotation), omega)
}

/// The body states of model state `x` relative to the femur: the femur and
/// pelvis at their `reference` poses, the tibia and the
/// patella where the model's coordinates put them (their origins' positions
/// in components along their own axes), moving at its speeds.
pub fn body_states(x: &[f64; NX], reference: &[Isometry3<f64>; 4]) -> BodyStates {
    let s = State::from_array(x);
    let mut states = BodyStates::at_rest(*reference, s.flexion);
    // The origin is at `R l` for the body-frame components `l`, so it moves
    // at `ω × R l + R l'`. The matrix rotates them; the pose keeps a quaternion.
    let moving = |angles: [f64; 3], rates: [f64; 3], at: [f64; 3], velocity: [f64; 3]| {
        let (rotation, angular_velocity) = zxy(angles, rates);
        let origin = rotation * Vector3::from(at);
        BodyState {
            pose: Isometry3::from_parts(
                Translation3::from(origin),
                UnitQuaternion::from_rotation_matrix(&rotation),
            ),
            velocity: angular_velocity.cross(&origin) + rotation * Vector3::from(velocity),
            angular_velocity,
        }
    };
    *states.get_mut(Body::Tibia) = moving(
        [-s.flexion, s.adduction, s.rotation],
        [-s.flexion_rate, s.adduction_rate, s.rotation_rate],
        [s.tibia_x, s.tibia_y, s.tibia_z],
        [s.tibia_x_rate, s.tibia_y_rate, s.tibia_z_rate],
    );
    *states.get_mut(Body::Pat) = moving(
        [-s.patella_flexion, s.patella_spin, s.patella_tilt],
        [-s.patella_flexion_rate, s.patella_spin_rate, s.patella_tilt_rate],
        [s.patella_x, s.patella_y, s.patella_z],
        [s.patella_x_rate, s.patella_y_rate, s.patella_z_rate],
    );
    states
}

/// The tissue `loads` evaluated at `states` as one resultant per body.
pub fn resultant_wrenches(loads: &[PointLoad], states: &BodyStates) -> Wrenches {
    let mut resultants = Resultants::new(states);
    loads.iter().for_each(|l| resultants.add(l));
    resultants.wrenches
}

/// Per body (indexed by [`Body::index`]), the resultant force of its loads
/// and their torque about its origin, components in the femur frame: what
/// the models take as inputs, each for the bodies it lets move.
pub type Wrenches = [[Vector3<f64>; 2]; 4];

/// [`resultant_wrenches`] gathered one load at a time, for loads that are
/// never collected (the leg's, at every right-hand side).
#[derive(Debug, Clone, Copy)]
pub struct Resultants<'s> {
    states: &'s BodyStates,
    /// The resultants so far.
    pub wrenches: Wrenches,
}

impl<'s> Resultants<'s> {
    /// No load yet, on bodies in `states`.
    pub fn new(states: &'s BodyStates) -> Self {
        Resultants {
            states,
            wrenches: [[Vector3::zeros(); 2]; 4],
        }
    }

    /// Adds load `l`.
    pub fn add(&mut self, l: &PointLoad) {
        let arm = l.position - self.states.get(l.body).pose.translation.vector;
        let w = &mut self.wrenches[l.body.index()];
        w[0] += l.force;
        w[1] += arm.cross(&l.force);
    }
}

//! From a knee model's state to the tissue code's body states relative to
//! the femur, and from the tissue loads back to resultants per body.
//!
//! The models take tissue forces as one resultant force and torque per
//! moving body (about its origin, components in the femur frame): the
//! generalized forces of any set of point loads on a rigid body depend only
//! on that resultant, and six inputs per body stay six whatever the tissue
//! topology, so adding a ligament changes no equation.

use crate::tissue::{BodyState, BodyStates, PointLoad};
use kane_runtime::{FrameMotion, PointMotion};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A body's frame and origin, as a generated model's `frame_motion` and
/// `point_motion` give them.
pub(super) type Placed = (FrameMotion, PointMotion);

/// The state relative to the femur of the body placed at `body`, from the
/// femur's own placement: its pose (its origin's position, components in
/// the femur frame) and its motion seen in the femur.
pub(super) fn relative_to(femur: &Placed, body: &Placed) -> BodyState {
    let (frame, origin) = femur;
    let turned = frame.relative(&body.0);
    let moved = body.1.relative(origin, frame);
    BodyState {
        pose: Isometry3::from_parts(
            Translation3::from(moved.position),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(turned.rotation)),
        ),
        velocity: moved.velocity,
        angular_velocity: turned.angular_velocity,
    }
}

/// The tissue `loads` evaluated at `states` as one resultant per body.
pub fn resultant_wrenches(loads: &[PointLoad], states: &BodyStates) -> Wrenches {
    let mut resultants = Resultants::new(states);
    loads.iter().for_each(|l| resultants.add(l));
    resultants.wrenches
}

/// Per body (indexed by [`Body::index`](crate::params::Body::index)), the
/// resultant force of its loads and their torque about its origin,
/// components in the femur frame: what the models take as inputs, each for
/// the bodies it lets move.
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

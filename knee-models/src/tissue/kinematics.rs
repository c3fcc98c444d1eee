//! Body poses and velocities in N: what the tissue forces depend on.

use nalgebra::{Isometry3, Matrix3, Vector3};

use crate::params::Body;

/// A point fixed in a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// The body.
    pub body: Body,
    /// Coordinates in the body's frame, m.
    pub point: Vector3<f64>,
}

/// One body's pose and velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Body frame to N: `pose * p` is the N position of body point `p`.
    pub pose: Isometry3<f64>,
    /// Velocity of the body frame's origin, N components, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, N components, rad/s.
    pub angular_velocity: Vector3<f64>,
}

impl BodyState {
    /// A body at rest at `pose`.
    pub fn at_rest(pose: Isometry3<f64>) -> Self {
        Self {
            pose,
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }
}

/// The state of every body and the knee flexion angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyStates {
    /// Indexed by [`Body::index`].
    pub bodies: [BodyState; 4],
    /// Knee flexion, rad, positive in flexion (used by flexion-dependent wrapping and the hamstrings).
    pub flexion: f64,
}

impl BodyStates {
    /// Every body at rest at its pose.
    pub fn at_rest(poses: [Isometry3<f64>; 4], flexion: f64) -> Self {
        Self {
            bodies: poses.map(BodyState::at_rest),
            flexion,
        }
    }

    /// The state of `body`.
    pub fn get(&self, body: Body) -> &BodyState {
        &self.bodies[body.index()]
    }

    /// The state of `body`, mutable.
    pub fn get_mut(&mut self, body: Body) -> &mut BodyState {
        &mut self.bodies[body.index()]
    }

    /// N position of an anchor, m.
    pub fn position(&self, a: Anchor) -> Vector3<f64> {
        (self.get(a.body).pose * nalgebra::Point3::from(a.point)).coords
    }

    /// N velocity of an anchor, m/s.
    pub fn velocity(&self, a: Anchor) -> Vector3<f64> {
        let s = self.get(a.body);
        s.velocity + s.angular_velocity.cross(&(s.pose.rotation * a.point))
    }
}

/// A body point placed in N at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placed {
    /// The body it is fixed in.
    pub body: Body,
    /// From the body's origin to the point, N components, m.
    pub arm: Vector3<f64>,
    /// Its N position, m.
    pub position: Vector3<f64>,
}

/// [`BodyStates`] with every body's rotation as a matrix. A tissue
/// evaluation places hundreds of points in a few bodies, and a matrix
/// rotates a vector in half the operations of a quaternion, so the
/// conversion is paid once per body rather than per point.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frames<'a> {
    states: &'a BodyStates,
    rotations: [Matrix3<f64>; 4],
}

impl<'a> Frames<'a> {
    /// The frames of `states`.
    pub fn new(states: &'a BodyStates) -> Self {
        Self {
            states,
            rotations: states.bodies.map(|b| *b.pose.rotation.to_rotation_matrix().matrix()),
        }
    }

    /// The states these frames are of.
    pub fn states(&self) -> &'a BodyStates {
        self.states
    }

    /// `v`, body-frame components of `body`, in N components.
    pub fn rotate(&self, body: Body, v: Vector3<f64>) -> Vector3<f64> {
        self.rotations[body.index()] * v
    }

    /// The point at `arm` (N components) from the origin of `body`.
    pub fn at_arm(&self, body: Body, arm: Vector3<f64>) -> Placed {
        Placed {
            body,
            arm,
            position: self.states.get(body).pose.translation.vector + arm,
        }
    }

    /// An anchor placed in N.
    pub fn place(&self, a: Anchor) -> Placed {
        self.at_arm(a.body, self.rotate(a.body, a.point))
    }

    /// N velocity of a placed point, m/s.
    pub fn velocity(&self, p: &Placed) -> Vector3<f64> {
        let s = self.states.get(p.body);
        s.velocity + s.angular_velocity.cross(&p.arm)
    }
}

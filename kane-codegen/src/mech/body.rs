//! Rigid bodies, particles and the loads on them.

use super::system::{FrameId, PointId};
use super::vector::{Dyadic, Vector};
use crate::expr::Expr;

/// A rigid body: mass, mass centre, and central inertia in a body frame.
#[derive(Clone, Debug)]
pub struct RigidBody {
    /// Name, for reports.
    pub name: String,
    /// The frame fixed in the body.
    pub frame: FrameId,
    /// The mass centre.
    pub mass_center: PointId,
    /// The mass.
    pub mass: Expr,
    /// The central inertia dyadic (about the mass centre).
    pub inertia: Dyadic,
}

/// A point mass.
#[derive(Clone, Debug)]
pub struct Particle {
    /// Name, for reports.
    pub name: String,
    /// Where the mass is.
    pub point: PointId,
    /// The mass.
    pub mass: Expr,
}

/// A load: a force through a point or a torque on a frame.
#[derive(Clone, Debug)]
pub enum Load {
    /// A force whose line of action passes through `point`.
    Force {
        /// The point of application.
        point: PointId,
        /// The force.
        force: Vector,
    },
    /// A couple acting on the body fixed in `frame`.
    Torque {
        /// The frame of the body acted on.
        frame: FrameId,
        /// The torque.
        torque: Vector,
    },
}

impl Load {
    /// An equal-and-opposite pair: `force` at `on`, `-force` at `reaction`
    /// (action and reaction between two bodies, such as a spring).
    pub fn force_pair(on: PointId, reaction: PointId, force: Vector) -> [Load; 2] {
        [
            Load::Force {
                point: reaction,
                force: -&force,
            },
            Load::Force { point: on, force },
        ]
    }

    /// An equal-and-opposite torque pair: `torque` on `on`, `-torque` on
    /// `reaction`.
    pub fn torque_pair(on: FrameId, reaction: FrameId, torque: Vector) -> [Load; 2] {
        [
            Load::Torque {
                frame: reaction,
                torque: -&torque,
            },
            Load::Torque { frame: on, torque },
        ]
    }
}

//! Mechanics: frames, vectors, points, bodies and Kane's method.

mod body;
mod composite;
mod kane;
pub mod linsolve;
mod listing;
pub mod rank;
pub mod rotation;
mod sources;
mod system;
mod vector;

pub use body::{Load, Particle, RigidBody};
pub use kane::{COMPARED, Constraint, ConstraintKind, Equations, Evaluated, InertiaForm, KanesMethod, solve_augmented};
pub use sources::{Source, Sources};
pub use system::{FrameId, PointId, System};
pub use vector::{Components, Dyadic, Vector, add3, cross3, dot3, scale3};

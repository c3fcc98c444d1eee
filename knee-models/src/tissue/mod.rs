//! Tissue forces: what the generated equations take as point-load inputs.
//!
//! * [`ligament`]: the strain-based spring (Blankevoort & Huiskes' C¹
//!   quadratic toe, then linear), damping and preload while taut.
//! * [`path`]: straight and via-point paths with length, rate and the
//!   balancing forces at origin, via point and insertion (seed Figure 15).
//! * [`muscle`]: quadriceps element force from Q_T and factors (eq 1.21);
//!   hamstring co-contraction against flexion.
//! * [`passive`]: a muscle's passive fibre tension along its path, on
//!   [`fibre_curve`], Millard 2012's passive force–length curve.
//! * [`preload`]: ligament-group preloads from a body's static equilibrium.
//! * [`set`]: every element of a subject built from the parameter files,
//!   evaluated into [`PointLoad`]s (forces in N at body-fixed points).
//!
//! Inputs are body poses and velocities in N ([`BodyStates`]) and knee flexion.

pub mod fibre_curve;
pub mod kinematics;
pub mod ligament;
pub mod muscle;
pub mod passive;
pub mod path;
pub mod preload;
pub mod set;

pub use fibre_curve::FibreForceLength;
pub use kinematics::{Anchor, BodyState, BodyStates};
pub use ligament::{LigamentForce, LigamentLaw};
pub use muscle::{CoContraction, QuadDrive};
pub use passive::{FibreState, PassiveFibre};
pub use path::{Path, PathState, Role, Via, WrapRule};
pub use preload::{PreloadError, PreloadSolution, solve_preloads};
pub use set::{BuildError, Drive, Element, ElementKind, ElementReport, PointLoad, TissueLoads, TissueSet};

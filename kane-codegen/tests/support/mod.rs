//! Shared test models and references.

pub mod nlink;
pub mod planar_rnea;

//! Mesh tools: STL reading, fitting surfaces and contact paths to meshes, and
//! plots of a fitted surface against its mesh.
//!
//! * [`stl`]: read binary and ASCII STL (errors, never panics, on bad files).
//! * [`Placement`]: put a mesh in its body frame.
//! * [`surface_fit`]: fit the normal angles and a height field to a region.
//! * [`data_span`]: where a polar fit's data ends, as lines across the surface.
//! * [`contact_path`]: the lowest-point path of a femoral mesh over flexion.
//! * [`lsq`]: the least-squares fits and the rule choosing the degree.
//! * [`plot`]: the sagittal profile and residual map as SVG.

pub mod contact_path;
pub mod data_span;
mod frame;
pub mod lsq;
pub mod plot;
pub mod region;
pub mod stl;
pub mod surface_fit;

pub use frame::Placement;
pub use stl::{MAX_STL_BYTES, Mesh, StlError, parse_stl, read_stl};

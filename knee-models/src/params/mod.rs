//! The TOML parameter files, one per concern, each checked on load.
//!
//! * [`Subject`]: body weight, height, each body's mass, mass centre,
//!   principal inertias and reference-pose placement.
//! * [`TissueFile`]: ligament bundles, quadriceps and hamstring elements,
//!   with attachment points in named body frames.
//! * [`ControllerFile`]: flexion and patella controller gains, quadriceps factors.
//! * [`SimulationFile`]: activity, flexion range and rate, integrator settings.
//! * [`reference::ReferenceFile`]: published values (the seed's model, in
//!   vivo and cadaver data) that figures are drawn against.
//! * [`calibration::CalibrationFile`]: the reference strains a calibration may
//!   move, with their ranges, and the targets it scores a sweep against.
//!
//! Every file states its units and the axis convention; serde refuses
//! unknown keys and body names; [`Validate`] checks signs, ranges and unit
//! axes. A [`ParamError`] names the file, the key path and, where the TOML
//! source locates it, the line and column.
//!
//! Scaling to another subject (see [`scale`]): lengths ∝ height, masses ∝
//! body weight, inertias ∝ mass × length², ligament stiffness and preload ∝
//! length^`stiffness_scale_exponent`.

mod body;
pub mod calibration;
mod check;
pub mod controller;
pub mod error;
pub(crate) mod load;
pub mod reference;
pub mod scale;
pub mod shipped;
pub mod simulation;
pub mod subject;
pub mod tissues;
mod units;
pub(crate) mod vector;
pub mod write;

pub use body::Body;
pub use controller::ControllerFile;
pub use error::{Invalid, KeyPath, ParamError, ParamErrorKind, Seg};
pub use load::{Validate, invalid_in, load, parse};
pub use simulation::SimulationFile;
pub use subject::{Kinematics, Segment, Subject};
pub use tissues::{Muscle, TissueFile};
pub use units::{FRAME_CONVENTION, LengthUnit, Units};

/// The source tree's folder of the shipped parameter files
/// (`knee-models/data`), for the tests and tools of the repository; the
/// program reads the copies it carries ([`shipped`]).
pub fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

//! The knee simulator's hand-written half: everything the generated
//! equations of motion call into.
//!
//! * [`tissue`]: ligament elements, via-point wrapping, muscle elements.
//! * [`geometry`]: contact surfaces and contact-point paths, with their
//!   derivatives, behind one trait the generated `Host` methods call.
//! * [`mesh`]: STL reading and the fitting of surfaces and contact paths.
//! * [`model`]: the equations generated from `models/*.kane`.
//! * [`params`]: the TOML parameter files (subject, tissues, implant,
//!   controller, simulation) with checks that name the file and the key.

pub mod extension;
pub mod geometry;
pub mod mesh;
pub mod model;
pub mod params;
pub mod report;
pub mod tissue;

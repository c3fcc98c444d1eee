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
//! * [`extension`]: the seed's Model 1 as a run: setup, the leg's dynamics,
//!   starting states, contact forces and the flexion controller.
//! * [`bend`]: what the seed's Model 2, the deep knee bend, adds to that.
//! * [`report`]: a run's time series and figures.
//! * [`interrupt`]: a stop asked for by Ctrl-C.

pub mod bend;
pub mod extension;
pub mod geometry;
pub mod interrupt;
pub mod mesh;
pub mod model;
pub mod params;
pub mod read_limit;
pub mod report;
pub mod tissue;

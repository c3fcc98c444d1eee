//! Contact geometry: fitted surfaces and paths, their derivatives, implant design files, and the mesh tools.
//!
//! One test binary for the group, so `cargo test` links it once.

mod cli;
mod derivatives;
mod design_settings;
mod file;
mod implant_designs;
mod implants;
mod mesh_common;
mod mesh_fit;
mod mesh_path;
mod mesh_stl;

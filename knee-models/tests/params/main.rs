//! The parameter files: located errors, the shipped files, scaling.
//!
//! One test binary for the group, so `cargo test` links it once.

mod errors;
mod files;
mod scale;

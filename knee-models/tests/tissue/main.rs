//! Ligaments, muscles, their paths and preloads.
//!
//! One test binary for the group, so `cargo test` links it once.

mod ligament;
mod muscle;
mod passive;
mod path;
mod preload;

//! `kane`: multibody equations of motion from text.
//!
//! The engine lives in [`kane_codegen`]; this package will hold the `kane`
//! command and the example gallery.

pub use kane_codegen as codegen;

//! `kane`: Kane's-method multibody models from text.
//!
//! * [`dsl`] (`kane-dsl`): the `.kane` language, its parser and checks.
//! * [`codegen`] (`kane-codegen`): the symbolic engine, Kane's method and
//!   linearization.
//! * [`cli`]: the `kane` command (`check`, `eom`, `gen`, `eval`, `lin`,
//!   `simulate`, `import`).
//! * [`import`]: AUTOLEV files translated to `.kane`.
//! * [`interpreted`]: a model run from its file without a Rust compiler.

pub mod cli;
pub mod import;
pub mod interpreted;

pub use kane_codegen as codegen;
pub use kane_dsl as dsl;

/// `docs/generated-code.md`, whose Rust runs as doctests against the
/// gallery models `build.rs` generates, so that the page stays true to the
/// generated code and the runtime.
#[cfg(doctest)]
#[doc = include_str!("../docs/generated-code.md")]
pub struct GeneratedCodePage;

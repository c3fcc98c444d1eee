//! `kane`: Kane's-method multibody models from text.
//!
//! * [`dsl`] (`kane-dsl`): the `.kane` language, its parser and checks.
//! * [`codegen`] (`kane-codegen`): the symbolic engine, Kane's method and
//!   linearization.
//! * [`cli`]: the `kane` command (`check`, `eom`, `eval`, `lin`).

pub mod cli;

pub use kane_codegen as codegen;
pub use kane_dsl as dsl;

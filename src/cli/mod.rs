//! The `kane` command line: `check`, `eom`, `gen`, `eval`, `lin`,
//! `simulate` and `import`.
//!
//! [`run`] takes the arguments and two writers and returns the exit code,
//! so tests drive it in-process: 0 on success, 1 for a model or evaluation
//! error, 2 for a usage error.

mod args;
mod energy;
mod figures;
mod import;
mod load;
mod params;
mod progress;
mod report;
mod run_folder;
mod run_record;
mod run_summary;
mod simulate;
mod stop;

use args::{Cli, Command};
use clap::Parser;
use std::ffi::OsString;
use std::io::Write;

/// Exit code: success.
pub const OK: i32 = 0;
/// Exit code: the model is wrong or cannot be evaluated.
pub const MODEL_ERROR: i32 = 1;
/// Exit code: the command line is wrong.
pub const USAGE_ERROR: i32 = 2;

/// Why a command failed.
#[derive(Debug)]
pub enum Failure {
    /// Bad arguments (exit 2).
    Usage(String),
    /// A model or evaluation error (exit 1); diagnostics already printed
    /// are not repeated.
    Model(String),
    /// An error from the engine (exit 1), kept whole so that one a model
    /// statement causes can be shown at that statement.
    Engine(kane_codegen::Error),
}

impl From<kane_codegen::Error> for Failure {
    fn from(e: kane_codegen::Error) -> Failure {
        Failure::Engine(e)
    }
}

/// Runs the command line `args` (program name first).
pub fn run(args: &[OsString], out: &mut dyn Write, err: &mut dyn Write) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { USAGE_ERROR } else { OK };
            let text = e.render().to_string();
            if e.use_stderr() {
                let _ = write!(err, "{text}");
            } else {
                let _ = write!(out, "{text}");
            }
            return code;
        }
    };
    let result = match &cli.command {
        Command::Check { file } => load::checked(file, err).map(|_| ()),
        Command::Eom { file } => load::built(file, err).and_then(|b| report::eom(&b, out)),
        Command::Gen { file, out: path } => load::built_with_sources(file, err)
            .and_then(|(b, sources)| report::generate(&b, &sources, path.as_deref(), out)),
        Command::Eval { file, point } => load::built_with_sources(file, err)
            .and_then(|(b, s)| report::eval(&b, point, out).map_err(|f| load::located(f, &b, &s, err))),
        Command::Import { file, out: path } => import::import(file, path.as_deref(), out, err),
        Command::Lin { file, point, states } => load::built_with_sources(file, err).and_then(|(b, s)| {
            report::lin(&b, point, states.as_deref(), out, err).map_err(|f| load::located(f, &b, &s, err))
        }),
        Command::Simulate(sim) => load::built_with_sources(&sim.file, err)
            .and_then(|(b, s)| simulate::simulate(&b, &s, sim, out, err).map_err(|f| load::located(f, &b, &s, err))),
    };
    match result {
        Ok(()) => OK,
        Err(Failure::Usage(m)) => {
            let _ = writeln!(err, "error: {m}");
            USAGE_ERROR
        }
        Err(Failure::Engine(e)) => {
            let _ = writeln!(err, "error: {e}");
            MODEL_ERROR
        }
        Err(Failure::Model(m)) => {
            if !m.is_empty() {
                let _ = writeln!(err, "error: {m}");
            }
            MODEL_ERROR
        }
    }
}

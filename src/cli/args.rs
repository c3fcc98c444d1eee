//! Command-line arguments.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Kane's-method multibody models from `.kane` files.
#[derive(Parser, Debug)]
#[command(name = "kane", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Parse and check a model; exit 0 if it has no errors (warnings allowed).
    Check {
        /// The `.kane` file.
        file: PathBuf,
    },
    /// Print the equations of motion: kinematics, Kane's F_r + F_r* = 0, and M u' = f.
    Eom {
        /// The `.kane` file.
        file: PathBuf,
    },
    /// Emit the model as a Rust module (for `include!`), to OUT.rs or stdout.
    Gen {
        /// The `.kane` file.
        file: PathBuf,
        /// Where to write the module.
        #[arg(short, long, value_name = "OUT.rs")]
        out: Option<PathBuf>,
    },
    /// Evaluate the equations at one state, without compiling anything.
    Eval {
        /// The `.kane` file.
        file: PathBuf,
        /// The state and parameters.
        #[command(flatten)]
        point: Point,
    },
    /// Translate an AUTOLEV file to `.kane`, to OUT.kane or stdout; what is
    /// not translated is warned about on stderr and marked in the output.
    Import {
        /// The AUTOLEV (`.al`) file.
        file: PathBuf,
        /// Where to write the model.
        #[arg(short, long, value_name = "OUT.kane")]
        out: Option<PathBuf>,
    },
    /// Linearize about an operating point and report the eigenvalues.
    Lin {
        /// The `.kane` file.
        file: PathBuf,
        /// The operating point.
        #[command(flatten)]
        point: Point,
        /// Keep only these independent states (comma-separated) in the reduced system.
        #[arg(long, value_delimiter = ',')]
        states: Option<Vec<String>>,
    },
}

/// Where to evaluate: parameter values and a state.
#[derive(Args, Debug)]
pub struct Point {
    /// Set a constant, coordinate, speed or input: `NAME=VALUE` (repeatable).
    /// Unset coordinates and speeds are 0; unset constants take their defaults.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// A TOML file of `name = value` pairs, applied before `--set`.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

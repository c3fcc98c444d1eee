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
    /// Integrate the model from its file (no Rust toolchain needed) and write
    /// states.csv, summary.json and figures into a run folder.
    Simulate(Simulate),
}

/// `kane simulate`'s options.
#[derive(Args, Debug)]
pub struct Simulate {
    /// The `.kane` file.
    pub file: PathBuf,
    /// The starting state and the parameters (`--json` prints the summary
    /// as JSON on stdout).
    #[command(flatten)]
    pub point: Point,
    /// The end time, s.
    #[arg(long, value_name = "T")]
    pub until: f64,
    /// The integrator.
    #[arg(long, value_enum, default_value_t = Method::Dopri5)]
    pub method: Method,
    /// RK4's step, s (default: the sampling interval, at most `T`/1000).
    #[arg(long, value_name = "H")]
    pub step: Option<f64>,
    /// The relative tolerance of Dormand-Prince and Radau.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// The absolute tolerance of Dormand-Prince and Radau.
    #[arg(long, default_value_t = 1e-10)]
    pub atol: f64,
    /// Write a row every DT seconds (default `T`/500), not at every step.
    #[arg(long, value_name = "DT")]
    pub sample_every: Option<f64>,
    /// Stop when a coordinate, speed, multiplier or scalar output crosses a
    /// value: `NAME<VALUE` (falls below) or `NAME>VALUE` (rises above).
    /// Repeatable; the first to happen stops the run.
    #[arg(long, value_name = "NAME<VALUE")]
    pub stop_when: Vec<String>,
    /// Project onto the constraints after each step to this tolerance
    /// (models with constraints only).
    #[arg(long, value_name = "TOL", default_value_t = 1e-10)]
    pub project: f64,
    /// Fail the run when a constraint residual exceeds this after projection.
    #[arg(long, value_name = "LIMIT", default_value_t = 1e-6)]
    pub max_residual: f64,
    /// Fail the run after this many accepted steps: a model that needs
    /// vanishing steps (a stiff one) ends with a message, not a hang.
    #[arg(long, value_name = "N", default_value_t = 1_000_000)]
    pub max_steps: usize,
    /// The run folder (default `./MODEL-run`, MODEL the file's stem).
    #[arg(short, long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// An integrator of `kane simulate`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), adaptive.
    Dopri5,
    /// Radau IIA of order 5, implicit and adaptive: for stiff models.
    Radau5,
    /// Classical Runge-Kutta of order 4, fixed step.
    Rk4,
}

impl Method {
    /// Its name in the summary.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Radau5 => "radau5",
            Method::Rk4 => "rk4",
        }
    }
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

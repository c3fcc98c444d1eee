//! `knee compare RUN...`: runs written by `knee simulate` overlaid, one
//! figure per quantity, with each run's published reference values.

use std::path::PathBuf;

use clap::Args;
use knee_models::extension::compare::compare;

use super::CliError;

/// Options of `knee compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The runs' folders (each with `timeseries.csv` and `summary.json`).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Where to write the figures.
    #[arg(long, default_value = "compare-out")]
    out: PathBuf,
}

/// Draws the comparison.
pub fn run(a: CompareArgs) -> Result<(), CliError> {
    let written = compare(&a.runs, &a.out)?;
    say!(
        "{} figures (PNG and SVG) in {}: {}",
        written.len(),
        a.out.display(),
        written.join(", ")
    );
    Ok(())
}

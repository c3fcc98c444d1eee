//! `knee simulate`: run a knee model from its parameter files and write
//! its results to a folder.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use knee_models::extension::Knee;
use knee_models::extension::output::{SUMMARY_FILE, simulate};
use knee_models::report::TIMESERIES_FILE;

use super::CliError;
use super::args::KneeFiles;

/// The models that can be run.
#[derive(Debug, Subcommand)]
pub enum SimulateCommand {
    /// The seed's Model 1: seated, the leg hanging at 90°, the quadriceps extend it to 0°.
    Extension(ExtensionArgs),
}

/// Options of `knee simulate extension`.
#[derive(Debug, Args)]
pub struct ExtensionArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// Where to write the results.
    #[arg(long, default_value = "extension-out")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs a `simulate` subcommand.
pub fn run(cmd: SimulateCommand) -> Result<(), CliError> {
    let SimulateCommand::Extension(a) = cmd;
    let knee = Knee::load(&a.files.files()?)?;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} extension [{bar:40}] {percent:>3}% {elapsed_precise} {msg}")
            .map_err(|e| CliError(e.to_string()))?
            .progress_chars("=> "),
    );
    bar.set_message("finding the start");
    let summary = simulate(&knee, &a.out, |done| {
        bar.set_message("");
        bar.set_position((1000.0 * done) as u64);
    })?;
    bar.finish_and_clear();
    say!(
        "{}: {} samples in {}, summary in {}",
        summary.design,
        summary.samples,
        a.out.join(TIMESERIES_FILE).display(),
        a.out.join(SUMMARY_FILE).display()
    );
    match summary.failure {
        None => {
            say!(
                "completed: mean |flexion error| {:.3}°, max {:.3}°; {:.3} s wall, {} right-hand sides of {:.1} µs",
                summary.mean_abs_flexion_error_deg,
                summary.max_abs_flexion_error_deg,
                summary.wall_time_s,
                summary.rhs_evaluations.unwrap_or(0),
                summary.time_per_rhs_us.unwrap_or(f64::NAN)
            );
            Ok(())
        }
        Some(why) => Err(CliError(format!(
            "the run failed: {why}; what it wrote up to then is in {}",
            a.out.display()
        ))),
    }
}

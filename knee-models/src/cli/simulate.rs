//! `knee simulate`: run a knee model from its parameter files and write
//! its results to a folder.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use knee_models::extension::budget;
use knee_models::extension::output::{SUMMARY_FILE, simulate};
use knee_models::extension::{Files, Knee};
use knee_models::params::simulation::Activity;
use knee_models::report::TIMESERIES_FILE;

use super::CliError;
use super::args::KneeFiles;

/// The models that can be run.
#[derive(Debug, Subcommand)]
pub enum SimulateCommand {
    /// The seed's Model 1: seated, the leg hanging at 90°, the quadriceps extend it to 0°.
    Extension(RunArgs),
    /// The seed's Model 2: standing, the weight-bearing deep knee bend from 5° to 140°.
    Dkb(RunArgs),
}

/// Options of `knee simulate ACTIVITY`.
#[derive(Debug, Args)]
pub struct RunArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// Where to write the results [default: extension-out or dkb-out].
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Makes a first Ctrl-C end the run cleanly at its next step (its rows
/// kept, its folder put in place, marked interrupted), and a second end the
/// program at once, as Ctrl-C would without this.
fn stop_on_ctrl_c() -> Result<(), CliError> {
    use signal_hook::consts::SIGINT;
    let flag = knee_models::interrupt::flag();
    // The exit must be registered first: it acts on the flag as the
    // signal finds it, set only by an earlier Ctrl-C.
    signal_hook::flag::register_conditional_shutdown(SIGINT, INTERRUPTED_EXIT.into(), flag.clone())
        .and_then(|_| signal_hook::flag::register(SIGINT, flag))
        .map_err(|e| CliError(format!("cannot handle Ctrl-C: {e}")))?;
    Ok(())
}

/// The exit status of an interrupted command, as a shell reports a
/// command that SIGINT ended (128 + 2).
pub const INTERRUPTED_EXIT: u8 = 130;

/// Runs a `simulate` subcommand.
pub fn run(cmd: SimulateCommand) -> Result<(), CliError> {
    let (a, name, activity, defaults) = match cmd {
        SimulateCommand::Extension(a) => (a, "extension", Activity::Extension, Files::extension_defaults()),
        SimulateCommand::Dkb(a) => (a, "dkb", Activity::DeepKneeBend, Files::bend_defaults()),
    };
    let knee = Knee::load(&a.files.files_of(defaults)?)?;
    knee.require(activity)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(format!("{name}-out")));
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {} [{{bar:40}}] {{percent:>3}}% {{elapsed_precise}} {{msg}}",
            name
        ))
        .map_err(|e| CliError(e.to_string()))?
        .progress_chars("=> "),
    );
    bar.set_message("finding the start");
    stop_on_ctrl_c()?;
    let searching = bar.clone();
    let summary = budget::reporting(
        move |p| {
            searching.set_message(format!(
                "finding the start: {} iterations, {:.0} s, best residual {:.1e}",
                p.iterations, p.seconds, p.best_residual
            ))
        },
        || {
            simulate(&knee, &out, |done| {
                bar.set_message("");
                bar.set_position((1000.0 * done) as u64);
            })
        },
    )?;
    bar.finish_and_clear();
    if summary.interrupted {
        return Err(CliError(format!(
            "interrupted: {} samples kept in {}, summary in {}",
            summary.samples,
            out.join(TIMESERIES_FILE).display(),
            out.join(SUMMARY_FILE).display()
        )));
    }
    say!(
        "{}: {} samples in {}, summary in {}",
        summary.design,
        summary.samples,
        out.join(TIMESERIES_FILE).display(),
        out.join(SUMMARY_FILE).display()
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
            out.display()
        ))),
    }
}

//! `knee calibrate`: tunes the tissue file's reference strains inside the
//! calibration file's ranges against its targets, prints how far each
//! target is met, and with `--write` writes the best strains into the
//! tissue file (comments kept).

use std::path::PathBuf;

use clap::Args;
use knee_models::extension::Knee;
use knee_models::extension::calibrate::{Calibration, Evaluation, write_shifts};
use knee_models::params::calibration::CalibrationFile;
use knee_models::params::{load, shipped};

use super::CliError;
use super::args::KneeFiles;

/// Options of `knee calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// The calibration file: parameters with their ranges, and targets.
    #[arg(long, default_value_os_t = shipped::root().join("calibration/extension.toml"))]
    calibration: PathBuf,
    /// Write the best strains into the tissue file.
    #[arg(long)]
    write: bool,
}

/// Runs the search and reports it.
pub fn run(a: CalibrateArgs) -> Result<(), CliError> {
    let files = a.files.files()?;
    let knee = Knee::load(&files)?;
    let path = a.calibration;
    let file: CalibrationFile = load(&path)?;
    let mut best = f64::INFINITY;
    let mut count = 0usize;
    let calibration = Calibration::new(&knee, &file, &path.display().to_string())?.on_evaluation(|e| {
        count += 1;
        if e.cost < best {
            best = e.cost;
            say!(
                "[{count:4}] cost {:10.4}, {} flexions reached, shifts {}",
                e.cost,
                e.reached,
                e.shifts
                    .iter()
                    .map(|s| format!("{s:+.4}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    });
    let names: Vec<String> = calibration.names().iter().map(|n| (*n).to_owned()).collect();
    let start = calibration.evaluate(&vec![0.0; names.len()])?;
    let (found, log) = calibration.run()?;
    say!("{} sweeps", log.len());
    report(&file, &names, "the tissue file as it is", &start);
    report(&file, &names, "the best found", &found);
    if a.write {
        let shifts: Vec<(String, f64)> = file
            .parameter
            .iter()
            .zip(&found.shifts)
            .flat_map(|(p, s)| p.bundles.iter().map(move |b| (b.clone(), *s)))
            .collect();
        write_shifts(&files.tissues, &shifts)?;
        say!("written to {}", shipped::shown(&files.tissues));
    }
    Ok(())
}

/// Prints an evaluation: each parameter's shift, each target's value against its range.
fn report(file: &CalibrationFile, names: &[String], what: &str, e: &Evaluation) {
    say!("\n{what}: cost {:.4}, {} flexions reached", e.cost, e.reached);
    for (n, s) in names.iter().zip(&e.shifts) {
        say!("  {n:<12} shift {s:+.4}");
    }
    for (t, v) in file.target.iter().zip(&e.values) {
        let (shown, mark) = match v {
            Some(v) if (t.range[0]..=t.range[1]).contains(v) => (format!("{v:9.3}"), "met"),
            Some(v) => (format!("{v:9.3}"), "MISSED"),
            None => ("        -".to_owned(), "not reached"),
        };
        say!("  {:<46} {shown}  in [{}, {}]  {mark}", t.name, t.range[0], t.range[1]);
    }
}

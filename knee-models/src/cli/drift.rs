//! `knee drift`: how far the seed's velocity-level contacts drift from the
//! surfaces, against the projected gap contacts, over the start of the
//! extension run.

use std::path::PathBuf;

use clap::Args;
use knee_models::extension::Knee;
use knee_models::extension::drift::{ContactForm, Drift, Stepping, measure};
use knee_models::extension::run::start;
use knee_models::extension::stepper::adaptive_method;
use knee_models::params::write::replace_file;

use super::CliError;
use super::args::{KneeFiles, positive};

/// The most fixed steps a run may take (the seed's 0.5 s at 1e-4 s is
/// 5,000), so that a mistyped step fails at once rather than never ends.
const MAX_STEPS: f64 = 1e6;

/// Options of `knee drift`.
#[derive(Debug, Args)]
pub struct DriftArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// Fixed RK4 steps to run at, s, comma-separated (the seed's is 1e-4).
    #[arg(long, value_delimiter = ',', default_value = "1e-4", value_parser = positive)]
    step: Vec<f64>,
    /// How long to run from the start, s (at most the simulation file's `max_time`).
    #[arg(long, default_value_t = 0.5, value_parser = positive)]
    until: f64,
    /// Also write the measurements to this JSON file.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Runs `knee drift`: both contact forms at each RK4 step and adaptively.
pub fn run(a: DriftArgs) -> Result<(), CliError> {
    if let Some(bad) = a.step.iter().find(|h| a.until / **h > MAX_STEPS) {
        return Err(CliError(format!(
            "--step {bad:e} takes {:.2e} steps to --until {} s, more than {MAX_STEPS:e}",
            a.until / bad,
            a.until
        )));
    }
    let knee = Knee::load(&a.files.files()?)?;
    let max_time = knee.simulation.integrator.max_time;
    if a.until > max_time {
        return Err(CliError(format!(
            "--until {:e} s is beyond the simulation file's max_time, {max_time} s",
            a.until
        )));
    }
    let start = start(&knee)?;
    let steppings = a
        .step
        .iter()
        .map(|&step| Stepping::Rk4 { step })
        .chain([Stepping::Adaptive {
            integrator: adaptive_method(&knee.simulation.integrator),
        }]);
    let mut runs = Vec::new();
    say!(
        "{:<24} {:<12} {:>7} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>7} {:>7}",
        "model",
        "integrator",
        "t (s)",
        "flex (°)",
        "TF med (m)",
        "TF lat (m)",
        "PF med (m)",
        "PF lat (m)",
        "ML (m)",
        "vel (m/s)",
        "steps",
        "wall s"
    );
    for stepping in steppings {
        for form in ContactForm::ALL {
            let d = measure(&knee, &start, form, stepping, a.until)?;
            print_row(&d);
            runs.push(d);
        }
    }
    if let Some(path) = &a.json {
        let text = serde_json::to_string_pretty(&runs)?;
        replace_file(path, &(text + "\n")).map_err(|e| CliError(format!("{}: {e}", path.display())))?;
        say!("written to {}", path.display());
    }
    Ok(())
}

/// One run's line of the table: the largest |gap| of each contact, the
/// mediolateral residual and the model's own largest velocity residual.
fn print_row(d: &Drift) {
    let integrator = match d.stepping {
        Stepping::Rk4 { step } => format!("rk4 {step:e}"),
        Stepping::Adaptive { integrator } => integrator.name().to_owned(),
    };
    let [tm, tl, pm, pl] = d.gap;
    say!(
        "{:<24} {:<12} {:>7.4} {:>8.2} {tm:>10.2e} {tl:>10.2e} {pm:>10.2e} {pl:>10.2e} {:>10.2e} {:>10.2e} {:>7} {:>7.2}",
        d.form.model(),
        integrator,
        d.t,
        d.flexion_deg,
        d.ml,
        d.velocity,
        d.steps,
        d.wall_time_s
    );
    if let Some(why) = &d.failure {
        say!("    stopped early: {why}");
    }
}

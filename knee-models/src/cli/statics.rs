//! `knee statics`: the leg's rest states across flexion, as a table.

use std::path::PathBuf;

use clap::Args;
use knee_models::extension::Knee;
use knee_models::extension::statics::{STATICS_FILE, flexions, sweep};
use knee_models::extension::{Contacts, run::contacts};
use knee_models::model::extension::State;

use super::CliError;
use super::args::{KneeFiles, flexion_deg, positive};

/// The most rows a sweep may have: each is a rest search of its own, so a
/// mistyped step would otherwise run for days or exhaust memory.
const MAX_ROWS: f64 = 10_000.0;

/// Options of `knee statics`.
#[derive(Debug, Args)]
pub struct StaticsArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// The first flexion, degrees (default: the activity's start).
    #[arg(long, allow_hyphen_values = true, value_parser = flexion_deg)]
    from: Option<f64>,
    /// The last flexion, degrees (default: the activity's end).
    #[arg(long, allow_hyphen_values = true, value_parser = flexion_deg)]
    to: Option<f64>,
    /// The flexion step, degrees.
    #[arg(long, default_value_t = 5.0, value_parser = positive)]
    step: f64,
    /// Where to write `statics.csv`.
    #[arg(long, default_value = "statics-out")]
    out: PathBuf,
}

/// Sweeps the rest states, printing a line per flexion.
pub fn run(a: StaticsArgs) -> Result<(), CliError> {
    let knee = Knee::load(&a.files.files()?)?;
    let activity = &knee.simulation.activity;
    let (from, to) = (
        a.from.unwrap_or(activity.start_flexion_deg),
        a.to.unwrap_or(activity.end_flexion_deg),
    );
    let rows = (to - from).abs() / a.step;
    if rows > MAX_ROWS {
        return Err(CliError(format!(
            "--step {:e}° gives {rows:.2e} rows from {from}° to {to}°, more than {MAX_ROWS}",
            a.step
        )));
    }
    let angles = flexions(from, to, a.step).expect("--step is positive and finite, the ends finite");
    say!("flexion  Q_T (N)  rotation  adduction  AP med/lat (mm)  TF med/lat (N)  PF med/lat (N)");
    let result = sweep(&knee, &angles, &a.out, |deg, s| {
        let st = State::from_array(&s.x);
        let c = s.sample(&knee).map(|smp| contacts(&knee, &smp));
        if let Ok(Contacts { tf, pf, tf_points, .. }) = c {
            say!(
                "{deg:6.1}° {:8.1} {:8.1}° {:9.1}° {:7.1} {:6.1} {:8.0} {:6.0} {:8.0} {:6.0}",
                s.drive[0],
                st.rotation.to_degrees(),
                st.adduction.to_degrees(),
                1e3 * tf_points[0][0],
                1e3 * tf_points[1][0],
                tf[0],
                tf[1],
                pf[0],
                pf[1],
            );
        }
    });
    let path = a.out.join(STATICS_FILE);
    match result {
        Ok(states) => {
            say!("{} rest states in {}", states.len(), path.display());
            Ok(())
        }
        Err(e) => Err(CliError(format!("{e} (the rows before it are in {})", path.display()))),
    }
}

//! `knee statics`: the leg's rest states across flexion, as a table.

use std::path::PathBuf;

use clap::Args;
use knee_models::extension::Knee;
use knee_models::extension::statics::{STATICS_FILE, sweep};
use knee_models::extension::{Contacts, run::contacts};
use knee_models::model::extension::State;

use super::CliError;
use super::args::{KneeFiles, SweepArgs};

/// Options of `knee statics`.
#[derive(Debug, Args)]
pub struct StaticsArgs {
    #[command(flatten)]
    files: KneeFiles,
    #[command(flatten)]
    sweep: SweepArgs,
    /// Where to write `statics.csv`.
    #[arg(long, default_value = "statics-out")]
    out: PathBuf,
}

/// Sweeps the rest states, printing a line per flexion.
pub fn run(a: StaticsArgs) -> Result<(), CliError> {
    let knee = Knee::load(&a.files.files()?)?;
    let angles = a.sweep.flexions(&knee.simulation.activity)?;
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

//! `knee preload`: the ligament-group preloads that hold the tibia at the
//! start of the extension run, printed and optionally written into the
//! tissue file.

use clap::Args;
use knee_models::extension::Knee;
use knee_models::extension::preload::{GROUPS, preloads, write};
use knee_models::params::shipped;

use super::CliError;
use super::args::KneeFiles;

/// The residual (N and N m together) below which a start needs no preloads.
const RESIDUAL_HELD: f64 = 1e-3;

/// Options of `knee preload`.
#[derive(Debug, Args)]
pub struct PreloadArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// Write the preloads into the tissue file's `[preload]` table.
    #[arg(long)]
    write: bool,
}

/// Solves, prints and (with `--write`) writes the preloads.
pub fn run(a: PreloadArgs) -> Result<(), CliError> {
    let files = a.files.files()?;
    let knee = Knee::load(&files)?;
    let solution = preloads(&knee)?;
    say!(
        "preloads at {:.1}° flexion, {}, muscles off, patella held (N, as the model applies them):",
        knee.simulation.activity.start_flexion_deg,
        if knee.start_pose.is_some() {
            "the design's in vivo start pose"
        } else {
            "the run's first rest state"
        }
    );
    let ordered = GROUPS.iter().filter_map(|g| solution.preloads.get_key_value(*g));
    for (group, value) in ordered {
        let note = if solution.dropped.contains(group) {
            "  (dropped: would be negative or has nothing taut)"
        } else {
            ""
        };
        say!("  {group:<11} {value:10.3}{note}");
    }
    say!(
        "equilibrium residual left: {:.4} (N and N m together)",
        solution.residual
    );
    let all_dropped = solution.preloads.keys().all(|g| solution.dropped.contains(g));
    if all_dropped && solution.residual > RESIDUAL_HELD {
        return Err(CliError(format!(
            "every ligament group was dropped and {:.1} (N and N m) of the start's equilibrium is \
             left: no preloads hold this start pose{}",
            solution.residual,
            if a.write {
                "; the tissue file is not written"
            } else {
                ""
            }
        )));
    }
    if a.write {
        write(&files.tissues, &knee.tissue_file, &solution)?;
        say!("written to {}", shipped::shown(&files.tissues));
    }
    Ok(())
}

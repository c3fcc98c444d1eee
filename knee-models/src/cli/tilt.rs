//! `knee tilt`: the patella's tilt-moment budget along the deep knee bend,
//! one row every few degrees, to find what the eq 1.26 stabiliser answers.

use clap::Args;
use knee_models::bend::tilt::{ENTRIES, tilt_budget};
use knee_models::extension::flexion_control::{VL, VM};
use knee_models::extension::run::{run as bend, start};
use knee_models::extension::{Files, Knee};
use knee_models::model::State;
use knee_models::params::simulation::Activity;

use super::CliError;
use super::args::{KneeFiles, positive};

/// Options of `knee tilt`.
#[derive(Debug, Args)]
pub struct TiltArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// A row every this many degrees of flexion.
    #[arg(long, default_value_t = 5.0, value_parser = positive)]
    every: f64,
}

/// Runs the bend and prints the budget in N mm per body weight, with the
/// patella's tilt and the VL and VM factors the stabiliser has set.
pub fn run(a: TiltArgs) -> Result<(), CliError> {
    let knee = Knee::load(&a.files.files_of(Files::bend_defaults())?)?;
    knee.require(Activity::DeepKneeBend)?;
    let rest = start(&knee)?;
    // N m -> N mm per body weight, the size of these moments.
    let scale = 1e3 / knee.body_weight();
    say!(
        "N mm/BW; flexion   tilt    VL    VM {} {:>6}",
        ENTRIES.map(|e| format!("{e:>6}")).join(" "),
        "sum"
    );
    let mut next = f64::NEG_INFINITY;
    let ran = bend(&knee, &rest, |s| {
        let st = State::from_array(&s.x);
        let deg = st.flexion.to_degrees();
        if deg < next {
            return;
        }
        next = deg + a.every;
        let b = tilt_budget(&knee, s);
        let cells: Vec<String> = b.moments.iter().map(|m| format!("{:6.2}", m * scale)).collect();
        say!(
            "{deg:15.1}° {:5.2}° {:5.2} {:5.2} {} {:6.2}",
            st.patella_tilt.to_degrees(),
            s.r[VL],
            s.r[VM],
            cells.join(" "),
            b.sum() * scale
        );
    });
    ran.map(|_| ())
        .map_err(|e| CliError(format!("the bend stopped: {e} (the rows before it are printed)")))
}

//! `knee moments`: the tibia's moment budget at the rest states of a sweep,
//! about the flexion axis or its long axis, with `--stiffness` each group's
//! torsional stiffness instead.

use clap::{Args, ValueEnum};
use knee_models::extension::Knee;
use knee_models::extension::moments::{Axis, GROUPS, budget};
use knee_models::extension::pose::{assemble, settle_patella};
use knee_models::extension::run::LegSample;
use knee_models::extension::statics::{StaticsError, walk};
use knee_models::model::extension as g;
use knee_models::params::simulation::Activity;

use super::CliError;
use super::args::{KneeFiles, SweepArgs};

/// The axes on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum AxisArg {
    /// The femur's flexion axis; positive extends the knee.
    Flexion,
    /// The tibia's long axis; positive turns it internally.
    Axial,
}

/// Options of `knee moments`.
#[derive(Debug, Args)]
pub struct MomentsArgs {
    #[command(flatten)]
    files: KneeFiles,
    /// The axis.
    #[arg(long, value_enum, default_value = "flexion")]
    axis: AxisArg,
    #[command(flatten)]
    sweep: SweepArgs,
    /// Each group's stiffness (N m per degree of the tibia's rotation, the
    /// contact forces held) instead of its moment; about the long axis only.
    #[arg(long)]
    stiffness: bool,
}

/// Prints one row per rest state.
pub fn run(a: MomentsArgs) -> Result<(), CliError> {
    let knee = Knee::load(&a.files.files()?)?;
    knee.require(Activity::Extension)?;
    let angles = a.sweep.flexions(&knee.simulation.activity)?;
    let axis = match a.axis {
        AxisArg::Flexion => Axis::Flexion,
        AxisArg::Axial => Axis::Axial,
    };
    if a.stiffness && axis != Axis::Axial {
        return Err(CliError(
            "--stiffness is about the tibia's long axis: add --axis axial".into(),
        ));
    }
    let rotation = g::COORDINATES
        .iter()
        .position(|n| *n == "rotation")
        .ok_or_else(|| CliError("the model has no rotation coordinate".into()))?;
    let unit = if a.stiffness { "N m/deg" } else { "N m" };
    say!(
        "{unit}; flexion rotation {} sum PT_arm_mm",
        GROUPS.map(|g| format!("{g:>6}")).join(" ")
    );
    let swept = walk(&knee, &angles, |deg, s, _| {
        let fail = |e: String| StaticsError::NoRest {
            flexion_deg: deg,
            cause: Box::new(knee_models::extension::run::RunError::Failed {
                t: 0.0,
                flexion_deg: deg,
                cause: e,
                stats: None,
                state: s.x.to_vec(),
            }),
        };
        let sample = s.sample(&knee).map_err(|e| fail(e.to_string()))?;
        let at = budget(&knee, &sample, axis).map_err(|e| fail(e.to_string()))?;
        let mut shown = at.moments.clone();
        if a.stiffness {
            let turned = |delta: f64| {
                let mut x = s.x;
                x[rotation] += delta.to_radians();
                assemble(&knee, 0.0, &mut x).map_err(|e| fail(e.to_string()))?;
                settle_patella(&knee, &mut x, &s.drive, 1e-9).map_err(|e| fail(e.to_string()))?;
                budget(&knee, &LegSample { x, ..sample }, axis).map_err(|e| fail(e.to_string()))
            };
            let (plus, minus) = (turned(1.0)?, turned(-1.0)?);
            for (k, v) in shown.iter_mut() {
                *v = (plus.moments[k] - minus.moments[k]) / 2.0;
            }
        }
        let cells: Vec<String> = GROUPS.iter().map(|k| format!("{:6.2}", shown[k])).collect();
        // A moment arm about the long axis would mean nothing.
        let arm = match axis {
            Axis::Flexion => format!("{:6.1}", 1e3 * at.patellar_ligament_arm()),
            Axis::Axial => "     -".to_owned(),
        };
        say!(
            "{deg:6.1}° {:7.1}° {} {:6.2} {arm}",
            s.x[rotation].to_degrees(),
            cells.join(" "),
            shown.values().sum::<f64>(),
        );
        Ok(())
    });
    swept
        .map(|_| ())
        .map_err(|e| CliError(format!("the sweep stopped: {e} (the rows before it are printed)")))
}

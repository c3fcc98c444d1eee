//! Shared argument types.

use clap::Args;
use std::path::{Path, PathBuf};

use knee_models::extension::Files;
use knee_models::extension::statics::{FlexionsError, flexions};
use knee_models::mesh::Placement;
use knee_models::params::shipped;
use knee_models::params::simulation::{ActivitySettings, FLEXION_RANGE_DEG};

use super::CliError;

/// A knee flexion, degrees, inside the range a motion may span.
pub fn flexion_deg(s: &str) -> Result<f64, String> {
    let [lo, hi] = FLEXION_RANGE_DEG;
    let v = number(s)?;
    if !(lo..=hi).contains(&v) {
        return Err(format!("{}° is outside {lo}° to {hi}°", s.trim()));
    }
    Ok(v)
}

/// The flexions of a sweep of rest states (`knee statics`, `knee moments`).
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The first flexion, degrees (default: the activity's start).
    #[arg(long, allow_hyphen_values = true, value_parser = flexion_deg)]
    from: Option<f64>,
    /// The last flexion, degrees (default: the activity's end).
    #[arg(long, allow_hyphen_values = true, value_parser = flexion_deg)]
    to: Option<f64>,
    /// The flexion step, degrees.
    #[arg(long, default_value_t = 5.0, value_parser = positive)]
    step: f64,
}

impl SweepArgs {
    /// The flexions asked for, the activity's ends where none are given.
    pub fn flexions(&self, activity: &ActivitySettings) -> Result<Vec<f64>, CliError> {
        let (from, to) = (
            self.from.unwrap_or(activity.start_flexion_deg),
            self.to.unwrap_or(activity.end_flexion_deg),
        );
        flexions(from, to, self.step).map_err(|e| match e {
            FlexionsError::TooMany { .. } => CliError(format!("--step: {e}")),
            FlexionsError::NotFinite { .. } => CliError(format!("--from, --to, --step: {e}")),
        })
    }
}

/// A positive finite number.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v <= 0.0 {
        return Err(format!("{} is not positive", s.trim()));
    }
    Ok(v)
}

/// Three comma-separated numbers.
pub fn vec3(s: &str) -> Result<[f64; 3], String> {
    let v = numbers(s)?;
    v.try_into()
        .map_err(|v: Vec<f64>| format!("expected 3 comma-separated numbers, found {}", v.len()))
}

/// Two comma-separated numbers, the first not above the second.
pub fn range(s: &str) -> Result<[f64; 2], String> {
    let v = numbers(s)?;
    let r: [f64; 2] = v
        .try_into()
        .map_err(|v: Vec<f64>| format!("expected MIN,MAX (2 numbers), found {}", v.len()))?;
    if r[0] > r[1] {
        return Err(format!("MIN {} is above MAX {}", r[0], r[1]));
    }
    Ok(r)
}

fn numbers(s: &str) -> Result<Vec<f64>, String> {
    s.split(',').map(number).collect()
}

fn number(s: &str) -> Result<f64, String> {
    let s = s.trim();
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not a finite number"))
}

/// Where the mesh sits in the body frame: `p_body = R p_mesh + t`.
#[derive(Debug, Clone, Args)]
pub struct PlacementArgs {
    /// Body-fixed X-Y-Z rotation of the mesh, degrees (`0,180,0` for the DM implant meshes).
    #[arg(long, value_name = "RX,RY,RZ", value_parser = vec3, allow_hyphen_values = true)]
    pub rotate_deg: Option<[f64; 3]>,
    /// Translation after the rotation, metres.
    #[arg(long, value_name = "X,Y,Z", value_parser = vec3, allow_hyphen_values = true)]
    pub translate: Option<[f64; 3]>,
}

impl PlacementArgs {
    /// The placement, with `base` for what was not given.
    pub fn placement(&self, base: Placement) -> Placement {
        Placement {
            rotation_deg: self.rotate_deg.unwrap_or(base.rotation_deg),
            translation: self.translate.unwrap_or(base.translation),
        }
    }
}

/// The parameter files of a knee run; each defaults to the shipped normal
/// knee's files of the command's activity.
#[derive(Debug, Clone, Args)]
pub struct KneeFiles {
    /// The subject file.
    #[arg(long, default_value_os_t = Files::extension_defaults().subject)]
    subject: PathBuf,
    /// The design: a shipped name (normal, medial_pivot, nkii_cpe, ...) or a geometry file.
    #[arg(long, default_value = "normal")]
    implant: String,
    /// The tissue file.
    #[arg(long, default_value_os_t = Files::extension_defaults().tissues)]
    tissues: PathBuf,
    /// The controller file [default: the activity's, data/controller/extension.toml or deep_knee_bend.toml].
    #[arg(long)]
    controller: Option<PathBuf>,
    /// The simulation file, activity and integrator [default: the activity's, data/simulation/extension.toml or deep_knee_bend.toml].
    #[arg(long)]
    simulation: Option<PathBuf>,
}

impl KneeFiles {
    /// The files named, the seated extension's where none is; an
    /// `--implant` name that is no shipped design is an error listing those
    /// that are.
    pub fn files(&self) -> Result<Files, CliError> {
        self.files_of(Files::extension_defaults())
    }

    /// The files named, `defaults`' controller and simulation where none is.
    pub fn files_of(&self, defaults: Files) -> Result<Files, CliError> {
        let implant = Files::implant_path(&self.implant);
        if implant != Path::new(&self.implant) && !shipped::exists(&implant) {
            return Err(CliError(format!(
                "--implant `{}` is not a shipped design ({}) nor a geometry file's path",
                self.implant,
                Files::shipped_designs().join(", ")
            )));
        }
        Ok(Files {
            subject: self.subject.clone(),
            tissues: self.tissues.clone(),
            controller: self.controller.clone().unwrap_or(defaults.controller),
            simulation: self.simulation.clone().unwrap_or(defaults.simulation),
            implant,
        })
    }
}

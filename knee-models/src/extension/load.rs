//! A knee ready to run: its files read ([`Knee::read`]), its start pose
//! placed where its design gives one, and its slack lengths set where the
//! tissue file measures its strains.

use super::setup::{Files, Knee, SetupError};
use super::start_pose::place;
use crate::geometry::GeometryFile;
use crate::params::simulation::Activity;
use crate::params::tissues::StrainPose;
use crate::params::{KeyPath, shipped};

impl Knee {
    /// Loads and checks every file of `files` and assembles the knee. A
    /// bend starts from the design's `[design.bend] start_flexion_deg` if it
    /// gives one. With
    /// `strain_pose = "start"` (in the bend the design's `[design.bend]`,
    /// else the tissue file's) the slack lengths are set where the activity
    /// starts: the
    /// extension's at the design's in vivo start pose (placed by the
    /// geometry alone), the bend's at its standing rest
    /// ([`crate::bend::slack`]).
    pub fn load(files: &Files) -> Result<Knee, SetupError> {
        Knee::load_with(files, GeometryFile::load(&files.implant)?)
    }

    /// [`Knee::load`] with the geometry `implant` in place of the file
    /// `files.implant` names: a design built in memory, as `knee implant
    /// balance` tries its placements.
    pub fn load_with(files: &Files, implant: GeometryFile) -> Result<Knee, SetupError> {
        let mut knee = Knee::read(files, implant)?;
        let design = knee.implant.raw.design.as_ref();
        if let (Activity::DeepKneeBend, Some(bend)) = (knee.activity(), design.and_then(|d| d.bend.clone())) {
            if let Some(pose) = bend.strain_pose {
                knee.tissue_file.strain_pose = pose;
            }
            if let Some(start) = bend.start_flexion_deg {
                let end = knee.simulation.activity.end_flexion_deg;
                if start >= end {
                    let key = KeyPath::root().key("design").key("bend").key("start_flexion_deg");
                    return Err(knee
                        .implant
                        .invalid(key, format!("{start}° is not below the bend's end, {end}°"))
                        .into());
                }
                knee.simulation.activity.start_flexion_deg = start;
            }
        }
        let fail = |message: String| SetupError::StartPose {
            file: shipped::shown(&files.implant),
            message,
        };
        // The in vivo pose is the extension's start; the bend starts standing.
        let pose = match knee.activity() {
            Activity::Extension => knee.implant.raw.design.as_ref().and_then(|d| d.extension_start.clone()),
            Activity::DeepKneeBend => None,
        };
        let x = match &pose {
            Some(p) => Some(place(&knee, p).map_err(|e| fail(format!("cannot be placed: {e}")))?),
            None => None,
        };
        knee.start_pose = x;
        if let Some(rest) = crate::bend::slack::stand(&mut knee)? {
            // Its slack lengths are set there already when it measures its strains at the start.
            knee.start_pose = Some(rest.x);
            return Ok(knee);
        }
        if knee.tissue_file.strain_pose == StrainPose::Start {
            if knee.start_pose.is_none() {
                return Err(fail(format!(
                    "is missing ([design.extension_start]), and {} measures its strains there",
                    shipped::shown(&files.tissues)
                )));
            }
            knee.tissues = knee
                .build_tissues(&knee.tissue_file)
                .map_err(|error| SetupError::Tissues {
                    file: shipped::shown(&files.tissues),
                    error,
                })?;
        }
        Ok(knee)
    }
}

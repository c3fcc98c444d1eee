//! The seed's ligament preloads (eqs 1.33-1.35) for a knee at the start of
//! its extension run, and their writing into the tissue file.
//!
//! The tibia is placed at its initial position, the design's in vivo start
//! pose where its file gives one (as the seed placed its tibia at the
//! fluoroscopic pose), otherwise the run's first rest state; the patella is
//! held fixed, all the tibia's speeds zero, and the six group preloads (PCL,
//! ACL, MCL, LCL, medial and lateral patellar ligament) are found that, with
//! the ligaments' spring forces, hold it against gravity without the contact
//! forces: the seed's "keep the tibia from falling off the femur". The leg
//! is passive for this (no quadriceps drive, no hamstring co-contraction):
//! a preload is a property of the ligaments, and with the muscles pulling
//! the tibia into the femur only the contacts, never a ligament, could hold
//! it. The solve itself is [`solve_preloads`].

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Vector3};

use super::leg::drive_array;
use super::run::{RunError, start};
use super::setup::{Knee, SetupError};
use crate::params::write::{edit_toml, set_number};
use crate::params::{Body, TissueFile};
use crate::tissue::{BuildError, PreloadError, PreloadSolution, solve_preloads};

/// The groups the seed solves for, in its order.
pub const GROUPS: [&str; 6] = ["PCL", "ACL", "MCL", "LCL", "PT_medial", "PT_lateral"];

/// Why the preloads were not found or not written.
#[derive(Debug, thiserror::Error)]
pub enum PreloadRunError {
    /// No starting pose.
    #[error("no starting pose: {0}")]
    Start(#[from] RunError),
    /// The knee is not the extension's.
    #[error("{0}")]
    Setup(#[from] SetupError),
    /// The tissues do not build without their preloads.
    #[error("{0}")]
    Build(#[from] BuildError),
    /// The least-squares solve failed.
    #[error("{0}")]
    Solve(#[from] PreloadError),
    /// The tissue file could not be read, parsed or written.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// The preloads of `knee`'s ligament groups at the start of its run. Groups
/// the implant removes are not solved for.
pub fn preloads(knee: &Knee) -> Result<PreloadSolution, PreloadRunError> {
    let x = match knee.start_pose {
        Some(x) => x,
        None => start(knee)?.x,
    };
    let passive = drive_array(0.0, &knee.controller.quadriceps.factors);
    let mut unloaded = knee.tissue_file.clone();
    unloaded.preload.values_mut().for_each(|v| *v = 0.0);
    unloaded.hamstrings.force_bw.iter_mut().for_each(|f| *f = 0.0);
    let set = knee.build_tissues(&unloaded)?;
    let p = knee.extension_params()?;
    let states = knee.equations.body_states(&knee.host, &x, &set.reference);
    let gravity = -p.g * Vector3::new(p.thigh_angle.sin(), p.thigh_angle.cos(), 0.0) * p.m_tibia;
    let tibia = states.get(Body::Tibia).pose;
    let centre = tibia * Point3::new(p.com_tibia_x, p.com_tibia_y, p.com_tibia_z);
    let weight = (gravity, centre.coords.cross(&gravity));
    let groups: Vec<&str> = GROUPS
        .iter()
        .copied()
        .filter(|g| knee.tissue_file.ligament.iter().any(|b| b.group == *g))
        .collect();
    Ok(solve_preloads(
        &set,
        &states,
        &super::leg::drive_of(&passive),
        Body::Tibia,
        &groups,
        weight,
    )?)
}

/// Writes `solution`'s preloads into the `[preload]` table of the tissue
/// file at `path` (whose contents are `tissues`), keeping its comments and
/// layout, in the file's own units: a preload in the file is multiplied on
/// load by its bundles' scale factor to the power
/// `stiffness_scale_exponent`, so the solved one is divided by it here.
pub fn write(path: &Path, tissues: &TissueFile, solution: &PreloadSolution) -> Result<(), PreloadRunError> {
    let fail = |message: String| PreloadRunError::File {
        path: path.to_path_buf(),
        message,
    };
    edit_toml(path, |doc| {
        let table = doc
            .get_mut("preload")
            .and_then(|t| t.as_table_like_mut())
            .ok_or("has no [preload] table")?;
        for (group, value) in &solution.preloads {
            let scale = tissues.ligament.iter().find(|b| &b.group == group).map_or(1.0, |b| {
                tissues.factor(None, &b.scale).powf(tissues.stiffness_scale_exponent)
            });
            // Rounded to 0.1 mN: far below any force the model resolves.
            let v = (value / scale * 1e4).round() / 1e4;
            match table.get_mut(group).and_then(|i| i.as_value_mut()) {
                Some(slot) => set_number(slot, v),
                None => {
                    table.insert(group, toml_edit::value(v));
                }
            }
        }
        Ok(())
    })
    .map_err(fail)
}

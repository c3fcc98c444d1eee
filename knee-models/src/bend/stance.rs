//! Where the other leg holds the femoral head mediolaterally.
//!
//! Two contacts fix the knee's adduction and the tibia stands on the
//! ground, so the femoral head's mediolateral position follows from the
//! leg's geometry and its loads; held anywhere else, the other leg would
//! push on it (at 20°, 5 mm off, with 0.08 BW, loading the lateral plateau
//! with four times the medial's force). It is held where the leg at rest at
//! the bend's first flexion needs no push: where the constraint's force is
//! zero.

use crate::extension::budget;
use crate::extension::pose::{Placement, PoseError, assemble, starting_guess};
use crate::extension::run::{RunError, Start, contacts, rest_at};
use crate::extension::setup::{Knee, SetupError};
use crate::model::{Equations, NO_LOADS, NU, constants, dkb, extension, split};

/// The femoral head's mediolateral position from the ankle, in N (the
/// third component of the output `hip`).
const HIP_ML: usize = dkb::output::hip + 2;

/// How small the other leg's push at the start is made, in body weights.
const PUSH_TOL_BW: f64 = 1e-6;

/// The secant iterations allowed, and the first step, m.
const ITERATIONS: usize = 30;
const FIRST_STEP: f64 = 2e-3;

/// Sets the bend's `hip_ml` where the leg of `knee` rests at its first
/// flexion with no mediolateral push from the other leg, and returns that
/// rest; a knee that is not the bend's is left as it is (`None`).
pub fn place_hip(knee: &mut Knee) -> Result<Option<Start>, SetupError> {
    // One allowance for the whole search, not one per trial's rest.
    let limits = knee.simulation.start.clone();
    budget::within(&limits, || search_hip(knee))
}

fn search_hip(knee: &mut Knee) -> Result<Option<Start>, SetupError> {
    if knee.equations.bend().is_none() {
        return Ok(None);
    }
    let flexion = knee.simulation.activity.start_flexion_deg.to_radians();
    let fail = |message: String| SetupError::Stance {
        file: knee.files.implant.display().to_string(),
        flexion_deg: flexion.to_degrees(),
        message,
    };
    // A first position: the knee assembled with the tibia centred under the
    // femur, as the extension's mediolateral constraint centres it.
    let values = constants::values(&knee.subject, &knee.simulation);
    let centred: extension::Params = constants::params(&values).map_err(|name| SetupError::Constant { name })?;
    let mut standing = knee.clone();
    standing.equations = Equations::Extension(centred);
    let pose_error = |e: PoseError| fail(e.to_string());
    let mut x = starting_guess(&standing, flexion, Placement::Dependent).map_err(pose_error)?;
    assemble(&standing, 0.0, &mut x).map_err(pose_error)?;
    let (q, _) = split(&x);
    let out = knee
        .equations
        .outputs(&knee.host, 0.0, &q, &[0.0; NU], &[0.0; NU], &NO_LOADS);
    let bw = knee.body_weight();
    // Each trial rests from the last, whose pose is close: Newton's method
    // converges from there where a fresh guess may not. One copy of the
    // knee serves every trial, its hip moved each time.
    let mut trial = knee.clone();
    let mut push = |h: f64, from: Option<&Start>| -> Result<(f64, Start), RunError> {
        if let Equations::Bend(p, _) = &mut trial.equations {
            p.hip_ml = h;
        }
        let rest = rest_at(&trial, flexion, from)?;
        let c = contacts(
            &trial,
            &rest.sample(&trial).map_err(|e| RunError::Failed {
                t: 0.0,
                flexion_deg: flexion.to_degrees(),
                cause: e.to_string(),
                stats: None,
                state: rest.x.to_vec(),
            })?,
        );
        Ok((c.ml / bw, rest))
    };
    let (mut h0, mut h1) = (out[HIP_ML], out[HIP_ML] + FIRST_STEP);
    let run_error = |e: RunError| fail(e.to_string());
    let (mut f0, mut last) = push(h0, None).map_err(run_error)?;
    for _ in 0..ITERATIONS {
        let (f1, rest) = push(h1, Some(&last)).map_err(run_error)?;
        if f1.abs() < PUSH_TOL_BW {
            if let Equations::Bend(p, _) = &mut knee.equations {
                p.hip_ml = h1;
            }
            return Ok(Some(rest));
        }
        if f1 == f0 {
            // The push does not change with the hip's position: no root to
            // step towards.
            break;
        }
        let next = h1 - f1 * (h1 - h0) / (f1 - f0);
        (h0, f0, h1, last) = (h1, f1, next, rest);
    }
    Err(fail(format!(
        "the other leg's push at the hip did not vanish within {ITERATIONS} secant steps"
    )))
}

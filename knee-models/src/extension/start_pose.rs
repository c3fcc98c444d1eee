//! The in vivo pose a design's extension starts from: the tibia turned and
//! slid until its two tibiofemoral contacts sit at the AP positions that
//! fluoroscopy reports for the design at the start of the activity (the
//! seed placed its model at Subject 3's fluoroscopic pose), the contacts
//! closed, the patella on its groove as the first guess puts it (its
//! patellar ligament in its toe region).
//!
//! It is where the start's relaxation begins, and where the tissue file's
//! reference strains are measured when it says `strain_pose = "start"`.

use kane_runtime::nalgebra::{DMatrix, DVector, Vector2};

use super::budget;
use super::contact::Contacts;
use super::pose::{Placement, PoseError, assemble, starting_guess};
use super::setup::Knee;
use crate::geometry::design::StartPose;
use crate::model::extension::coordinate as c;
use crate::model::{CONTACT_OUTPUTS, NC, NO_LOADS, NU, NX, split};

/// How closely the contacts are put at their AP positions, m.
const AP_TOL: f64 = 1e-9;

/// The largest Newton step of the AP translation, m, and of the rotation, rad.
const AP_STEP: f64 = 0.002;
const ROTATION_STEP: f64 = 0.02;

/// The medial and lateral contacts' AP positions on the tibia at `x`, m.
fn contact_ap(knee: &Knee, x: &[f64; NX]) -> Vector2<f64> {
    let (q, _) = split(x);
    let zero = [0.0; NU];
    let out = knee.equations.outputs(&knee.host, 0.0, &q, &zero, &zero, &NO_LOADS);
    let [m, l] = Contacts::new(&knee.host, &out[..CONTACT_OUTPUTS], &[0.0; NC]).tf_points;
    Vector2::new(m[0], l[0])
}

/// The state of `knee` at `pose`, at rest: the tibia's AP position (and
/// its rotation, unless the pose gives it) solved by Newton's method for the
/// contacts' AP positions (mm as a run reports them), every dependent
/// coordinate assembled, the patella where [`starting_guess`] puts it. It is
/// not settled: the tissues it would settle under are the ones whose slack
/// lengths this pose is to set.
pub fn place(knee: &Knee, pose: &StartPose) -> Result<[f64; NX], PoseError> {
    let flexion = pose.flexion_deg.to_radians();
    let mut x = starting_guess(knee, flexion, Placement::Dependent)?;
    // The unknowns and the residuals: the AP position against the medial
    // contact, the rotation (when free) against the lateral one.
    let (unknowns, limits): (Vec<usize>, Vec<f64>) = match pose.rotation_deg {
        Some(r) => {
            x[c::rotation] = r.to_radians();
            (vec![c::tibia_x], vec![AP_STEP])
        }
        None => (vec![c::tibia_x, c::rotation], vec![AP_STEP, ROTATION_STEP]),
    };
    assemble(knee, 0.0, &mut x)?;
    let target = [Some(pose.medial_ap_mm), pose.lateral_ap_mm].map(|v| v.map(|mm| mm * 1e-3));
    let misses = |x: &[f64; NX]| -> DVector<f64> {
        let ap = contact_ap(knee, x);
        DVector::from_iterator(
            unknowns.len(),
            target.iter().zip(ap.iter()).filter_map(|(t, a)| t.map(|t| a - t)),
        )
    };
    let mut residual = f64::INFINITY;
    for _ in 0..50 {
        budget::check()?;
        let r = misses(&x);
        residual = r.amax();
        if residual <= AP_TOL {
            return Ok(x);
        }
        let n = unknowns.len();
        let mut jac = DMatrix::zeros(n, n);
        for (c, &i) in unknowns.iter().enumerate() {
            let h = 1e-7;
            let mut y = x;
            y[i] += h;
            assemble(knee, 0.0, &mut y)?;
            jac.set_column(c, &((misses(&y) - &r) / h));
        }
        let Some(step) = jac.lu().solve(&-&r) else { break };
        let shrink = (0..n).map(|k| limits[k] / step[k].abs()).fold(1.0f64, f64::min);
        for (c, &i) in unknowns.iter().enumerate() {
            x[i] += shrink * step[c];
        }
        assemble(knee, 0.0, &mut x)?;
    }
    Err(PoseError::NotPlaced {
        flexion_deg: pose.flexion_deg,
        residual,
    })
}

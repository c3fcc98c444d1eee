//! Contact forces and contact points from the model's multipliers and outputs.
//!
//! Each contact constraint is `g(d) = 0` with `d` the contact point
//! relative to the surface's reference point and `g` the surface's gap.
//! The constraint force on the point is `λ ∇g`, so the normal force is the
//! multiplier times `|∇g|`. With `M u' = f + Aᵀ λ`, a positive multiplier
//! pushes the constraint towards separation: it is compressive.

use crate::model::extension::{Host, multiplier};
use crate::model::{ImplantHost, NC};

/// The contact forces (N, compressive positive) and points at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contacts {
    /// Tibiofemoral normal force, medial then lateral.
    pub tf: [f64; 2],
    /// Patellofemoral normal force, medial then lateral.
    pub pf: [f64; 2],
    /// The mediolateral constraint force on the tibia, N (along the femur's z).
    pub ml: f64,
    /// Each plateau's gap gradient, a unit vector in the tibia frame: the
    /// femur pushes the tibia against it. Medial, lateral.
    pub tf_normals: [[f64; 3]; 2],
    /// Where the femur touches each plateau, in the tibia frame relative to
    /// TIBREF, m: medial, lateral.
    pub tf_points: [[f64; 3]; 2],
    /// Patellofemoral contact points in the femur frame, m: medial, lateral.
    pub pf_points: [[f64; 3]; 2],
    /// Each trochlear facet's gap gradient at its contact, a unit vector in
    /// the femur frame: the femur pushes the patella along it. Medial, lateral.
    pub pf_normals: [[f64; 3]; 2],
}

/// Multiplier rows, by the constraints' names (every knee model orders them
/// alike: `crate::model::Equations`).
pub(super) const TF_MEDIAL: usize = multiplier::tf_medial;
pub(super) const TF_LATERAL: usize = multiplier::tf_lateral;
pub(super) const ML: usize = multiplier::ml;
pub(super) const PF_MEDIAL: usize = multiplier::pf_medial;
pub(super) const PF_LATERAL: usize = multiplier::pf_lateral;
pub(super) const PATELLA_DRIVE: usize = multiplier::patella_drive;

/// The four contacts' multiplier rows: tibiofemoral medial and lateral,
/// then patellofemoral medial and lateral.
pub(super) const FORCE_ROWS: [usize; 4] = [TF_MEDIAL, TF_LATERAL, PF_MEDIAL, PF_LATERAL];

/// Whether every contact force in multipliers `lambda` is compressive or
/// zero: a normal force is its multiplier times a gradient's norm
/// ([`Contacts::new`]), so its sign is the multiplier's, known without the
/// contact points.
pub fn none_tensile(lambda: &[f64; NC]) -> bool {
    FORCE_ROWS.iter().all(|&k| lambda[k] >= 0.0)
}

/// The normal force of a contact whose multiplier is `lambda`, on a
/// surface whose gap has the gradient `grad` at the contact, `λ |∇g|`, and
/// the gradient's direction.
fn normal_force(lambda: f64, grad: [f64; 3]) -> (f64, [f64; 3]) {
    let norm = grad.iter().map(|c| c * c).sum::<f64>().sqrt();
    (lambda * norm, grad.map(|c| c / norm))
}

impl Contacts {
    /// The contacts from the model's contact `outputs` (its first
    /// [`crate::model::CONTACT_OUTPUTS`]) and multipliers `lambda`.
    pub fn new(host: &ImplantHost, outputs: &[f64], lambda: &[f64; NC]) -> Contacts {
        let point = |k: usize| [outputs[3 * k], outputs[3 * k + 1], outputs[3 * k + 2]];
        let [m, l] = [point(0), point(1)];
        let [(medial_touch, medial_gradient), (lateral_touch, lateral_gradient)] =
            [host.tibia_contact(0, m), host.tibia_contact(1, l)];
        let tf_points = [medial_touch, lateral_touch];
        let pf_points = [point(2), point(3)];
        let (tf_medial, medial_normal) = normal_force(lambda[TF_MEDIAL], medial_gradient);
        let (tf_lateral, lateral_normal) = normal_force(lambda[TF_LATERAL], lateral_gradient);
        let [m, l] = pf_points;
        let (pf_medial, pf_medial_normal) =
            normal_force(lambda[PF_MEDIAL], host.trochlea_medial_gap(m[0], m[1], m[2]).gradient);
        let (pf_lateral, pf_lateral_normal) =
            normal_force(lambda[PF_LATERAL], host.trochlea_lateral_gap(l[0], l[1], l[2]).gradient);
        Contacts {
            tf: [tf_medial, tf_lateral],
            tf_normals: [medial_normal, lateral_normal],
            pf: [pf_medial, pf_lateral],
            ml: lambda[ML],
            tf_points,
            pf_points,
            pf_normals: [pf_medial_normal, pf_lateral_normal],
        }
    }

    /// The angle of the line from the medial to the lateral tibiofemoral
    /// contact, about the tibia's long axis, from the tibia's lateral axis:
    /// positive when the lateral contact is the more anterior, radians.
    pub fn contact_line_angle(&self) -> f64 {
        let [m, l] = self.tf_points;
        (l[0] - m[0]).atan2(l[2] - m[2])
    }
}

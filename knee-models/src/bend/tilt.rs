//! The patella's tilt-moment budget: each quadriceps muscle's, each
//! patellar ligament's and retinacular ligament's, and each
//! patellofemoral contact's moment about the patella's tilt axis (its
//! superior axis, `P.y`, through its origin), the balance the eq 1.26
//! stabiliser holds by moving force between VL and VM. Whatever grows in it
//! as the knee flexes is what the stabiliser has to answer.
//!
//! The patella is light (0.1 kg), so outside the start's transient its
//! entries sum to nearly zero; what they leave is the prescribed patellar
//! flexion's constraint torque (about the femur's flexion axis, which the
//! patella's spin and tilt turn a little onto `P.y`), the joint dampers' and
//! the patella's inertia.

use nalgebra::{Point3, Vector3};

use crate::extension::leg::Leg;
use crate::extension::run::{LegSample, contacts};
use crate::extension::setup::Knee;
use crate::params::Body;

/// The budget's entries, in order: the four quadriceps muscles, the
/// patellar ligament, the medial and lateral patellofemoral ligaments,
/// then the medial and lateral patellofemoral contacts.
pub const ENTRIES: [&str; 9] = ["VL", "VI", "RF", "VM", "PT", "MPFL", "LPFL", "PFmed", "PFlat"];

/// The entry of the patella's tissue element `name` (`VL.3` -> `VL`,
/// `LPFL_sup.1` -> `LPFL`, `PT_lateral.2` -> `PT`).
fn entry(name: &str) -> Option<usize> {
    let group = name.split(['.', '_']).next().unwrap_or(name);
    ENTRIES.iter().position(|e| *e == group)
}

/// One sample's budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltBudget {
    /// Each entry's moment about the patella's tilt axis, N m, in the
    /// order of [`ENTRIES`]; positive turns the patella towards positive tilt.
    pub moments: [f64; 9],
}

impl TiltBudget {
    /// The moment of entry `name`, N m.
    pub fn get(&self, name: &str) -> Option<f64> {
        ENTRIES.iter().position(|e| *e == name).map(|k| self.moments[k])
    }

    /// The sum of every entry, N m: what the prescribed flexion, the
    /// dampers and the patella's inertia carry.
    pub fn sum(&self) -> f64 {
        self.moments.iter().sum()
    }
}

/// The tilt budget of `knee` at sample `s`.
pub fn tilt_budget(knee: &Knee, s: &LegSample) -> TiltBudget {
    let (states, loads) = Leg::new(knee).tissue_loads(&s.x, &s.r);
    let patella = states.get(Body::Pat).pose;
    let femur = states.get(Body::Femur).pose;
    let origin = patella.translation.vector;
    let axis = patella.rotation * Vector3::y();
    let moment = |at: Vector3<f64>, force: Vector3<f64>| (at - origin).cross(&force).dot(&axis);
    let mut moments = [0.0; 9];
    for l in loads.loads.iter().filter(|l| l.body == Body::Pat) {
        if let Some(k) = entry(&knee.tissues.elements[l.element].name) {
            moments[k] += moment(l.position, l.force);
        }
    }
    let c = contacts(knee, s);
    for side in 0..2 {
        let at = femur * Point3::from(Vector3::from(c.pf_points[side]));
        let force = femur.rotation * (c.pf[side] * Vector3::from(c.pf_normals[side]));
        moments[7 + side] = moment(at.coords, force);
    }
    TiltBudget { moments }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_element_of_the_patella_falls_in_its_entry() {
        assert_eq!(entry("VL.3"), Some(0));
        assert_eq!(entry("VM.1"), Some(3));
        assert_eq!(entry("PT_lateral.2"), Some(4));
        assert_eq!(entry("MPFL_sup.1"), Some(5));
        assert_eq!(entry("LPFL_inf.2"), Some(6));
        assert_eq!(entry("ACL_AM.1"), None);
    }
}

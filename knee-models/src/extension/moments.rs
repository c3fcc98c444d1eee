//! The moment budget of the tibia at rest: each tissue group's, each
//! contact's, the mediolateral constraint's and the leg's weight moment
//! about one axis, which at rest sum to zero. About the flexion axis it says
//! what the quadriceps must answer (the patellar ligament's moment arm
//! against the weight and the ligaments); about the tibia's long axis, what
//! turns the tibia.
//!
//! About the flexion axis three more entries are needed. The contact points
//! are paths in flexion (the femur's condyles, the patella's facets) and the
//! patella's flexion is prescribed in it, so the constraints put generalized
//! forces on the flexion coordinate that no physical force on the tibia
//! carries, each constraint's `λ ∂g/∂flexion`: `TFpath` the tibiofemoral
//! contacts' less their forces' moments (zero where a path runs along its
//! plateau, its tangent normal to the gap's gradient), `PFpath` the
//! patellofemoral contacts' (through the patella's paths), `drive` the
//! prescribed patella flexion's.

use std::collections::BTreeMap;

use nalgebra::{Point3, Vector3};

use super::contact::{PATELLA_DRIVE, PF_LATERAL, PF_MEDIAL, TF_LATERAL, TF_MEDIAL};
use super::leg::Leg;
use super::run::{LegSample, contacts};
use super::setup::{Knee, SetupError};
use crate::model::split;
use crate::params::Body;

/// The axis moments are taken about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The femur's flexion axis (its `z`) through its origin; positive extends the knee.
    Flexion,
    /// The tibia's long axis (its `y`) through its origin; positive turns it internally.
    Axial,
}

/// The budget's entries, in order: tissue groups (a ligament's bundles
/// together, the patellar ligament's two sides together), the contacts,
/// the ML constraint and the weight.
pub const GROUPS: [&str; 20] = [
    "ACL", "PCL", "sMCL", "dMCL", "pMCL", "LCL", "PT", "MPFL", "LPFL", "SM", "ST", "BFLH", "BFSH", "TFmed", "TFlat",
    "ML", "weight", "TFpath", "PFpath", "drive",
];

/// The flexion's place among the speeds.
const FLEXION: usize = 0;

/// The entry of tissue element `name` (`ACL_AM.1` -> `ACL`).
fn group(name: &str) -> &str {
    if name.starts_with("PT") {
        "PT"
    } else {
        name.split(['.', '_']).next().unwrap_or(name)
    }
}

/// One rest state's budget.
#[derive(Debug, Clone, PartialEq)]
pub struct Budget {
    /// Each entry's moment, N m.
    pub moments: BTreeMap<&'static str, f64>,
    /// The patellar ligament's tension, N.
    pub patellar_ligament: f64,
}

impl Budget {
    /// The patellar ligament's moment arm, m: its moment over its tension.
    pub fn patellar_ligament_arm(&self) -> f64 {
        self.moments["PT"] / self.patellar_ligament
    }

    /// The sum of every entry: zero at rest, to the rest's tolerance.
    pub fn sum(&self) -> f64 {
        self.moments.values().sum()
    }
}

/// The moments on the tibia of the extension at the state of `s` under its drive about
/// `axis`, its multipliers giving the constraint forces.
pub fn budget(knee: &Knee, s: &LegSample, axis: Axis) -> Result<Budget, SetupError> {
    let (x, drive) = (&s.x, &s.r);
    let c = contacts(knee, s);
    let p = knee.extension_params()?;
    let (states, loads) = Leg::new(knee).tissue_loads(x, drive);
    let tibia = states.get(Body::Tibia).pose;
    // Positions and forces in N; the axis through the femur's or the tibia's origin.
    let moment = |r: Vector3<f64>, f: Vector3<f64>| match axis {
        Axis::Flexion => r.cross(&f).z,
        Axis::Axial => {
            let arm = r - tibia.translation.vector;
            arm.cross(&f).dot(&(tibia.rotation * Vector3::y()))
        }
    };
    let mut m: BTreeMap<&'static str, f64> = GROUPS.iter().map(|k| (*k, 0.0)).collect();
    for l in loads.loads.iter().filter(|l| l.body == Body::Tibia) {
        let name = group(&knee.tissues.elements[l.element].name);
        if let Some(k) = GROUPS.iter().find(|k| **k == name) {
            *m.entry(k).or_default() += moment(l.position, l.force);
        }
    }
    let patellar_ligament = knee
        .tissues
        .elements
        .iter()
        .zip(&loads.reports)
        .filter(|(e, _)| group(&e.name) == "PT")
        .map(|(_, r)| r.tension)
        .sum();
    let tibref = Vector3::new(p.tibref_x, p.tibref_y, p.tibref_z);
    for (k, name) in [(0, "TFmed"), (1, "TFlat")] {
        let f = -c.tf[k] * Vector3::from(c.tf_normals[k]);
        let r = tibia * Point3::from(tibref + Vector3::from(c.tf_points[k]));
        m.insert(name, moment(r.coords, tibia.rotation * f));
    }
    let aref = tibia * Point3::new(p.aref_x, p.aref_y, p.aref_z);
    m.insert("ML", moment(aref.coords, Vector3::z() * c.ml));
    let gravity = -p.g * Vector3::new(p.thigh_angle.sin(), p.thigh_angle.cos(), 0.0) * p.m_tibia;
    let centre = tibia * Point3::new(p.com_tibia_x, p.com_tibia_y, p.com_tibia_z);
    m.insert("weight", moment(centre.coords, gravity));
    if axis == Axis::Flexion {
        // The tibia turns by -flexion about z, so a moment +z is minus the
        // generalized force on flexion.
        let (q, u) = split(x);
        let (a, _) = knee.equations.velocity_constraints(&knee.host, s.t, &q, &u);
        let on_flexion = |rows: &[usize]| -> f64 { -rows.iter().map(|k| a[(*k, FLEXION)] * s.lambda[*k]).sum::<f64>() };
        let tf = on_flexion(&[TF_MEDIAL, TF_LATERAL]) - m["TFmed"] - m["TFlat"];
        m.insert("TFpath", tf);
        m.insert("PFpath", on_flexion(&[PF_MEDIAL, PF_LATERAL]));
        m.insert("drive", on_flexion(&[PATELLA_DRIVE]));
    }
    Ok(Budget {
        moments: m,
        patellar_ligament,
    })
}

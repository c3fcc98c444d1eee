//! The knee models' constants from the parameter files, by the names the
//! `.kane` files give them: each model takes the ones it declares.

use std::collections::BTreeMap;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::params::{Body, SimulationFile, Subject};

/// Every constant a knee model may declare, for `subject` in `simulation`:
/// the segments' masses, inertias and mass centres, the joint centres, the
/// surfaces measured from the tibia's and the femur's origins, the seated
/// thigh horizontal, and the tibia's (extension) or the femoral head's
/// (deep knee bend) mediolateral position held where it is at the reference
/// pose. The trunk carries the activity's share of the upper body.
pub fn values(subject: &Subject, simulation: &SimulationFile) -> BTreeMap<String, f64> {
    let mut v = BTreeMap::new();
    let mut set = |name: &str, x: f64| {
        v.insert(name.to_owned(), x);
    };
    set("g", subject.subject.gravity);
    set("thigh_angle", std::f64::consts::FRAC_PI_2);
    let share = simulation.activity.load_share;
    for (body, stem, scale) in [
        (Body::Tibia, "tibia", 1.0),
        (Body::Pat, "patella", 1.0),
        (Body::Femur, "femur", 1.0),
        (Body::Pelvis, "pelvis", share),
    ] {
        let seg = subject.segment(body).expect("a checked subject has every body");
        set(&format!("m_{stem}"), scale * seg.mass);
        let i = seg.inertia();
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            set(&format!("I{axis}{axis}_{stem}"), scale * i[k]);
            set(&format!("com_{stem}_{axis}"), seg.com[k]);
        }
    }
    let j = &subject.joints;
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        for point in ["tibref", "femref", "aref"] {
            set(&format!("{point}_{axis}"), 0.0);
        }
        set(&format!("ankle_{axis}"), j.ankle_in_tibia[k]);
        set(&format!("hip_{axis}"), j.hip_in_femur[k]);
        set(&format!("pelvis_hip_{axis}"), j.hip_in_pelvis[k]);
    }
    let origin = |b: Body| {
        subject
            .segment(b)
            .expect("a checked subject has every body")
            .origin_at_reference
    };
    let (femur, tibia) = (origin(Body::Femur), origin(Body::Tibia));
    set("aref_ml", tibia[2] - femur[2]);
    set("k_hip_rotation", j.hip_rotation_stiffness);
    for (key, c) in j.damping.coefficients() {
        set(&format!("c_{key}"), c);
    }
    set("hip_ml", femur[2] + j.hip_in_femur[2] - tibia[2] - j.ankle_in_tibia[2]);
    v
}

/// A model's `Params` with each constant it declares taken from `values`,
/// or the name of the first one `values` lacks.
pub fn params<P: Default + Serialize + DeserializeOwned>(values: &BTreeMap<String, f64>) -> Result<P, String> {
    let declared = toml::Value::try_from(P::default()).expect("generated params serialize");
    let mut table = toml::map::Map::new();
    for name in declared.as_table().expect("generated params are a table").keys() {
        let v = values.get(name).ok_or_else(|| name.clone())?;
        table.insert(name.clone(), toml::Value::Float(*v));
    }
    Ok(toml::Value::Table(table)
        .try_into()
        .expect("every declared constant is a number"))
}

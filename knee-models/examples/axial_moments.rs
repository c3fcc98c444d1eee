//! The moments about the tibia's long axis at the rest states of a sweep,
//! by tissue group and contact: what sets the tibia's internal-external
//! rotation (docs/validation.md, "What does not work yet").
//!
//! ```text
//! cargo run --release -p knee-models --example axial_moments -- \
//!     [--implant normal] [--from 90] [--to 0] [--step 5] [--stiffness] [--out DIR]
//! ```
//!
//! Each row is one rest state: the flexion, the tibia's rotation (degrees,
//! positive internal) and each group's moment about the tibia's `+y` axis
//! through its origin, N m, positive internal (the contacts' forces along
//! their gaps' gradients through the points where they touch the plateau;
//! `ML` the mediolateral constraint's force at AREF). At rest they sum to
//! the weight's small moment, so `sum` is near zero.
//!
//! With `--stiffness` each entry is instead the group's torsional
//! stiffness, N m per degree of internal rotation: the rotation moved ±1°,
//! the dependent coordinates reassembled and the patella settled again,
//! the contact and constraint forces held at their rest values. Negative
//! resists the turn.

use std::collections::BTreeMap;
use std::path::PathBuf;

use knee_models::extension::pose::{assemble, settle_patella};
use knee_models::extension::statics::{flexions, sweep};
use knee_models::extension::{Files, Knee, Leg, ND, run::contacts};
use knee_models::model::extension::{self as g, Host};
use knee_models::params::Body;
use nalgebra::Vector3;

/// The columns: tissue groups (a ligament's bundles together, the patellar
/// ligament's two sides together), the contacts and the ML constraint.
const GROUPS: [&str; 16] = [
    "ACL", "PCL", "sMCL", "dMCL", "pMCL", "LCL", "PT", "MPFL", "LPFL", "SM", "ST", "BFLH", "BFSH", "TFmed", "TFlat",
    "ML",
];

/// The column of tissue element `name`.
fn group(name: &str) -> String {
    if name.starts_with("PT") {
        "PT".into()
    } else {
        name.split(['.', '_']).next().unwrap_or(name).into()
    }
}

/// The moments at state `x` under `drive`, with the tibiofemoral normal
/// forces `tf` (N, medial then lateral) and the ML constraint force `ml` (N).
fn moments(knee: &Knee, x: &[f64; g::NX], drive: &[f64; ND], tf: [f64; 2], ml: f64) -> BTreeMap<String, f64> {
    let p = &knee.params;
    let tibref = Vector3::new(p.tibref_x, p.tibref_y, p.tibref_z);
    let aref = Vector3::new(p.aref_x, p.aref_y, p.aref_z);
    let (states, loads) = Leg::new(knee).tissue_loads(x, drive);
    let tibia = states.get(Body::Tibia).pose;
    let axial = |r: Vector3<f64>, f: Vector3<f64>| r.cross(&f).y;
    let mut m: BTreeMap<String, f64> = GROUPS.iter().map(|k| (k.to_string(), 0.0)).collect();
    for l in loads.loads.iter().filter(|l| l.body == Body::Tibia) {
        let r = tibia.inverse_transform_point(&l.position.into()).coords;
        let f = tibia.rotation.inverse_transform_vector(&l.force);
        *m.entry(group(&knee.tissues.elements[l.element].name)).or_default() += axial(r, f);
    }
    let (q, u) = g::split(x);
    let out = g::outputs(&knee.params, &knee.host, 0.0, &q, &u, &[0.0; g::NU], &[0.0; g::NR]);
    for (k, name) in [(0, "TFmed"), (1, "TFlat")] {
        let d = [out[3 * k], out[3 * k + 1], out[3 * k + 2]];
        let gap = |i: u8| match k {
            0 => knee.host.tibia_medial_gap(&[i], d[0], d[1], d[2]),
            _ => knee.host.tibia_lateral_gap(&[i], d[0], d[1], d[2]),
        };
        // The femur pushes the tibia against the gap's gradient.
        let f = -tf[k] * Vector3::new(gap(0), gap(1), gap(2)).normalize();
        let r = tibref + Vector3::from(knee.host.tibia_touch(k, d));
        m.insert(name.into(), axial(r, f));
    }
    let z = tibia.rotation.inverse_transform_vector(&Vector3::z());
    m.insert("ML".into(), axial(aref, z * ml));
    m
}

struct Args {
    implant: String,
    from: f64,
    to: f64,
    step: f64,
    stiffness: bool,
    out: PathBuf,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        implant: "normal".into(),
        from: 90.0,
        to: 0.0,
        step: 5.0,
        stiffness: false,
        out: std::env::temp_dir().join("axial_moments"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "--stiffness" {
            a.stiffness = true;
            continue;
        }
        let value = it.next().ok_or(format!("{flag} needs a value"))?;
        let number = || value.parse::<f64>().map_err(|e| format!("{flag} {value}: {e}"));
        match flag.as_str() {
            "--implant" => a.implant = value.clone(),
            "--from" => a.from = number()?,
            "--to" => a.to = number()?,
            "--step" => a.step = number()?,
            "--out" => a.out = PathBuf::from(&value),
            _ => return Err(format!("unknown option {flag}")),
        }
    }
    Ok(a)
}

fn main() -> Result<(), String> {
    let a = args()?;
    let files = Files {
        implant: Files::implant_path(&a.implant),
        ..Files::extension_defaults()
    };
    let knee = Knee::load(&files).map_err(|e| e.to_string())?;
    let angles = flexions(a.from, a.to, a.step).ok_or("the step must be a positive number of degrees")?;
    let rotation = g::COORDINATES
        .iter()
        .position(|n| *n == "rotation")
        .ok_or("the model has no rotation")?;
    println!("flexion rotation {} sum", GROUPS.map(|g| format!("{g:>6}")).join(" "));
    let mut failed = None;
    let swept = sweep(&knee, &angles, &a.out, |deg, s| {
        let Ok(sample) = s.sample(&knee) else { return };
        let c = contacts(&knee, &sample);
        let mut m = moments(&knee, &s.x, &s.drive, c.tf, c.ml);
        if a.stiffness {
            let turned = |delta: f64| -> Result<BTreeMap<String, f64>, String> {
                let mut x = s.x;
                x[rotation] += delta.to_radians();
                assemble(&knee, 0.0, &mut x).map_err(|e| e.to_string())?;
                settle_patella(&knee, &mut x, &s.drive, 1e-9).map_err(|e| e.to_string())?;
                Ok(moments(&knee, &x, &s.drive, c.tf, c.ml))
            };
            match (turned(1.0), turned(-1.0)) {
                (Ok(plus), Ok(minus)) => m.iter_mut().for_each(|(k, v)| *v = (plus[k] - minus[k]) / 2.0),
                (Err(e), _) | (_, Err(e)) => {
                    failed = Some(format!("at {deg}°: {e}"));
                    return;
                }
            }
        }
        let sum: f64 = m.values().sum();
        let cells: Vec<String> = GROUPS.iter().map(|k| format!("{:6.2}", m[*k])).collect();
        println!(
            "{deg:6.1}° {:7.1}° {} {sum:6.2}",
            s.x[rotation].to_degrees(),
            cells.join(" ")
        );
    });
    if let Some(e) = failed {
        eprintln!("stiffness: {e}");
    }
    match swept {
        Ok(_) => Ok(()),
        Err(e) => {
            eprintln!("the sweep stopped: {e}");
            Ok(())
        }
    }
}

//! Ligament-group preloads from the tibia's static equilibrium.

use std::collections::BTreeMap;

use approx::assert_relative_eq;
use knee_models::params::{Body, ControllerFile, Subject, TissueFile, data_dir};
use knee_models::tissue::{BodyStates, Drive, ElementKind, PreloadError, TissueSet, solve_preloads};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

const GROUPS: [&str; 6] = ["PT_lateral", "PT_medial", "MCL", "LCL", "ACL", "PCL"];

struct Case {
    tissues: TissueFile,
    subject: Subject,
    drive: Drive,
}

fn case() -> Case {
    let subject = Subject::load(data_dir().join("subjects/normal.toml")).unwrap();
    let mut tissues = TissueFile::load(data_dir().join("tissues/normal.toml")).unwrap();
    // No damping and no co-contraction, so only springs and preloads act on a resting tibia.
    tissues.ligament_law.damping_time = 0.0;
    tissues.hamstrings.force_bw.iter_mut().for_each(|f| *f = 0.0);
    let ctrl = ControllerFile::load(data_dir().join("controller/extension.toml")).unwrap();
    let mut drive = Drive::from_controller(&ctrl);
    drive.quadriceps.qt = 0.0;
    Case {
        tissues,
        subject,
        drive,
    }
}

/// A resting pose with the tibia pulled 4 mm down and 2 mm forward, so that most groups are taut.
fn distracted(set: &TissueSet) -> BodyStates {
    let mut s = BodyStates::at_rest(set.reference, 0.1);
    s.get_mut(Body::Tibia).pose = Isometry3::from_parts(
        Translation3::new(0.002, -0.004, 0.0),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, -0.1)),
    );
    s
}

/// The groups with some element taut (fully past the ramp) on the tibia.
fn taut_groups(set: &TissueSet, s: &BodyStates, ramp: f64) -> Vec<&'static str> {
    let out = set.evaluate(s, &case().drive);
    GROUPS
        .into_iter()
        .filter(|g| {
            set.elements.iter().zip(&out.reports).any(|(e, r)| {
                matches!(&e.kind, ElementKind::Ligament { group, .. } if group == g) && r.strain.unwrap() > ramp
            })
        })
        .collect()
}

fn with_preloads(t: &TissueFile, p: &BTreeMap<&str, f64>) -> TissueFile {
    let mut t = t.clone();
    let s2 = t.source_scale["knee"].powf(t.stiffness_scale_exponent);
    for (g, v) in p {
        // The file's preloads are before scaling.
        t.preload.insert((*g).to_owned(), v / s2);
    }
    t
}

#[test]
fn recovers_known_preloads() {
    let c = case();
    let set = TissueSet::build(&c.tissues, &c.subject).unwrap();
    let s = distracted(&set);
    let taut = taut_groups(&set, &s, c.tissues.ligament_law.ramp_strain);
    assert!(taut.len() >= 4, "{taut:?}");
    let truth: BTreeMap<&str, f64> = taut
        .iter()
        .enumerate()
        .map(|(i, g)| (*g, 5.0 + 7.0 * i as f64))
        .collect();
    let loaded = TissueSet::build(&with_preloads(&c.tissues, &truth), &c.subject).unwrap();
    // The external load is whatever balances the preloaded tissues, so the true preloads hold the tibia exactly.
    let (f, m) = loaded.evaluate(&s, &c.drive).resultant(Body::Tibia, &s);
    let sol = solve_preloads(&set, &s, &c.drive, Body::Tibia, &taut, (-f, -m)).unwrap();
    for (g, v) in &truth {
        assert_relative_eq!(sol.preloads[*g], *v, max_relative = 1e-8);
    }
    assert!(sol.dropped.is_empty());
    assert!(sol.residual < 1e-9, "{}", sol.residual);
}

#[test]
fn negative_groups_get_none_and_the_rest_are_solved_again() {
    let c = case();
    let set = TissueSet::build(&c.tissues, &c.subject).unwrap();
    let s = distracted(&set);
    let taut = taut_groups(&set, &s, c.tissues.ligament_law.ramp_strain);
    let negative = taut[0];
    let truth: BTreeMap<&str, f64> = taut
        .iter()
        .enumerate()
        .map(|(i, g)| (*g, if *g == negative { -40.0 } else { 10.0 + 3.0 * i as f64 }))
        .collect();
    let loaded = TissueSet::build(&with_preloads(&c.tissues, &truth), &c.subject).unwrap();
    let (f, m) = loaded.evaluate(&s, &c.drive).resultant(Body::Tibia, &s);
    let sol = solve_preloads(&set, &s, &c.drive, Body::Tibia, &taut, (-f, -m)).unwrap();
    assert!(sol.dropped.contains(&negative.to_owned()), "{sol:?}");
    assert_eq!(sol.preloads[negative], 0.0);
    assert!(sol.preloads.values().all(|v| *v >= 0.0), "{sol:?}");
    // Not exactly solvable any more, so a residual remains.
    assert!(sol.residual > 1e-6);
}

#[test]
fn slack_groups_are_dropped_and_unknown_groups_refused() {
    let c = case();
    let set = TissueSet::build(&c.tissues, &c.subject).unwrap();
    // At the reference pose the cruciates are slack (knee-data §4.2): nothing of theirs to solve for.
    let s = BodyStates::at_rest(set.reference, 0.0);
    let sol = solve_preloads(
        &set,
        &s,
        &c.drive,
        Body::Tibia,
        &["ACL", "PCL"],
        (Vector3::zeros(), Vector3::zeros()),
    )
    .unwrap();
    assert_eq!(sol.dropped, vec!["ACL".to_owned(), "PCL".to_owned()]);
    assert_eq!(sol.preloads["ACL"], 0.0);
    let e = solve_preloads(
        &set,
        &s,
        &c.drive,
        Body::Tibia,
        &["XCL"],
        (Vector3::zeros(), Vector3::zeros()),
    )
    .unwrap_err();
    assert_eq!(e, PreloadError::UnknownGroup("XCL".into()));
}

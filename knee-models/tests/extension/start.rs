//! The start of an extension run: the knee assembled from its files, the
//! implant's removed ligaments left out, and a static equilibrium in which
//! the leg at rest does not accelerate and the contacts push.

use knee_models::extension::run::{RunError, contacts, start};
use knee_models::extension::{Files, Knee, PoseError, SetupError};
use knee_models::model::extension::NQ;
use knee_models::params::shipped;
use knee_models::tissue::ElementKind;

fn medial_pivot() -> Knee {
    let files = Files {
        implant: Files::implant_path("medial_pivot"),
        ..Files::extension_defaults()
    };
    Knee::load(&files).expect("the shipped files load")
}

#[test]
fn the_implants_removed_ligaments_are_left_out() {
    let knee = medial_pivot();
    let groups: Vec<&str> = knee
        .tissues
        .elements
        .iter()
        .filter_map(|e| match &e.kind {
            ElementKind::Ligament { group, .. } => Some(group.as_str()),
            _ => None,
        })
        .collect();
    assert!(!groups.contains(&"ACL"), "the Medial Pivot sacrifices the ACL");
    assert!(groups.contains(&"PCL") && groups.contains(&"MCL"));
}

#[test]
fn an_unknown_removed_ligament_is_named() {
    let dir = std::env::temp_dir().join(format!("knee-start-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let src = shipped::read_to_string(Files::implant_path("medial_pivot")).expect("reads");
    let bad = src.replace("removed_ligaments = [\"ACL\"]", "removed_ligaments = [\"ALC\"]");
    assert_ne!(src, bad);
    let path = dir.join("typo.toml");
    std::fs::write(&path, bad).expect("writes");
    let files = Files {
        implant: path.clone(),
        ..Files::extension_defaults()
    };
    let err = Knee::load(&files).expect_err("no ligament group ALC");
    assert!(matches!(err, SetupError::UnknownLigament { .. }), "{err}");
    let message = err.to_string();
    assert!(message.contains("typo.toml") && message.contains("`ALC`"), "{message}");
}

/// Starts `knee` at `degrees` and checks the static state: the flexion
/// kept, at rest, no acceleration with the drive held, every contact pushing.
/// Returns Q_T.
fn static_start(mut knee: Knee, degrees: f64) -> f64 {
    knee.simulation.activity.start_flexion_deg = degrees;
    let s = start(&knee).expect("a static equilibrium");
    assert!((s.x[0].to_degrees() - degrees).abs() < 1e-6, "the flexion is kept");
    assert!(s.x[NQ..].iter().all(|u| *u == 0.0), "at rest");
    // Static check: with the drive the solve found held, nothing accelerates.
    let sample = s.sample(&knee).expect("solves");
    let worst = sample.dx[NQ..].iter().fold(0.0f64, |m, a| m.max(a.abs()));
    assert!(worst < 1e-6, "accelerations up to {worst:e}");
    let c = contacts(&knee, &sample);
    for f in c.tf.iter().chain(&c.pf) {
        assert!(*f > 0.0, "contact forces {:?} {:?} N", c.tf, c.pf);
    }
    s.drive[0]
}

#[test]
fn the_start_is_at_rest_with_compressive_contacts() {
    let qt = static_start(medial_pivot(), 30.0);
    assert!(qt > 0.0, "the quadriceps pulls: Q_T {qt}");
}

#[test]
fn a_start_is_found_where_the_relaxation_once_swung_away() {
    // With the acceleration feedback on while relaxing, the Medial Pivot's
    // first guess at 50° swung off and no rest state was found. That was its
    // earlier geometry (docs/validation.md); with the present one this is a
    // start at 50° of a design whose rest there needs little Q_T.
    let qt = static_start(medial_pivot(), 50.0);
    assert!(qt > 0.0, "the quadriceps pulls: Q_T {qt}");
}

#[test]
fn a_start_the_quadriceps_cannot_hold_is_refused_with_the_push_it_needs() {
    // The tissue file's hamstrings at 90° cut from 0.10 to 0.04 BW: the
    // ligaments then extend the hanging leg (the reason for 0.10 BW), and
    // only a flexor could hold it at 90°. (At 0.02 BW the relaxation finds
    // no equilibrium at all with the in vivo patella; 0.04-0.07 need a push.)
    let dir = std::env::temp_dir().join(format!("knee-push-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let src = shipped::read_to_string(Files::extension_defaults().tissues).expect("reads");
    let weak = src.replace(
        "force_bw = [0.05, 0.05, 0.06, 0.10, 0.10]",
        "force_bw = [0.05, 0.05, 0.06, 0.04, 0.04]",
    );
    assert_ne!(src, weak, "the shipped hamstring curve");
    let tissues = dir.join("weak_hamstrings.toml");
    std::fs::write(&tissues, weak).expect("writes");
    let knee = Knee::load(&Files {
        tissues,
        ..Files::extension_defaults()
    })
    .expect("loads");
    let err = start(&knee).expect_err("no pull holds the leg");
    let message = err.to_string();
    assert!(
        matches!(err, RunError::Start(PoseError::NeedsPush { qt, .. }) if qt < 0.0),
        "{message}"
    );
    assert!(message.contains("90.00°") && message.contains("Q_T = -"), "{message}");
}

#[test]
fn the_normal_knee_starts_at_rest_at_90_degrees_with_the_quadriceps_pulling() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let qt = static_start(knee, 90.0);
    assert!(qt > 0.0, "Q_T {qt}");
}

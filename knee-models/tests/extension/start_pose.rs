//! The in vivo start pose of a design, and slack lengths set from reference
//! strains measured there (`strain_pose = "start"`).

use knee_models::extension::run::{contacts, start};
use knee_models::extension::{Files, Knee, SetupError};
use knee_models::model::extension::State;
use knee_models::params::shipped;
use knee_models::params::tissues::StrainPose;
use knee_models::tissue::{BuildError, ElementKind, TissueSet};

fn files(implant: &str, tissues: Option<&std::path::Path>) -> Files {
    let d = Files::extension_defaults();
    Files {
        implant: Files::implant_path(implant),
        tissues: tissues.map_or(d.tissues.clone(), |p| p.to_path_buf()),
        ..d
    }
}

/// The shipped tissue file with its strains measured at the start pose.
fn start_tissues(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("knee-start-pose-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let src = shipped::read_to_string(Files::extension_defaults().tissues).expect("reads");
    let text = src.replacen("[source_scale]", "strain_pose = \"start\"\n\n[source_scale]", 1);
    assert_ne!(src, text);
    let path = dir.join("tissues.toml");
    std::fs::write(&path, text).expect("writes");
    path
}

/// The reported AP positions of the two contacts at the start pose, mm.
fn contact_ap(knee: &Knee) -> (f64, f64, State) {
    let x = knee.start_pose.expect("the design gives a start pose");
    let s = knee_models::extension::run::Start {
        x,
        drive: [10.0, 0.5, 4.0, 0.9, 0.5],
        residual: 0.0,
    };
    let c = contacts(knee, &s.sample(knee).expect("a state the model can evaluate"));
    (c.tf_points[0][0] * 1e3, c.tf_points[1][0] * 1e3, State::from_array(&x))
}

#[test]
fn the_medial_pivot_starts_at_its_in_vivo_contact_positions() {
    let knee = Knee::load(&files("medial_pivot", None)).expect("loads");
    let (m, l, st) = contact_ap(&knee);
    // The seed's fluoroscopy of 20 Medial Pivot knees: -4.2 and -3.5 mm.
    assert!(
        (m + 4.2).abs() < 1e-5 && (l + 3.5).abs() < 1e-5,
        "medial {m} lateral {l}"
    );
    assert!((st.flexion.to_degrees() - 90.0).abs() < 1e-9);
}

#[test]
fn the_normal_knee_starts_turned_internally_with_its_medial_contact_placed() {
    let knee = Knee::load(&files("normal", None)).expect("loads");
    let (m, _, st) = contact_ap(&knee);
    assert!((m - 11.3).abs() < 1e-5, "medial {m}");
    assert!((st.rotation.to_degrees() - 15.0).abs() < 1e-12);
    // The contacts are closed there.
    let (q, _) = knee_models::model::extension::split(&knee.start_pose.unwrap());
    let (gaps, _) = knee.equations.position_constraints(&knee.host, 0.0, &q);
    assert!(gaps.iter().all(|g| g.abs() < 1e-12), "{gaps:?}");
}

#[test]
fn strains_measured_at_the_start_pose_hold_there() {
    let path = start_tissues("hold");
    let knee = Knee::load(&files("normal", Some(&path))).expect("loads");
    assert_eq!(knee.tissue_file.strain_pose, StrainPose::Start);
    let states = knee.body_states(&knee.start_pose.unwrap());
    let mut checked = 0;
    for b in &knee.tissue_file.ligament {
        let elements = knee
            .tissues
            .elements
            .iter()
            .filter(|e| matches!(&e.kind, ElementKind::Ligament { bundle, .. } if bundle == &b.name));
        for (k, e) in elements.enumerate() {
            let ElementKind::Ligament { law, .. } = &e.kind else {
                unreachable!()
            };
            let want = b.split.as_ref().map_or(b.reference_strain, |s| s[k].reference_strain);
            let strain = e.path.state(&states).length / law.slack_length - 1.0;
            assert!((strain - want).abs() < 1e-12, "{}: {strain} against {want}", e.name);
            checked += 1;
        }
    }
    assert_eq!(checked, 32, "every ligament element of the normal knee");
    // The same strains at another pose are other slack lengths.
    let reference = Knee::load(&files("normal", None)).expect("loads");
    let differs = knee
        .tissues
        .elements
        .iter()
        .zip(&reference.tissues.elements)
        .filter(|(a, b)| match (&a.kind, &b.kind) {
            (ElementKind::Ligament { law: la, .. }, ElementKind::Ligament { law: lb, .. }) => {
                (la.slack_length - lb.slack_length).abs() > 1e-6
            }
            _ => false,
        })
        .count();
    assert_eq!(differs, 32);
    // And the run starts from them.
    start(&knee).expect("a rest state at 90 degrees");
}

#[test]
fn strains_at_the_start_need_a_start_pose() {
    let path = start_tissues("missing");
    let e = Knee::load(&files("teletibia", Some(&path))).expect_err("the Teletibia gives no start pose");
    let SetupError::StartPose { message, .. } = &e else {
        panic!("{e}")
    };
    assert!(message.contains("[design.extension_start]"), "{message}");
    // Built without a model, such a file is refused rather than read at the wrong pose.
    let knee = Knee::load(&files("normal", Some(&path))).expect("loads");
    assert!(matches!(
        TissueSet::build(&knee.tissue_file, &knee.subject),
        Err(BuildError::NeedsStartPose)
    ));
}

#[test]
fn a_start_pose_needs_one_of_its_lateral_contact_and_rotation() {
    let dir = std::env::temp_dir().join(format!("knee-start-pose-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let src = shipped::read_to_string(Files::implant_path("medial_pivot")).expect("reads");
    let bad = src.replacen("lateral_ap_mm = -3.5", "lateral_ap_mm = -3.5\nrotation_deg = 2.0", 1);
    assert_ne!(src, bad);
    let path = dir.join("mp.toml");
    std::fs::write(&path, bad).expect("writes");
    let e = Knee::load(&Files {
        implant: path,
        ..Files::extension_defaults()
    })
    .expect_err("both given");
    let text = e.to_string();
    assert!(
        text.contains("extension_start") && text.contains("exactly one"),
        "{text}"
    );
}

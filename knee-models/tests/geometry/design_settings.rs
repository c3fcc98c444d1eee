//! A design's own patellar settings (`[design.patella]`): where a design file
//! gives them, its extension runs with them; where it does not, and in the
//! bend, with the subject's and the controller's.

use knee_models::extension::{Files, apply_design_settings};
use knee_models::geometry::GeometryFile;
use knee_models::geometry::design::{DesignDef, PatellaSettings};
use knee_models::params::simulation::Activity;
use knee_models::params::{ControllerFile, Subject, shipped};

fn shipped() -> (Subject, ControllerFile) {
    let f = Files::extension_defaults();
    (
        Subject::load(&f.subject).unwrap(),
        ControllerFile::load(&f.controller).unwrap(),
    )
}

#[test]
fn a_design_without_settings_takes_the_subjects_and_controllers() {
    let (mut subject, mut controller) = shipped();
    let (s0, c0) = (subject.clone(), controller.clone());
    let normal = GeometryFile::load(Files::implant_path("normal")).unwrap();
    apply_design_settings(
        normal.raw.design.as_ref().unwrap(),
        Activity::Extension,
        &mut subject,
        &mut controller,
    );
    assert_eq!((subject, controller), (s0, c0));
}

#[test]
fn a_design_with_settings_replaces_only_what_it_gives() {
    let (mut subject, mut controller) = shipped();
    let c0 = controller.clone();
    let design = DesignDef {
        patella: Some(PatellaSettings {
            source: "test".into(),
            flexion: Some(vec![0.0, 0.8]),
            stabiliser_gain: Some(0.0),
            stabiliser_step: None,
        }),
        ..DesignDef::default()
    };
    let (mut bend_subject, mut bend_controller) = (subject.clone(), controller.clone());
    let s0 = subject.clone();
    apply_design_settings(&design, Activity::Extension, &mut subject, &mut controller);
    assert_eq!(subject.kinematics.patella_flexion, vec![0.0, 0.8]);
    assert_eq!(controller.patella.gain, 0.0);
    assert_eq!(controller.patella.step, c0.patella.step);
    assert_eq!(controller.flexion, c0.flexion);
    assert_eq!(controller.quadriceps, c0.quadriceps);
    // Both were tuned on the extension; the bend keeps the subject's in
    // vivo patellar flexion and its own stabiliser.
    apply_design_settings(&design, Activity::DeepKneeBend, &mut bend_subject, &mut bend_controller);
    assert_eq!(bend_subject, s0);
    assert_eq!(bend_controller, c0);
}

#[test]
fn the_medial_pivots_knee_runs_with_its_buttons_settings() {
    let knee = knee_models::extension::Knee::load(&Files {
        implant: Files::implant_path("medial_pivot"),
        ..Files::extension_defaults()
    })
    .expect("the Medial Pivot loads");
    let (subject, controller) = shipped();
    assert_ne!(
        subject.kinematics.patella_flexion,
        vec![0.0, 0.8],
        "the subject's is not the button's"
    );
    assert!((knee.host.patella_flexion_at(1.0) - 0.8).abs() < 1e-15);
    assert_eq!(knee.subject.kinematics.patella_flexion, vec![0.0, 0.8]);
    assert_eq!((knee.controller.patella.gain, knee.controller.patella.step), (0.0, 0.0));
    assert_eq!(knee.controller.flexion, controller.flexion);
    assert_eq!(knee.controller.quadriceps, controller.quadriceps);
}

#[test]
fn a_negative_stabiliser_gain_is_refused_with_its_key() {
    let path = Files::implant_path("medial_pivot");
    let text = shipped::read_to_string(&path).unwrap();
    let bad = text.replacen("stabiliser_gain = 0.0", "stabiliser_gain = -1.0", 1);
    assert_ne!(bad, text);
    let e = GeometryFile::parse(&bad, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("design.patella.stabiliser_gain"), "{e}");
}

#[test]
fn a_bend_start_outside_0_to_150_degrees_is_refused_with_its_key_and_line() {
    let path = Files::implant_path("teletibia");
    let text = shipped::read_to_string(&path).unwrap();
    let bad = text.replacen("start_flexion_deg = 10.0", "start_flexion_deg = -10.0", 1);
    assert_ne!(bad, text);
    let e = GeometryFile::parse(&bad, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("design.bend.start_flexion_deg"), "{e}");
    let line = 1 + bad[..bad.find("start_flexion_deg = -10.0").unwrap()]
        .matches('\n')
        .count();
    assert!(e.contains(&format!(":{line}")), "{e}");
}

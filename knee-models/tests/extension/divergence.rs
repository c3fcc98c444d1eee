//! A run whose integration fails says so, when and at which flexion, and
//! keeps the last good state; Radau's Newton iterates that wander off the
//! model's reach are steps too long, not failures.

use knee_models::extension::output::simulate;
use knee_models::extension::{Files, Knee};
use knee_models::params::data_dir;
use knee_models::params::simulation::Method;

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("knee-divergence-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn radau_samples_ten_times_finer_than_the_control_period() {
    // With samples every 0.1 ms (the control period is 1 ms) a Newton
    // iterate reached 1.7e47° of flexion at 11 ms, the constrained solve
    // was singular there, and the run failed with that as its cause.
    let mut knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    assert_eq!(knee.simulation.integrator.method, Method::Radau5);
    knee.simulation.integrator.sample_every = 1e-4;
    knee.simulation.activity.end_flexion_deg = 88.0;
    let dir = scratch("fine");
    let summary = simulate(&knee, &dir, |_| ()).expect("the folder is written");
    assert!(summary.completed, "{:?}", summary.failure);
    // 2° at 45°/s is 44 ms, the flexion lagging the desired a little: a
    // sample every 0.1 ms.
    assert!((445..=500).contains(&summary.samples), "{} samples", summary.samples);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_collapsing_step_is_reported_as_a_divergence_with_the_last_good_state() {
    // Dormand-Prince on the stiff patella is held to steps near 0.8 ms: a
    // smallest step of 0.9 ms makes its step size collapse at once.
    let mut knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    knee.simulation.integrator.method = Method::Dopri5;
    knee.simulation.integrator.min_step = 9e-4;
    let dir = scratch("collapse");
    let summary = simulate(&knee, &dir, |_| ()).expect("the folder is written");
    assert!(!summary.completed && !summary.interrupted);
    let why = summary.failure.expect("a failure");
    assert!(
        why.contains("the integration diverged: the step size fell to") && why.contains("error estimate"),
        "{why}"
    );
    assert!(why.starts_with("at t = 0.00") && why.contains("90.0"), "{why}");
    let state = summary.failure_state.expect("the last good state");
    assert_eq!(state.len(), 24);
    assert!(state.values().all(|v| v.is_finite()), "{state:?}");
    assert!((state["flexion"].to_degrees() - 90.0).abs() < 1.0, "{state:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The flexion a failure message gives ("at t = 0.1216 s, 89.91° flexion: ...").
fn flexion_of(why: &str) -> f64 {
    let (_, rest) = why.split_once(" s, ").expect("a time");
    let (deg, _) = rest.split_once("° flexion").expect("a flexion");
    deg.parse().expect("a number")
}

/// The shipped subject with `from` replaced by `to`, in a file of its own.
fn subject_with(from: &str, to: &str, name: &str) -> Files {
    let text = std::fs::read_to_string(data_dir().join("subjects/normal.toml")).unwrap();
    assert!(text.contains(from), "{from}");
    let dir = scratch(name);
    std::fs::create_dir_all(&dir).unwrap();
    let subject = dir.join("subject.toml");
    std::fs::write(&subject, text.replacen(from, to, 1)).unwrap();
    Files {
        subject,
        ..Files::extension_defaults()
    }
}

#[test]
fn overloaded_legs_fail_at_a_flexion_they_reached() {
    // Once reported at "14734467772686682.00° flexion", a Newton iterate's.
    // A tibia a thousand times heavier swings off its surfaces while it
    // relaxes; a body a hundred times heavier has no rest state.
    for (from, to, name) in [
        ("mass = 5.23114", "mass = 5231.14", "tibia"),
        ("body_weight = 900.0", "body_weight = 90000.0", "weight"),
    ] {
        let files = subject_with(from, to, name);
        let knee = Knee::load(&files).expect("the files load");
        let out = scratch(&format!("{name}-out"));
        let summary = simulate(&knee, &out, |_| ()).expect("the folder is written");
        let why = summary.failure.clone().expect("a failure");
        let flexion = if why.starts_with("no rest state") {
            assert!(why.contains("at 90.00° flexion"), "{name}: {why}");
            90.0
        } else {
            let state = summary.failure_state.expect("the last good state");
            assert!(state.values().all(|v| v.is_finite()), "{name}: {state:?}");
            flexion_of(&why)
        };
        assert!((0.0..=91.0).contains(&flexion), "{name}: {why}");
        std::fs::remove_dir_all(&out).unwrap();
        std::fs::remove_dir_all(files.subject.parent().unwrap()).unwrap();
    }
}

//! A run whose integration fails says so, when and at which flexion, and
//! keeps the last good state; Radau's Newton iterates that wander off the
//! model's reach are steps too long, not failures.

use knee_models::extension::output::simulate;
use knee_models::extension::{Files, Knee};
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

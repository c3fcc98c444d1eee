//! The integrator's tolerances: the patella's tilt and spin rates held to
//! their own (`[integrator.atol_of]`), what that costs in accuracy, and a
//! name that is not the knee's refused where it is written.

use knee_models::extension::run::{self, contacts};
use knee_models::extension::{Files, Knee, SetupError};
use knee_models::params::simulation::Method;
use knee_models::params::{SimulationFile, data_dir, parse};

/// The normal knee's contact forces (BW) at each sample of its first 10°
/// of extension under `knee`'s integrator, with the flexion (degrees).
fn first_ten_degrees(knee: &mut Knee) -> Vec<(f64, [f64; 4])> {
    knee.simulation.activity.end_flexion_deg = 80.0;
    let start = run::start(knee).expect("a static start");
    let bw = knee.body_weight();
    let mut samples = Vec::new();
    run::run(knee, &start, |s| {
        let c = contacts(knee, s);
        let f = [c.tf[0], c.tf[1], c.pf[0], c.pf[1]].map(|f| f / bw);
        samples.push((s.t, f));
    })
    .expect("the first 10 degrees run");
    samples
}

#[test]
fn the_shipped_tolerances_keep_the_contact_forces_near_a_tight_run() {
    let mut shipped = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    assert_eq!(
        shipped.simulation.integrator.atol_of.len(),
        2,
        "the patella's tilt and spin rates"
    );
    let mut tight = shipped.clone();
    let i = &mut tight.simulation.integrator;
    (i.method, i.rtol, i.atol, i.speed_atol) = (Method::Dopri5, 1e-7, 1e-9, Some(1e-9));
    i.atol_of.clear();
    let (ours, reference) = (first_ten_degrees(&mut shipped), first_ten_degrees(&mut tight));
    assert!(ours.len() > 200, "{} samples", ours.len());
    let mut worst: f64 = 0.0;
    // Every step ends on a sample, whichever method takes it, but for the
    // last, where each run finds its own end.
    let n = ours.len().min(reference.len()) - 1;
    for ((t, f), (t_ref, f_ref)) in ours[..n].iter().zip(&reference[..n]) {
        assert!((t - t_ref).abs() < 1e-12, "{t} against {t_ref}");
        for (a, b) in f.iter().zip(f_ref) {
            worst = worst.max((a - b).abs());
        }
    }
    // A tenth of the 0.05 BW within which issue 21 asks the forces to agree
    // across flexion rates.
    assert!(worst < 5e-3, "a contact force {worst:e} BW from the tight run");
}

#[test]
fn an_own_tolerance_names_a_coordinate_or_speed_of_the_knee() {
    let src = std::fs::read_to_string(data_dir().join("simulation/extension.toml")).unwrap();
    let wrong = src.replacen("patella_spin_rate = ", "patella_spun_rate = ", 1);
    let dir = std::env::temp_dir().join(format!("knee-tolerance-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("extension.toml");
    std::fs::write(&path, &wrong).unwrap();
    let files = Files {
        simulation: path.clone(),
        ..Files::extension_defaults()
    };
    let Err(SetupError::Param(e)) = Knee::load(&files) else {
        panic!("a misspelt state name is refused as a parameter error");
    };
    assert_eq!(e.key.to_string(), "integrator.atol_of.patella_spun_rate", "{e}");
    let line = wrong[..wrong.find("patella_spun_rate").unwrap()].matches('\n').count() + 1;
    assert_eq!(e.line_col.map(|(l, _)| l), Some(line), "{e}");
    assert!(e.to_string().starts_with(&path.display().to_string()), "{e}");
    assert!(
        e.to_string().contains("patella_spin_rate"),
        "the names it could be: {e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let negative = src.replacen("patella_tilt_rate = 1e-2", "patella_tilt_rate = -1e-2", 1);
    let e = parse::<SimulationFile>("sim.toml", &negative).unwrap_err();
    assert_eq!(e.key.to_string(), "integrator.atol_of.patella_tilt_rate", "{e}");
}

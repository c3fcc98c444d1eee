//! The deep knee bend in motion (`knee simulate dkb`): what holds along a
//! run however far it gets, on a design that bends well past 60°.

use knee_models::extension::run::{contacts, run, start};
use knee_models::extension::{Files, Knee};
use knee_models::model::{NO_LOADS, NQ, NU, dkb, index_of, split};

#[test]
fn along_the_bend_the_mass_centre_stays_over_the_foot_and_the_flexion_on_course() {
    let files = Files {
        implant: Files::implant_path("hermes_aclr"),
        ..Files::bend_defaults()
    };
    let knee = Knee::load(&files).expect("the Hermes stands");
    let s = start(&knee).expect("a rest");
    let motion = knee_models::extension::run::motion(&knee);
    let centre = index_of(&dkb::OUTPUTS, "mass_centre.x in N");
    let (mut seated, mut worst_error, mut reached) = (0usize, 0.0f64, 0.0f64);
    let mut behind = Vec::new();
    let _ = run(&knee, &s, |sample| {
        let c = contacts(&knee, sample);
        if c.tf.iter().chain(&c.pf).any(|f| *f <= 0.0) {
            return;
        }
        seated += 1;
        let (q, u) = split(&sample.x);
        let ud: [f64; NU] = std::array::from_fn(|i| sample.dx[NQ + i]);
        let out = knee.equations.outputs(&knee.host, sample.t, &q, &u, &ud, &NO_LOADS);
        // The foot reaches about 5 cm behind the ankle centre and 20 cm ahead (KD §2.1).
        if !(-0.05..0.20).contains(&out[centre]) {
            behind.push((sample.x[0].to_degrees(), out[centre]));
        }
        let (desired, _) = motion.at(sample.t);
        worst_error = worst_error.max((sample.x[0] - desired).abs().to_degrees());
        reached = reached.max(sample.x[0].to_degrees());
    });
    assert!(seated > 100 && reached > 30.0, "{seated} samples, to {reached}°");
    assert!(
        behind.is_empty(),
        "the mass centre leaves the foot: {:?}",
        &behind[..behind.len().min(5)]
    );
    // The bound on the flexion error (the seed's worst was 0.77°, L993).
    assert!(worst_error < 1.0, "flexion error {worst_error}° by {reached}°");
}

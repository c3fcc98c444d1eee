//! The leg's inputs: it keeps the last state's tissue resultants split by
//! what the drive scales, so a new drive at the same state (the sample after
//! a control update) must give what the tissues themselves give.

use knee_models::extension::ND;
use knee_models::extension::run::start;
use knee_models::extension::{Files, Knee, Leg, drive_of};
use knee_models::model::extension::{NQ, NX};
use knee_models::model::{Wrenches, resultant_wrenches};

/// The normal knee's rest state at 90°, set moving (every speed 0.05 m/s
/// or rad/s, so the ligaments' damping is in the passive part too), and its
/// drive.
fn moving_start(knee: &Knee) -> ([f64; NX], [f64; ND]) {
    let s = start(knee).expect("a rest state");
    let mut x = s.x;
    x[NQ..].iter_mut().for_each(|v| *v += 0.05);
    (x, s.drive)
}

fn largest_difference(a: &Wrenches, b: &Wrenches) -> f64 {
    let (a, b) = (a.iter().flatten().flatten(), b.iter().flatten().flatten());
    a.zip(b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

fn largest(w: &Wrenches) -> f64 {
    w.iter().flatten().flatten().fold(0.0, |m: f64, v| m.max(v.abs()))
}

#[test]
fn a_new_drive_at_the_same_state_gives_the_tissues_own_resultants() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let (x, drive) = moving_start(&knee);
    let mut changed = drive;
    changed[0] *= 1.7;
    changed[2] += 0.3;
    let leg = Leg::new(&knee);
    let first = leg.wrenches(&x, &drive);
    let reused = leg.wrenches(&x, &changed);
    let fresh = Leg::new(&knee).wrenches(&x, &changed);
    let states = knee.body_states(&x);
    let expected = resultant_wrenches(&knee.tissues.evaluate(&states, &drive_of(&changed)).loads, &states);
    let scale = largest(&expected);
    assert!(scale > 10.0, "the tissues load the leg: {scale}");
    assert!(largest_difference(&reused, &fresh) <= 1e-12 * scale);
    assert!(largest_difference(&reused, &expected) <= 1e-12 * scale);
    // The drive matters: Q_T rose by 70 %, so the inputs moved.
    assert!(largest_difference(&first, &reused) > 1e-3 * scale);
    // At another state the leg evaluates its tissues afresh.
    let mut y = x;
    y[0] += 1e-3;
    let other = leg.wrenches(&y, &drive);
    assert!(largest_difference(&other, &Leg::new(&knee).wrenches(&y, &drive)) <= 1e-12 * scale);
}

#[test]
fn the_settling_leg_damps_with_either_drive() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let (x, drive) = moving_start(&knee);
    let mut changed = drive;
    changed[0] *= 0.5;
    let settling = Leg::settling(&knee, 0.02);
    settling.wrenches(&x, &drive);
    let damped = settling.wrenches(&x, &changed);
    let free = Leg::new(&knee).wrenches(&x, &changed);
    let fresh = Leg::settling(&knee, 0.02).wrenches(&x, &changed);
    let scale = largest(&free);
    assert!(largest_difference(&damped, &fresh) <= 1e-12 * scale);
    // 0.05 m/s and rad/s over 20 ms on the tibia's kilograms: newtons of damping.
    assert!(largest_difference(&damped, &free) > 1e-2);
}

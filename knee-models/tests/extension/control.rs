//! The flexion controller on a plant whose answer is known: a shank
//! swinging about the knee, `J θ'' = -r Q_T + m g d sin θ`, extended at a
//! constant rate from 90° to 0° with the seed's zero-order hold. The gains
//! of the shipped file place the error dynamics' poles at -9 rad/s for
//! `b = r / J = 0.5`, so the ramp is followed to a fraction of a degree
//! (0.33°, with the shipped acceleration filter), and with gains that are
//! rates the tracking does not depend on the control period.

use knee_models::extension::flexion_control::{FlexionController, Motion};
use knee_models::extension::{ND, drive_array};
use knee_models::model::extension::{NQ, NX};
use knee_models::params::{ControllerFile, data_dir};

const J: f64 = 0.5;
const R: f64 = 0.25;
const GRAVITY_MOMENT: f64 = 13.6;

/// θ'' of the plant at flexion `theta` under `qt`.
fn acceleration(theta: f64, qt: f64) -> f64 {
    (-R * qt + GRAVITY_MOMENT * theta.cos()) / J
}

/// Runs the plant under the controller with `period`, returning the largest
/// |flexion error| in degrees after the first 0.1 s, and the final Q_T.
fn track(period: f64) -> (f64, f64) {
    let mut file = ControllerFile::load(data_dir().join("controller/extension.toml")).expect("controller file");
    file.flexion.period = period;
    let rate = -45f64.to_radians();
    let motion = Motion {
        start: 90f64.to_radians(),
        rate,
        hold: 0.0,
    };
    // Start on the path, moving with it, with the Q_T that holds it.
    let (mut theta, mut omega) = (motion.start, rate);
    let hold = GRAVITY_MOMENT * theta.cos() / R;
    let factors = [(knee_models::params::Muscle::VI, 1.0)].into();
    let mut c = FlexionController::new(&file, motion, drive_array(hold, &factors), 900.0);
    let mut drive: [f64; ND] = c.drive;
    let (mut t, mut worst) = (0.0, 0.0f64);
    let sub = 20;
    while t < 2.0 {
        let mut x = [0.0; NX];
        let mut dx = [0.0; NX];
        x[0] = theta;
        x[NQ] = omega;
        dx[NQ] = acceleration(theta, drive[0]);
        drive = c.update(t, &x, &dx).expect("no saturation");
        // RK4 substeps over the period, the drive held.
        let h = period / sub as f64;
        for _ in 0..sub {
            let f = |th: f64, om: f64| (om, acceleration(th, drive[0]));
            let k1 = f(theta, omega);
            let k2 = f(theta + h / 2.0 * k1.0, omega + h / 2.0 * k1.1);
            let k3 = f(theta + h / 2.0 * k2.0, omega + h / 2.0 * k2.1);
            let k4 = f(theta + h * k3.0, omega + h * k3.1);
            theta += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            omega += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        t += period;
        if t > 0.1 {
            worst = worst.max((theta - motion.at(t).0).abs().to_degrees());
        }
    }
    (worst, drive[0])
}

#[test]
fn the_ramp_is_followed_closely() {
    let (worst, qt) = track(1e-3);
    // Within the bound on the mean error, here on the largest
    // (0.33° measured; the poles at -30 rad/s gave 0.05°).
    assert!(worst < 0.5, "largest error {worst}°");
    // At full extension Q_T holds the whole gravity moment.
    assert!((qt - GRAVITY_MOMENT / R).abs() < 0.5, "final Q_T {qt}");
}

#[test]
fn the_tracking_does_not_depend_on_the_period() {
    let (coarse, _) = track(1e-3);
    let (fine, _) = track(1e-4);
    assert!(
        (coarse - fine).abs() < 0.2 * fine.max(1e-3),
        "1 ms: {coarse}°, 0.1 ms: {fine}°"
    );
}

#[test]
fn the_fed_back_acceleration_lags_by_the_filters_time_constant() {
    let mut file = ControllerFile::load(data_dir().join("controller/extension.toml")).expect("controller file");
    let tau = 0.02;
    file.flexion.acceleration_filter = tau;
    let motion = Motion {
        start: 1.0,
        rate: 0.0,
        hold: 0.0,
    };
    let factors = [(knee_models::params::Muscle::VI, 1.0)].into();
    let mut c = FlexionController::new(&file, motion, drive_array(100.0, &factors), 900.0);
    // On the motion and at rest, Q_T changes only by h Kfa times the
    // filtered acceleration: a step of 1 rad/s² reaches 1 - (τ/(τ + h))^n
    // of itself after n updates, 63 % after about τ.
    let mut x = [0.0; NX];
    x[0] = 1.0;
    let mut dx = [0.0; NX];
    let h = 1e-3;
    c.update(0.0, &x, &dx).expect("first update");
    dx[NQ] = 1.0;
    let mut qt = c.drive[0];
    for n in 1..=40 {
        let next = c.update(n as f64 * h, &x, &dx).expect("update")[0];
        let filtered = (next - qt) / (h * file.flexion.kfa);
        let want = 1.0 - (tau / (tau + h)).powi(n);
        assert!((filtered - want).abs() < 1e-9, "update {n}: {filtered} against {want}");
        qt = next;
    }
}

#[test]
fn a_saturated_quadriceps_fails_with_the_flexion() {
    let file = ControllerFile::load(data_dir().join("controller/extension.toml")).expect("controller file");
    let motion = Motion {
        start: 1.0,
        rate: -1.0,
        hold: 0.0,
    };
    let factors = [(knee_models::params::Muscle::VI, 1.0)].into();
    // 8990 N is 9.99 BW; one update 10 ms later with the knee 11.5° behind
    // the motion takes Q_TOT above 10 BW.
    let mut c = FlexionController::new(&file, motion, drive_array(8990.0, &factors), 900.0);
    let mut x = [0.0; NX];
    x[0] = 1.2;
    let dx = [0.0; NX];
    c.update(0.0, &x, &dx).expect("first update");
    let err = c.update(0.01, &x, &dx).expect_err("Q_TOT above 10 BW");
    assert!(err.contains("saturated") && err.contains("68.75°"), "{err}");
}

#[test]
fn the_stabiliser_shifts_force_from_vm_to_vl_as_the_tilt_grows() {
    use knee_models::model::extension::State;
    let mut file = ControllerFile::load(data_dir().join("controller/extension.toml")).expect("controller file");
    file.patella.gain = 10.0;
    file.patella.step = 0.001;
    let motion = Motion {
        start: 1.0,
        rate: 0.0,
        hold: 0.0,
    };
    let factors = file.quadriceps.factors.clone();
    let mut c = FlexionController::new(&file, motion, drive_array(50.0, &factors), 900.0);
    let dx = [0.0; NX];
    let mut drives = Vec::new();
    for (k, tilt) in [0.0, 0.01, 0.02, 0.02].into_iter().enumerate() {
        let x = State {
            flexion: 1.0,
            patella_tilt: tilt,
            ..Default::default()
        }
        .to_array();
        drives.push(c.update(1e-3 * k as f64, &x, &dx).expect("no saturation"));
    }
    // VL is drive[1], VM drive[4]; the first update has no tilt change to act on.
    let (vl, vm) = (
        factors[&knee_models::params::Muscle::VL],
        factors[&knee_models::params::Muscle::VM],
    );
    assert_eq!((drives[0][1], drives[0][4]), (vl, vm));
    // 10 per rad × 0.01 rad.
    assert!((drives[1][1] - (vl + 0.1)).abs() < 1e-12 && (drives[1][4] - (vm - 0.1)).abs() < 1e-12);
    // The tilt grew again the same way: the constant step is added.
    assert!((drives[2][1] - (vl + 0.201)).abs() < 1e-12, "{:?}", drives[2]);
    // No change, no shift; and the factors stay within the file's range.
    assert_eq!(drives[3][1], drives[2][1]);
    assert!(
        drives
            .iter()
            .all(|d| d[1] >= file.quadriceps.min && d[4] <= file.quadriceps.max)
    );
}

/// The stabiliser answers a growing tilt with VL: at the normal knee's rest
/// state, more VL turns the patella towards negative tilt and more VM
/// towards positive, which is the direction `FlexionController` assumes.
#[test]
fn vl_and_vm_turn_the_patella_opposite_ways() {
    use kane_runtime::Dynamics;
    use knee_models::extension::run::start;
    use knee_models::extension::{Files, Knee, Leg};
    use knee_models::model::extension::SPEEDS;
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let s = start(&knee).expect("a rest state");
    let tilt = NQ
        + SPEEDS
            .iter()
            .position(|n| *n == "patella_tilt_rate")
            .expect("a tilt speed");
    let tilt_acceleration = |muscle: usize| {
        let mut d = s.drive;
        d[muscle] += 0.5;
        Leg::new(&knee).rhs(0.0, &s.x, &d).expect("solves").0[tilt]
    };
    let (vl, vm) = (tilt_acceleration(1), tilt_acceleration(4));
    assert!(vl < 0.0 && vm > 0.0, "tilt accelerations: VL {vl:e}, VM {vm:e} rad/s²");
}

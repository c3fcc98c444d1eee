//! Generated models run by the runtime's simulation driver: energy
//! conservation of the double pendulum, the rolling disk's constraints kept
//! by projection and its contact force in steady rolling, a pendulum's
//! quarter period found as a stop event, and a violated constraint reported
//! with its time.

#[allow(dead_code)]
mod pendulum {
    include!(concat!(env!("OUT_DIR"), "/pendulum.rs"));
}
#[allow(dead_code)]
mod double_pendulum {
    include!(concat!(env!("OUT_DIR"), "/double_pendulum.rs"));
}
#[allow(dead_code)]
mod rolling_disk {
    include!(concat!(env!("OUT_DIR"), "/rolling_disk.rs"));
}

use kane_runtime::integrate::{Dopri5, Rk4, Tolerance};
use kane_runtime::{Cause, Dynamics, Simulation};

fn tight() -> Dopri5 {
    Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-10))
}

#[test]
fn double_pendulum_conserves_energy_over_10_s() {
    use double_pendulum as g;
    let p = g::Params::default();
    let energy = |x: &[f64; g::NX]| {
        let (q, u) = g::split(x);
        let (t, v) = g::energy(&p, &(), 0.0, &q, &u, &[]);
        t + v
    };
    let x0 = [1.2, -0.5, 0.0, 0.8];
    let e0 = energy(&x0);
    let mut worst = 0.0f64;
    let model = g::Model { params: &p, host: &() };
    let summary = Simulation::until(10.0)
        .run(&model, &mut tight(), 0.0, x0, [], |s| {
            worst = worst.max(((energy(&s.x) - e0) / e0).abs());
        })
        .expect("integrates");
    assert_eq!(summary.t, 10.0);
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

/// Index of `name` in `names`.
fn at(names: &[&str], name: &str) -> usize {
    names
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

/// A disk leaning by 0.3 rad, turning and spinning, with its height and
/// centre velocity not yet consistent with the constraints.
fn leaning_disk(p: &rolling_disk::Params) -> [f64; rolling_disk::NX] {
    use rolling_disk as g;
    let mut x0 = [0.0; g::NX];
    x0[at(&g::COORDINATES, "lean")] = 0.3;
    x0[at(&g::COORDINATES, "z")] = p.r;
    x0[g::NQ + at(&g::SPEEDS, "yaw_rate")] = 0.8;
    x0[g::NQ + at(&g::SPEEDS, "spin_rate")] = 6.0;
    x0
}

#[test]
fn rolling_disk_stays_on_its_constraints_for_10_s_with_projection() {
    use rolling_disk as g;
    let p = g::Params::default();
    let model = g::Model { params: &p, host: &() };
    // The projection at the start makes the state consistent.
    let x0 = leaning_disk(&p);
    let energy = |x: &[f64; g::NX]| {
        let (q, u) = g::split(x);
        let (t, v) = g::energy(&p, &(), 0.0, &q, &u, &[]);
        t + v
    };
    let mut worst = 0.0f64;
    let mut energies = Vec::new();
    let summary = Simulation::until(10.0)
        .project(1e-12)
        .sample_every(0.01)
        .run(&model, &mut Rk4 { h: 1e-3 }, 0.0, x0, [], |s| {
            worst = worst.max(model.residuals(s.t, &s.x, &s.r).max());
            energies.push(energy(&s.x));
        })
        .expect("integrates");
    assert_eq!(summary.t, 10.0);
    assert_eq!(energies.len(), 1001, "a sample every 10 ms, both ends included");
    assert!(worst < 1e-9, "constraint residual {worst:e}");
    assert!(summary.worst_residuals.max() < 1e-9, "{:?}", summary.worst_residuals);
    // Rolling without slip does no work: the energy stays (to the
    // integrator's accuracy, not the projection's tolerance).
    let drift = energies.iter().map(|e| (e - energies[0]).abs()).fold(0.0, f64::max) / energies[0];
    assert!(drift < 1e-6, "relative energy drift {drift:e}");
}

#[test]
fn rolling_disk_carries_its_weight_in_steady_rolling() {
    use rolling_disk as g;
    let p = g::Params::default();
    let model = g::Model { params: &p, host: &() };
    // Upright, rolling straight along N.x: spin rate w, x_rate = r w, the
    // centre at height r.
    let w = 3.0;
    let mut x0 = [0.0; g::NX];
    x0[at(&g::COORDINATES, "z")] = p.r;
    x0[g::NQ + at(&g::SPEEDS, "spin_rate")] = w;
    x0[g::NQ + at(&g::SPEEDS, "x_rate")] = p.r * w;
    let (normal, lean) = (at(&g::MULTIPLIERS, "normal"), at(&g::COORDINATES, "lean"));
    let mut worst = 0.0f64;
    let mut end = x0;
    Simulation::until(10.0)
        .project(1e-12)
        .run(&model, &mut Rk4 { h: 1e-3 }, 0.0, x0, [], |s| {
            worst = worst.max((s.lambda[normal] - p.m * p.g).abs()).max(s.x[lean].abs());
            end = s.x;
        })
        .expect("integrates");
    assert!(worst < 1e-9, "normal force or lean off by {worst:e}");
    let x = end[at(&g::COORDINATES, "x")];
    assert!((x - 10.0 * p.r * w).abs() < 1e-8, "rolled {x} m in 10 s");
}

/// The complete elliptic integral of the first kind, by the
/// arithmetic-geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-16 {
        (a, b) = ((a + b) / 2.0, (a * b).sqrt());
    }
    std::f64::consts::FRAC_PI_2 / a
}

#[test]
fn a_released_pendulum_reaches_the_bottom_after_a_quarter_period() {
    use pendulum as g;
    let p = g::Params::default();
    let model = g::Model { params: &p, host: &() };
    let theta0: f64 = 2.0;
    let summary = Simulation::until(10.0)
        .stop_when("bottom", |s| -s.x[0])
        .run(&model, &mut tight(), 0.0, [theta0, 0.0], [], |_| {})
        .expect("integrates");
    let quarter = (p.l / p.g).sqrt() * elliptic_k((theta0 / 2.0).sin());
    assert_eq!(summary.stopped_by.as_deref(), Some("bottom"));
    assert!((summary.t - quarter).abs() < 1e-9, "{} vs {quarter}", summary.t);
}

#[test]
fn a_violated_constraint_stops_the_run_with_its_time() {
    use rolling_disk as g;
    let p = g::Params::default();
    let model = g::Model { params: &p, host: &() };
    let mut x0 = leaning_disk(&p);
    // Consistent at the start, then left to drift under a coarse step.
    model.project(0.0, &mut x0, &[], 1e-14).expect("projects");
    let mut last = 0.0;
    let err = Simulation::until(10.0)
        .max_residual(1e-6)
        .run(&model, &mut Rk4 { h: 0.05 }, 0.0, x0, [], |s| last = s.t)
        .expect_err("drifts off the constraints");
    assert!(matches!(err.cause, Cause::ConstraintViolated { .. }), "{err}");
    assert!(
        err.t > 0.0 && err.t > last - 1e-12,
        "failed at {} after reporting {last}",
        err.t
    );
    assert!(
        err.to_string()
            .starts_with(&format!("at t = {} s: a constraint is violated", err.t)),
        "{err}"
    );
}

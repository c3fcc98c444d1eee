//! Models run from their files (`kane::interpreted`, the compiled tapes
//! behind `kane simulate`): the same right-hand side, multipliers,
//! residuals, energies and outputs as the generated Rust to 1e-12 at
//! random states; and the physics of runs with the runtime's driver on
//! vectors: a pendulum's exact period, the double pendulum's energy and
//! the rolling disk's constraints.

mod common;

use kane::codegen::eval::Values;
use kane::codegen::model::Built;
use kane::interpreted::Interpreted;
use kane_runtime::integrate::{Dopri5, Rk4, Tolerance};
use kane_runtime::{DynSimulation, Dynamics, System};

#[path = "support/splitmix.rs"]
mod splitmix;

#[macro_use]
#[path = "support/generated.rs"]
mod generated_modules;

generated!(
    pendulum,
    double_pendulum,
    rolling_disk,
    free_body,
    n_link_pendulum_8,
    whipple_bicycle
);

/// The model `name` from its file with its default constants.
fn interpreted(name: &str) -> (Built, Interpreted) {
    let b = common::model(name);
    let (values, _) = b.state(&[], &Values::new()).expect("a consistent state");
    let constants: Vec<f64> = b.constants.iter().map(|c| values.0[c]).collect();
    let model = Interpreted::new(&b, &constants).expect("compiles");
    (b, model)
}

/// 20 states in [-1, 1) from a fixed SplitMix64 sequence.
fn states(n: usize) -> Vec<Vec<f64>> {
    let mut next = splitmix::uniform(0x1234_5678);
    (0..20).map(|_| (0..n).map(|_| next()).collect()).collect()
}

/// `a` and `b` agree to `1e-12` relative to the larger entry of `b` (or
/// absolutely below 1).
fn close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * scale,
            "{what}[{i}]: interpreted {x} vs generated {y}"
        );
    }
}

/// The interpreted model against the generated module `$m` at 20 states.
macro_rules! agrees {
    ($m:ident) => {{
        use $m as g;
        let (b, model) = interpreted(stringify!($m));
        let p = g::Params::default();
        let generated = g::Model { params: &p, host: &() };
        assert_eq!(model.nx(), g::NX);
        let r = vec![0.0; g::NR];
        let mut compared = 0;
        for x in states(g::NX) {
            let xa: [f64; g::NX] = x.clone().try_into().expect("NX");
            let expected = g::rhs(&p, &(), 0.3, &xa, &[0.0; g::NR]);
            let got = System::rhs(&model, 0.3, &x, &r);
            let (Ok((dx, lambda)), Ok((gdx, glambda))) = (&got, &expected) else {
                // A state where W is singular fails both ways alike.
                assert_eq!(got.err(), expected.err(), "{x:?}");
                continue;
            };
            compared += 1;
            close("x'", dx, gdx);
            close("λ", lambda, glambda);
            let (q, u) = g::split(&xa);
            let (t, v) = g::energy(&p, &(), 0.3, &q, &u, &[0.0; g::NR]);
            let (ti, vi) = model.energy(0.3, &x, &r);
            close("(T, V)", &[ti, vi], &[t, v]);
            let udot: [f64; g::NU] = std::array::from_fn(|i| gdx[g::NQ + i]);
            let outputs = g::outputs(&p, &(), 0.3, &q, &u, &udot, &[0.0; g::NR]);
            close("outputs", &model.outputs(0.3, &x, &r, &udot), &outputs);
            let res = Dynamics::residuals(&generated, 0.3, &xa, &[0.0; g::NR]);
            let resi = System::residuals(&model, 0.3, &x, &r);
            close(
                "residuals",
                &[resi.position, resi.velocity],
                &[res.position, res.velocity],
            );
        }
        assert!(compared >= 15, "{}: only {compared} regular states", b.name);
    }};
}

#[test]
fn the_interpreted_pendulums_are_the_generated_ones() {
    agrees!(pendulum);
    agrees!(double_pendulum);
    agrees!(n_link_pendulum_8);
}

#[test]
fn the_interpreted_rolling_disk_is_the_generated_one() {
    agrees!(rolling_disk);
}

#[test]
fn the_interpreted_free_body_in_general_speeds_is_the_generated_one() {
    agrees!(free_body);
}

#[test]
fn the_interpreted_bicycle_is_the_generated_one() {
    agrees!(whipple_bicycle);
}

/// The complete elliptic integral of the first kind `K(k)`, by the
/// arithmetic-geometric mean: `K = π / (2 agm(1, √(1 - k²)))`.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    // Quadratic convergence: ten steps reach rounding from any k < 1.
    for _ in 0..10 {
        (a, b) = ((a + b) / 2.0, (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn the_pendulum_swings_with_its_exact_period() {
    // From rest at θ0 the pendulum first passes the bottom after a quarter
    // of T = 4 K(sin(θ0/2)) √(l/g), found as a stop event.
    let (_, model) = interpreted("pendulum");
    for theta0 in [0.01, 1.0, 2.5] {
        let quarter = elliptic_k((theta0 / 2.0f64).sin()) * (1.0 / 9.81f64).sqrt();
        let summary = DynSimulation::until(10.0)
            .stop_when("bottom", |s| -s.x[0])
            .integrate(
                &model,
                &mut Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-10)),
                0.0,
                vec![theta0, 0.0],
                vec![],
                |_| {},
            )
            .expect("swings");
        assert_eq!(summary.stopped_by.as_deref(), Some("bottom"));
        assert!(
            (summary.t - quarter).abs() < 1e-9,
            "θ0 = {theta0}: {} vs {quarter}",
            summary.t
        );
    }
    // And at small amplitude, the linear solution θ0 cos(ω t) throughout.
    let omega = 9.81f64.sqrt();
    let mut worst = 0.0f64;
    DynSimulation::until(5.0)
        .sample_every(0.01)
        .integrate(&model, &mut Rk4 { h: 1e-3 }, 0.0, vec![1e-4, 0.0], vec![], |s| {
            worst = worst.max((s.x[0] - 1e-4 * (omega * s.t).cos()).abs());
        })
        .expect("swings");
    // The nonlinearity shifts the frequency by θ0²/16 ≈ 6e-10 relative.
    assert!(worst < 1e-4 * 1e-8, "{worst:e}");
}

#[test]
fn the_interpreted_double_pendulum_conserves_energy() {
    let (_, model) = interpreted("double_pendulum");
    let energy = |x: &[f64]| {
        let (t, v) = model.energy(0.0, x, &[]);
        t + v
    };
    let x0 = vec![1.2, -0.5, 0.0, 0.8];
    let e0 = energy(&x0);
    let mut worst = 0.0f64;
    let summary = DynSimulation::until(10.0)
        .integrate(
            &model,
            &mut Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-10)),
            0.0,
            x0,
            vec![],
            |s| worst = worst.max(((energy(&s.x) - e0) / e0).abs()),
        )
        .expect("integrates");
    assert_eq!(summary.t, 10.0);
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

#[test]
fn the_interpreted_rolling_disk_keeps_its_constraints() {
    let (b, model) = interpreted("rolling_disk");
    // Leaning by 0.3 rad, turning and spinning; the dependent coordinate
    // and speeds solved from the constraints.
    let set = common::set(&[("lean", 0.3), ("yaw_rate", 0.4), ("spin_rate", 5.0)]);
    let (values, _) = b.state(&set, &Values::new()).expect("consistent");
    let eq = &b.equations;
    let x0: Vec<f64> = eq.coordinates.iter().chain(&eq.speeds).map(|s| values.0[s]).collect();
    assert!(System::residuals(&model, 0.0, &x0, &vec![]).max() < 1e-12);
    let mut normal = Vec::new();
    let summary = DynSimulation::until(3.0)
        .project(1e-12)
        .max_residual(1e-9)
        .sample_every(0.05)
        .integrate(
            &model,
            &mut Dopri5::new(Tolerance::uniform(1e-9, 1e-9, 1e-10)),
            0.0,
            x0,
            vec![],
            |s| normal.push(s.lambda[0]),
        )
        .expect("rolls");
    assert_eq!(summary.t, 3.0);
    assert!(summary.worst_residuals.max() < 1e-9, "{:?}", summary.worst_residuals);
    // The ground holds the disk up: the normal force stays positive, about
    // its weight m g = 9.81 N.
    assert!(normal.iter().all(|n| *n > 0.0), "{normal:?}");
    let mean = normal.iter().sum::<f64>() / normal.len() as f64;
    assert!((mean - 9.81).abs() < 3.0, "mean normal force {mean}");
}

#[test]
fn a_model_with_host_functions_is_refused_by_name() {
    let b = common::model("planar_knee");
    let err = Interpreted::new(&b, &vec![1.0; b.constants.len()])
        .err()
        .expect("host code is refused");
    assert!(err.to_string().contains("external function"), "{err}");
}

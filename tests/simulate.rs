//! Generated models integrated with the runtime: energy conservation of the
//! double pendulum, and the rolling disk's contact force in steady rolling.

#[allow(dead_code)]
mod double_pendulum {
    include!(concat!(env!("OUT_DIR"), "/double_pendulum.rs"));
}
#[allow(dead_code)]
mod rolling_disk {
    include!(concat!(env!("OUT_DIR"), "/rolling_disk.rs"));
}

use kane_runtime::integrate::{Tolerance, dopri5, rk4};

#[test]
fn double_pendulum_conserves_energy_over_10_s() {
    use double_pendulum as g;
    let p = g::Params::default();
    let energy = |x: &[f64; g::NX]| {
        let (q, u) = ([x[0], x[1]], [x[2], x[3]]);
        let k = g::OUTPUTS
            .iter()
            .position(|n| *n == "energy")
            .expect("an energy output");
        g::outputs(&p, &(), 0.0, &q, &u, &[0.0; g::NU], &[])[k]
    };
    let x0 = [1.2, -0.5, 0.0, 0.8];
    let e0 = energy(&x0);
    let mut worst = 0.0f64;
    let tol = Tolerance {
        rtol: 1e-12,
        atol: 1e-12,
        min_step: 1e-10,
    };
    dopri5(
        |t, x| g::rhs(&p, &(), t, x, &[]).map(|r| r.0),
        0.0,
        x0,
        10.0,
        tol,
        |_, x| {
            worst = worst.max(((energy(x) - e0) / e0).abs());
        },
    )
    .expect("integrates");
    assert!(worst < 1e-8, "relative energy drift {worst:e}");
}

#[test]
fn rolling_disk_carries_its_weight_in_steady_rolling() {
    use rolling_disk as g;
    let p = g::Params::default();
    // Upright, rolling straight along N.x: spin rate w, x_rate = r w, the
    // centre at height r.
    let w = 3.0;
    let idx = |name: &str| g::SPEEDS.iter().position(|s| *s == name).expect("a speed");
    let mut x0 = [0.0; g::NX];
    x0[g::COORDINATES.iter().position(|s| *s == "z").expect("z")] = p.r;
    x0[g::NQ + idx("spin_rate")] = w;
    x0[g::NQ + idx("x_rate")] = p.r * w;
    let normal = g::MULTIPLIERS.iter().position(|s| *s == "normal").expect("normal");
    let lean = g::COORDINATES.iter().position(|s| *s == "lean").expect("lean");
    let mut worst = 0.0f64;
    let end = rk4(
        |t, x| g::rhs(&p, &(), t, x, &[]).map(|r| r.0),
        0.0,
        x0,
        1e-3,
        1000,
        |t, x| {
            let (_, lambda) = g::rhs(&p, &(), t, x, &[]).expect("solves");
            worst = worst.max((lambda[normal] - p.m * p.g).abs()).max(x[lean].abs());
        },
    )
    .expect("integrates");
    assert!(worst < 1e-9, "normal force or lean off by {worst:e}");
    let x = end[g::COORDINATES.iter().position(|s| *s == "x").expect("x")];
    assert!((x - p.r * w).abs() < 1e-9, "rolled {x} m in 1 s");
}

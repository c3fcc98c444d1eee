//! The example gallery against closed forms and an independent
//! recursive Newton-Euler implementation.

mod common;
#[path = "../kane-codegen/tests/support/planar_rnea.rs"]
mod planar_rnea;

use common::{close, eval, lin, model, multiplier, value};

#[test]
fn pendulum_matches_closed_form() {
    let b = model("pendulum");
    for q in [-2.0, -0.3, 0.0, 0.7, 2.5] {
        let (_, _, ev) = eval(&b, &[("q", q), ("u", 1.3), ("l", 0.8), ("m", 2.0)]);
        close(ev.mass_matrix[(0, 0)], 2.0 * 0.64, 1e-12, "M");
        close(ev.udot[0], -9.81 / 0.8 * q.sin(), 1e-12, "u'");
    }
}

#[test]
fn double_pendulum_matches_closed_form() {
    let b = model("double_pendulum");
    let (m1, m2, l1, l2, g) = (1.5, 0.7, 1.1, 0.6, 9.81);
    for &(q1, q2, u1, u2) in &[(0.3, -0.4, 0.5, 2.0), (2.0, 1.0, -1.0, 0.3), (0.0, 0.0, 0.0, 0.0)] {
        let (_, _, ev) = eval(
            &b,
            &[
                ("m1", m1),
                ("m2", m2),
                ("l1", l1),
                ("l2", l2),
                ("q1", q1),
                ("q2", q2),
                ("u1", u1),
                ("u2", u2),
            ],
        );
        let c = (q1 - q2).cos();
        let s = (q1 - q2).sin();
        let m = [
            [(m1 + m2) * l1 * l1, m2 * l1 * l2 * c],
            [m2 * l1 * l2 * c, m2 * l2 * l2],
        ];
        let f = [
            -m2 * l1 * l2 * s * u2 * u2 - (m1 + m2) * g * l1 * q1.sin(),
            m2 * l1 * l2 * s * u1 * u1 - m2 * g * l2 * q2.sin(),
        ];
        for (i, row) in m.iter().enumerate() {
            close(ev.forcing[i], f[i], 1e-12, "f");
            for (j, mij) in row.iter().enumerate() {
                close(ev.mass_matrix[(i, j)], *mij, 1e-12, "M");
            }
        }
    }
}

#[test]
fn double_pendulum_energy_output_is_conserved_along_a_trajectory() {
    // RK4 on the evaluated equations; the `energy` output must stay put.
    let b = model("double_pendulum");
    let deriv = |x: [f64; 4]| {
        let (_, _, ev) = eval(&b, &[("q1", x[0]), ("q2", x[1]), ("u1", x[2]), ("u2", x[3])]);
        [x[2], x[3], ev.udot[0], ev.udot[1]]
    };
    let energy = |x: [f64; 4]| {
        let (values, _, _) = eval(&b, &[("q1", x[0]), ("q2", x[1]), ("u1", x[2]), ("u2", x[3])]);
        let e = &b
            .outputs
            .iter()
            .find(|o| o.name == "energy")
            .expect("an energy output")
            .values;
        kane::codegen::eval::eval(e[0], &values).expect("evaluates")
    };
    let mut x = [1.2, -0.5, 0.0, 0.8];
    let e0 = energy(x);
    let h = 1e-3;
    for _ in 0..500 {
        let add =
            |a: [f64; 4], k: [f64; 4], s: f64| [a[0] + s * k[0], a[1] + s * k[1], a[2] + s * k[2], a[3] + s * k[3]];
        let k1 = deriv(x);
        let k2 = deriv(add(x, k1, h / 2.0));
        let k3 = deriv(add(x, k2, h / 2.0));
        let k4 = deriv(add(x, k3, h));
        for i in 0..4 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    close(energy(x), e0, 1e-9, "energy after 0.5 s");
}

#[test]
fn spherical_pendulum_matches_closed_form() {
    let b = model("spherical_pendulum");
    let (m, l, g) = (1.0, 1.0, 9.81);
    for &(q1, q2, u1, u2) in &[(0.3, 0.2, 0.5, -1.0), (-1.0, 0.9, 2.0, 0.4)] {
        let (_, _, ev) = eval(&b, &[("q1", q1), ("q2", q2), ("u1", u1), ("u2", u2)]);
        let (s2, c2) = (f64::sin(q2), f64::cos(q2));
        close(ev.mass_matrix[(0, 0)], m * l * l * c2 * c2, 1e-12, "M11");
        close(ev.mass_matrix[(1, 1)], m * l * l, 1e-12, "M22");
        close(ev.mass_matrix[(0, 1)], 0.0, 1e-12, "M12");
        close(
            ev.forcing[0],
            2.0 * m * l * l * s2 * c2 * u1 * u2 - m * g * l * q1.sin() * c2,
            1e-12,
            "f1",
        );
        close(
            ev.forcing[1],
            -m * l * l * s2 * c2 * u1 * u1 - m * g * l * q1.cos() * s2,
            1e-12,
            "f2",
        );
    }
}

#[test]
fn rolling_disk_contact_forces_are_named_multipliers() {
    let b = model("rolling_disk");
    // Upright, rolling straight: the ground carries the weight, no friction.
    let (v, _, ev) = eval(&b, &[("spin_rate", 4.0), ("m", 2.0)]);
    close(multiplier(&b, &ev, "normal"), 2.0 * 9.81, 1e-12, "normal force");
    close(multiplier(&b, &ev, "friction_x"), 0.0, 1e-12, "friction x");
    close(multiplier(&b, &ev, "friction_y"), 0.0, 1e-12, "friction y");
    close(value(&v, "x_rate"), 0.5 * 4.0, 1e-12, "rolling speed r*omega");
    assert!(ev.udot.iter().all(|a| a.abs() < 1e-12), "steady rolling: {:?}", ev.udot);
    // Leaning at rest: Newton's second law for the whole disk links the
    // multipliers to the mass centre's acceleration.
    let (values, _, ev) = eval(&b, &[("lean", 0.3), ("lean_rate", 0.5)]);
    let outputs = b
        .evaluate_outputs(&values, ev.udot.as_slice(), &values)
        .expect("outputs");
    let k = b
        .outputs
        .iter()
        .position(|o| o.name == "centre_acceleration")
        .expect("an output");
    let a = &outputs[k];
    close(multiplier(&b, &ev, "friction_x"), a[0], 1e-10, "x: F = m a");
    close(multiplier(&b, &ev, "friction_y"), a[1], 1e-10, "y: F = m a");
    close(multiplier(&b, &ev, "normal") - 9.81, a[2], 1e-10, "z: N - m g = m a");
}

#[test]
fn rolling_disk_is_stable_above_the_critical_speed() {
    // A thin disk rolling upright is stable above v = sqrt(g r / 3).
    let b = model("rolling_disk");
    let r = 0.5;
    let critical = (9.81 * r / 3.0f64).sqrt();
    let growth = |v: f64| {
        let l = lin(
            &b,
            &[("spin_rate", v / r)],
            Some(&["lean", "yaw_rate", "lean_rate", "spin_rate"]),
        );
        l.eigenvalues()
            .expect("eigenvalues")
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(growth(0.8 * critical) > 1e-3, "slow rolling must be unstable");
    assert!(growth(1.2 * critical).abs() < 1e-9, "fast rolling is neutrally stable");
}

#[test]
fn n_link_chains_match_recursive_newton_euler() {
    for n in [4, 8] {
        let b = model(&format!("n_link_pendulum_{n}"));
        let p = planar_rnea::Params {
            m: 1.3,
            l: 0.7,
            g: 9.81,
        };
        let q: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 + 1.0).sin()).collect();
        let u: Vec<f64> = (0..n).map(|i| 0.5 * (i as f64 * 0.7).cos()).collect();
        let mut pairs = vec![("m".to_owned(), p.m), ("l".to_owned(), p.l)];
        for i in 0..n {
            pairs.push((format!("q{}", i + 1), q[i]));
            pairs.push((format!("u{}", i + 1), u[i]));
        }
        let pairs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let (_, _, ev) = eval(&b, &pairs);
        let m_ref = planar_rnea::mass_matrix(&p, &q);
        let f_ref = -planar_rnea::bias(&p, &q, &u);
        assert!((&ev.mass_matrix - &m_ref).amax() < 1e-10, "{n} links: M");
        assert!((&ev.forcing - &f_ref).amax() < 1e-10, "{n} links: f");
    }
}

//! Linearization against closed forms: pendulums (with and without dependent
//! coordinates), the cart-pole's A and B, and the critical speed of an
//! upright rolling disk (a moving operating point with dependent speeds).
// Index loops over parallel arrays of symbols and values read best here.
#![allow(clippy::needless_range_loop)]

mod common;

use common::models::{CartPole, Pendulum, PlanarPoint, RollingDisk};
use common::{close, constant};
use kane_codegen::Expr;
use kane_codegen::eval::Values;
use kane_codegen::linearize::{Partition, linearize};
use nalgebra::{Matrix2, Vector2};

fn max_real(eigs: &[nalgebra::Complex<f64>]) -> f64 {
    eigs.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn pendulum_frequencies_hanging_and_inverted() {
    let pendulum = Pendulum::new();
    let (ms, ls, gs, q, u) = (pendulum.m, pendulum.l, pendulum.g, pendulum.q, pendulum.u);
    let eq = pendulum.kane().equations().unwrap();
    for (q0, stable) in [(0.0, true), (std::f64::consts::PI, false)] {
        let vals = Values::new()
            .with(ms, 1.3)
            .with(ls, 0.7)
            .with(gs, 9.81)
            .with(q, q0)
            .with(u, 0.0);
        let lin = linearize(&eq, &vals, &[], &Partition::default()).unwrap();
        let w = (9.81f64 / 0.7).sqrt();
        let mut eig = lin.eigenvalues().expect("eigenvalues");
        eig.sort_by(|a, b| (a.re, a.im).partial_cmp(&(b.re, b.im)).unwrap());
        if stable {
            close(eig[0].re, 0.0, 1e-12, "re");
            close(eig[1].im, w, 1e-12, "im");
        } else {
            close(eig[1].re, w, 1e-12, "re");
            close(eig[0].re, -w, 1e-12, "re");
        }
    }
}

#[test]
fn cartesian_pendulum_with_a_dependent_coordinate() {
    let point = PlanarPoint::new();
    let (ms, gs, [x, y], [ux, uy]) = (point.m, point.g, point.q, point.u);
    let (ls, l) = constant("l");
    let (xe, ye) = (Expr::sym(x), Expr::sym(y));
    let mut km = point.kane();
    km.configuration_constraint("tension", (xe.powi(2) + ye.powi(2) - l.powi(2)) / (2 * l));
    let eq = km.equations().unwrap();
    let vals = Values::new()
        .with(ms, 1.3)
        .with(ls, 0.7)
        .with(gs, 9.81)
        .with(x, 0.0)
        .with(y, -0.7)
        .with(ux, 0.0)
        .with(uy, 0.0);
    // The rod tension, as the multiplier, balances gravity at rest.
    let ev = eq.evaluate(&vals).unwrap();
    close(ev.multipliers[0], -1.3 * 9.81, 1e-12, "tension");
    for part in [
        Partition::default(),
        Partition {
            dependent_coordinates: vec![y],
            dependent_speeds: vec![uy],
        },
    ] {
        let lin = linearize(&eq, &vals, &[], &part).unwrap();
        assert_eq!(lin.states, vec![x, ux]);
        let eig = lin.eigenvalues().expect("eigenvalues");
        let w = (9.81f64 / 0.7).sqrt();
        for e in &eig {
            close(e.re, 0.0, 1e-12, "re");
            close(e.im.abs(), w, 1e-12, "im");
        }
    }
    // y cannot be independent here: the constraint's gradient has no x part.
    let bad = Partition {
        dependent_coordinates: vec![x],
        dependent_speeds: vec![ux],
    };
    assert!(linearize(&eq, &vals, &[], &bad).is_err());
}

#[test]
fn cart_pole_a_and_b_match_textbook_linearization() {
    let CartPole {
        eq,
        mc: mcs,
        mp: mps,
        l: ls,
        g: gs,
        f: fsym,
        q: [x, y, th],
        u: [ux, uy, ut],
    } = CartPole::new();
    let (vmc, vmp, vl, vg) = (1.5, 0.4, 0.8, 9.81);
    let mut vals = Values::new()
        .with(mcs, vmc)
        .with(mps, vmp)
        .with(ls, vl)
        .with(gs, vg)
        .with(fsym, 0.0);
    for s in [x, y, th, ux, uy, ut] {
        vals.set(s, 0.0);
    }
    let lin = linearize(&eq, &vals, &[fsym], &Partition::default()).unwrap();
    assert_eq!(lin.states, vec![x, th, ux, ut]);
    let m0 = Matrix2::new(vmc + vmp, vmp * vl, vmp * vl, vmp * vl * vl);
    let inv = m0.try_inverse().unwrap();
    let stiff = inv * Matrix2::new(0.0, 0.0, 0.0, vmp * vg * vl);
    let input = inv * Vector2::new(1.0, 0.0);
    for i in 0..2 {
        for j in 0..2 {
            close(lin.a[(i, j)], 0.0, 1e-13, "dq/dq");
            close(lin.a[(i, j + 2)], if i == j { 1.0 } else { 0.0 }, 1e-13, "dq/du");
            close(lin.a[(i + 2, j)], stiff[(i, j)], 1e-12, "du/dq");
            close(lin.a[(i + 2, j + 2)], 0.0, 1e-13, "du/du");
        }
        close(lin.b[(i, 0)], 0.0, 1e-13, "B top");
        close(lin.b[(i + 2, 0)], input[i], 1e-12, "B bottom");
    }
}

/// A uniform disk rolling upright is stable above `v = sqrt(g r / 3)`.
#[test]
fn rolling_disk_critical_speed() {
    let RollingDisk {
        eq,
        m: ms,
        r: rs,
        g: gs,
        q: qs,
        u: us,
        ..
    } = RollingDisk::new();
    let (vr, vg) = (0.3, 9.81);
    let part = Partition {
        dependent_coordinates: vec![],
        dependent_speeds: us[3..].to_vec(),
    };
    let growth = |speed: f64| {
        let spin = speed / vr;
        let mut vals = Values::new();
        for &s in qs.iter().chain(&us) {
            vals.set(s, 0.0);
        }
        let vals = vals
            .with(ms, 2.0)
            .with(rs, vr)
            .with(gs, vg)
            .with(qs[5], vr)
            .with(us[1], spin)
            .with(us[3], speed);
        let lin = linearize(&eq, &vals, &[], &part).unwrap();
        let lean = lin.keep(&[qs[1], us[0], us[1], us[2]]).unwrap();
        max_real(&lean.eigenvalues().expect("eigenvalues"))
    };
    let critical = (vg * vr / 3.0f64).sqrt();
    assert!(growth(0.5 * critical) > 1e-3, "slow rolling must be unstable");
    assert!(growth(1.5 * critical).abs() < 1e-9, "fast rolling is neutrally stable");
    let (mut lo, mut hi) = (0.5 * critical, 1.5 * critical);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if growth(mid) > 1e-9 { lo = mid } else { hi = mid }
    }
    close(hi, critical, 1e-8, "critical speed");
}

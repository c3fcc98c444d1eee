//! Linearization against closed forms: pendulums (with and without dependent
//! coordinates), the cart-pole's A and B, and the critical speed of an
//! upright rolling disk (a moving operating point with dependent speeds).
// Index loops over parallel arrays of symbols and values read best here.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{axis, close, constant, coordinate, speed};
use kane_codegen::eval::Values;
use kane_codegen::linearize::{Partition, linearize};
use kane_codegen::mech::{Dyadic, KanesMethod, Load, Particle, RigidBody, System, Vector};
use kane_codegen::{Expr, SymKind, Symbol};
use nalgebra::{Matrix2, Vector2};

fn max_real(eigs: &[nalgebra::Complex<f64>]) -> f64 {
    eigs.iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn pendulum_frequencies_hanging_and_inverted() {
    let (ms, m) = constant("m");
    let (ls, l) = constant("l");
    let (gs, g) = constant("g");
    let (q, qe) = coordinate("q");
    let (u, ue) = speed("u");
    let mut sys = System::default();
    sys.set_rate(q, ue);
    let n = sys.newtonian();
    let a = sys.frame_simple("A", n, axis(2), qe);
    let p = sys.point("P", sys.origin(), Vector::basis(a, 1, -l));
    let mut km = KanesMethod::new(&sys, &[q], &[u]);
    km.particle(Particle {
        name: "P".into(),
        point: p,
        mass: m,
    });
    km.gravity(Vector::basis(n, 1, -g));
    let eq = km.equations().unwrap();
    for (q0, stable) in [(0.0, true), (std::f64::consts::PI, false)] {
        let vals = Values::new()
            .with(ms, 1.3)
            .with(ls, 0.7)
            .with(gs, 9.81)
            .with(q, q0)
            .with(u, 0.0);
        let lin = linearize(&eq, &vals, &[], &Partition::default()).unwrap();
        let w = (9.81f64 / 0.7).sqrt();
        let mut eig = lin.eigenvalues();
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
    let (ms, m) = constant("m");
    let (ls, l) = constant("l");
    let (gs, g) = constant("g");
    let (x, xe) = coordinate("x");
    let (y, ye) = coordinate("y");
    let (ux, uxe) = speed("ux");
    let (uy, uye) = speed("uy");
    let mut sys = System::default();
    sys.set_rate(x, uxe);
    sys.set_rate(y, uye);
    let n = sys.newtonian();
    let p = sys.point("P", sys.origin(), &Vector::basis(n, 0, xe) + &Vector::basis(n, 1, ye));
    let mut km = KanesMethod::new(&sys, &[x, y], &[ux, uy]);
    km.particle(Particle {
        name: "P".into(),
        point: p,
        mass: m,
    });
    km.gravity(Vector::basis(n, 1, -g));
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
        let eig = lin.eigenvalues();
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
    let (mcs, mc) = constant("M");
    let (mps, mp) = constant("mp");
    let (ls, l) = constant("L");
    let (gs, g) = constant("g");
    let fsym = Symbol::new("F", SymKind::Input);
    let (x, xe) = coordinate("x");
    let (y, ye) = coordinate("y");
    let (th, the) = coordinate("theta");
    let (ux, uxe) = speed("ux");
    let (uy, uye) = speed("uy");
    let (ut, ute) = speed("ut");
    let mut sys = System::default();
    sys.set_rate(x, uxe);
    sys.set_rate(y, uye);
    sys.set_rate(th, ute);
    let n = sys.newtonian();
    let cart = sys.point(
        "cart",
        sys.origin(),
        &Vector::basis(n, 0, xe) + &Vector::basis(n, 1, ye),
    );
    let p = sys.frame_simple("P", n, axis(2), -the);
    let bob = sys.point("bob", cart, Vector::basis(p, 1, l));
    let mut km = KanesMethod::new(&sys, &[x, y, th], &[ux, uy, ut]);
    km.particle(Particle {
        name: "cart".into(),
        point: cart,
        mass: mc,
    });
    km.particle(Particle {
        name: "bob".into(),
        point: bob,
        mass: mp,
    });
    km.gravity(Vector::basis(n, 1, -g));
    km.load(Load::Force {
        point: cart,
        force: Vector::basis(n, 0, Expr::sym(fsym)),
    });
    km.configuration_constraint("rail", ye);
    let eq = km.equations().unwrap();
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
    let (ms, m) = constant("m");
    let (rs, r) = constant("r");
    let (gs, g) = constant("g");
    let q: Vec<(Symbol, Expr)> = ["yaw", "lean", "spin", "x", "y", "z"]
        .iter()
        .map(|s| coordinate(s))
        .collect();
    let u: Vec<(Symbol, Expr)> = (1..=6).map(|k| speed(&format!("u{k}"))).collect();
    let mut sys = System::default();
    let n = sys.newtonian();
    for (qk, _) in &q {
        sys.set_rate(*qk, Expr::sym(qk.rate().unwrap()));
    }
    let yf = sys.frame_simple("Y", n, axis(2), q[0].1);
    let l = sys.frame_simple("L", yf, axis(0), q[1].1);
    let d = sys.frame_simple("D", l, axis(1), q[2].1);
    let w = sys.express(&sys.omega(d).unwrap(), l);
    let rate = |k: usize| Expr::sym(q[k].0.rate().unwrap());
    let (qs, us): (Vec<Symbol>, Vec<Symbol>) = (q.iter().map(|x| x.0).collect(), u.iter().map(|x| x.0).collect());
    sys.speeds_from_rates(&qs, &us, &[w[0], w[1], w[2], rate(3), rate(4), rate(5)])
        .unwrap();
    let center = sys.point("Dmc", sys.origin(), Vector::new(n, [q[3].1, q[4].1, q[5].1]));
    let contact = sys.point("C", center, Vector::basis(l, 2, -r));
    sys.set_velocity(center, Vector::new(n, [u[3].1, u[4].1, u[5].1]));
    let mut km = KanesMethod::new(&sys, &qs, &us);
    let (ia, id) = (m * r.powi(2) / 2, m * r.powi(2) / 4);
    km.body(RigidBody {
        name: "D".into(),
        frame: d,
        mass_center: center,
        mass: m,
        inertia: Dyadic::inertia(d, [id, ia, id], [Expr::zero(); 3]),
    });
    km.gravity(Vector::basis(n, 2, -g));
    // The material point of the disk at the contact (fixed in D, not the
    // geometric contact point that travels round the rim).
    let vc = sys.v2pts(d, center, contact).unwrap();
    for (k, name) in ["Fx", "Fy", "Fz"].iter().enumerate() {
        km.motion_constraint(name, sys.dot(&vc, &Vector::basis(n, k, Expr::one())));
    }
    let eq = km.equations().unwrap();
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
        max_real(&lean.eigenvalues())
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

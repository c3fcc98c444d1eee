//! The mass matrix and forcing by composite bodies against the textbook
//! sums over partial velocities (`InertiaForm`), on
//! models that leave the composite form's easy case: branches, bodies that
//! share a frame, a slider, speeds that drive several joints, a rotation
//! prescribed in time, inertia given in another frame, particles, loads, a
//! closed loop, and a hinge whose velocity is set explicitly.

mod common;

use common::{Rng, axis, constant, coordinate, speed};
use kane_codegen::cse::Program;
use kane_codegen::eval::{Values, eval_many};
use kane_codegen::mech::{
    Dyadic, Equations, InertiaForm, KanesMethod, Load, Particle, PointId, RigidBody, System, Vector,
};
use kane_codegen::{Expr, SymKind, Symbol};

/// `M` and `f` from both forms agree at random states to `1e-12` relative
/// to the largest entry, and so do `u'` and `λ`.
fn agree(both: [Equations; 2], symbols: &[Symbol], seed: u64) {
    let [fast, direct] = both;
    let mut rng = Rng(seed);
    for _ in 0..10 {
        let mut values = Values::new();
        for &s in symbols {
            values.set(
                s,
                1.5 * rng.next() + if s.kind() == SymKind::Constant { 2.0 } else { 0.0 },
            );
        }
        let exprs = |eq: &Equations| {
            let mut v: Vec<Expr> = eq.mass_matrix.iter().flatten().copied().collect();
            v.extend(&eq.forcing);
            eval_many(&v, &values).unwrap()
        };
        let (a, b) = (exprs(&fast), exprs(&direct));
        let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!((x - y).abs() <= 1e-12 * scale, "entry {i}: {x} vs {y}");
        }
        let (ea, eb) = (fast.evaluate(&values).unwrap(), direct.evaluate(&values).unwrap());
        for (x, y) in ea
            .udot
            .iter()
            .chain(&ea.multipliers)
            .zip(eb.udot.iter().chain(&eb.multipliers))
        {
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1.0), "u' or λ: {x} vs {y}");
        }
    }
}

fn rod(frame: kane_codegen::mech::FrameId, center: PointId, m: Expr, i: [Expr; 3], name: &str) -> RigidBody {
    RigidBody {
        name: name.into(),
        frame,
        mass_center: center,
        mass: m,
        inertia: Dyadic::inertia(frame, i, [Expr::zero(); 3]),
    }
}

#[test]
fn branched_tree_with_a_slider_shared_frames_and_mixed_speeds() {
    let (m, me) = constant("m");
    let (l, le) = constant("l");
    let (g, ge) = constant("g");
    let (c, ce) = constant("c");
    let qs: Vec<(Symbol, Expr)> = (1..=8).map(|i| coordinate(&format!("q{i}"))).collect();
    let us: Vec<(Symbol, Expr)> = (1..=8).map(|i| speed(&format!("u{i}"))).collect();
    let t = Symbol::new("t", SymKind::Time);
    let q = |i: usize| qs[i - 1].1;
    let u = |i: usize| us[i - 1].1;
    let mut sys = System::default();
    // Speeds that are not joint rates: u2 drives two joints, and q4's rate
    // mixes three speeds.
    let rates = [
        u(1),
        u(2) + u(3),
        u(3),
        u(4) - u(2) + ce * u(1),
        u(5),
        u(6),
        u(7) + u(2),
        u(8),
    ];
    for (k, r) in rates.into_iter().enumerate() {
        sys.set_rate(qs[k].0, r);
    }
    let n = sys.newtonian();
    let o = sys.origin();
    // A: on a ball joint at the origin.
    let a = sys.frame_body_fixed("A", n, "313", [q(1), q(2), q(3)]).unwrap();
    let ga = sys.point("GA", o, Vector::basis(a, 2, le / 2));
    let hinge_b = sys.point("HB", o, Vector::basis(a, 2, le));
    let hinge_c = sys.point("HC", o, &Vector::basis(a, 0, le / 3) + &Vector::basis(a, 2, le / 2));
    // B and C: two branches hinged on A about different axes.
    let b = sys.frame_simple("B", a, axis(0), q(4));
    let gb = sys.point("GB", hinge_b, Vector::basis(b, 1, le / 2));
    let cf = sys.frame_simple("C", a, axis(1), q(5));
    let gc = sys.point("GC", hinge_c, Vector::basis(cf, 0, le / 2));
    // D: a slider in C's frame, at q6 along C.x.
    let gd = sys.point("GD", hinge_c, Vector::basis(cf, 0, q(6)));
    // E: hinged on B, its inertia given in B's frame.
    let e = sys.frame_simple("E", b, axis(2), q(7));
    let ge_pt = sys.point("GE", gb, &Vector::basis(e, 0, le / 2) + &Vector::basis(b, 1, le / 4));
    // F: turned on E by a rotation prescribed in time, plus a joint.
    let f0 = sys.frame_simple("F0", e, axis(0), Expr::sym(t) * 3 / 10);
    let f = sys.frame_simple("F", f0, axis(1), q(8));
    let gf = sys.point("GF", ge_pt, Vector::basis(f, 2, le / 3));
    let tip = sys.point("tip", gf, Vector::basis(f, 0, le / 5));
    let sys = sys;
    let inertia = |k: i64| {
        [
            me * le.powi(2) / (10 + k),
            me * le.powi(2) / (7 + k),
            me * le.powi(2) / (13 + k),
        ]
    };
    let build = |direct: bool| {
        let speeds: Vec<Symbol> = us.iter().map(|x| x.0).collect();
        let coords: Vec<Symbol> = qs.iter().map(|x| x.0).collect();
        let mut km = KanesMethod::new(&sys, &coords, &speeds);
        km.inertia_form(if direct {
            InertiaForm::PartialVelocities
        } else {
            InertiaForm::CompositeBodies
        });
        km.body(rod(a, ga, me, inertia(0), "A"));
        km.body(rod(b, gb, me * 2, inertia(1), "B"));
        km.body(rod(cf, gc, me / 2, inertia(2), "C"));
        km.body(rod(cf, gd, me / 3, inertia(3), "D"));
        km.body(RigidBody {
            name: "E".into(),
            frame: e,
            mass_center: ge_pt,
            mass: me,
            inertia: Dyadic::inertia(b, inertia(4), [me / 50, me / 70, -me / 90]),
        });
        km.body(rod(f, gf, me / 4, inertia(5), "F"));
        km.particle(Particle {
            name: "P".into(),
            point: tip,
            mass: me / 5,
        });
        km.gravity(Vector::basis(n, 1, -ge));
        km.load(Load::Force {
            point: gd,
            force: Vector::basis(a, 0, ce * u(6)),
        });
        for l in Load::torque_pair(e, b, Vector::basis(e, 2, -ce * q(7))) {
            km.load(l);
        }
        km.equations().unwrap()
    };
    let mut symbols = vec![m, l, g, c, t];
    symbols.extend(qs.iter().map(|x| x.0));
    symbols.extend(us.iter().map(|x| x.0));
    agree([build(false), build(true)], &symbols, 11);
}

#[test]
fn closed_four_bar_loop() {
    let (m, me) = constant("m");
    let (l, le) = constant("l");
    let (g, ge) = constant("g");
    let [(q1, e1), (q2, e2), (q3, e3)] = ["q1", "q2", "q3"].map(coordinate);
    let [(u1, v1), (u2, v2), (u3, v3)] = ["u1", "u2", "u3"].map(speed);
    let mut sys = System::default();
    for (q, u) in [(q1, v1), (q2, v2), (q3, v3)] {
        sys.set_rate(q, u);
    }
    let n = sys.newtonian();
    let o = sys.origin();
    let a = sys.frame_simple("A", n, axis(2), e1);
    let b = sys.frame_simple("B", a, axis(2), e2);
    let c = sys.frame_simple("C", b, axis(2), e3);
    let ga = sys.point("GA", o, Vector::basis(a, 0, le / 2));
    let pa = sys.point("PA", o, Vector::basis(a, 0, le));
    let gb = sys.point("GB", pa, Vector::basis(b, 0, le));
    let pb = sys.point("PB", pa, Vector::basis(b, 0, le * 2));
    let gc = sys.point("GC", pb, Vector::basis(c, 0, le / 2));
    let pc = sys.point("PC", pb, Vector::basis(c, 0, le));
    let sys = sys;
    let ground = Vector::basis(n, 0, le * 2);
    let gap = &sys.position(pc, o) - &ground;
    let build = |form: InertiaForm| {
        let mut km = KanesMethod::new(&sys, &[q1, q2, q3], &[u1, u2, u3]);
        km.inertia_form(form);
        let i = [Expr::zero(), me * le.powi(2) / 12, me * le.powi(2) / 12];
        km.body(rod(a, ga, me, i, "A"));
        km.body(rod(b, gb, me * 2, i.map(|x| x * 4), "B"));
        km.body(rod(c, gc, me, i, "C"));
        km.gravity(Vector::basis(n, 1, -ge));
        km.configuration_constraint("x", sys.dot(&gap, &Vector::basis(n, 0, Expr::one())));
        km.configuration_constraint("y", sys.dot(&gap, &Vector::basis(n, 1, Expr::one())));
        km.equations().unwrap()
    };
    let [composite, sums, fewest] = [
        InertiaForm::CompositeBodies,
        InertiaForm::PartialVelocities,
        InertiaForm::Fewest,
    ]
    .map(build);
    // The default keeps the form with fewer operations.
    let ops = |eq: &Equations| {
        let mut v: Vec<Expr> = (0..3).flat_map(|r| eq.mass_matrix[r][r..].to_vec()).collect();
        v.extend(&eq.forcing);
        Program::new(&v).op_count()
    };
    assert_eq!(ops(&fewest), ops(&composite).min(ops(&sums)));
    agree([composite, sums], &[m, l, g, q1, q2, q3, u1, u2, u3], 12);
}

#[test]
fn a_cart_carries_a_pendulum_on_a_hinge_whose_velocity_is_set() {
    let (m, me) = constant("m");
    let (l, le) = constant("l");
    let (g, ge) = constant("g");
    let [(x, xe), (q, qe)] = ["x", "q"].map(coordinate);
    let [(ux, uxe), (uq, uqe)] = ["ux", "uq"].map(speed);
    let mut sys = System::default();
    sys.set_rate(x, uxe);
    sys.set_rate(q, uqe);
    let n = sys.newtonian();
    let o = sys.origin();
    let cart = sys.point("cart", o, Vector::basis(n, 0, xe));
    // The hinge moves with the cart, but its position is not tracked: the
    // composite form must not take relative velocities from positions.
    let hinge = sys.point("hinge", o, Vector::zero());
    sys.set_velocity(hinge, Vector::basis(n, 0, uxe));
    let a = sys.frame_simple("A", n, axis(2), qe);
    let bob = sys.point("G", hinge, Vector::basis(a, 1, -le / 2));
    let sys = sys;
    let build = |direct: bool| {
        let mut km = KanesMethod::new(&sys, &[x, q], &[ux, uq]);
        km.inertia_form(if direct {
            InertiaForm::PartialVelocities
        } else {
            InertiaForm::CompositeBodies
        });
        km.body(rod(n, cart, me * 3, [Expr::zero(); 3], "cart"));
        km.body(rod(
            a,
            bob,
            me,
            [me * le.powi(2) / 12, Expr::zero(), me * le.powi(2) / 12],
            "pendulum",
        ));
        km.gravity(Vector::basis(n, 1, -ge));
        km.equations().unwrap()
    };
    agree([build(false), build(true)], &[m, l, g, x, q, ux, uq], 13);
}

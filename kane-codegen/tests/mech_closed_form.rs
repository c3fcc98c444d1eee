//! Kane's method against closed-form mechanics: double pendulum, rotation
//! sequences, Euler's equations, rolling disk, cart-pole.
// Index loops over parallel arrays of symbols and values read best here.
#![allow(clippy::needless_range_loop)]

mod common;

use common::models::{CartPole, RollingDisk};
use common::{Rng, axis, close, constant, coordinate, speed};
use kane_codegen::eval::{Values, eval, eval_many};
use kane_codegen::mech::{Dyadic, KanesMethod, Load, Particle, RigidBody, System, Vector};
use kane_codegen::{Expr, Symbol};
use nalgebra::{Matrix2, Rotation3, Unit, Vector2, Vector3};

#[test]
fn double_pendulum_matches_textbook_mass_matrix_and_forcing() {
    let (m1s, m1) = constant("m1");
    let (m2s, m2) = constant("m2");
    let (l1s, l1) = constant("l1");
    let (l2s, l2) = constant("l2");
    let (gs, g) = constant("g");
    let (q1, q1e) = coordinate("q1");
    let (q2, q2e) = coordinate("q2");
    let (u1, u1e) = speed("u1");
    let (u2, u2e) = speed("u2");
    let mut sys = System::default();
    sys.set_rate(q1, u1e);
    sys.set_rate(q2, u2e);
    let n = sys.newtonian();
    // Absolute angles from the downward vertical.
    let a = sys.frame_simple("A", n, axis(2), q1e);
    let b = sys.frame_simple("B", n, axis(2), q2e);
    let p1 = sys.point("P1", sys.origin(), Vector::basis(a, 1, -l1));
    let p2 = sys.point("P2", p1, Vector::basis(b, 1, -l2));
    let mut km = KanesMethod::new(&sys, &[q1, q2], &[u1, u2]);
    km.particle(Particle {
        name: "P1".into(),
        point: p1,
        mass: m1,
    });
    km.particle(Particle {
        name: "P2".into(),
        point: p2,
        mass: m2,
    });
    km.gravity(Vector::basis(n, 1, -g));
    let eq = km.equations().unwrap();

    let mut rng = Rng(7);
    for _ in 0..20 {
        let (vm1, vm2, vl1, vl2, vg) = (
            1.0 + rng.next().abs(),
            1.0 + rng.next().abs(),
            0.5 + rng.next().abs(),
            0.5 + rng.next().abs(),
            9.81,
        );
        let (t1, t2, w1, w2) = (3.0 * rng.next(), 3.0 * rng.next(), 2.0 * rng.next(), 2.0 * rng.next());
        let vals = Values::new()
            .with(m1s, vm1)
            .with(m2s, vm2)
            .with(l1s, vl1)
            .with(l2s, vl2)
            .with(gs, vg)
            .with(q1, t1)
            .with(q2, t2)
            .with(u1, w1)
            .with(u2, w2);
        let ev = eq.evaluate(&vals).unwrap();
        let c = (t1 - t2).cos();
        let s = (t1 - t2).sin();
        let m_ref = Matrix2::new(
            (vm1 + vm2) * vl1 * vl1,
            vm2 * vl1 * vl2 * c,
            vm2 * vl1 * vl2 * c,
            vm2 * vl2 * vl2,
        );
        let f_ref = Vector2::new(
            -vm2 * vl1 * vl2 * s * w2 * w2 - (vm1 + vm2) * vg * vl1 * t1.sin(),
            vm2 * vl1 * vl2 * s * w1 * w1 - vm2 * vg * vl2 * t2.sin(),
        );
        for i in 0..2 {
            close(ev.forcing[i], f_ref[i], 1e-12, "forcing");
            for j in 0..2 {
                close(ev.mass_matrix[(i, j)], m_ref[(i, j)], 1e-12, "mass matrix");
            }
        }
    }
}

fn nalgebra_axis(i: usize) -> Unit<Vector3<f64>> {
    Vector3::ith_axis(i)
}

#[test]
fn all_twelve_sequences_match_nalgebra_rotations_and_dcm_angular_velocity() {
    let seqs = [
        "123", "132", "213", "231", "312", "321", "121", "131", "212", "232", "313", "323",
    ];
    let qs: Vec<(Symbol, Expr)> = (1..=3).map(|i| coordinate(&format!("s{i}"))).collect();
    let us: Vec<(Symbol, Expr)> = (1..=3).map(|i| speed(&format!("w{i}"))).collect();
    let mut rng = Rng(11);
    for seq in seqs {
        let mut sys = System::default();
        for k in 0..3 {
            sys.set_rate(qs[k].0, us[k].1);
        }
        let n = sys.newtonian();
        let angles = [qs[0].1, qs[1].1, qs[2].1];
        let body = sys.frame_body_fixed("B", n, seq, angles).unwrap();
        let space = sys.frame_space_fixed("S", n, seq, angles).unwrap();
        let c_body = sys.dcm(n, body);
        let from_dcm = sys.frame_dcm("D", n, c_body);
        let axes: Vec<usize> = seq.bytes().map(|b| (b - b'1') as usize).collect();
        for _ in 0..5 {
            let th: Vec<f64> = (0..3).map(|_| 3.0 * rng.next()).collect();
            let om: Vec<f64> = (0..3).map(|_| rng.next()).collect();
            let mut vals = Values::new();
            for k in 0..3 {
                vals.set(qs[k].0, th[k]);
                vals.set(us[k].0, om[k]);
            }
            let rot = |k: usize| Rotation3::from_axis_angle(&nalgebra_axis(axes[k]), th[k]);
            let body_ref = (rot(0) * rot(1) * rot(2)).into_inner();
            let space_ref = (rot(2) * rot(1) * rot(0)).into_inner();
            let c_space = sys.dcm(n, space);
            for i in 0..3 {
                for j in 0..3 {
                    close(eval(c_body[i][j], &vals).unwrap(), body_ref[(i, j)], 1e-13, seq);
                    close(eval(c_space[i][j], &vals).unwrap(), space_ref[(i, j)], 1e-13, seq);
                }
            }
            // The sequence's angular velocity equals the one derived from
            // the direction cosines, and both equal the nalgebra one:
            // body-fixed rates about the rotated axes.
            let w_seq = sys.express(&sys.omega(body).unwrap(), body);
            let w_dcm = sys.express(&sys.omega(from_dcm).unwrap(), from_dcm);
            let partial = |k: usize| {
                let mut r = Rotation3::identity();
                for j in (k + 1)..3 {
                    r *= rot(j);
                }
                r.inverse() * nalgebra_axis(axes[k]).into_inner()
            };
            let w_ref: Vector3<f64> = (0..3).map(|k| partial(k) * om[k]).sum();
            for i in 0..3 {
                close(eval(w_seq[i], &vals).unwrap(), w_ref[i], 1e-12, seq);
                close(eval(w_dcm[i], &vals).unwrap(), w_ref[i], 1e-12, seq);
            }
        }
    }
}

#[test]
fn free_rigid_body_reproduces_eulers_equations() {
    let i: Vec<(Symbol, Expr)> = (1..=3).map(|k| constant(&format!("I{k}"))).collect();
    let (ms, m) = constant("m");
    let qs: Vec<(Symbol, Expr)> = (1..=3).map(|k| coordinate(&format!("e{k}"))).collect();
    let us: Vec<(Symbol, Expr)> = (1..=3).map(|k| speed(&format!("om{k}"))).collect();
    let ts: Vec<(Symbol, Expr)> = (1..=3).map(|k| constant(&format!("T{k}"))).collect();
    let mut sys = System::default();
    let n = sys.newtonian();
    for (q, _) in &qs {
        sys.set_rate(*q, Expr::sym(q.rate().unwrap()));
    }
    let b = sys
        .frame_body_fixed("B", n, "123", [qs[0].1, qs[1].1, qs[2].1])
        .unwrap();
    // u = ω·b_i: general generalized speeds, solved for q'.
    let w = sys.express(&sys.omega(b).unwrap(), b);
    let (q_syms, u_syms): (Vec<Symbol>, Vec<Symbol>) =
        (qs.iter().map(|x| x.0).collect(), us.iter().map(|x| x.0).collect());
    sys.speeds_from_rates(&q_syms, &u_syms, &w).unwrap();
    sys.set_angular_velocity(b, Vector::new(b, [us[0].1, us[1].1, us[2].1]));
    let g = sys.point("G", sys.origin(), Vector::zero());
    let mut km = KanesMethod::new(&sys, &q_syms, &u_syms);
    km.body(RigidBody {
        name: "B".into(),
        frame: b,
        mass_center: g,
        mass: m,
        inertia: Dyadic::inertia(b, [i[0].1, i[1].1, i[2].1], [Expr::zero(); 3]),
    });
    km.load(Load::Torque {
        frame: b,
        torque: Vector::new(b, [ts[0].1, ts[1].1, ts[2].1]),
    });
    let eq = km.equations().unwrap();
    let [w1, w2, w3] = [us[0].1, us[1].1, us[2].1];
    let [i1, i2, i3] = [i[0].1, i[1].1, i[2].1];
    // Exact symbolic agreement: M = diag(I), f = T + (I_j - I_k) w_j w_k.
    assert_eq!(eq.mass_matrix[0], vec![i1, Expr::zero(), Expr::zero()]);
    assert_eq!(eq.mass_matrix[1], vec![Expr::zero(), i2, Expr::zero()]);
    let euler = [
        ts[0].1 + (i2 - i3) * w2 * w3,
        ts[1].1 + (i3 - i1) * w3 * w1,
        ts[2].1 + (i1 - i2) * w1 * w2,
    ];
    let mut rng = Rng(13);
    for _ in 0..10 {
        let mut vals = Values::new();
        for k in 0..3 {
            vals.set(i[k].0, 1.0 + rng.next().abs());
            vals.set(us[k].0, rng.next());
            vals.set(ts[k].0, rng.next());
            vals.set(qs[k].0, rng.next());
        }
        for k in 0..3 {
            close(
                eval(eq.forcing[k], &vals).unwrap(),
                eval(euler[k], &vals).unwrap(),
                1e-13,
                "Euler's equations",
            );
        }
    }
    // The solved kinematics invert the sequence's angular velocity.
    let mut rng = Rng(3);
    for _ in 0..10 {
        let mut vals = Values::new().with(ms, 1.0);
        for k in 0..3 {
            vals.set(qs[k].0, rng.next());
            vals.set(us[k].0, rng.next());
        }
        let qdot = eval_many(&eq.kinematics, &vals).unwrap();
        let mut with_rates = vals.clone();
        for k in 0..3 {
            with_rates.set(qs[k].0.rate().unwrap(), qdot[k]);
        }
        for k in 0..3 {
            close(
                eval(w[k], &with_rates).unwrap(),
                with_rates.0[&us[k].0],
                1e-12,
                "kinematics",
            );
        }
    }
}

/// The rolling disk with six speeds (body-frame spin rates and the centre's
/// velocity) and the three rolling constraints whose multipliers are the
/// contact force components in N.
#[test]
fn rolling_disk_contact_force_matches_closed_form() {
    let RollingDisk {
        sys,
        eq,
        disk: d,
        lean_frame: l,
        m: ms,
        r: rs,
        g: gs,
        q: qs,
        u: us,
    } = RollingDisk::new();
    let n = sys.newtonian();
    let r = Expr::sym(rs);
    assert_eq!(eq.constraint_matrix.len(), 3);

    let mut rng = Rng(5);
    for _ in 0..20 {
        let (vm, vr, vg) = (2.0, 0.3, 9.81);
        let mut vals = Values::new().with(ms, vm).with(rs, vr).with(gs, vg);
        let lean = 0.6 * rng.next();
        let angles = [3.0 * rng.next(), lean, 3.0 * rng.next()];
        for k in 0..3 {
            vals.set(qs[k], angles[k]);
            vals.set(qs[k + 3], rng.next());
            vals.set(us[k], 2.0 * rng.next());
        }
        // Centre velocity that satisfies rolling: v = ω × (r l3).
        let vcenter = sys.express(&sys.cross(&sys.omega(d).unwrap(), &Vector::basis(l, 2, r)), n);
        for k in 0..3 {
            vals.set(us[k + 3], 0.0);
            let v = eval(vcenter[k], &vals).unwrap();
            vals.set(us[k + 3], v);
        }
        let ev = eq.evaluate(&vals).unwrap();
        let (u1, u1dot) = (vals.0[&us[0]], ev.udot[0]);
        let normal = vm * (vg - vr * u1 * u1 * lean.cos() - vr * lean.sin() * u1dot);
        close(ev.multipliers[2], normal, 1e-10, "normal force");
        // Newton: the contact force accelerates the centre against gravity.
        close(ev.multipliers[0], vm * ev.udot[3], 1e-10, "Fx");
        close(ev.multipliers[1], vm * ev.udot[4], 1e-10, "Fy");
        close(ev.multipliers[2], vm * (ev.udot[5] + vg), 1e-10, "Fz");
    }
}

#[test]
fn cart_pole_rail_reaction_is_a_named_multiplier() {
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
    let mut rng = Rng(9);
    for _ in 0..20 {
        let (vmc, vmp, vl, vg, vf) = (1.5, 0.4, 0.8, 9.81, 3.0 * rng.next());
        let (t, w, vx) = (3.0 * rng.next(), 2.0 * rng.next(), rng.next());
        let vals = Values::new()
            .with(mcs, vmc)
            .with(mps, vmp)
            .with(ls, vl)
            .with(gs, vg)
            .with(fsym, vf)
            .with(x, 0.2)
            .with(y, 0.0)
            .with(th, t)
            .with(ux, vx)
            .with(uy, 0.0)
            .with(ut, w);
        let ev = eq.evaluate(&vals).unwrap();
        // Lagrange's equations of the cart-pole, solved independently.
        let mm = Matrix2::new(vmc + vmp, vmp * vl * t.cos(), vmp * vl * t.cos(), vmp * vl * vl);
        let rhs = Vector2::new(vf + vmp * vl * t.sin() * w * w, vmp * vg * vl * t.sin());
        let acc = mm.lu().solve(&rhs).unwrap();
        close(ev.udot[0], acc[0], 1e-11, "cart acceleration");
        close(ev.udot[2], acc[1], 1e-11, "pole acceleration");
        close(ev.udot[1], 0.0, 1e-11, "no vertical acceleration");
        let reaction = (vmc + vmp) * vg - vmp * vl * (t.sin() * acc[1] + t.cos() * w * w);
        close(ev.multipliers[0], reaction, 1e-11, "rail reaction");
    }
}

#[test]
fn spherical_pendulum_through_a_body_fixed_sequence() {
    let (ms, m) = constant("m");
    let (ls, l) = constant("l");
    let (gs, g) = constant("g");
    let (phi, phie) = coordinate("phi");
    let (th, the) = coordinate("theta");
    let (uphi, uphie) = speed("uphi");
    let (uth, uthe) = speed("utheta");
    let mut sys = System::default();
    sys.set_rate(phi, uphie);
    sys.set_rate(th, uthe);
    let n = sys.newtonian();
    let b = sys.frame_body_fixed("B", n, "321", [phie, the, Expr::zero()]).unwrap();
    let p = sys.point("P", sys.origin(), Vector::basis(b, 2, -l));
    let mut km = KanesMethod::new(&sys, &[phi, th], &[uphi, uth]);
    km.particle(Particle {
        name: "bob".into(),
        point: p,
        mass: m,
    });
    km.gravity(Vector::basis(n, 2, -g));
    let eq = km.equations().unwrap();
    let mut rng = Rng(17);
    for _ in 0..20 {
        let (vm, vl, vg) = (1.1, 0.6, 9.81);
        let (vphi, vth, wphi, wth) = (3.0 * rng.next(), 0.2 + 1.2 * rng.next().abs(), rng.next(), rng.next());
        let vals = Values::new()
            .with(ms, vm)
            .with(ls, vl)
            .with(gs, vg)
            .with(phi, vphi)
            .with(th, vth)
            .with(uphi, wphi)
            .with(uth, wth);
        let ev = eq.evaluate(&vals).unwrap();
        let (s, c) = (vth.sin(), vth.cos());
        // Lagrange's equations of the spherical pendulum.
        close(ev.mass_matrix[(0, 0)], vm * vl * vl * s * s, 1e-12, "M phi");
        close(ev.mass_matrix[(1, 1)], vm * vl * vl, 1e-12, "M theta");
        close(ev.mass_matrix[(0, 1)], 0.0, 1e-12, "M coupling");
        close(ev.forcing[0], -2.0 * vm * vl * vl * s * c * wth * wphi, 1e-12, "f phi");
        close(
            ev.forcing[1],
            vm * vl * vl * s * c * wphi * wphi - vm * vg * vl * s,
            1e-12,
            "f theta",
        );
    }
}

/// An asymmetric rigid body swinging about a fixed point conserves energy
/// and the vertical component of its angular momentum about that point.
#[test]
fn swinging_rigid_body_conserves_energy_and_vertical_momentum() {
    let (ms, m) = constant("m");
    let (gs, g) = constant("g");
    let q: Vec<(Symbol, Expr)> = (1..=3).map(|k| coordinate(&format!("a{k}"))).collect();
    let u: Vec<(Symbol, Expr)> = (1..=3).map(|k| speed(&format!("w{k}"))).collect();
    let mut sys = System::default();
    for k in 0..3 {
        sys.set_rate(q[k].0, u[k].1);
    }
    let n = sys.newtonian();
    let b = sys.frame_body_fixed("B", n, "312", [q[0].1, q[1].1, q[2].1]).unwrap();
    let gpt = sys.point(
        "G",
        sys.origin(),
        Vector::new(
            b,
            [Expr::rational(1, 10), Expr::rational(-1, 20), Expr::rational(-1, 2)],
        ),
    );
    let inertia = Dyadic::inertia(
        b,
        [Expr::rational(3, 10), Expr::rational(2, 10), Expr::rational(1, 10)],
        [Expr::rational(1, 100), Expr::zero(), Expr::rational(-1, 50)],
    );
    let (qs, us): (Vec<Symbol>, Vec<Symbol>) = (q.iter().map(|x| x.0).collect(), u.iter().map(|x| x.0).collect());
    let mut km = KanesMethod::new(&sys, &qs, &us);
    km.body(RigidBody {
        name: "B".into(),
        frame: b,
        mass_center: gpt,
        mass: m,
        inertia: inertia.clone(),
    });
    km.gravity(Vector::basis(n, 2, -g));
    let eq = km.equations().unwrap();
    // H_O · n3 = (I·ω + r × m v) · n3.
    let w = sys.omega(b).unwrap();
    let r = sys.position(gpt, sys.origin());
    let iw = Vector::new(b, inertia.dot_components(&sys.express(&w, b)));
    let h = &iw + &sys.cross(&r, &(&sys.velocity(gpt).unwrap() * m));
    let hz = sys.dot(&h, &Vector::basis(n, 2, Expr::one()));
    let energy = eq.kinetic_energy + eq.potential_energy;
    let watch = kane_codegen::cse::Program::new(&[energy, hz]);
    let mut x = [0.3, 0.4, -0.2, 1.0, -0.5, 0.8];
    let values = |x: &[f64; 6]| {
        let mut v = Values::new().with(ms, 2.0).with(gs, 9.81);
        for k in 0..3 {
            v.set(qs[k], x[k]);
            v.set(us[k], x[k + 3]);
        }
        v
    };
    let rhs = |x: &[f64; 6]| -> [f64; 6] {
        let v = values(x);
        let ev = eq.evaluate(&v).unwrap();
        let qd = kane_codegen::eval::eval_many(&eq.kinematics, &v).unwrap();
        [qd[0], qd[1], qd[2], ev.udot[0], ev.udot[1], ev.udot[2]]
    };
    let start = watch.eval(&values(&x)).unwrap();
    let dt = 1e-3;
    for _ in 0..1000 {
        let k1 = rhs(&x);
        let k2 = rhs(&std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
        let k3 = rhs(&std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
        let k4 = rhs(&std::array::from_fn(|i| x[i] + dt * k3[i]));
        x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    let end = watch.eval(&values(&x)).unwrap();
    close(end[0], start[0], 1e-9, "energy");
    close(end[1], start[1], 1e-9, "vertical angular momentum");
}

/// A point sliding along a rotating rod: its velocity and acceleration in
/// the rod's frame are the relative ones, and in N they obey the
/// Coriolis theorem `a_N = a_B + 2 ω × v_B + α × r + ω × (ω × r)`.
#[test]
fn relative_kinematics_obey_the_coriolis_theorem() {
    let (q, qe) = coordinate("rod_angle");
    let (s, se) = coordinate("slide");
    let (u, ue) = speed("rod_rate");
    let (v, ve) = speed("slide_rate");
    let mut sys = System::default();
    sys.set_rate(q, ue);
    sys.set_rate(s, ve);
    let n = sys.newtonian();
    let b = sys.frame_simple("B", n, axis(2), qe);
    let p = sys.point("P", sys.origin(), Vector::basis(b, 0, se));
    let o = sys.origin();
    let rel_v = sys.velocity_in(p, b, o).unwrap();
    let rel_a = sys.acceleration_in(p, b, o).unwrap();
    assert_eq!(sys.express(&rel_v, b), [ve, Expr::zero(), Expr::zero()]);
    assert_eq!(
        sys.express(&rel_a, b),
        [Expr::sym(v.rate().unwrap()), Expr::zero(), Expr::zero()]
    );
    let w = sys.omega(b).unwrap();
    let r = sys.position(p, o);
    let coriolis = &(&(&rel_a + &(&sys.cross(&w, &rel_v) * Expr::int(2))) + &sys.cross(&sys.alpha(b).unwrap(), &r))
        + &sys.cross(&w, &sys.cross(&w, &r));
    let a_n = sys.acceleration(p).unwrap();
    let mut rng = Rng(29);
    for _ in 0..10 {
        let mut vals = Values::new();
        for sym in [q, s, u, v, u.rate().unwrap(), v.rate().unwrap()] {
            vals.set(sym, rng.next());
        }
        let (lhs, rhs) = (sys.express(&a_n, n), sys.express(&coriolis, n));
        for k in 0..3 {
            close(
                eval(lhs[k], &vals).unwrap(),
                eval(rhs[k], &vals).unwrap(),
                1e-13,
                "Coriolis",
            );
        }
        let alpha_rel = sys.express(&sys.alpha_in(b, n).unwrap(), n);
        close(
            eval(alpha_rel[2], &vals).unwrap(),
            vals.0[&u.rate().unwrap()],
            1e-14,
            "alpha",
        );
    }
}

//! General speeds `u = W(q) q' + b`: the rates solved from them are right
//! wherever `W` is regular, and a state where it is singular is an error.
//!
//! References are independent of the engine: the rotation matrices and the
//! angular velocity `ω = vee(Rᵀ R')` are formed numerically with nalgebra,
//! and the accelerations are Euler's and Newton's equations in the body
//! frame, written out here.

mod common;

use kane::codegen::Error;
use kane::codegen::eval::Values;
use kane::codegen::model::{Built, build};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::f64::consts::FRAC_PI_2;

#[macro_use]
#[path = "support/generated.rs"]
mod generated_modules;

generated!(free_body);

const TOL: f64 = 1e-10;

fn built(text: &str) -> Built {
    let checked = kane::dsl::check_text("test.kane", text);
    assert!(checked.diagnostics.is_empty(), "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("builds")
}

/// `|a - b|∞ <= TOL |b|∞`.
fn agree(a: &[f64], b: &[f64], what: &str) {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(diff <= TOL * scale, "{what}: {a:?} vs {b:?} (diff {diff:e})");
}

fn unit(axis: char) -> Unit<Vector3<f64>> {
    match axis {
        'x' => Vector3::x_axis(),
        'y' => Vector3::y_axis(),
        _ => Vector3::z_axis(),
    }
}

/// The three elementary rotations of a sequence and their axes, in the
/// order they multiply: `R = R_0 R_1 R_2` maps body components to the
/// parent's. A space-fixed sequence is the body-fixed one reversed.
fn factors(seq: &str, space: bool, q: [f64; 3]) -> Vec<(Unit<Vector3<f64>>, Matrix3<f64>)> {
    let mut f: Vec<_> = seq
        .chars()
        .zip(q)
        .map(|(a, angle)| (unit(a), *Rotation3::from_axis_angle(&unit(a), angle).matrix()))
        .collect();
    if space {
        f.reverse();
    }
    f
}

/// `W` with `ω·b_i = Σ_j W_ij q_j'`, from `R' = Σ_j q_j' R_0 … K_j R_j … R_2`.
fn w_matrix(seq: &str, space: bool, q: [f64; 3]) -> Matrix3<f64> {
    let f = factors(seq, space, q);
    let r: Matrix3<f64> = f.iter().map(|x| x.1).product();
    // Column j of W belongs to angle j; reversed products keep that pairing.
    let angle_of = |k: usize| if space { 2 - k } else { k };
    let mut w = Matrix3::zeros();
    for k in 0..3 {
        let dr: Matrix3<f64> = f
            .iter()
            .enumerate()
            .map(|(i, (axis, m))| if i == k { axis.cross_matrix() * m } else { *m })
            .product();
        let omega = r.transpose() * dr;
        let col = Vector3::new(omega[(2, 1)], omega[(0, 2)], omega[(1, 0)]);
        w.set_column(angle_of(k), &col);
    }
    w
}

/// Euler's equations of a torque-free body with principal inertia `i`.
fn euler(i: [f64; 3], w: [f64; 3]) -> [f64; 3] {
    [
        (i[1] - i[2]) * w[1] * w[2] / i[0],
        (i[2] - i[0]) * w[2] * w[0] / i[1],
        (i[0] - i[1]) * w[0] * w[1] / i[2],
    ]
}

fn sequence_model(seq: &str, space: bool) -> Built {
    let kind = if space { "space" } else { "body" };
    built(&format!(
        "model s\nconstant I1 = 1.3, I2 = 2.1, I3 = 2.9\ncoordinate q1, q2, q3\nspeed u1, u2, u3\n\
         newtonian N\nframe B = {kind}_{seq}(N, q1, q2, q3)\n\
         kinematics u1 = dot(omega(B), B.x)\nkinematics u2 = dot(omega(B), B.y)\nkinematics u3 = dot(omega(B), B.z)\n\
         body b frame B center No mass 1 inertia (I1, I2, I3)\n"
    ))
}

fn values(b: &Built, pairs: &[(&str, f64)]) -> Values {
    b.bind(&common::set(pairs)).expect("binds")
}

const SEQUENCES: [&str; 12] = [
    "xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
];

/// Whether a sequence's `W` is singular at middle angle `q2`: a proper
/// Euler sequence (first axis = last) where `sin q2 = 0`, a Tait–Bryan one
/// where `cos q2 = 0`, judged on the multiple of π/2 `q2` was made from.
fn gimbal_lock(seq: &str, quarter_turns: usize) -> bool {
    let proper = seq.as_bytes()[0] == seq.as_bytes()[2];
    quarter_turns.is_multiple_of(2) == proper
}

fn check_sequence(b: &Built, seq: &str, space: bool, q: [f64; 3], u: [f64; 3]) -> Result<(), Error> {
    let v = values(
        b,
        &[
            ("q1", q[0]),
            ("q2", q[1]),
            ("q3", q[2]),
            ("u1", u[0]),
            ("u2", u[1]),
            ("u3", u[2]),
        ],
    );
    let ev = b.equations.evaluate(&v)?;
    let w = w_matrix(seq, space, q);
    let qdot_ref = w.lu().solve(&Vector3::from(u)).expect("W is regular here");
    let what = format!("{}_{seq} at q = {q:?}", if space { "space" } else { "body" });
    agree(ev.qdot.as_slice(), qdot_ref.as_slice(), &format!("q' of {what}"));
    agree(ev.udot.as_slice(), &euler([1.3, 2.1, 2.9], u), &format!("u' of {what}"));
    Ok(())
}

#[test]
fn every_rotation_sequence_with_body_frame_angular_speeds() {
    let mut rng = common::Rng(20);
    let quarter = |k: usize| k as f64 * FRAC_PI_2;
    for space in [false, true] {
        for seq in SEQUENCES {
            let b = sequence_model(seq, space);
            for _ in 0..20 {
                // Middle angles at least 0.1 from a gimbal lock.
                let proper = seq.as_bytes()[0] == seq.as_bytes()[2];
                let mid = 0.1 + (std::f64::consts::PI - 0.2) * rng.uniform();
                let q2 = if proper { mid } else { mid - FRAC_PI_2 };
                let q = [6.0 * rng.uniform() - 3.0, q2, 6.0 * rng.uniform() - 3.0];
                let u = [
                    2.0 * rng.uniform() - 1.0,
                    2.0 * rng.uniform() - 1.0,
                    2.0 * rng.uniform() - 1.0,
                ];
                check_sequence(&b, seq, space, q, u).expect("regular");
            }
            let u = [0.4, -0.9, 0.7];
            for (k1, k2, k3) in (0..64).map(|k| (k % 4, (k / 4) % 4, k / 16)) {
                let q = [quarter(k1), quarter(k2), quarter(k3)];
                match check_sequence(&b, seq, space, q, u) {
                    Ok(()) => assert!(!gimbal_lock(seq, k2), "{seq} at {q:?} should be singular"),
                    Err(Error::SingularKinematics { speeds, .. }) => {
                        assert!(gimbal_lock(seq, k2), "{seq} at {q:?} is regular: {speeds:?}");
                    }
                    Err(e) => panic!("{seq} at {q:?}: {e}"),
                }
            }
        }
    }
}

#[test]
fn a_planar_body_with_body_frame_velocity_components() {
    let b = built(
        "model planar\nconstant m = 2, I = 0.5, g = 9.81\ncoordinate x, y, th\nspeed u1, u2, u3\n\
         kinematics u1 = x'*cos(th) + y'*sin(th)\nkinematics u2 = -x'*sin(th) + y'*cos(th)\nkinematics u3 = th'\n\
         newtonian N\nframe B = rotate(N, z, th)\npoint G = No + x*N.x + y*N.y\n\
         body b frame B center G mass m inertia (1, 1, I)\ngravity = -g*N.y\n",
    );
    let mut rng = common::Rng(3);
    let grid = (0..4).map(|k| k as f64 * FRAC_PI_2);
    let random: Vec<f64> = (0..20).map(|_| 8.0 * rng.uniform() - 4.0).collect();
    for th in grid.chain(random) {
        let (u1, u2, u3) = (1.0, 0.5, 2.0);
        let v = values(&b, &[("th", th), ("u1", u1), ("u2", u2), ("u3", u3), ("x", 0.3)]);
        let ev = b.equations.evaluate(&v).expect("W is a rotation: regular everywhere");
        let (s, c) = th.sin_cos();
        agree(
            ev.qdot.as_slice(),
            &[c * u1 - s * u2, s * u1 + c * u2, u3],
            &format!("q' at {th}"),
        );
        // m (u1' - u3 u2) = -m g sin th, m (u2' + u3 u1) = -m g cos th.
        let g = 9.81;
        agree(
            ev.udot.as_slice(),
            &[u3 * u2 - g * s, -u3 * u1 - g * c, 0.0],
            &format!("u' at {th}"),
        );
    }
}

/// The gallery's free body, generated: its state's derivative against
/// Newton's and Euler's equations in the body frame and the rates from the
/// numeric `W`, and its `rhs` refusing the gimbal lock.
fn free_body_reference(p: &free_body::Params, x: &[f64; free_body::NX]) -> [f64; free_body::NX] {
    let (angles, v, w) = (
        [x[3], x[4], x[5]],
        Vector3::new(x[6], x[7], x[8]),
        Vector3::new(x[9], x[10], x[11]),
    );
    let r: Matrix3<f64> = factors("zxz", false, angles).iter().map(|f| f.1).product();
    let pos_rate = r * v;
    let angle_rate = w_matrix("zxz", false, angles).lu().solve(&w).expect("regular");
    // m (v' + ω × v) = Rᵀ m g, and Euler's equations for ω.
    let vdot = r.transpose() * Vector3::new(0.0, 0.0, -p.g) - w.cross(&v);
    let wdot = euler([p.I1, p.I2, p.I3], [w[0], w[1], w[2]]);
    let mut out = [0.0; free_body::NX];
    out[..3].copy_from_slice(pos_rate.as_slice());
    out[3..6].copy_from_slice(angle_rate.as_slice());
    out[6..9].copy_from_slice(vdot.as_slice());
    out[9..].copy_from_slice(&wdot);
    out
}

#[test]
fn the_generated_free_body_agrees_with_newton_and_euler() {
    let p = free_body::Params::default();
    let mut rng = common::Rng(11);
    let mut states: Vec<[f64; free_body::NX]> = (0..20)
        .map(|_| {
            let mut x: [f64; free_body::NX] = std::array::from_fn(|_| 4.0 * rng.uniform() - 2.0);
            x[4] = 0.2 + 2.7 * rng.uniform();
            x
        })
        .collect();
    // Angles a quarter turn apart away from the lock (q2 = π/2, 3π/2).
    for k in 0..16 {
        let mut x = [0.3, -0.2, 0.1, 0.0, 0.0, 0.0, 0.5, -1.0, 0.7, 0.9, -0.4, 1.1];
        x[3] = (k % 4) as f64 * FRAC_PI_2;
        x[4] = if k < 8 { FRAC_PI_2 } else { 3.0 * FRAC_PI_2 };
        x[5] = ((k / 2) % 4) as f64 * FRAC_PI_2;
        states.push(x);
    }
    for x in &states {
        let (dx, _) = free_body::rhs(&p, &(), 0.0, x, &[]).expect("regular");
        agree(&dx, &free_body_reference(&p, x), &format!("x' at {x:?}"));
    }
    for q2 in [0.0, std::f64::consts::PI, -std::f64::consts::PI] {
        let mut x = states[0];
        x[4] = q2;
        let err = free_body::rhs(&p, &(), 0.0, &x, &[]).expect_err("the gimbal lock");
        let text = err.to_string();
        assert!(
            text.contains("`w1`, `w2`") && text.contains("free_body.kane"),
            "the message names the speeds and the lines: {text}"
        );
    }
}

/// The interpreter says the same of the same states, and names the lines.
#[test]
fn the_interpreter_refuses_the_gimbal_lock_at_its_kinematics_lines() {
    let b = common::model("free_body");
    let v = values(&b, &[("q2", 0.0), ("w1", 1.0)]);
    let err = b.equations.evaluate(&v).expect_err("the gimbal lock");
    let d = b.locate(&err).expect("a located diagnostic");
    let checked =
        kane::dsl::check_file(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/free_body.kane"))
            .expect("reads");
    let text = d.render(&checked.sources);
    assert!(
        text.contains("free_body.kane:21:1") && text.contains("kinematics w2"),
        "{text}"
    );
    let lin = kane::codegen::linearize::linearize(
        &b.equations,
        &v,
        &b.inputs,
        &b.partition(&v, &Values::new()).expect("partition"),
    );
    assert!(matches!(lin, Err(Error::SingularKinematics { .. })));
}

/// A torque-free body in the runtime keeps its kinetic energy and its
/// angular momentum in N for 10 s, through the quarter turns of q3 where
/// a solve that divided by `cos q3` failed.
#[test]
fn the_free_body_conserves_energy_and_angular_momentum() {
    use kane_runtime::Simulation;
    use kane_runtime::integrate::{Dopri5, Tolerance};
    let p = free_body::Params {
        g: 0.0,
        ..Default::default()
    };
    let model = free_body::Model { params: &p, host: &() };
    let momentum = |x: &[f64; free_body::NX]| {
        let (q, u) = free_body::split(x);
        free_body::outputs(&p, &(), 0.0, &q, &u, &[0.0; free_body::NU], &[])
    };
    let energy = |x: &[f64; free_body::NX]| {
        let (q, u) = free_body::split(x);
        free_body::energy(&p, &(), 0.0, &q, &u, &[]).0
    };
    let x0 = [0.0, 0.0, 0.0, 0.2, 1.1, 1.4, 0.1, 0.2, 0.3, 0.8, -0.5, 1.2];
    let (h0, t0) = (momentum(&x0), energy(&x0));
    let (mut worst_h, mut worst_t, mut q3_turns) = (0.0f64, 0.0f64, 0.0f64);
    let summary = Simulation::until(10.0)
        .run(
            &model,
            &mut Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-10)),
            0.0,
            x0,
            [],
            |s| {
                let h = momentum(&s.x);
                let dh = (0..3).fold(0.0f64, |m, k| m.max((h[k] - h0[k]).abs()));
                worst_h = worst_h.max(dh / h0.iter().fold(0.0f64, |m, v| m.max(v.abs())));
                worst_t = worst_t.max(((energy(&s.x) - t0) / t0).abs());
                q3_turns = q3_turns.max(((s.x[5] - x0[5]) / FRAC_PI_2).abs());
            },
        )
        .expect("integrates");
    assert_eq!(summary.t, 10.0);
    assert!(q3_turns > 4.0, "q3 turned {q3_turns} quarter turns");
    assert!(worst_h < 1e-8, "angular momentum drift {worst_h:e}");
    assert!(worst_t < 1e-8, "kinetic energy drift {worst_t:e}");
}

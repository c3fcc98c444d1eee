//! The generated frame and point accessors (`frame_motion`, `point_motion`)
//! against independent computations: the double pendulum's closed form,
//! and for every gallery model without host functions, finite differences
//! along the motion: a point's velocity is its position's rate, and a
//! frame's angular velocity is `ω` with `skew(ω) = Ċ Cᵀ`. The relative
//! motions `kane_runtime` composes from them are checked the same way.

#[macro_use]
#[path = "support/generated.rs"]
mod generated_modules;

#[path = "support/splitmix.rs"]
mod splitmix;

use kane_runtime::nalgebra::{Matrix3, Vector3};
use kane_runtime::{FrameMotion, PointMotion};

generated!(
    pendulum,
    double_pendulum,
    spherical_pendulum,
    rolling_disk,
    free_body,
    n_link_pendulum_4,
    whipple_bicycle
);

/// `ω` of `skew(ω) = w`, from its antisymmetric part.
fn vee(w: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) / 2.0
}

fn close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= tol * (1.0 + y.abs()), "{what}[{k}]: {x} vs {y}");
    }
}

#[test]
fn double_pendulum_motion_is_the_closed_form() {
    use double_pendulum as g;
    let p = g::Params {
        l1: 0.7,
        l2: 1.3,
        ..Default::default()
    };
    let mut rng = splitmix::uniform(3);
    for _ in 0..20 {
        let q = [3.0 * rng(), 3.0 * rng()];
        let u = [2.0 * rng(), 2.0 * rng()];
        let frame = |f| g::frame_motion(&p, &(), 0.0, &q, &u, &[], f);
        let point = |pt| g::point_motion(&p, &(), 0.0, &q, &u, &[], pt);
        let rz = |a: f64| Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0);
        let (a, b) = (frame(g::Frame::A), frame(g::Frame::B));
        close("C_NA", a.rotation.as_slice(), rz(q[0]).as_slice(), 1e-15);
        close("w_A", a.angular_velocity.as_slice(), &[0.0, 0.0, u[0]], 1e-15);
        // The rods hang from the downward vertical: P1 = l1 (sin q1, -cos q1).
        let rod = |l: f64, q: f64, u: f64| {
            (
                Vector3::new(l * q.sin(), -l * q.cos(), 0.0),
                Vector3::new(l * u * q.cos(), l * u * q.sin(), 0.0),
            )
        };
        let ((r1, v1), (r12, v12)) = (rod(p.l1, q[0], u[0]), rod(p.l2, q[1], u[1]));
        let (p1, p2) = (point(g::Point::P1), point(g::Point::P2));
        close("r_P1", p1.position.as_slice(), r1.as_slice(), 1e-15);
        close("v_P1", p1.velocity.as_slice(), v1.as_slice(), 1e-15);
        close("r_P2", p2.position.as_slice(), (r1 + r12).as_slice(), 1e-15);
        close("v_P2", p2.velocity.as_slice(), (v1 + v12).as_slice(), 1e-15);
        // Seen from the first rod, the second turns by q2 - q1 at u2 - u1,
        // and P2 circles P1 at that rate.
        let ba = a.relative(&b);
        close("C_AB", ba.rotation.as_slice(), rz(q[1] - q[0]).as_slice(), 1e-14);
        close("w_B/A", ba.angular_velocity.as_slice(), &[0.0, 0.0, u[1] - u[0]], 1e-14);
        let (r, v) = rod(p.l2, q[1] - q[0], u[1] - u[0]);
        let seen = p2.relative(&p1, &a);
        close("r_P2/P1 in A", seen.position.as_slice(), r.as_slice(), 1e-14);
        close("v_P2/P1 in A", seen.velocity.as_slice(), v.as_slice(), 1e-14);
    }
}

/// A model's motions at time `t` and coordinates `q` (speeds `u`).
struct Motions {
    frames: Vec<FrameMotion>,
    points: Vec<PointMotion>,
}

/// The finite-difference checks, for a model whose motions are `at(t, q,
/// u)` and whose coordinates move at `rates(t, q, u)`.
fn check_rates(
    name: &str,
    sizes: (usize, usize),
    at: impl Fn(f64, &[f64], &[f64]) -> Motions,
    rates: impl Fn(f64, &[f64], &[f64]) -> Vec<f64>,
) {
    let (nq, nu) = sizes;
    let mut rng = splitmix::uniform(11);
    let h = 1e-5;
    for _ in 0..10 {
        let t = rng();
        let q: Vec<f64> = (0..nq).map(|_| rng()).collect();
        let u: Vec<f64> = (0..nu).map(|_| rng()).collect();
        let qd = rates(t, &q, &u);
        let step = |s: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(q, r)| q + s * h * r).collect() };
        let now = at(t, &q, &u);
        let (ahead, behind) = (at(t + h, &step(1.0), &u), at(t - h, &step(-1.0), &u));
        let rate = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(a, b)| (a - b) / (2.0 * h)).collect() };
        for (k, f) in now.frames.iter().enumerate() {
            let cdot = (ahead.frames[k].rotation - behind.frames[k].rotation) / (2.0 * h);
            let w = vee(&(cdot * f.rotation.transpose()));
            close(
                &format!("{name} frame {k} ω"),
                f.angular_velocity.as_slice(),
                w.as_slice(),
                1e-7,
            );
            // Orthonormal, right-handed.
            let err = (f.rotation.transpose() * f.rotation - Matrix3::identity()).abs().max();
            assert!(
                err < 1e-14 && (f.rotation.determinant() - 1.0).abs() < 1e-14,
                "{name} frame {k}"
            );
        }
        for (k, p) in now.points.iter().enumerate() {
            let v = rate(
                ahead.points[k].position.as_slice(),
                behind.points[k].position.as_slice(),
            );
            close(&format!("{name} point {k} velocity"), p.velocity.as_slice(), &v, 1e-7);
        }
        // Every point relative to every other, seen in every frame: the
        // rate of the relative position's components, and every frame
        // relative to every other: skew(ω_b/a) = Ċ Cᵀ of C_ab.
        for (i, a) in now.frames.iter().enumerate() {
            for (j, b) in now.frames.iter().enumerate() {
                let rel = a.relative(b);
                let later = ahead.frames[i].relative(&ahead.frames[j]).rotation;
                let earlier = behind.frames[i].relative(&behind.frames[j]).rotation;
                let w = vee(&((later - earlier) / (2.0 * h) * rel.rotation.transpose()));
                close(
                    &format!("{name} ω of frame {j} in {i}"),
                    rel.angular_velocity.as_slice(),
                    w.as_slice(),
                    1e-7,
                );
            }
            for (j, p) in now.points.iter().enumerate() {
                for (o, origin) in now.points.iter().enumerate() {
                    let seen = p.relative(origin, a);
                    let later = ahead.points[j].relative(&ahead.points[o], &ahead.frames[i]).position;
                    let earlier = behind.points[j].relative(&behind.points[o], &behind.frames[i]).position;
                    let v = rate(later.as_slice(), earlier.as_slice());
                    close(
                        &format!("{name} point {j} from {o} in frame {i}"),
                        seen.velocity.as_slice(),
                        &v,
                        1e-7,
                    );
                }
            }
        }
    }
}

macro_rules! rates_agree {
    ($test:ident, $m:ident) => {
        #[test]
        fn $test() {
            use $m as g;
            let p = g::Params::default();
            let arr = |v: &[f64]| -> ([f64; g::NQ], [f64; g::NU]) {
                (
                    std::array::from_fn(|i| v[i]),
                    std::array::from_fn(|i| v[g::NQ + i]),
                )
            };
            let at = |t: f64, q: &[f64], u: &[f64]| {
                let (q, u) = arr(&[q, u].concat());
                Motions {
                    frames: g::Frame::ALL
                        .iter()
                        .map(|&f| g::frame_motion(&p, &(), t, &q, &u, &[0.0; g::NR], f))
                        .collect(),
                    points: g::Point::ALL
                        .iter()
                        .map(|&pt| g::point_motion(&p, &(), t, &q, &u, &[0.0; g::NR], pt))
                        .collect(),
                }
            };
            let rates = |t: f64, q: &[f64], u: &[f64]| {
                let (q, u) = arr(&[q, u].concat());
                g::kinematics(&p, &(), t, &q, &u, &[0.0; g::NR]).to_vec()
            };
            check_rates(stringify!($m), (g::NQ, g::NU), at, rates);
        }
    };
}

rates_agree!(pendulum_rates_agree, pendulum);
rates_agree!(double_pendulum_rates_agree, double_pendulum);
rates_agree!(spherical_pendulum_rates_agree, spherical_pendulum);
rates_agree!(rolling_disk_rates_agree, rolling_disk);
rates_agree!(free_body_rates_agree, free_body);
rates_agree!(n_link_pendulum_4_rates_agree, n_link_pendulum_4);
rates_agree!(whipple_bicycle_rates_agree, whipple_bicycle);

#[test]
fn frames_and_points_are_named_as_the_model_names_them() {
    use whipple_bicycle as g;
    let names: Vec<&str> = g::Frame::ALL.iter().map(|f| f.name()).collect();
    assert_eq!(names, ["N", "Y", "L", "B", "R", "S", "Hs", "H", "F"]);
    assert_eq!(g::Point::ALL[0].name(), "No");
    assert_eq!(g::Point::Q.name(), "Q");
}

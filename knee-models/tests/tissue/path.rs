//! Paths: length, rate and the balancing forces at origin, via point and
//! insertion, against finite differences and virtual work.

use approx::assert_relative_eq;
use knee_models::params::Body;
use knee_models::tissue::{Anchor, BodyState, BodyStates, Path, Via, WrapRule};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn pose(t: [f64; 3], axis_angle: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::from(axis_angle)),
    )
}

/// Three bodies in general poses, moving.
fn states() -> BodyStates {
    let mut s = BodyStates::at_rest(
        [
            pose([0.0, 0.5, 0.0], [0.0, 0.0, 0.0]),
            pose([0.01, 0.0, -0.02], [0.1, -0.2, 0.3]),
            pose([0.06, 0.01, 0.0], [0.0, 0.2, -0.4]),
            pose([-0.01, -0.02, 0.01], [0.3, 0.1, 1.2]),
        ],
        1.0,
    );
    s.bodies[Body::Femur.index()].velocity = Vector3::new(0.02, -0.01, 0.03);
    s.bodies[Body::Femur.index()].angular_velocity = Vector3::new(0.5, -0.3, 0.2);
    s.bodies[Body::Tibia.index()] = BodyState {
        pose: s.bodies[Body::Tibia.index()].pose,
        velocity: Vector3::new(-0.1, 0.05, 0.02),
        angular_velocity: Vector3::new(0.1, 0.4, -2.0),
    };
    s.bodies[Body::Pat.index()].velocity = Vector3::new(0.0, 0.07, -0.03);
    s
}

fn wrapped_path(rule: WrapRule) -> Path {
    Path {
        origin: Anchor {
            body: Body::Femur,
            point: Vector3::new(0.002, 0.012, -0.04),
        },
        insertion: Anchor {
            body: Body::Tibia,
            point: Vector3::new(0.01, -0.065, -0.017),
        },
        via: Some(Via {
            anchor: Anchor {
                body: Body::Pat,
                point: Vector3::new(-0.05, -0.05, -0.05),
            },
            rule,
            axis: None,
        }),
    }
}

/// The path length with one anchor's N position moved by `d`.
fn length_with_moved(path: &Path, s: &BodyStates, which: usize, d: Vector3<f64>) -> f64 {
    // Moving a point in N is moving its body's translation: no other anchor of these paths shares a body.
    let via = path.via.map_or(path.origin.body, |v| v.anchor.body);
    let body = [path.origin.body, via, path.insertion.body][which];
    let mut t = *s;
    t.get_mut(body).pose.translation.vector += d;
    path.state(&t).length
}

fn check_forces_are_minus_gradient(path: &Path, s: &BodyStates) {
    let st = path.state(s);
    let h = 1e-7;
    let points = if st.wrapped { vec![0, 1, 2] } else { vec![0, 2] };
    for which in points {
        for axis in 0..3 {
            let mut d = Vector3::zeros();
            d[axis] = h;
            let fd = (length_with_moved(path, s, which, d) - length_with_moved(path, s, which, -d)) / (2.0 * h);
            // A unit tension's force at a point is −∂L/∂x there (virtual work).
            assert_relative_eq!(-fd, st.unit_forces[which][axis], epsilon = 1e-7);
        }
    }
}

fn check_rate_is_time_derivative(path: &Path, s: &BodyStates) {
    let h = 1e-6;
    let advance = |dt: f64| {
        let mut t = *s;
        for b in &mut t.bodies {
            b.pose.translation.vector += b.velocity * dt;
            b.pose.rotation = UnitQuaternion::from_scaled_axis(b.angular_velocity * dt) * b.pose.rotation;
        }
        path.state(&t).length
    };
    let fd = (advance(h) - advance(-h)) / (2.0 * h);
    assert_relative_eq!(path.state(s).rate, fd, epsilon = 1e-8);
}

#[test]
fn straight_path_length_rate_and_forces() {
    let s = states();
    let path = Path::straight(
        wrapped_path(WrapRule::Always).origin,
        wrapped_path(WrapRule::Always).insertion,
    );
    let st = path.state(&s);
    let o = s.position(path.origin);
    let i = s.position(path.insertion);
    assert_relative_eq!(st.length, (i - o).norm(), epsilon = 1e-15);
    assert!(!st.wrapped);
    assert_relative_eq!(st.unit_forces[0] + st.unit_forces[2], Vector3::zeros(), epsilon = 1e-15);
    assert_relative_eq!(st.unit_forces[0], (i - o).normalize(), epsilon = 1e-15);
    check_forces_are_minus_gradient(&path, &s);
    check_rate_is_time_derivative(&path, &s);
}

#[test]
fn via_point_forces_balance_and_follow_figure_15() {
    let s = states();
    let path = wrapped_path(WrapRule::Always);
    let st = path.state(&s);
    assert!(st.wrapped);
    let o = s.position(path.origin);
    let w = s.position(path.via.unwrap().anchor);
    let i = s.position(path.insertion);
    assert_relative_eq!(st.length, (w - o).norm() + (i - w).norm(), epsilon = 1e-15);
    let sum = st.unit_forces[0] + st.unit_forces[1] + st.unit_forces[2];
    assert_relative_eq!(sum, Vector3::zeros(), epsilon = 1e-15);
    // At W: F (u_WO + u_WI), with u the unit vectors from W to O and from W to I.
    let expected = (o - w).normalize() + (i - w).normalize();
    assert_relative_eq!(st.unit_forces[1], expected, epsilon = 1e-14);
    // The moments about any point also balance: each pair acts along one line.
    let m = o.cross(&st.unit_forces[0]) + w.cross(&st.unit_forces[1]) + i.cross(&st.unit_forces[2]);
    assert_relative_eq!(m, Vector3::zeros(), epsilon = 1e-15);
    check_forces_are_minus_gradient(&path, &s);
    check_rate_is_time_derivative(&path, &s);
}

#[test]
fn flexion_rule_engages_beyond_the_threshold() {
    let mut s = states();
    let path = wrapped_path(WrapRule::FlexionAbove(80f64.to_radians()));
    s.flexion = 79f64.to_radians();
    assert!(!path.state(&s).wrapped);
    let straight = path.state(&s).length;
    assert_eq!(path.state(&s).unit_forces[1], Vector3::zeros());
    s.flexion = 81f64.to_radians();
    let st = path.state(&s);
    assert!(st.wrapped);
    assert!(st.length > straight);
}

#[test]
fn normal_rule_engages_when_the_line_passes_behind_the_via_point() {
    // A line along y at x = 0, a via point at x = 0.01 with outward normal +x:
    // the line runs behind it (through the obstacle), so it wraps.
    let s = BodyStates::at_rest([Isometry3::identity(); 4], 0.0);
    let mk = |vx: f64, n: [f64; 3]| Path {
        origin: Anchor {
            body: Body::Femur,
            point: Vector3::new(0.0, 0.05, 0.0),
        },
        insertion: Anchor {
            body: Body::Tibia,
            point: Vector3::new(0.0, -0.05, 0.0),
        },
        via: Some(Via {
            anchor: Anchor {
                body: Body::Tibia,
                point: Vector3::new(vx, 0.0, 0.0),
            },
            rule: WrapRule::Behind(Vector3::from(n)),
            axis: None,
        }),
    };
    assert!(mk(0.01, [1.0, 0.0, 0.0]).state(&s).wrapped);
    assert!(!mk(-0.01, [1.0, 0.0, 0.0]).state(&s).wrapped);
    assert!(!mk(0.01, [-1.0, 0.0, 0.0]).state(&s).wrapped);
    // The normal turns with the via point's body.
    let mut turned = s;
    turned.get_mut(Body::Tibia).pose.rotation =
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, std::f64::consts::PI, 0.0));
    // Body point (0.01, 0, 0) now sits at x = -0.01 with its normal along -x: still behind the line.
    assert!(mk(0.01, [1.0, 0.0, 0.0]).state(&turned).wrapped);
    let p = mk(0.01, [1.0, 0.0, 0.0]);
    let st = p.state(&s);
    assert_relative_eq!(
        st.length,
        2.0 * (0.05f64.powi(2) + 0.01f64.powi(2)).sqrt(),
        epsilon = 1e-15
    );
}

/// The path of `wrapped_path` over the line through its via point along
/// `axis` (the via body's frame).
fn over_a_line(rule: WrapRule, axis: [f64; 3]) -> Path {
    let mut path = wrapped_path(rule);
    if let Some(v) = path.via.as_mut() {
        v.axis = Some(Vector3::from(axis).normalize());
    }
    path
}

#[test]
fn a_via_line_is_crossed_where_the_path_is_shortest() {
    let s = states();
    let path = over_a_line(WrapRule::Always, [0.3, -0.2, 1.0]);
    let st = path.state(&s);
    assert!(st.wrapped);
    let via = path.via.unwrap();
    let (o, i, w) = (
        s.position(path.origin),
        s.position(path.insertion),
        s.position(via.anchor),
    );
    let a = s.get(via.anchor.body).pose.rotation * via.axis.unwrap();
    let through = |t: f64| (w + t * a - o).norm() + (i - w - t * a).norm();
    // The shortest crossing, by golden-section search along the line.
    let (mut lo, mut hi) = (-1.0, 1.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if through(x1) < through(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    assert_relative_eq!(st.length, through(0.5 * (lo + hi)), epsilon = 1e-12);
    // Frictionless: the line takes no force along itself.
    assert!(st.unit_forces[1].dot(&a).abs() < 1e-12, "{}", st.unit_forces[1].dot(&a));
    // The load acts where the path crosses, which lies on the line.
    let at = s.position(st.crossing.expect("wrapped"));
    assert!((at - w).cross(&a).norm() < 1e-15);
    check_forces_are_minus_gradient(&path, &s);
    check_rate_is_time_derivative(&path, &s);
}

#[test]
fn a_via_line_engages_without_a_jump() {
    // The straight line from (0, 0.05, 0.01) to (0, -0.05, -0.01) and a via
    // line along z at x = vx with outward normal +x: wrapped for vx > 0.
    // Through a via point at (vx, 0, 0.004), off the line in z, the length
    // would jump at vx = 0 by the detour to that point.
    let s = BodyStates::at_rest([Isometry3::identity(); 4], 0.0);
    let mk = |vx: f64, axis: Option<Vector3<f64>>| Path {
        origin: Anchor {
            body: Body::Femur,
            point: Vector3::new(0.0, 0.05, 0.01),
        },
        insertion: Anchor {
            body: Body::Tibia,
            point: Vector3::new(0.0, -0.05, -0.01),
        },
        via: Some(Via {
            anchor: Anchor {
                body: Body::Femur,
                point: Vector3::new(vx, 0.0, 0.004),
            },
            rule: WrapRule::Behind(Vector3::x()),
            axis,
        }),
    };
    let straight = mk(-1e-9, Some(Vector3::z())).state(&s);
    assert!(!straight.wrapped);
    let line = mk(1e-9, Some(Vector3::z())).state(&s);
    assert!(line.wrapped);
    assert!(
        (line.length - straight.length).abs() < 1e-12,
        "{:e}",
        line.length - straight.length
    );
    let point = mk(1e-9, None).state(&s);
    assert!(point.wrapped && point.length - straight.length > 1e-4);
}

#[test]
fn coincident_points_give_no_direction_rather_than_nan() {
    let s = BodyStates::at_rest([Isometry3::identity(); 4], 0.0);
    let a = Anchor {
        body: Body::Femur,
        point: Vector3::zeros(),
    };
    let st = Path::straight(
        a,
        Anchor {
            body: Body::Tibia,
            point: Vector3::zeros(),
        },
    )
    .state(&s);
    assert_eq!(st.length, 0.0);
    assert!(st.unit_forces.iter().all(|f| f.iter().all(|c| c.is_finite())));
}

//! Language features end to end: prescribed motion, springs and dampers,
//! vector inputs, direction cosines and space-fixed sequences, explicit
//! angular velocities, general speeds, and composition by `include`.

mod common;

use common::{close, set};
use kane::codegen::eval::Values;
use kane::codegen::linearize::linearize;
use kane::codegen::mech::Evaluated;
use kane::codegen::model::{Built, build};

fn built(text: &str) -> Built {
    let checked = kane::dsl::check_text("inline.kane", text);
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("builds")
}

fn eval(b: &Built, pairs: &[(&str, f64)]) -> (Values, Evaluated) {
    let (v, _) = b.state(&set(pairs), &Values::new()).expect("a state");
    let ev = b.equations.evaluate(&v).expect("evaluates");
    (v, ev)
}

const PENDULUM: &str = "constant m = 2, l = 0.5, g = 9.81
coordinate q
speed u
newtonian N
frame A = rotate(N, z, q)
point P = No - l*A.y
particle P mass m
gravity = -g*N.y
";

#[test]
fn prescribed_motion_reports_the_driving_torque() {
    let b = built(&format!("{PENDULUM}prescribe drive: q = 0.3*sin(2*t)\n"));
    let t = 0.4;
    let (v, ev) = eval(&b, &[("t", t)]);
    let h = 0.3 * (2.0 * t).sin();
    close(common::value(&v, "q"), h, 1e-14, "q follows the prescription");
    close(common::value(&v, "u"), 0.6 * (2.0 * t).cos(), 1e-14, "u follows");
    let hddot = -1.2 * (2.0 * t).sin();
    let torque = 2.0 * 0.25 * hddot + 2.0 * 9.81 * 0.5 * h.sin();
    close(ev.multipliers[0], torque, 1e-12, "the torque that drives q");
    close(ev.udot[0], hddot, 1e-12, "u'");
}

#[test]
fn spring_and_damper_between_points() {
    let b = built(
        "constant m = 2, k = 50, c = 3, l0 = 0.4
coordinate x
speed v
newtonian N
point P = No + x*N.x
particle P mass m
spring between No and P stiffness k length l0
damper between No and P coefficient c
",
    );
    let (_, ev) = eval(&b, &[("x", 0.7), ("v", 1.5)]);
    close(
        ev.forcing[0],
        -50.0 * (0.7 - 0.4) - 3.0 * 1.5,
        1e-12,
        "f = -k (x - l0) - c v",
    );
}

#[test]
fn vector_force_input_enters_b() {
    let b = built(
        "constant m = 4
coordinate x, y
speed vx, vy
newtonian N
point P = No + x*N.x + y*N.y
particle P mass m
input force push on P in N [N]
",
    );
    assert_eq!(
        b.inputs.iter().map(|s| s.name()).collect::<Vec<_>>(),
        ["push_x", "push_y", "push_z"]
    );
    let (v, part) = b.state(&[], &Values::new()).expect("a state");
    let l = linearize(&b.equations, &v, &b.inputs, &part).expect("linearizes");
    close(l.b[(2, 0)], 0.25, 1e-14, "vx' = push_x / m");
    close(l.b[(3, 1)], 0.25, 1e-14, "vy' = push_y / m");
    close(l.b[(2, 2)], 0.0, 1e-14, "push_z does nothing in the plane");
}

/// The same spherical pendulum written three ways gives the same equations.
#[test]
fn rotations_written_three_ways_agree() {
    let tail = "point P = No - l*A.z\nparticle P mass m\ngravity = -g*N.z\n";
    let head = "constant m = 1.3, l = 0.7, g = 9.81\ncoordinate a, b\nspeed ua, ub\nnewtonian N\n";
    let body = built(&format!("{head}frame A = body_xyz(N, a, b, 0)\n{tail}"));
    let space = built(&format!("{head}frame A = space_zyx(N, 0, b, a)\n{tail}"));
    let dcm = built(&format!(
        "{head}frame A1 = rotate(N, x, a)\nframe A = dcm(A1, cos(b), 0, sin(b), 0, 1, 0, -sin(b), 0, cos(b))\n{tail}"
    ));
    let at = [("a", 0.4), ("b", -0.7), ("ua", 0.9), ("ub", -1.1)];
    let (_, e0) = eval(&body, &at);
    for other in [&space, &dcm] {
        let (_, e) = eval(other, &at);
        assert!((&e.mass_matrix - &e0.mass_matrix).amax() < 1e-12);
        assert!((&e.forcing - &e0.forcing).amax() < 1e-12);
    }
}

#[test]
fn explicit_angular_velocity_and_general_speeds() {
    // u is the angular rate about N.z written in a rotated frame's terms,
    // and q' is defined through it: q' = u / 2 means u = 2 q'.
    let b = built(
        "constant m = 1, l = 1, g = 9.81
coordinate q
speed u
kinematics u = 2*q'
newtonian N
frame A = rotate(N, z, q)
angular_velocity A = u/2*N.z
point P = No - l*A.y
particle P mass m
gravity = -g*N.y
",
    );
    let (_, ev) = eval(&b, &[("q", 0.5), ("u", 0.8)]);
    // m l^2 q'' = -m g l sin q with q'' = u'/2.
    close(ev.udot[0], -2.0 * 9.81 * 0.5f64.sin(), 1e-12, "u'");
}

/// A velocity given as a rate of a position, with the default pairing
/// `x' = u`: twice the true velocity doubles the partial velocity and the
/// acceleration, so `2*(F - m*2*u') = 0` and `u' = F/(2m)`.
#[test]
fn a_given_velocity_may_differentiate_positions() {
    let b = built(
        "newtonian N\ncoordinate x\nspeed u\npoint P = No + x*N.x\nvelocity P = 2*dt(pos(P, No), N)\n\
         particle P mass 2\nforce on P = 3*N.x\n",
    );
    let (_, ev) = eval(&b, &[("x", 0.4), ("u", 1.5)]);
    close(ev.udot[0], 3.0 / 4.0, 1e-15, "u'");
}

#[test]
fn the_generated_code_says_whether_each_rate_is_its_speed() {
    // An implicit integrator solves its Newton systems on the speeds alone
    // when q' = u; with u = 2 q' it must not.
    let emitted = |text: &str| {
        let checked = kane::dsl::check_text("inline.kane", text);
        let b = build(checked.model.as_ref().expect("no errors")).expect("builds");
        kane::codegen::emit::emit(&b, &checked.sources).expect("emits")
    };
    let tail = "newtonian N\nframe A = rotate(N, z, q)\npoint P = No - A.y\nparticle P mass 1\ngravity = -9.81*N.y\n";
    let plain = emitted(&format!("coordinate q\nspeed u\n{tail}"));
    assert!(plain.contains("pub const SECOND_ORDER: usize = 1;"), "{plain}");
    let scaled = emitted(&format!("coordinate q\nspeed u\nkinematics u = 2*q'\n{tail}"));
    assert!(scaled.contains("pub const SECOND_ORDER: usize = 0;"), "{scaled}");
}

#[test]
fn include_adds_a_body_without_copying() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("kane-dsl/tests/fixtures/foot.kane");
    let checked = kane::dsl::check_file(&root).expect("the fixture exists");
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    let b = build(checked.model.as_ref().expect("a model")).expect("builds");
    assert_eq!(b.equations.speeds.len(), 2);
    let (_, ev) = eval(&b, &[("q", 0.2)]);
    // The foot hangs on the leg: the mass matrix couples the two.
    assert!(ev.mass_matrix[(0, 1)].abs() > 1e-3);
}

#[test]
fn a_moving_rotation_axis_is_an_error() {
    // Rotating about N.x from a frame that itself turns about N.z would need
    // the axis's own motion in the angular velocity; the model says so.
    let checked = kane::dsl::check_text(
        "inline.kane",
        "coordinate a, b\nspeed ua, ub\nnewtonian N\nframe A = rotate(N, z, a)\nframe B = rotate(A, N.x, b)\npoint P = No + B.y\nparticle P mass 1\n",
    );
    let model = checked.model.as_ref().expect("the language accepts it");
    let err = build(model).err().expect("the lowering refuses it");
    assert!(err.message.contains("axis moves"), "{}", err.message);
}

/// A host that gives `offset(q) = (r, 0, 0)` in its frame, and zero for
/// every derivative.
struct Offset(f64);

impl kane::codegen::eval::Env for Offset {
    fn symbol(&self, _: kane::codegen::Symbol) -> Option<f64> {
        None
    }

    fn external(&self, f: kane::codegen::ExtFn, partials: &[u8], _: &[f64]) -> Option<f64> {
        Some(if f.name() == "offset_x" && partials.is_empty() {
            self.0
        } else {
            0.0
        })
    }
}

#[test]
fn a_vector_external_in_a_moving_frame() {
    // The frame is declared before the external that uses it, and the
    // builder reads externals before frames: the frame must be resolved
    // when the external is used (this used to index out of bounds).
    let b = built(
        "constant m = 2, g = 9.81
coordinate q
speed u
newtonian N
frame A = rotate(N, z, q)
external offset(q) vector in A
point P = No + offset(q)
particle P mass m
gravity = -g*N.y
",
    );
    let r = 0.7;
    let host = Offset(r);
    let pairs = set(&[("q", 0.4)]);
    let (values, _) = b.state(&pairs, &host).expect("a state");
    let env = kane::codegen::eval::WithHost {
        values: &values,
        host: &host,
    };
    let ev = b.equations.evaluate(&env).expect("evaluates");
    // A particle at radius r on a rod turning about N.z: M = m r², and
    // gravity's moment -m g r cos q.
    close(ev.mass_matrix[(0, 0)], 2.0 * r * r, 1e-12, "M");
    close(ev.forcing[0], -2.0 * 9.81 * r * 0.4f64.cos(), 1e-12, "f");
}

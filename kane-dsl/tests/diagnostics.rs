//! Every diagnostic class, rendered: a snapshot of the text users see, and
//! a check that the class is the one reported.

use kane_dsl::{Checked, check_file, check_text};
use std::path::Path;

#[path = "support/base.rs"]
mod base;
use base::BASE;

fn render(c: &Checked) -> String {
    c.render()
}

/// Checks `BASE + extra` and asserts that `code` is among the diagnostics.
fn case(code: &str, extra: &str) -> String {
    let text = format!("{BASE}{extra}");
    let c = check_text("case.kane", &text);
    assert!(
        c.diagnostics.iter().any(|d| d.code == code),
        "expected a `{code}` diagnostic, got:\n{}",
        render(&c)
    );
    render(&c)
}

macro_rules! snap {
    ($name:ident, $code:expr, $extra:expr) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(case($code, $extra));
        }
    };
}

snap!(syntax_missing_operand, "syntax", "output bad = 1 +\n");
snap!(
    syntax_unknown_statement,
    "syntax",
    "bodyy B frame A center P mass 1 inertia (1, 1, 1)\n"
);
snap!(unexpected_character, "unexpected-character", "output x = 2 $ 3\n");
snap!(unterminated_string, "unterminated-string", "include \"leg.kane\n");
snap!(unknown_name_did_you_mean, "unknown-name", "output e = kk*q\n");
snap!(point_used_as_frame, "wrong-kind", "frame B = rotate(P, z, q)\n");
snap!(frame_used_as_point, "wrong-kind", "force on A = k*N.x\n");
snap!(duplicate_definition, "duplicate", "point P = No + l*N.x\n");
snap!(vector_as_scalar, "vector-as-scalar", "output e = sin(A.x)\n");
snap!(vector_plus_scalar, "type-mismatch", "force on P = k*N.x + 1\n");
snap!(scalar_as_vector, "scalar-as-vector", "force on P = k*q\n");
snap!(no_kinematics, "no-kinematics", "coordinate q2\n");
snap!(
    too_many_constraints,
    "too-many-constraints",
    "constraint a: q = 0\nconstraint b: u = 1\n"
);
snap!(external_arity, "arity", "external h(x, y)\noutput e = h(q)\n");
snap!(builtin_arity, "arity", "output e = atan2(q)\n");
snap!(unused_warning, "unused", "constant unused_c = 3\n");
snap!(unused_family, "unused", "constant c{1:50} = 1\n");
snap!(
    let_used_before_definition,
    "unknown-name",
    "output e = z\nlet z = 2*q\n"
);
snap!(let_redefined, "duplicate", "let z = q\nlet z = 2*q\noutput e = z\n");
snap!(
    let_vector_as_scalar,
    "vector-as-scalar",
    "let r = l*A.x\noutput e = sin(r)\n"
);
snap!(
    let_speed_in_position,
    "not-configuration",
    "let w = u*l\npoint Q = No + w*N.x\n"
);
snap!(unused_let, "unused", "let z = q\n");
snap!(autolev_assignment, "syntax", "Z = 2*q\n");
snap!(
    energy_in_a_mass,
    "circular",
    "point Q = No + l*N.x\nparticle Q mass ke()/g\n"
);
snap!(
    energy_through_a_let_in_gravity,
    "circular",
    "let e = pe()\ngravity = -e*N.y\n"
);
snap!(energy_arity, "arity", "output e = ke(P)\n");
snap!(autolev_ke, "unknown-name", "output e = KE()\n");
snap!(torque_as_force, "dimension", "force on P = k*l*l*N.x\n");
snap!(sine_of_a_length, "dimension", "output e = sin(l)\n");
snap!(length_plus_stiffness, "dimension", "output e = l + 2*k\n");
snap!(
    constraint_sides_differ,
    "dimension",
    "constraint c: dot(pos(P, No), N.x) = 3 [s]\n"
);
snap!(unknown_unit, "unknown-unit", "constant c = 1 [furlong]\noutput e = c\n");
snap!(state_unit_not_si, "unit-not-si", "coordinate x [mm]\nspeed v [m/s]\n");
snap!(
    computed_default_unit_not_si,
    "unit-not-si",
    "constant l2 = 2*l [mm]\noutput e = l2\n"
);
snap!(reserved_name, "reserved-name", "constant pi = 3\n");
snap!(bad_range, "bad-range", "constant a{5:1} = 1\n");
snap!(missing_clause, "missing-clause", "body B frame A center P mass 1\n");
snap!(
    unknown_clause,
    "unknown-clause",
    "body B frame A center P mas 1 inertia (1, 1, 1)\n"
);
snap!(output_needs_frame, "output-frame", "output r = pos(P, No)\n");
snap!(bad_rotation, "bad-frame", "frame B = body_xyy(A, q, 0, 0)\n");
snap!(
    range_in_reference,
    "range-in-reference",
    "constant a{1:3} = 1\noutput e = a{1:2}\n"
);
snap!(
    range_in_definition,
    "range-in-definition",
    "point R{1:2} = No + l*A.x\n"
);
snap!(rate_outside_kinematics, "rate-outside-kinematics", "output e = q'\n");
snap!(
    acceleration_constraint,
    "acceleration-constraint",
    "coordinate q2\nspeed u2\nconstraint c: dot(acc(P), N.x) = 0\n"
);
snap!(
    dependent_count,
    "dependent-count",
    "coordinate q2\nspeed u2\nconstraint c: q2 = q\ndependent u2\n"
);
snap!(initial_not_constant, "initial-not-constant", "initial u = q\n");
snap!(
    bad_inertia,
    "bad-inertia",
    "body B frame A center P mass 1 inertia (1, 1)\n"
);
snap!(bad_point, "bad-point", "point Q = l*A.x\n");
snap!(bad_axis, "bad-axis", "output e = dot(A.w, N.x)\n");
snap!(not_integer, "not-integer", "constant a{1:2.5} = 1\n");
snap!(tuple_as_value, "tuple", "output e = (1, 2)\n");
snap!(bad_kinematics, "bad-kinematics", "kinematics q + 1 = u\n");
snap!(prescribed_motion, "prescribed-motion", "prescribe drive: q = u\n");
snap!(
    include_in_loop,
    "include-in-loop",
    "for i in 1:2\n  include \"leg.kane\"\nend\n"
);
snap!(
    vector_derivative_needs_frame,
    "missing-frame",
    "output e = dot(dt(A.x), N.x)\n"
);
snap!(newtonian_does_not_rotate, "wrong-kind", "angular_velocity N = q*N.z\n");
snap!(
    negative_index,
    "bad-range",
    "for i in 0:1\n  constant c{i-1} = 1\nend\n"
);
snap!(loop_not_closed, "syntax", "for i in 1:3\n  constant c{i} = i\n");

// AUTOLEV habits (issue 24 item 7): each answered with the `.kane` that says the same.
snap!(
    autolev_family_of_one,
    "unknown-name",
    "coordinate Q{2}\nspeed U{2}\noutput e = Q1\n"
);
snap!(
    autolev_family_of_one_in_the_counts,
    "no-kinematics",
    "coordinate Q{2}\nspeed U{1:2}\n"
);
snap!(autolev_reserved_speeds, "reserved-name", "speed omega, alpha\n");
snap!(
    input_in_a_constraint,
    "input-derivative",
    "input F\nconstraint c: dot(pos(P, No), N.x) = F\n"
);
snap!(
    input_in_kinematics,
    "input-derivative",
    "input F\ncoordinate x\nspeed v\nkinematics q' = u\nkinematics x' = v + F\n"
);
snap!(autolev_axis_number, "scalar-as-vector", "frame B = rotate(A, 3, q)\n");
snap!(autolev_bare_kinematics, "syntax", "q' = u\n");
snap!(autolev_express, "unknown-name", "output e = express(A.x, N)\n");
snap!(autolev_simprot, "syntax", "SIMPROT(A, B, 3, q)\n");
snap!(autolev_frames, "syntax", "FRAMES B\n");
snap!(autolev_mass, "syntax", "MASS P = 1\n");
snap!(autolev_comment, "unexpected-character", "% a comment\n");
snap!(autolev_points, "syntax", "point Q{1:2}\n");
snap!(
    speed_in_position,
    "not-configuration",
    "input F\npoint Q = P + u*N.x + F*N.y\nparticle Q mass 1\n"
);
snap!(
    input_in_orientation,
    "not-configuration",
    "input T\nframe B = rotate(A, z, T)\n"
);

/// The codes of `BASE + extra`'s errors.
fn error_codes(extra: &str) -> Vec<&'static str> {
    let c = check_text("case.kane", &format!("{BASE}{extra}"));
    c.errors().map(|d| d.code).collect()
}

#[test]
fn an_input_is_refused_wherever_the_equations_differentiate_it() {
    // Each once, where it is written, with no follow-on from the counts of
    // kinematical equations or dependent states the statement is part of.
    for extra in [
        "input F\nconstraint c: dot(pos(P, No), N.x) = F\ndependent q, u\n",
        "input F\nconstraint c: dot(vel(P), N.x) = F\ndependent u\n",
        "input F\nlet w = 2*F\nconstraint c: q*w = 0\n",
        "input F\nframe B = rotate(A, z, q)\nangular_velocity B = (u + F)*N.z\n",
        "input F [m/s]\npoint Q = P + l*N.x\nvelocity Q = F*N.x\n",
        "input F\ncoordinate x\nspeed v\nkinematics q' = u\nkinematics x' = v + F\n",
    ] {
        assert_eq!(error_codes(extra), ["input-derivative"], "{extra}");
    }
    // Loads take inputs; that is what inputs are for.
    assert_eq!(error_codes("input F [N]\nforce on P = F*N.x\n"), Vec::<&str>::new());
}

#[test]
fn a_refused_speed_is_not_also_a_missing_one() {
    // `omega` is refused; the count of speeds one short is its consequence.
    let c = check_text("case.kane", "model m\ncoordinate q\nspeed omega\nnewtonian N\n");
    let codes: Vec<&str> = c.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["reserved-name"], "{}", render(&c));
}

#[test]
fn no_newtonian() {
    let c = check_text("case.kane", "model m\nconstant a = 1\npoint P = No\n");
    assert!(c.diagnostics.iter().any(|d| d.code == "no-newtonian"));
    insta::assert_snapshot!(render(&c));
}

#[test]
fn include_cycle() {
    let c = check_file(Path::new("tests/fixtures/cycle_a.kane")).expect("fixture exists");
    assert!(c.diagnostics.iter().any(|d| d.code == "include-cycle"));
    insta::assert_snapshot!(render(&c));
}

#[test]
fn include_missing() {
    let c = check_file(Path::new("tests/fixtures/missing_include.kane")).expect("fixture exists");
    assert!(c.diagnostics.iter().any(|d| d.code == "include-missing"));
    insta::assert_snapshot!(render(&c));
}

#[test]
fn every_error_is_reported_in_one_run() {
    // Two syntax errors and three name errors in other statements: one run
    // reports all five, in source order.
    let text =
        format!("{BASE}output a = 1 +\noutput b = kk\nforce on A = N.x\nframe C = rotate(P, z, q)\noutput c = (\n");
    let c = check_text("case.kane", &text);
    let codes: Vec<&str> = c.errors().map(|d| d.code).collect();
    assert_eq!(
        codes,
        ["syntax", "unknown-name", "wrong-kind", "wrong-kind", "syntax"],
        "{}",
        render(&c)
    );
}

#[test]
fn a_broken_definition_is_reported_once() {
    // The frame's definition fails; its later uses do not add errors.
    let text = format!("{BASE}frame B = rotate(N, z, qq)\npoint Q = P + l*B.x\nparticle Q mass 1\n");
    let c = check_text("case.kane", &text);
    let codes: Vec<&str> = c.errors().map(|d| d.code).collect();
    assert_eq!(codes, ["unknown-name"], "{}", render(&c));
}

#[test]
fn autolev_style_body_named_like_its_frame_and_a_zero_force() {
    let text = format!("{BASE}body A frame A center P mass 1 inertia (1, 1, 1)\ntorque on A = 0\n");
    let c = check_text("case.kane", &text);
    assert_eq!(c.errors().count(), 0, "{}", render(&c));
}

#[test]
fn include_composes_models() {
    let c = check_file(Path::new("tests/fixtures/foot.kane")).expect("fixture exists");
    assert_eq!(c.errors().count(), 0, "{}", render(&c));
    let m = c.model.expect("a model");
    assert_eq!(m.name, "leg_with_foot");
    let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["q", "qf"]);
    assert_eq!(m.particles.len(), 2);
}

#[test]
fn families_and_loops_unroll() {
    let c = check_text(
        "chain.kane",
        "newtonian N\ncoordinate q{1:3}\nspeed u{1:3}\nframe A0 = rotate(N, z, 0)\nfor i in 1:3\n  frame A{i} = rotate(A{i-1}, z, q{i})\n  point P{i} = No + i*A{i}.x\n  particle P{i} mass 1\nend\n",
    );
    assert_eq!(c.errors().count(), 0, "{}", render(&c));
    let m = c.model.expect("a model");
    let frames: Vec<&str> = m.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(frames, ["N", "A0", "A1", "A2", "A3"]);
    assert_eq!(m.coordinates.len(), 3);
    assert_eq!(m.points.len(), 4);
}

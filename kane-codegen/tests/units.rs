//! Units: numbers and constants written in a unit are converted to SI when
//! the model is read, so a model in millimetres and degrees has the
//! equations and values of the same model in metres and radians.

use kane_codegen::eval::{Values, eval};
use kane_codegen::model::{Built, build};

fn built(text: &str) -> Built {
    let checked = kane_dsl::check_text("units.kane", text);
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("builds")
}

/// A pendulum with a push; `{l}`, `{angle}`, `{push}` and `{mass}` are
/// written in SI or in other units.
fn pendulum(l: &str, angle: &str, push: &str, mass: &str) -> String {
    format!(
        "constant m = {mass}, l = {l}, g = 9.81 [m/s^2]
coordinate q [rad]
speed u [rad/s]
newtonian N
frame A = rotate(N, z, q)
point P = No - l*A.y
particle P mass m
gravity = -g*N.y
force on P = {push}*A.x
initial q = {angle}
output x = dot(pos(P, No), N.x)
"
    )
}

fn evaluate(b: &Built) -> (f64, Vec<f64>, f64) {
    let (v, _) = b.state(&[], &Values::new()).expect("a state");
    let ev = b.equations.evaluate(&v).expect("evaluates");
    let x = b
        .evaluate_outputs(&v, ev.udot.as_slice(), &Values::new())
        .expect("outputs")[0][0];
    let q = eval(kane_codegen::Expr::sym(b.equations.coordinates[0]), &v).expect("q");
    (q, ev.forcing.as_slice().to_vec(), x)
}

#[test]
fn a_model_in_other_units_is_the_model_in_si() {
    let si = built(&pendulum("0.75 [m]", "0.5235987755982988", "2", "1.5 [kg]"));
    let other = built(&pendulum("750 [mm]", "30 [deg]", "0.002 [kN]", "1500 [g]"));
    let (q_si, f_si, x_si) = evaluate(&si);
    let (q, f, x) = evaluate(&other);
    assert!((q - std::f64::consts::PI / 6.0).abs() < 1e-15, "30 deg is pi/6: {q}");
    assert!((q - q_si).abs() < 1e-15);
    for (a, b) in f.iter().zip(&f_si) {
        assert!((a - b).abs() < 1e-13, "forcing {f:?} against {f_si:?}");
    }
    assert!(
        (x - x_si).abs() < 1e-15 && (x - 0.375).abs() < 1e-12,
        "x = l sin q: {x}"
    );
}

#[test]
fn rational_units_convert_exactly() {
    let b = built(&pendulum("5 [mm]", "0", "1 [N]", "2 [kg]"));
    let l = b.defaults[1].expect("a default");
    assert_eq!(l.as_number().and_then(|n| n.as_decimal()).as_deref(), Some("0.005"));
    // A default from other constants is in SI already: `[m]` scales by 1.
    let b = built(&pendulum("2*0.5 [m]", "0", "1", "2"));
    assert_eq!(
        b.defaults[1]
            .expect("a default")
            .as_number()
            .and_then(|n| n.as_decimal())
            .as_deref(),
        Some("1")
    );
}

/// The errors of `extra` after a pendulum whose constants have units or not.
fn dimension_errors(units: bool, extra: &str) -> usize {
    let (w, c) = if units { ("[rad/s]", "[N/m]") } else { ("", "") };
    let text = format!(
        "constant w = 2 {w}, c = 3 {c}\ncoordinate q\nspeed u\nnewtonian N\nframe A = rotate(N, z, q)\n\
         point P = No - A.y\nparticle P mass 1\n{extra}"
    );
    let checked = kane_dsl::check_text("dims.kane", &text);
    checked.errors().filter(|d| d.code == "dimension").count()
}

#[test]
fn implied_dimensions_are_held_only_against_declared_ones() {
    // Without units, the numbers and constants carry what nobody wrote.
    for extra in [
        "output s = sin(2*t)\n",
        "force on P = -3*vel(P)\n",
        "output a = sin(w*t)\n",
        "force on P = -c*vel(P)\n",
    ] {
        assert_eq!(dimension_errors(false, extra), 0, "{extra}");
    }
    // With units: w t is dimensionless, c v is not a force.
    assert_eq!(dimension_errors(true, "output a = sin(w*t)\n"), 0);
    assert_eq!(dimension_errors(true, "force on P = -c*vel(P)\n"), 1);
    assert_eq!(dimension_errors(true, "output a = sin(c*t)\n"), 1);
}

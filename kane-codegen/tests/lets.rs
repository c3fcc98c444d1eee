//! Intermediate variables (`let`): a model written with them has the
//! equations of the same model with every use written out, each let is one
//! node of the derivation, and it is named in the listing and in the
//! generated code.

use kane_codegen::eval::Values;
use kane_codegen::model::{Built, build};

fn built(text: &str) -> Built {
    let checked = kane_dsl::check_text("lets.kane", text);
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("builds")
}

/// A double pendulum with a spring and a damping torque; `{defs}` holds
/// the lets, and `{r1}`, `{r2}`, `{c}`, `{w}` and `{d}` are the rods, the
/// damping coefficient, the relative rate and the spring's length, written
/// out or by a let.
const CHAIN: &str = "model chain
constant m1 = 1.3 [kg], m2 = 0.7 [kg], l = 0.9 [m], g = 9.81 [m/s^2], k = 40 [N/m], c0 = 0.2
coordinate q1, q2
speed u1, u2
newtonian N
frame A = rotate(N, z, q1)
frame B = rotate(A, z, q2)
{defs}
point P1 = No + {r1}
point P2 = P1 + {r2}
particle P1 mass m1
particle P2 mass m2
{late}
gravity = -g*N.y
spring between No and P2 stiffness k length l
torque between A and B = -{c}*{w}*N.z
output tip = pos(P2, No) in N
output rate = {w}
output stretch = {d} - l
";

fn chain(defs: &str, r1: &str, r2: &str, c: &str, w: &str) -> String {
    // The spring's length is a let after the points, where there are lets.
    let (late, d) = if defs.is_empty() {
        ("", "mag(pos(P2, No))")
    } else {
        ("let d = mag(pos(P2, No))", "d")
    };
    CHAIN
        .replace("{defs}", defs)
        .replace("{late}", late)
        .replace("{d}", d)
        .replace("{r1}", r1)
        .replace("{r2}", r2)
        .replace("{c}", c)
        .replace("{w}", w)
}

fn inline() -> String {
    chain(
        "",
        "(-l*A.y)",
        "(-l*B.y)",
        "(c0*(1 + sin(q2)^2))",
        "(dot(omega(B), N.z) - dot(omega(A), N.z))",
    )
}

fn with_lets() -> String {
    chain(
        "let rod1 = -l*A.y\nlet rod2 = -l*B.y\nlet c = c0*(1 + sin(q2)^2)\nlet w = dot(omega(B), N.z) - dot(omega(A), N.z)",
        "rod1",
        "rod2",
        "c",
        "w",
    )
}

fn evaluate(b: &Built) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let set: Vec<(String, f64)> = [("q1", 0.4), ("q2", -1.1), ("u1", 0.3), ("u2", 2.0)]
        .iter()
        .map(|(n, x)| (n.to_string(), *x))
        .collect();
    let (v, _) = b.state(&set, &Values::new()).expect("a state");
    let ev = b.equations.evaluate(&v).expect("evaluates");
    let outputs = b
        .evaluate_outputs(&v, ev.udot.as_slice(), &Values::new())
        .expect("outputs");
    (
        ev.mass_matrix.as_slice().to_vec(),
        ev.forcing.as_slice().to_vec(),
        outputs,
    )
}

#[test]
fn lets_give_the_equations_of_the_model_written_out() {
    let (a, b) = (built(&inline()), built(&with_lets()));
    // One hash-consed DAG: equal expressions are the same node.
    assert_eq!(a.equations.mass_matrix, b.equations.mass_matrix);
    assert_eq!(a.equations.forcing, b.equations.forcing);
    let (ma, fa, oa) = evaluate(&a);
    let (mb, fb, ob) = evaluate(&b);
    assert_eq!((ma, fa, oa), (mb, fb, ob));
    // B's rate relative to A is u2, by the let as written out.
    let (_, _, o) = evaluate(&b);
    assert!((o[1][0] - 2.0).abs() < 1e-15, "w = u2: {:?}", o[1]);
}

#[test]
fn the_listing_names_each_let_and_uses_the_name() {
    let b = built(&with_lets());
    let text = b.equations.to_string();
    // `1 + sin(q2)^2` is a shared term of its own.
    assert!(text.contains("  let c = c0*$"), "{text}");
    // The spring's length is the node of `d`, and is printed by its name;
    // `c` and `w` are folded into the damping torque's product.
    assert!(text.contains("  let d = sqrt("), "{text}");
    let forcing: Vec<&str> = text.lines().filter(|l| l.starts_with("  f[")).collect();
    assert!(forcing.iter().all(|l| l.contains("/d")), "{forcing:?}");
    assert!(forcing[1].contains("c0*u2*"), "{forcing:?}");
    // A vector let's components, in the frame it was written in.
    assert!(text.contains("  let rod1[A.y] = -l\n"), "{text}");
    // A let that is a bare symbol or number is listed by its value.
    let b = built(&chain("let arm = l\nlet c = c0", "(-arm*A.y)", "(-l*B.y)", "c", "u2"));
    let text = b.equations.to_string();
    assert!(
        text.contains("  let arm = l\n") && text.contains("  let c = c0\n"),
        "{text}"
    );
}

#[test]
fn the_generated_code_computes_a_let_once_under_its_name() {
    let checked = kane_dsl::check_text("lets.kane", &with_lets());
    let b = build(checked.model.as_ref().expect("no errors")).expect("builds");
    let code = kane_codegen::emit::emit(&b, &checked.sources).expect("emits");
    let body = code
        .split("pub fn mass_forcing")
        .nth(1)
        .and_then(|s| s.split("\npub fn ").next())
        .expect("mass_forcing");
    let defs: Vec<&str> = body.lines().filter(|l| l.trim_start().starts_with("let d_x")).collect();
    assert_eq!(defs.len(), 1, "one definition of `d`:\n{body}");
    let name = defs[0].trim_start()["let ".len()..].split(':').next().expect("a name");
    assert!(body.matches(name).count() >= 2, "`{name}` is used:\n{body}");
}

/// A chain of lets each using the one before is lowered one let at a time,
/// not by recursion through the chain (on a thread with a small stack), and
/// each let once, however often it is used.
#[test]
fn a_long_chain_of_lets_takes_no_stack() {
    let mut text =
        String::from("constant l = 1\ncoordinate q\nspeed u\nnewtonian N\nframe A = rotate(N, z, q)\nlet a0 = q\n");
    text.push_str("for i in 1:3000\n  let a{i} = a{i-1} + l*q\nend\n");
    // Each of these uses the one before twice: lowered per use, they would
    // take 2^60 steps.
    text.push_str("let b0 = q\nfor i in 1:60\n  let b{i} = sin(b{i-1}) + cos(b{i-1})\nend\n");
    text.push_str("point P = No + a3000*A.x\nparticle P mass 1\noutput x = a3000\noutput y = b60\n");
    let out = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || {
            let b = built(&text);
            let set = vec![("q".to_owned(), 0.5)];
            let (v, _) = b.state(&set, &Values::new()).expect("a state");
            let out = b.evaluate_outputs(&v, &[0.0], &Values::new()).expect("outputs");
            (out[0][0], out[1][0])
        })
        .expect("thread")
        .join()
        .expect("no stack overflow");
    assert!((out.0 - 0.5 * 3001.0).abs() < 1e-9, "{out:?}");
    let y = (0..60).fold(0.5f64, |b, _| b.sin() + b.cos());
    assert!((out.1 - y).abs() < 1e-12, "{out:?} against {y}");
}

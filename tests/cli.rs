//! The `kane` command: exit codes, JSON reports, usage errors.

mod common;

use common::kane;

use serde_json::Value;
use std::path::PathBuf;

fn model(name: &str) -> String {
    format!("{}/models/{name}.kane", env!("CARGO_MANIFEST_DIR"))
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = kane(args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).expect("one JSON object")
}

/// A scratch file with `text`, unique to the test.
fn scratch(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kane-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

#[test]
fn check_is_quiet_on_a_clean_model() {
    let (code, out, err) = kane(&["check", &model("pendulum")]);
    assert_eq!((code, out.as_str(), err.as_str()), (0, "", ""));
}

#[test]
fn check_reports_file_line_col_and_exits_1() {
    let p = scratch(
        "bad.kane",
        "newtonian N\ncoordinate q\nspeed u\nframe A = rotate(N, z, qq)\n",
    );
    let (code, _, err) = kane(&["check", p.to_str().expect("utf-8")]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.kane:4:24"), "{err}");
    assert!(err.contains("did you mean `q`?"), "{err}");
}

#[test]
fn an_input_in_a_constraint_is_reported_at_the_input_not_the_newtonian_frame() {
    // Once reported only by `eom`, at `newtonian N`, as "cannot differentiate".
    let p = scratch(
        "held.kane",
        "model m\ncoordinate q\nspeed u\ninput F\nnewtonian N\nframe A = rotate(N, z, q)\npoint P = No + A.x\nparticle P mass 1\nconstraint c: dot(pos(P, No), N.x) = F\n",
    );
    for command in ["check", "eom", "eval", "lin"] {
        let (code, _, err) = kane(&[command, p.to_str().expect("utf-8")]);
        assert_eq!(code, 1, "{command}: {err}");
        assert!(
            err.contains("error[input-derivative]") && err.contains("held.kane:9:38"),
            "{command}: {err}"
        );
        assert!(!err.contains("newtonian"), "{command}: {err}");
    }
}

#[test]
fn check_allows_warnings() {
    let p = scratch("warn.kane", "newtonian N\nconstant unused = 1\n");
    let (code, _, err) = kane(&["check", p.to_str().expect("utf-8")]);
    assert_eq!(code, 0);
    assert!(err.contains("warning[unused]"), "{err}");
}

#[test]
fn eval_json_has_the_documented_keys() {
    let v = json(&["eval", &model("pendulum"), "--set", "q=0.5", "--set", "l=2", "--json"]);
    for key in [
        "coordinates",
        "speeds",
        "mass_matrix",
        "forcing",
        "udot",
        "multipliers",
        "outputs",
    ] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert_eq!(v["coordinates"], serde_json::json!(["q"]));
    common::close(
        v["udot"][0].as_f64().expect("a number"),
        -9.81 / 2.0 * 0.5f64.sin(),
        1e-12,
        "u'",
    );
    assert_eq!(v["outputs"]["velocity"].as_array().expect("a vector").len(), 3);
}

#[test]
fn eval_reports_independent_speeds_and_named_multipliers() {
    let v = json(&["eval", &model("whipple_bicycle"), "--set", "v=4", "--json"]);
    assert_eq!(
        v["independent_speeds"],
        serde_json::json!(["lean_rate", "rear_wheel_rate", "steer_rate"])
    );
    assert_eq!(v["udot"].as_array().expect("udot").len(), 3);
    let m = v["multipliers"].as_object().expect("multipliers");
    for name in [
        "front_normal",
        "rear_friction_x",
        "rear_friction_y",
        "front_friction_x",
        "front_friction_y",
    ] {
        assert!(m.contains_key(name), "{name}");
    }
    // Upright at constant speed: the front wheel carries part of the weight
    // (z is down, so the ground's push is negative), and nothing accelerates.
    assert!(m["front_normal"].as_f64().expect("a number") < 0.0);
    for a in v["udot"].as_array().expect("udot") {
        assert!(a.as_f64().expect("a number").abs() < 1e-10);
    }
}

#[test]
fn lin_gives_the_benchmark_eigenvalues() {
    let v = json(&[
        "lin",
        &model("whipple_bicycle"),
        "--set",
        "v=5",
        "--states",
        "lean,steer,lean_rate,steer_rate",
        "--json",
    ]);
    assert_eq!(
        v["states"],
        serde_json::json!(["lean", "steer", "lean_rate", "steer_rate"])
    );
    let eig: Vec<(f64, f64)> = v["eigenvalues"]
        .as_array()
        .expect("eigenvalues")
        .iter()
        .map(|p| (p[0].as_f64().expect("re"), p[1].as_f64().expect("im")))
        .collect();
    let expected = [
        (-14.07838969279822, 0.0),
        (-0.77534188219585, -4.46486771378823),
        (-0.77534188219585, 4.46486771378823),
        (-0.32286642900409, 0.0),
    ];
    for (g, e) in eig.iter().zip(expected) {
        common::close(g.0, e.0, 1e-11, "re");
        common::close(g.1, e.1, 1e-11, "im");
    }
}

#[test]
fn lin_of_a_pendulum_with_an_input_has_b() {
    let p = scratch(
        "driven.kane",
        "constant g = 9.81, l = 2\ncoordinate q\nspeed u\ninput T\nnewtonian N\nframe A = rotate(N, z, q)\npoint P = No - l*A.y\nparticle P mass 1\ngravity = -g*N.y\ntorque on A = T*N.z\n",
    );
    let v = json(&["lin", p.to_str().expect("utf-8"), "--json"]);
    let w = (9.81f64 / 2.0).sqrt();
    common::close(v["eigenvalues"][1][1].as_f64().expect("im"), w, 1e-12, "frequency");
    common::close(v["B"][1][0].as_f64().expect("B"), 1.0 / 4.0, 1e-12, "1/(m l^2)");
}

#[test]
fn params_file_sets_constants_and_names_bad_keys() {
    let good = scratch("good.toml", "l = 2.0\nm = 3\n");
    let v = json(&[
        "eval",
        &model("pendulum"),
        "--params",
        good.to_str().expect("utf-8"),
        "--set",
        "q=1",
        "--json",
    ]);
    common::close(v["mass_matrix"][0][0].as_f64().expect("M"), 12.0, 1e-12, "m l^2");
    let bad = scratch("bad.toml", "l = \"long\"\n");
    let (code, _, err) = kane(&["eval", &model("pendulum"), "--params", bad.to_str().expect("utf-8")]);
    assert_eq!(code, 2);
    assert!(err.contains("`l`"), "{err}");
    let unknown = scratch("unknown.toml", "length = 2.0\n");
    let (code, _, err) = kane(&["eval", &model("pendulum"), "--params", unknown.to_str().expect("utf-8")]);
    assert_eq!(code, 2);
    assert!(err.contains("`length`"), "{err}");
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["eval", &model("pendulum"), "--set", "nope=1"],
        vec!["eval", &model("pendulum"), "--set", "q=abc"],
        vec!["eval", &model("pendulum"), "--set", "q"],
        vec!["lin", &model("pendulum"), "--states", "lean"],
        vec!["frobnicate"],
        vec!["check", "/no/such/file.kane"],
    ] {
        let (code, _, err) = kane(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.is_empty(), "{args:?}");
    }
}

#[test]
fn models_with_host_functions_say_so() {
    let (code, _, err) = kane(&["eval", &model("planar_knee")]);
    assert_eq!(code, 1);
    assert!(err.contains("no value for external function"), "{err}");
}

#[test]
fn eom_listing() {
    let (code, out, _) = kane(&["eom", &model("double_pendulum")]);
    assert_eq!(code, 0);
    insta::assert_snapshot!(out);
}

/// The largest gallery model is left out of `build.rs` (its generated code
/// takes 20 s to compile in release): `kane eom` prints the listing a
/// build would write, and its summary is the snapshot (the listing is
/// 440 KB).
#[test]
fn eom_listing_of_the_32_link_chain() {
    let path = model("n_link_pendulum_32");
    let out = kane(&["eom", &path]);
    assert_eq!(out.0, 0, "{}", out.2);
    let compiled =
        kane::codegen::scoped(|| kane::codegen::compile::model(std::path::Path::new(&path))).expect("compiles");
    assert_eq!(out.1, compiled.listing);
    insta::assert_snapshot!("n_link_pendulum_32_summary", compiled.summary);
}

#[test]
fn the_binary_exits_with_the_codes() {
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_kane"))
            .args(args)
            .output()
            .expect("runs")
            .status
            .code()
    };
    assert_eq!(run(&["check", &model("rolling_disk")]), Some(0));
    assert_eq!(run(&["check", "/no/such/file.kane"]), Some(2));
    let p = scratch("broken.kane", "newtonian\n");
    assert_eq!(run(&["check", p.to_str().expect("utf-8")]), Some(1));
}

#[test]
fn gen_emits_a_module_with_host_functions() {
    let (code, out, err) = kane(&["gen", &model("pendulum")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("pub fn mass_forcing("), "{out}");
    let path = scratch("pendulum_gen.rs", "");
    let (code, _, _) = kane(&["gen", &model("pendulum"), "-o", path.to_str().expect("utf-8")]);
    assert_eq!(code, 0);
    assert_eq!(
        std::fs::read_to_string(&path).expect("written"),
        out,
        "the same bytes each time"
    );
    // `-o` replaces the file with a new one, never rewrites it in place (a
    // full disk left a partial module): a hard link to the old keeps it.
    let held = scratch("pendulum_held.rs", "");
    std::fs::remove_file(&held).expect("a fresh name");
    std::fs::write(&path, "// the old module\n").expect("written");
    std::fs::hard_link(&path, &held).expect("linked");
    let (code, _, _) = kane(&["gen", &model("pendulum"), "-o", path.to_str().expect("utf-8")]);
    assert_eq!(code, 0);
    assert_eq!(std::fs::read_to_string(&held).expect("kept"), "// the old module\n");
    assert_eq!(std::fs::read_to_string(&path).expect("written"), out);
    // External functions become methods of a `Host` trait, each returning
    // its jet.
    let (code, out, err) = kane(&["gen", &model("planar_knee")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("pub trait Host {"), "{out}");
    assert!(
        out.contains("fn medial_point(&self, phi: f64) -> MedialPointJet;"),
        "{out}"
    );
    assert!(out.contains("pub hessian: [[[f64; 3]; 1]; 1],"), "{out}");
}

/// General speeds: `eval` prints the rates solved from them, and `eval` and
/// `lin` stop at a gimbal lock with the `kinematics` lines that cause it.
#[test]
fn eval_and_lin_show_rates_and_locate_a_singular_w() {
    let v = json(&[
        "eval",
        &model("free_body"),
        "--set",
        "q3=1.5707963267948966",
        "--set",
        "w1=2",
        "--json",
    ]);
    // q3 = π/2, q2 = 0.5: ω·b1 = q1' sin q2 sin q3 + q2' cos q3 = 2 with w2 = w3 = 0.
    let qdot: Vec<f64> = v["qdot"]
        .as_array()
        .expect("qdot")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    let s2 = 0.5f64.sin();
    let expected = [0.0, 0.0, 0.0, 2.0 / s2, 0.0, -2.0 * 0.5f64.cos() / s2];
    for (a, b) in qdot.iter().zip(expected) {
        assert!((a - b).abs() < 1e-12, "{qdot:?} vs {expected:?}");
    }
    for command in ["eval", "lin"] {
        let (code, _, err) = kane(&[command, &model("free_body"), "--set", "q2=0"]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("error[singular-kinematics]"), "{err}");
        assert!(err.contains("free_body.kane:21:1"), "{err}");
        assert!(err.contains("kinematics w2 = dot(omega(B), B.y)"), "{err}");
    }
}

#[test]
fn lin_keeps_every_scale_of_g_and_stops_on_overflow() {
    // ±i√g for the unit pendulum, from 1e-300 to 1e300: the state matrix
    // is balanced before the eigenvalue solve.
    for g in [1e-300f64, 1e300] {
        let v = json(&["lin", &model("pendulum"), "--set", &format!("g={g}"), "--json"]);
        common::close(v["eigenvalues"][1][1].as_f64().expect("im"), g.sqrt(), 1e-12, "√g");
    }
    // The double pendulum's A overflows at g = 1e308: an error naming the
    // entries, where the eigenvalue solve used not to return.
    let (code, _, err) = kane(&["lin", &model("double_pendulum"), "--set", "g=1e308"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("the linearization is not finite: A[u1, q1] = NaN"),
        "{err}"
    );
}

#[test]
fn lin_of_a_model_without_independent_states_is_empty() {
    let p = scratch(
        "prescribed.kane",
        "constant l = 1, g = 9.81\ncoordinate q\nspeed u\nnewtonian N\nframe A = rotate(N, z, q)\npoint P = No - l*A.y\nparticle P mass 1\ngravity = -g*N.y\nprescribe drive: q = 0.3\n",
    );
    let v = json(&["lin", p.to_str().expect("utf-8"), "--json"]);
    assert_eq!(v["states"], serde_json::json!([]));
    assert_eq!(v["eigenvalues"], serde_json::json!([]));
    let (code, out, err) = kane(&["lin", p.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("eigenvalues: none (the model has no independent states)"),
        "{out}"
    );
}

#[test]
fn lin_warns_away_from_an_equilibrium() {
    let (code, _, err) = kane(&["lin", &model("pendulum"), "--set", "q=0.5"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: the operating point is not an equilibrium"),
        "{err}"
    );
    assert!(err.contains("u' = -4.703e0"), "{err}");
    // Hanging down, and the bicycle rolling upright at 5 m/s: no warning.
    for args in [
        vec!["lin", &model("pendulum")],
        vec!["lin", &model("whipple_bicycle"), "--set", "v=5"],
    ] {
        let (code, _, err) = kane(&args);
        assert_eq!((code, err.as_str()), (0, ""), "{args:?}");
    }
}

#[test]
fn tangent_and_redundant_constraints_are_named_errors() {
    let particle = "constant R = 1, g = 9.81\ncoordinate x, y, z\nspeed vx, vy, vz\nnewtonian N\npoint P = No + x*N.x + y*N.y + z*N.z\nparticle P mass 1\ngravity = -g*N.x\n";
    // Two circles that touch at (0, R): used to exit 0 with λ = 5.2e7.
    let tangent = scratch(
        "tangent.kane",
        &format!(
            "{particle}point C = No + 2*R*N.y\nconstraint lower: mag(pos(P, No)) = R\nconstraint upper: mag(pos(P, C)) = R\ndependent x, y, vx, vy\ninitial x = 0.1\ninitial y = 1.01\n"
        ),
    );
    let redundant = scratch(
        "redundant.kane",
        &format!("{particle}constraint floor: y = 0\nconstraint floor_again: 2*y = 0\n"),
    );
    for (file, names) in [
        (&tangent, "`lower` and `upper`"),
        (&redundant, "`floor` and `floor_again`"),
    ] {
        for cmd in ["eval", "lin"] {
            let (code, out, err) = kane(&[cmd, file.to_str().expect("utf-8")]);
            assert_eq!((code, out.as_str()), (1, ""), "{cmd} {file:?}");
            assert!(
                err.contains(&format!("{names} are redundant or tangent")),
                "{cmd}: {err}"
            );
        }
    }
}

#[test]
fn gen_errors_say_where() {
    let chain = "newtonian N\ncoordinate q\nspeed u\nframe A = rotate(N, z, q)\n";
    let cases = [
        // A name Rust cannot take, even raw: its declaration.
        ("self.kane", format!("{chain}constant self = 1\n"), ":5:10\n"),
        // Two externals whose jet structs would share a name: the second.
        (
            "jets.kane",
            format!(
                "{chain}external a_b(x)\nexternal aB(x)\npoint P = No + a_b(q)*A.x + aB(q)*A.y\nparticle P mass 1\n"
            ),
            ":6:10: external functions `a_b` and `aB` would share the jet struct `ABJet`; rename one",
        ),
        // A literal folded out of f64: the expression (for every command).
        ("folded.kane", format!("{chain}constant a = 1e308*10\n"), ":5:14\n"),
        // A coefficient that overflows as the equations are formed: the
        // function and the declarations it comes from.
        (
            "coefficient.kane",
            format!("{chain}point P = No + 1e200*q*A.x\nparticle P mass 1\n"),
            ":6:10: a coefficient of the equations is inf, out of the range of f64, in `mass_forcing`",
        ),
    ];
    for (name, text, place) in cases {
        let p = scratch(name, &text);
        let (code, out, err) = kane(&["gen", p.to_str().expect("utf-8")]);
        assert_eq!((code, out.as_str()), (1, ""), "{name}");
        assert!(err.contains(&format!("{name}{place}")), "{name}: {err}");
    }
}

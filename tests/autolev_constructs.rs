//! `kane import`, construct by construct: rotations, positions, loads,
//! intermediates, declarations, what is not translated, unreadable files,
//! garbage, and the command line.

mod common;

use common::kane;

use kane::codegen::eval::Values;
use kane::codegen::model::{Built, build};
use kane::import::target::K;
use kane::import::{Translation, import};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn translate(text: &str) -> Translation {
    import("inline", "inline.al", text).unwrap_or_else(|e| panic!("{}: {}", e.pos, e.message))
}

fn built(text: &str) -> Built {
    let t = translate(text);
    let checked = kane::dsl::check_text("inline.kane", &t.text);
    assert!(checked.errors().next().is_none(), "{}\n{}", checked.render(), t.text);
    build(checked.model.as_ref().expect("no errors")).expect("builds")
}

fn outputs(b: &Built, set: &[(&str, f64)]) -> Vec<Vec<f64>> {
    let (values, _) = b.state(&common::set(set), &Values::new()).expect("a state");
    let ev = b.equations.evaluate(&values).expect("evaluates");
    b.evaluate_outputs(&values, ev.udot.as_slice(), &Values::new())
        .expect("outputs")
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/autolev")
        .join(name)
}

const ROTATIONS: &str = "\
NEWTONIAN N
FRAMES A, B, C, D, E, F, G
PARTICLES P
MOTIONVARIABLES' Q{3}', U{3}'
DIRCOS(N, A, BODY312, Q1, Q2, Q3)
SIMPROT(N, B, 3, Q1)
SIMPROT(B, C, 1, Q2)
SIMPROT(C, D, 2, Q3)
N_E = [COS(Q1), -SIN(Q1), 0; SIN(Q1), COS(Q1), 0; 0, 0, 1]
SIMPROT(F, N, 3, Q1)
SIMPROT(N, G, -3, Q1)
Q1' = U1
Q2' = U2
Q3' = U3
P_NO_P> = Q1*N1> + Q2*N2> + Q3*N3>
MASS P = 1
OUTPUT DOT(A1>,D1>) + DOT(A2>,D2>) + DOT(A3>,D3>), DOT(E1>,B1>) + DOT(E2>,B2>), DOT(F1>, N2>) + SIN(Q1)
OUTPUT DOT(G1>, F1>) + DOT(G2>, F2>) + DOT(G3>, F3>)
";

/// DIRCOS, a direction-cosine matrix, a SIMPROT whose first frame is the
/// one oriented and a negative axis each give the orientation written
/// another way: the traces of the products are 3.
#[test]
fn rotations_agree_with_their_other_spellings() {
    let b = built(ROTATIONS);
    let mut rng = common::Rng(7);
    for _ in 0..5 {
        let q: Vec<f64> = (0..3).map(|_| 6.0 * rng.uniform() - 3.0).collect();
        let out = outputs(&b, &[("Q1", q[0]), ("Q2", q[1]), ("Q3", q[2])]);
        let got: Vec<f64> = out.iter().map(|o| o[0]).collect();
        for (g, want) in got.iter().zip([3.0, 2.0, 0.0, 3.0]) {
            common::close(*g, want, 1e-13, "a trace");
        }
    }
    let text = translate(ROTATIONS).text;
    for line in [
        "frame A = body_zxy(N, Q1, Q2, Q3)",
        "frame E = dcm(N, cos(Q1), -sin(Q1), 0, sin(Q1), cos(Q1), 0, 0, 0, 1)",
        "frame F = rotate(N, z, -Q1)",
        "frame G = rotate(N, -N.z, Q1)",
    ] {
        assert!(text.contains(line), "{line}\n{text}");
    }
}

/// docs/autolev.md's AUTOLEV script gives the eigenvalues of its
/// hand-written `.kane` translation (also given there).
#[test]
fn the_documented_two_link_script_linearizes_like_its_translation() {
    let text = std::fs::read_to_string(fixture("two_link.al")).expect("exists");
    let imported = built(&text);
    let by_hand = {
        let c = kane::dsl::check_file(&fixture("two_link.kane")).expect("exists");
        build(c.model.as_ref().expect("no errors")).expect("builds")
    };
    let eig = |b: &Built| {
        let l = common::lin(b, &[("Q1", 0.0)], None);
        let mut e: Vec<(f64, f64)> = l
            .eigenvalues()
            .expect("eigenvalues")
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        e.sort_by(|a, b| a.1.total_cmp(&b.1));
        e
    };
    let (a, b) = (eig(&imported), eig(&by_hand));
    assert_eq!(a.len(), 4);
    for (x, y) in a.iter().zip(&b) {
        common::close(x.0, y.0, 1e-9, "real part");
        common::close(x.1, y.1, 1e-9, "imaginary part");
    }
    common::close(a[3].1, 6.76976144422721, 1e-12, "the fast mode");
    common::close(a[2].1, 2.66048776670634, 1e-12, "the slow mode");
    insta::assert_snapshot!("autolev_two_link", translate(&text).text);
}

const LOADS: &str = "\
% loads and intermediates
newtonian n; bodies d
points o, p{1:2}
particles e
constants l+, k, m{2}, i{1:3}
specified tq, fx
motionvariables' q{2}', u{2}'
simprot(n, d, 3, q1)
q1' = u1; q2' = u2
r> = l*d1> + 0>   % a vector intermediate
z = l^2
p_o_p1> = r>
p_p1_p2> = z*d2>
p_no_do> = q2*n1>
p_do_e> = l*d2>
mass d = m1, e = m2
inertia d, i1, i2, i3
force(p1/p2, k*d1>)
torque(n/d, tq*n3>)
force_e> = -k*p_o_e>
torque_d> = fx*d3>
fx = 2*t
output q1, p_o_e>, z
";

#[test]
fn loads_intermediates_and_declarations() {
    let t = translate(LOADS);
    for line in [
        "# loads and intermediates",
        "constant l, k, m1, m2, i1, i2, i3",
        "input tq",
        "# r> = l*d1> + 0>  (substituted where used)  # a vector intermediate",
        "point p1 = o + l*d.x",
        "point p2 = p1 + l^2*d.y",
        "body d frame d center do mass m1 inertia (i1, i2, i3)",
        "force between p1 and p2 = k*d.x",
        "torque between n and d = tq*n.z",
        "force on e = -k*pos(e, o)",
        "output p_o_e_out = pos(e, o) in n",
        "output z_out = l^2",
    ] {
        assert!(t.text.contains(line), "{line}\n{}", t.text);
    }
    // `fx` is assigned after the torque uses it: AUTOLEV would say it is
    // unknown there, and so does the translation.
    assert!(t.text.contains("# not translated: torque_d> = fx*d3>"), "{}", t.text);
    let w = t
        .warnings
        .iter()
        .find(|w| w.message.contains("`fx`"))
        .expect("a warning");
    assert_eq!((w.pos.line, w.pos.col), (21, 13), "{}", w.message);
}

/// The translated loads act as AUTOLEV's: the particle on its rail is
/// pushed by `k` times its distance from `o`, and the torque `tq` about
/// `n3>` turns the body alone.
#[test]
fn loads_act_where_autolev_puts_them() {
    let text = "\
NEWTONIAN N
BODIES D
PARTICLES E
CONSTANTS K, I3, L
SPECIFIED TQ
MOTIONVARIABLES' Q{2}', U{2}'
SIMPROT(N, D, 3, Q1)
Q1' = U1
Q2' = U2
P_NO_DO> = 0>
P_NO_E> = Q2*N1> + L*N2>
MASS D = 1, E = 2
INERTIA D, 1, 1, I3
FORCE_E> = -K*P_NO_E>
TORQUE(N/D, TQ*N3>)
";
    let b = built(text);
    let (values, _) = b
        .state(
            &common::set(&[("K", 3.0), ("I3", 0.5), ("L", 1.0), ("TQ", 2.0), ("Q2", 0.4)]),
            &Values::new(),
        )
        .expect("a state");
    let ev = b.equations.evaluate(&values).expect("evaluates");
    common::close(ev.udot[0], 2.0 / 0.5, 1e-14, "the body's turn");
    common::close(ev.udot[1], -3.0 * 0.4 / 2.0, 1e-14, "the particle's push");
}

#[test]
fn general_speeds_and_own_speeds() {
    let t = translate(
        "NEWTONIAN N\nFRAMES A, B\nMOTIONVARIABLES' Q{2}', U{2}'\nSIMPROT(N, A, 3, Q1)\nSIMPROT(A, B, 3, Q2)\n\
         U1 = Q1'\nU2 = Q1' + Q2'\nPARTICLES P\nP_NO_P> = B1>\nMASS P = 1\n",
    );
    assert!(t.text.contains("kinematics U2 = Q1' + Q2'"), "{}", t.text);
    let t = translate("NEWTONIAN N\nMOTIONVARIABLES' X''\nPARTICLES P\nP_NO_P> = X*N1>\nMASS P = 1\nOUTPUT X'\n");
    assert!(
        t.text.contains("speed X_rate  # X' made speeds of their own"),
        "{}",
        t.text
    );
    assert!(t.text.contains("output output1_out = X_rate"), "{}", t.text);
}

/// Every AUTOLEV command with no `.kane` form: a warning at its line and
/// column, and a `# not translated:` comment where it stood.
#[test]
fn untranslated_commands_are_located_warnings() {
    let commands = [
        "EXPAND(ZERO)",
        "FACTOR(ZERO, Q1)",
        "SOLVE(ZERO, U1')",
        "ARRANGE(ZERO, 1, U1')",
        "EXPLICIT(ZERO)",
        "RHS(U1')",
        "EVALUATE(ZERO, Q1)",
        "REPLACE(ZERO, Q1)",
        "TAYLOR(Q1, 0:2)",
        "COEF(ZERO, U1)",
        "AUTOZ ON",
        "UNITS Q1 = DEG",
        "CODE ALGEBRAIC() a.c",
        "ZEE_NOT = [Z]",
        "SIMPLIFY(ZERO)",
        "PAUSE",
        "SAVE FILE.ALL",
        "AUXILIARY[1] = U1",
        "X = EVALUATE(Q1, 0)",
        "Y = D(Q1, Q1)",
        "ALF_A_N> = N1>",
        "INERTIA A(NO), 1, 1, 1",
        "INPUT TFINAL = 10",
    ];
    for c in commands {
        let text = format!("NEWTONIAN N\nBODIES A\nMOTIONVARIABLES' Q1', U1'\nQ1' = U1\n  {c}\n");
        let t = translate(&text);
        let w = t
            .warnings
            .iter()
            .find(|w| w.pos.line == 5)
            .unwrap_or_else(|| panic!("no warning for `{c}`: {:?}", t.warnings));
        assert!(w.message.starts_with("not translated: "), "{c}: {}", w.message);
        assert!(w.pos.col >= 3, "{c}: {}", w.pos);
        assert!(t.text.contains("# not translated: "), "{c}\n{}", t.text);
    }
}

#[test]
fn unreadable_files_are_errors_at_their_place() {
    for (text, line, col) in [
        ("NEWTONIAN N\nX = (1 + Q\n", 2, 11),
        ("NEWTONIAN N\nX = 1 $ 2\n", 2, 7),
        ("CONSTANTS L{3:1}\n", 1, 11),
        ("NEWTONIAN N\n  = 4\n", 2, 3),
        ("MASS A=\n", 1, 8),
    ] {
        let e = import("m", "m.al", text)
            .err()
            .unwrap_or_else(|| panic!("`{text}` reads"));
        assert_eq!((e.pos.line, e.pos.col), (line, col), "{text:?}: {}", e.message);
    }
}

/// A motion constraint and its dependent speed: the particle keeps to
/// N1>, so its push along N2> is balanced and only the N1> part moves it.
#[test]
fn a_motion_constraint_and_its_dependent_speed() {
    let text = "\
NEWTONIAN N
PARTICLES P
CONSTANTS F1, F2
MOTIONVARIABLES' X', Y', U{2}'
X' = U1
Y' = U2
P_NO_P> = X*N1> + Y*N2>
MASS P = 2
FORCE(P, F1*N1> + F2*N2>)
DEPENDENT[1] = DOT(V_P_N>, N2>)
CONSTRAIN(DEPENDENT[U2])
";
    let t = translate(text);
    assert!(
        t.text.contains("constraint dependent1: dot(vel(P), N.y) = 0"),
        "{}",
        t.text
    );
    assert!(t.text.contains("dependent U2"), "{}", t.text);
    let b = built(text);
    let (_, _, ev) = common::eval(&b, &[("F1", 3.0), ("F2", 5.0), ("X", 0.1), ("U1", 0.2)]);
    common::close(ev.udot[0], 1.5, 1e-14, "X's acceleration");
    common::close(ev.udot[1], 0.0, 1e-14, "Y's acceleration");
    common::close(
        common::multiplier(&b, &ev, "dependent1").abs(),
        5.0,
        1e-14,
        "the constraint force",
    );
    let t = translate(&text.replace("DEPENDENT[U2]", "DEPENDENT[U1, U2]"));
    let w = t.warnings.iter().find(|w| w.pos.line == 11).expect("a count mismatch");
    assert!(
        w.message.contains("2 dependent speeds for 1 constraints"),
        "{}",
        w.message
    );
}

/// A point used as a base before its own position is given is put at the
/// origin until it is; a position that would make a loop is refused.
#[test]
fn a_later_position_replaces_the_default_place() {
    let text = "\
NEWTONIAN N
POINTS O
PARTICLES P
CONSTANTS H
MOTIONVARIABLES' Q', U'
Q' = U
P_O_P> = Q*N1>
P_NO_O> = H*N2>
P_P_O> = N3>
MASS P = 1
OUTPUT P_NO_P>
";
    let t = translate(text);
    assert!(t.text.contains("point O = No + H*N.y"), "{}", t.text);
    let w = t
        .warnings
        .iter()
        .find(|w| w.pos.line == 9)
        .expect("the loop is refused");
    assert!(w.message.contains("both placed already"), "{}", w.message);
    let b = built(text);
    let out = outputs(&b, &[("Q", 0.3), ("H", 2.0)]);
    assert_eq!(out[0], [0.3, 2.0, 0.0]);
}

/// The file's name is quoted in the header comment; a line break in it
/// must not start a statement.
#[test]
fn a_file_name_cannot_add_statements() {
    let t = import("m", "a\nforce on No = N.x\r.al", "NEWTONIAN N\n").expect("reads");
    let lines: Vec<&str> = t.text.lines().collect();
    assert_eq!(
        lines[..3],
        [
            "# Translated from a?force on No = N.x?.al by `kane import`.",
            "model m",
            "newtonian N"
        ]
    );
}

/// Files built to blow up end quickly with a located answer: doubling
/// intermediates pass the node limit, and a long chain of them nests past
/// `.kane`'s depth.
#[test]
fn pathological_files_end_quickly() {
    let mut text = "NEWTONIAN N\nCONSTANTS C\nZ0 = C\n".to_owned();
    for i in 1..60 {
        text.push_str(&format!("Z{i} = Z{}*Z{}\n", i - 1, i - 1));
    }
    let e = import("p", "p.al", &text).err().expect("past the node limit");
    assert!(e.message.contains("expression nodes"), "{}: {}", e.pos, e.message);
    assert!(e.pos.line > 20 && e.pos.line < 40, "{}", e.pos);

    let mut text = "NEWTONIAN N\nCONSTANTS C\nZ0 = C\n".to_owned();
    for i in 1..400 {
        text.push_str(&format!("Z{i} = Z{} + 1\n", i - 1));
    }
    text.push_str("GRAVITY(Z399*N1>)\n");
    let t = translate(&text);
    let deep = t
        .warnings
        .iter()
        .find(|w| w.message.contains("nests deeper"))
        .expect("too deep");
    assert!(deep.pos.line > 200, "{}", deep.pos);
    assert!(
        t.text.contains("# not translated: GRAVITY(Z399*N1>)"),
        "the chain's end is unknown"
    );
}

/// A million names (a few lines of ranges) pass the limit on names; the
/// error is at the line that passes it.
#[test]
fn a_million_names_are_refused() {
    let text: String = (0..101).map(|j| format!("CONSTANTS X{j}_{{1:10000}}\n")).collect();
    let e = import("p", "p.al", &text).err().expect("past the limit on names");
    assert!(e.message.contains("names"), "{}: {}", e.pos, e.message);
    assert_eq!(e.pos.line, 101);
}

/// A random chain of up to three bodies, as AUTOLEV writes it and as a
/// `.kane` would: (AUTOLEV, `.kane`, the states).
fn random_chain(seed: u64) -> (String, String, Vec<String>) {
    let mut rng = common::Rng(seed);
    let n = 1 + rng.below(3);
    let num = |rng: &mut common::Rng, lo: f64, hi: f64| format!("{:.3}", lo + (hi - lo) * (rng.uniform() + 1.0) / 2.0);
    let bodies: Vec<String> = (1..=n).map(|i| format!("B{i}")).collect();
    let joints: Vec<String> = (1..=n).map(|i| format!("J{i}")).collect();
    let mut al = format!(
        "NEWTONIAN N\nBODIES {}\nPOINTS {}\nCONSTANTS G\nMOTIONVARIABLES' Q{{{n}}}', U{{{n}}}'\n",
        bodies.join(", "),
        joints.join(", ")
    );
    let mut kn = format!(
        "model chain\nconstant G = 9.81\ncoordinate {}\nspeed {}\nnewtonian N\n",
        (1..=n).map(|i| format!("Q{i}")).collect::<Vec<_>>().join(", "),
        (1..=n).map(|i| format!("U{i}")).collect::<Vec<_>>().join(", ")
    );
    for i in 1..=n {
        let parent = if i == 1 { "N".to_owned() } else { format!("B{}", i - 1) };
        let base = if i == 1 { ("NO", "No") } else { ("", "") };
        let base_al = if i == 1 {
            base.0.to_owned()
        } else {
            format!("J{}", i - 1)
        };
        let base_kn = if i == 1 {
            base.1.to_owned()
        } else {
            format!("J{}", i - 1)
        };
        let axis = 1 + rng.below(3);
        let sign = if rng.below(2) == 0 { "" } else { "-" };
        let xyz = ["x", "y", "z"][axis - 1];
        al.push_str(&format!("SIMPROT({parent}, B{i}, {sign}{axis}, Q{i})\nQ{i}' = U{i}\n"));
        // A negative axis is the positive one turned the other way.
        kn.push_str(&format!("frame B{i} = rotate({parent}, {xyz}, {sign}Q{i})\n"));
        let r: Vec<String> = (0..3).map(|_| num(&mut rng, -1.0, 1.0)).collect();
        let j: Vec<String> = (0..3).map(|_| num(&mut rng, -1.0, 1.0)).collect();
        al.push_str(&format!(
            "P_{base_al}_B{i}O> = {}*B{i}1> + {}*B{i}2> + {}*B{i}3>\n",
            r[0], r[1], r[2]
        ));
        al.push_str(&format!(
            "P_B{i}O_J{i}> = {}*B{i}1> + {}*B{i}2> + {}*B{i}3>\n",
            j[0], j[1], j[2]
        ));
        kn.push_str(&format!(
            "point C{i} = {base_kn} + {}*B{i}.x + {}*B{i}.y + {}*B{i}.z\n",
            r[0], r[1], r[2]
        ));
        kn.push_str(&format!(
            "point J{i} = C{i} + {}*B{i}.x + {}*B{i}.y + {}*B{i}.z\n",
            j[0], j[1], j[2]
        ));
        let m = num(&mut rng, 0.5, 2.0);
        let d: Vec<String> = (0..3).map(|_| num(&mut rng, 1.0, 2.0)).collect();
        let p: Vec<String> = (0..3).map(|_| num(&mut rng, -0.2, 0.2)).collect();
        al.push_str(&format!(
            "MASS B{i} = {m}\nINERTIA B{i}, {}, {}, {}, {}, {}, {}\n",
            d[0], d[1], d[2], p[0], p[1], p[2]
        ));
        kn.push_str(&format!(
            "body K{i} frame B{i} center C{i} mass {m} inertia ({}, {}, {}, {}, {}, {})\n",
            d[0], d[1], d[2], p[0], p[1], p[2]
        ));
        let k = num(&mut rng, 0.0, 3.0);
        al.push_str(&format!("TORQUE({parent}/B{i}, -{k}*Q{i}*B{i}3>)\n"));
        kn.push_str(&format!("torque between {parent} and B{i} = -{k}*Q{i}*B{i}.z\n"));
    }
    let g = 1 + rng.below(3);
    al.push_str(&format!("GRAVITY(-G*N{g}>)\n"));
    kn.push_str(&format!("gravity = -G*N.{}\n", ["x", "y", "z"][g - 1]));
    let states = (1..=n).flat_map(|i| [format!("Q{i}"), format!("U{i}")]).collect();
    (al, kn, states)
}

/// Random chains imported from AUTOLEV move as the same chains written in
/// `.kane`: the accelerations agree at a random state.
#[test]
fn random_chains_move_as_written_by_hand() {
    for seed in 1..=12 {
        let (al, kn, states) = random_chain(seed);
        let imported = built(&al);
        let by_hand = {
            let c = kane::dsl::check_text("chain.kane", &kn);
            assert!(c.errors().next().is_none(), "{}\n{kn}", c.render());
            build(c.model.as_ref().expect("no errors")).expect("builds")
        };
        let mut rng = common::Rng(100 + seed);
        let mut set: Vec<(&str, f64)> = states.iter().map(|s| (s.as_str(), 2.0 * rng.uniform())).collect();
        set.push(("G", 9.81));
        let (_, _, a) = common::eval(&imported, &set);
        let (_, _, b) = common::eval(&by_hand, &set);
        for (x, y) in a.udot.iter().zip(b.udot.iter()) {
            common::close(*x, *y, 1e-10 * (1.0 + y.abs()), &format!("seed {seed}\n{al}"));
        }
    }
}

/// A random scalar expression tree as `kane import` builds them.
fn expression() -> impl Strategy<Value = K> {
    let leaf = prop_oneof![
        (1u8..10).prop_map(|n| K::Num(n.to_string())),
        prop::sample::select(vec!["a", "b", "c"]).prop_map(|n| K::Name(n.to_owned())),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        // Exponents stay whole so that a negative base has a real power.
        let exponent = prop_oneof![
            (1u8..4).prop_map(|n| K::Num(n.to_string())),
            (1u8..4).prop_map(|n| K::negated(K::Num(n.to_string()))),
            (1u8..3, 1u8..3).prop_map(|(m, n)| K::bin('^', K::Num(m.to_string()), K::Num(n.to_string()))),
        ];
        prop_oneof![
            (
                prop::sample::select(vec!['+', '-', '*', '/']),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, a, b)| K::bin(op, a, b)),
            (inner.clone(), exponent).prop_map(|(a, e)| K::bin('^', a, e)),
            inner.clone().prop_map(K::negated),
            inner.prop_map(|a| K::Call("sin", vec![a])),
        ]
    })
}

/// The value of a tree, read as it was built.
fn value(k: &K) -> f64 {
    match k {
        K::Num(n) => n.parse().expect("a number"),
        K::Name(n) => match n.as_str() {
            "a" => 0.7,
            "b" => -1.3,
            _ => 2.1,
        },
        K::Neg(a) => -value(a),
        K::Call(_, args) => value(&args[0]).sin(),
        K::Bin(op, a, b) => {
            let (x, y) = (value(a), value(b));
            match op {
                '+' => x + y,
                '-' => x - y,
                '*' => x * y,
                '/' => x / y,
                _ => x.powf(y),
            }
        }
        other => panic!("not generated: {other:?}"),
    }
}

/// The largest magnitude of any subtree's value: a sine of a large
/// argument turns the argument's last-bit rounding (which the engine's
/// algebra may order differently) into an absolute error of its size.
fn largest(k: &K) -> f64 {
    let here = value(k).abs();
    match k {
        K::Neg(a) => here.max(largest(a)),
        K::Call(_, args) => args.iter().map(largest).fold(here, f64::max),
        K::Bin(_, a, b) => here.max(largest(a)).max(largest(b)),
        _ => here,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Printed with only the brackets precedence needs, a tree reads back
    /// in `.kane` as the same value: the printer drops no bracket that
    /// matters.
    #[test]
    fn printed_expressions_read_back_as_built(k in expression()) {
        let want = value(&k);
        prop_assume!(want.is_finite() && largest(&k) < 1e4);
        let text = format!(
            "constant a = 0.7, b = -1.3, c = 2.1\ncoordinate q\nspeed u\nnewtonian N\n\
             point P = No + q*N.x\nparticle P mass 1\noutput o = {k}\n"
        );
        let checked = kane::dsl::check_text("p.kane", &text);
        prop_assert!(checked.errors().next().is_none(), "{}\n{text}", checked.render());
        let b = build(checked.model.as_ref().expect("no errors")).expect("builds");
        let got = outputs(&b, &[])[0][0];
        prop_assert!((got - want).abs() <= 1e-9 * (1.0 + want.abs()), "{k}: {got} vs {want}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Whatever the bytes, import answers (a translation or a located
    /// error) and the translation goes through `kane check` without a
    /// panic.
    #[test]
    fn garbage_never_panics(text in "[A-Za-z0-9_ ,;:%'>(){}\\[\\]=+*/^.\\n-]{0,200}") {
        if let Ok(t) = import("g", "g.al", &text) {
            let _ = kane::dsl::check_text("g.kane", &t.text);
        }
    }

    /// Lines of the examples cut and shuffled: the same.
    #[test]
    fn mangled_examples_never_panic(picks in proptest::collection::vec((0usize..4, 0usize..40, 0usize..60), 0..40)) {
        let files: Vec<String> = ["chaos_pendulum", "double_pendulum", "mass_spring_damper", "non_min_pendulum"]
            .iter()
            .map(|f| std::fs::read_to_string(fixture(&format!("{f}.al"))).expect("exists"))
            .collect();
        let mut text = String::new();
        for (f, l, cut) in picks {
            let lines: Vec<&str> = files[f].lines().collect();
            let line = lines[l % lines.len()];
            text.push_str(&line[..line.len().min(cut)]);
            text.push('\n');
        }
        if let Ok(t) = import("g", "g.al", &text) {
            let _ = kane::dsl::check_text("g.kane", &t.text);
        }
    }
}

fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kane-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

#[test]
fn the_command_writes_the_model_and_warns_on_stderr() {
    let al = fixture("chaos_pendulum.al");
    let out = scratch("chaos.kane", b"old");
    let (code, stdout, stderr) = kane(&[
        "import",
        al.to_str().expect("utf-8"),
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(stdout, "");
    assert!(
        stderr.contains("chaos_pendulum.al:32:7: not translated: TFINAL"),
        "{stderr}"
    );
    let written = std::fs::read_to_string(&out).expect("written");
    assert!(written.starts_with("# Translated from chaos_pendulum.al"), "{written}");
    let (code, _, stderr) = kane(&["check", out.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{stderr}");
    // Without -o the model goes to stdout.
    let (code, stdout, _) = kane(&["import", al.to_str().expect("utf-8")]);
    assert_eq!((code, stdout), (0, written));
}

#[test]
fn the_command_locates_what_it_cannot_read() {
    let bad = scratch("bad.al", b"NEWTONIAN N\nX = (1 +\n");
    let (code, _, stderr) = kane(&["import", bad.to_str().expect("utf-8")]);
    assert_eq!(code, 1);
    assert!(stderr.contains("bad.al:2:9: expected an expression"), "{stderr}");
    let latin1 = scratch("latin1.al", b"% caf\xe9\n");
    let (code, _, stderr) = kane(&["import", latin1.to_str().expect("utf-8")]);
    assert_eq!(code, 1);
    assert!(stderr.contains("latin1.al:1:6: the file is not UTF-8 text"), "{stderr}");
    let (code, _, stderr) = kane(&["import", "/no/such/file.al"]);
    assert_eq!(code, 2, "{stderr}");
    // A failed import leaves an earlier output as it was.
    let out = scratch("kept.kane", b"kept");
    let (code, _, _) = kane(&[
        "import",
        bad.to_str().expect("utf-8"),
        "-o",
        out.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 1);
    assert_eq!(std::fs::read(&out).expect("exists"), b"kept");
}

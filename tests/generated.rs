//! The generated Rust (from `build.rs`) against the interpreter: the same
//! kinematics, mass matrix, forcing, constraint matrices and outputs at 20
//! random states of every compiled gallery model, to 1e-12 relative.

mod common;

use kane::codegen::eval::{Values, eval_many};
use kane::codegen::model::Built;

macro_rules! generated {
    ($($name:ident),* $(,)?) => {
        $(#[allow(dead_code)]
        mod $name {
            include!(concat!(env!("OUT_DIR"), "/", stringify!($name), ".rs"));
        })*
    };
}

generated!(
    pendulum,
    double_pendulum,
    spherical_pendulum,
    rolling_disk,
    n_link_pendulum_4,
    n_link_pendulum_8,
    whipple_bicycle
);

fn agree(what: &str, generated: &[f64], interpreted: &[f64]) {
    assert_eq!(generated.len(), interpreted.len(), "{what}: sizes");
    for (k, (g, i)) in generated.iter().zip(interpreted).enumerate() {
        assert!(
            (g - i).abs() <= 1e-12 * i.abs().max(1.0),
            "{what}[{k}]: generated {g}, interpreted {i}"
        );
    }
}

/// The interpreter's values for the generated code's arguments.
fn values(b: &Built, params: &serde_json::Value, t: f64, q: &[f64], u: &[f64], udot: &[f64], r: &[f64]) -> Values {
    let mut v = Values::new();
    for &c in &b.constants {
        v.set(c, params[c.name()].as_f64().expect("every constant is a field"));
    }
    let eq = &b.equations;
    for (s, x) in eq
        .coordinates
        .iter()
        .zip(q)
        .chain(eq.speeds.iter().zip(u))
        .chain(b.inputs.iter().zip(r))
    {
        v.set(*s, *x);
    }
    for (s, x) in eq.speeds.iter().zip(udot) {
        v.set(s.rate().expect("a rate"), *x);
    }
    v.set(b.time, t);
    v
}

macro_rules! check_model {
    ($test:ident, $m:ident) => {
        #[test]
        fn $test() {
            use $m as g;
            let b = common::model(stringify!($m));
            let params = g::Params::default();
            let json = serde_json::to_value(&params).expect("Params serialize");
            // The defaults are the interpreter's.
            let bound = b.bind(&[]).expect("defaults");
            for &c in &b.constants {
                common::close(
                    json[c.name()].as_f64().expect("a field"),
                    bound.0[&c],
                    1e-15,
                    &c.name(),
                );
            }
            let eq = &b.equations;
            assert_eq!(
                (g::NQ, g::NU, g::NC, g::NR),
                (
                    eq.coordinates.len(),
                    eq.speeds.len(),
                    eq.constraints.len(),
                    b.inputs.len()
                )
            );
            let mut rng = common::Rng(7);
            for _ in 0..20 {
                let t = rng.uniform();
                let q: [f64; g::NQ] = std::array::from_fn(|_| rng.uniform());
                let u: [f64; g::NU] = std::array::from_fn(|_| rng.uniform());
                let udot: [f64; g::NU] = std::array::from_fn(|_| rng.uniform());
                let r: [f64; g::NR] = std::array::from_fn(|_| rng.uniform());
                let v = values(&b, &json, t, &q, &u, &udot, &r);
                agree(
                    "q'",
                    &g::kinematics(&params, t, &q, &u, &r),
                    &eval_many(&eq.kinematics, &v).expect("evaluates"),
                );
                let (m, f) = g::mass_forcing(&params, t, &q, &u, &r);
                let m_rows: Vec<f64> = (0..g::NU)
                    .flat_map(|i| (0..g::NU).map(move |j| (i, j)))
                    .map(|(i, j)| m[(i, j)])
                    .collect();
                let m_ref: Vec<_> = eq.mass_matrix.iter().flatten().copied().collect();
                agree("M", &m_rows, &eval_many(&m_ref, &v).expect("evaluates"));
                agree("f", f.as_slice(), &eval_many(&eq.forcing, &v).expect("evaluates"));
                let (a, bias, rhs) = g::constraints(&params, t, &q, &u, &r);
                let a_rows: Vec<f64> = (0..g::NC)
                    .flat_map(|i| (0..g::NU).map(move |j| (i, j)))
                    .map(|(i, j)| a[(i, j)])
                    .collect();
                let a_ref: Vec<_> = eq.constraint_matrix.iter().flatten().copied().collect();
                agree("A", &a_rows, &eval_many(&a_ref, &v).expect("evaluates"));
                agree(
                    "b",
                    bias.as_slice(),
                    &eval_many(&eq.constraint_bias, &v).expect("evaluates"),
                );
                agree(
                    "c",
                    rhs.as_slice(),
                    &eval_many(&eq.constraint_rhs, &v).expect("evaluates"),
                );
                let outs: Vec<_> = b.outputs.iter().flat_map(|o| o.values.iter().copied()).collect();
                agree(
                    "outputs",
                    &g::outputs(&params, t, &q, &u, &udot, &r),
                    &eval_many(&outs, &v).expect("evaluates"),
                );
            }
        }
    };
}

check_model!(pendulum_agrees, pendulum);
check_model!(double_pendulum_agrees, double_pendulum);
check_model!(spherical_pendulum_agrees, spherical_pendulum);
check_model!(rolling_disk_agrees, rolling_disk);
check_model!(four_links_agree, n_link_pendulum_4);
check_model!(eight_links_agree, n_link_pendulum_8);
check_model!(bicycle_agrees, whipple_bicycle);

#[test]
fn params_load_from_toml_with_defaults_for_missing_keys() {
    let p: pendulum::Params = toml::from_str("l = 2.5").expect("parses");
    assert_eq!((p.l, p.m, p.g), (2.5, 1.0, 9.81));
    let err = toml::from_str::<pendulum::Params>("length = 2.5").expect_err("unknown keys are refused");
    assert!(err.to_string().contains("length"), "{err}");
}

#[test]
fn generated_code_snapshots() {
    let out = env!("OUT_DIR");
    for name in ["pendulum", "double_pendulum"] {
        let code = std::fs::read_to_string(format!("{out}/{name}.rs")).expect("generated");
        insta::assert_snapshot!(format!("{name}_rs"), code);
    }
}

#[test]
fn equation_listings_are_snapshots() {
    let out = env!("OUT_DIR");
    for name in [
        "pendulum",
        "double_pendulum",
        "spherical_pendulum",
        "rolling_disk",
        "n_link_pendulum_4",
        "n_link_pendulum_8",
        "whipple_bicycle",
    ] {
        let listing = std::fs::read_to_string(format!("{out}/{name}.eom.txt")).expect("written by build.rs");
        insta::assert_snapshot!(format!("{name}_eom"), listing);
    }
}

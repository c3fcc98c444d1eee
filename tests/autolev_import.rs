//! `kane import` on the four AUTOLEV examples of SymPy's test suite
//! (tests/fixtures/autolev/): each translation passes `kane check` and
//! gives the accelerations of SymPy's KanesMethod of the same model
//! (reference.json, from tests/reference/autolev_examples.py) and of a
//! `.kane` written by hand; its text is guarded by a snapshot.

mod common;

use kane::codegen::eval::Values;
use kane::codegen::model::{Built, build};
use serde_json::Value;
use std::path::{Path, PathBuf};

const EXAMPLES: [&str; 4] = [
    "chaos_pendulum",
    "double_pendulum",
    "mass_spring_damper",
    "non_min_pendulum",
];

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/autolev")
        .join(name)
}

fn translated(example: &str) -> kane::import::Translation {
    let file = format!("{example}.al");
    let text = std::fs::read_to_string(fixture(&file)).expect("the example exists");
    kane::import::import(example, &file, &text).expect("the example reads")
}

/// Checks `text` as a `.kane` file and builds it; `kane check` must find
/// no errors (the translation of non_min_pendulum keeps a frame that only
/// the dropped DEPENDENT[1] used, so warnings are allowed).
fn built(name: &str, text: &str) -> Built {
    let checked = kane::dsl::check_text(name, text);
    assert!(checked.errors().next().is_none(), "{}\n{text}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("the model builds")
}

/// The accelerations of the named speeds at `values` (dependent states
/// solved from the constraints, as `kane eval` does).
fn accelerations(b: &Built, values: &serde_json::Map<String, Value>, speeds: &[&str]) -> Vec<f64> {
    let set: Vec<(String, f64)> = values
        .iter()
        .map(|(k, v)| (k.clone(), v.as_f64().expect("a number")))
        .collect();
    let (state, part) = b.state(&set, &Values::new()).expect("a consistent state");
    let ev = b.equations.evaluate(&state).expect("the equations evaluate");
    let independent = b.independent_speeds(&part);
    speeds
        .iter()
        .map(|name| {
            let u = *independent
                .iter()
                .find(|u| u.name() == *name)
                .unwrap_or_else(|| panic!("`{name}` is not an independent speed"));
            ev.udot[b.equations.speeds.iter().position(|s| *s == u).expect("a speed")]
        })
        .collect()
}

fn reference() -> Value {
    let text = std::fs::read_to_string(fixture("reference.json")).expect("reference.json exists");
    serde_json::from_str(&text).expect("reference.json is JSON")
}

/// Compares a model's accelerations with SymPy's at every reference case.
fn matches_sympy(example: &str, b: &Built) {
    let cases = reference()[example].as_array().expect("cases").clone();
    assert!(!cases.is_empty());
    for (i, case) in cases.iter().enumerate() {
        let want = case["udot"].as_object().expect("udot");
        let speeds: Vec<&str> = want.keys().map(String::as_str).collect();
        let got = accelerations(b, case["values"].as_object().expect("values"), &speeds);
        for (name, g) in speeds.iter().zip(got) {
            let w = want[*name].as_f64().expect("a number");
            common::close(g, w, 1e-12 * (1.0 + w.abs()), &format!("{example} case {i}: {name}'"));
        }
    }
}

#[test]
fn every_example_passes_kane_check_and_matches_sympy() {
    for example in EXAMPLES {
        let t = translated(example);
        matches_sympy(example, &built(example, &t.text));
    }
}

#[test]
fn every_hand_written_model_matches_sympy() {
    for example in EXAMPLES {
        let path = fixture(&format!("{example}.kane"));
        let text = std::fs::read_to_string(&path).expect("the hand-written model exists");
        matches_sympy(example, &built(example, &text));
    }
}

/// An example, values set for it, and the speeds whose accelerations are
/// compared.
type Case = (&'static str, &'static [(&'static str, f64)], &'static [&'static str]);

/// The translation and the hand-written model agree away from the
/// reference states too: at their own default values.
#[test]
fn translations_match_the_hand_written_models_at_their_defaults() {
    let defaults: [Case; 4] = [
        (
            "chaos_pendulum",
            &[("OMEGA", 0.3), ("ALPHA", -0.7)],
            &["OMEGA", "ALPHA"],
        ),
        ("double_pendulum", &[("U1", 0.5), ("U2", -0.25)], &["U1", "U2"]),
        ("mass_spring_damper", &[("O", 2.0), ("t", 0.7)], &["SPEED"]),
        (
            "non_min_pendulum",
            &[
                ("L", 1.0),
                ("M", 1.0),
                ("G", 9.81),
                ("Q1", 0.8),
                ("Q2", 0.6),
                ("Q2_rate", 0.4),
            ],
            &["Q2_rate"],
        ),
    ];
    for (example, set, speeds) in defaults {
        let values: serde_json::Map<String, Value> =
            set.iter().map(|(k, v)| ((*k).to_owned(), Value::from(*v))).collect();
        let imported = accelerations(&built(example, &translated(example).text), &values, speeds);
        let text = std::fs::read_to_string(fixture(&format!("{example}.kane"))).expect("exists");
        let by_hand = accelerations(&built(example, &text), &values, speeds);
        for ((name, a), b) in speeds.iter().zip(&imported).zip(&by_hand) {
            common::close(*a, *b, 1e-12 * (1.0 + b.abs()), &format!("{example}: {name}'"));
        }
    }
}

#[test]
fn translations_are_as_recorded() {
    for example in EXAMPLES {
        let t = translated(example);
        let warnings: Vec<String> = t.warnings.iter().map(|w| format!("{}: {}", w.pos, w.message)).collect();
        insta::assert_snapshot!(
            format!("autolev_{example}"),
            format!("{}\n--- warnings\n{}\n", t.text, warnings.join("\n"))
        );
    }
}

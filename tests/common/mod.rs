//! Loading the example models for the integration tests.

#![allow(dead_code)]

use kane::codegen::eval::Values;
use kane::codegen::linearize::{Linearization, Partition, linearize};
use kane::codegen::mech::Evaluated;
use kane::codegen::model::{Built, build};
use std::path::Path;

/// Checks and builds `models/NAME.kane`, failing on any diagnostic (warnings
/// included: the gallery is kept clean).
pub fn model(name: &str) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(format!("{name}.kane"));
    let checked = kane::dsl::check_file(&path).expect("the model file exists");
    assert!(checked.diagnostics.is_empty(), "{}", checked.render());
    build(checked.model.as_ref().expect("no errors")).expect("the model builds")
}

/// `(name, value)` pairs from string slices.
pub fn set(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect()
}

/// A consistent state and the equations evaluated there.
pub fn eval(b: &Built, pairs: &[(&str, f64)]) -> (Values, Partition, Evaluated) {
    let (values, part) = b.state(&set(pairs), &Values::new()).expect("a consistent state");
    let ev = b.equations.evaluate(&values).expect("the equations evaluate");
    (values, part, ev)
}

/// The value of a named symbol.
pub fn value(v: &Values, name: &str) -> f64 {
    *v.0.iter()
        .find(|(s, _)| s.name() == name)
        .unwrap_or_else(|| panic!("no `{name}`"))
        .1
}

/// The multiplier named `name`.
pub fn multiplier(b: &Built, ev: &Evaluated, name: &str) -> f64 {
    let k = b
        .equations
        .constraints
        .iter()
        .position(|c| c.multiplier == name)
        .expect("a multiplier");
    ev.multipliers[k]
}

/// The linearization at a state, reduced to the named states if given.
pub fn lin(b: &Built, pairs: &[(&str, f64)], keep: Option<&[&str]>) -> Linearization {
    let (values, part) = b.state(&set(pairs), &Values::new()).expect("a consistent state");
    let l = linearize(&b.equations, &values, &b.inputs, &part).expect("linearizes");
    match keep {
        None => l,
        Some(names) => {
            let syms: Vec<_> = names
                .iter()
                .map(|n| *l.states.iter().find(|s| s.name() == *n).expect("a state"))
                .collect();
            l.keep(&syms).expect("keeps")
        }
    }
}

/// `|a - b| <= tol`, with a message.
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (diff {:e})", (a - b).abs());
}

/// SplitMix64: small, seedable and plenty for picking test states and
/// mutations.
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (0 for `n = 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Runs the `kane` command in-process: (exit code, stdout, stderr).
pub fn kane(args: &[&str]) -> (i32, String, String) {
    let argv: Vec<std::ffi::OsString> = std::iter::once("kane")
        .chain(args.iter().copied())
        .map(Into::into)
        .collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = kane::cli::run(&argv, &mut out, &mut err);
    (
        code,
        String::from_utf8(out).expect("utf-8"),
        String::from_utf8(err).expect("utf-8"),
    )
}

/// A fresh scratch folder for one test of the binary `suite`.
pub fn scratch(suite: &str, test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("kane-{suite}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// A `kane simulate` run folder's `states.csv` as its header and rows of numbers.
pub fn states(run: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_path(run.join("states.csv")).expect("states.csv");
    let header = r.headers().expect("header").iter().map(str::to_owned).collect();
    let rows = r
        .records()
        .map(|rec| rec.expect("row").iter().map(|v| v.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}

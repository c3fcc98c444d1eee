//! Mutation fuzzing: the example models with bytes flipped, ranges deleted,
//! tokens swapped, lines duplicated and files truncated. Parsing, checking,
//! building, evaluating and the command line must return errors on every
//! case, never panic.
//!
//! `KANE_FUZZ_CASES` sets the number of cases (default 3,000; the issue's
//! 100,000 run is `KANE_FUZZ_CASES=100000 cargo test --release --test fuzz`).

mod common;

use common::Rng;
use kane::codegen::eval::Values;
use kane::codegen::model::build;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The seed corpus: every example small enough to build quickly.
fn corpus() -> Vec<(String, String)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("models/")
        .filter_map(|e| {
            let p = e.ok()?.path();
            let name = p.file_name()?.to_str()?.to_owned();
            let big = name.contains("_16") || name.contains("_32");
            (name.ends_with(".kane") && !big).then(|| (name, std::fs::read_to_string(&p).expect("readable")))
        })
        .collect();
    out.sort();
    out
}

const SNIPPETS: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    "'",
    ",",
    ":",
    "=",
    "*",
    "^",
    "-",
    ".",
    "\n",
    "for i in 1:3\n",
    "end\n",
    "q{",
    "N.x",
    "pos(",
    "vel(P)",
    "constraint c: ",
    "1e308",
    "0",
    "/0",
    "dependent ",
    "include \"x.kane\"\n",
    "\"",
    "#",
    "\u{e9}",
];

fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(3) {
        let n = bytes.len().max(1);
        match rng.below(6) {
            0 => {
                let i = rng.below(n);
                if let Some(b) = bytes.get_mut(i) {
                    *b = (rng.next_u64() & 0xff) as u8;
                }
            }
            1 => {
                let i = rng.below(n);
                let len = 1 + rng.below(12);
                bytes.drain(i.min(bytes.len())..(i + len).min(bytes.len()));
            }
            2 => bytes.truncate(rng.below(n)),
            3 => {
                let i = rng.below(n).min(bytes.len());
                let s = SNIPPETS[rng.below(SNIPPETS.len())].as_bytes();
                bytes.splice(i..i, s.iter().copied());
            }
            4 => {
                // Swap two whitespace-separated tokens.
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut toks: Vec<&str> = s.split(' ').collect();
                let (a, b) = (rng.below(toks.len()), rng.below(toks.len()));
                toks.swap(a, b);
                bytes = toks.join(" ").into_bytes();
            }
            _ => {
                // Duplicate or drop a line.
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let i = rng.below(lines.len());
                    if rng.below(2) == 0 {
                        let l = lines[i];
                        lines.insert(i, l);
                    } else {
                        lines.remove(i);
                    }
                }
                bytes = lines.join("\n").into_bytes();
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Everything a user can do with a file, short of the command line.
fn exercise(text: &str) {
    let checked = kane::dsl::check_text("fuzz.kane", text);
    let _ = checked.render();
    let Some(model) = &checked.model else { return };
    let Ok(built) = build(model) else { return };
    let _ = built.equations.to_string();
    let Ok((values, part)) = built.state(&[], &Values::new()) else {
        return;
    };
    if let Ok(ev) = built.equations.evaluate(&values) {
        let _ = built.evaluate_outputs(&values, ev.udot.as_slice(), &values);
    }
    let _ = kane::codegen::linearize::linearize(&built.equations, &values, &built.inputs, &part);
}

fn cli(path: &std::path::Path) {
    let p = path.to_str().expect("utf-8");
    for args in [
        vec!["kane", "check", p],
        vec!["kane", "eval", p, "--json"],
        vec!["kane", "lin", p, "--json"],
    ] {
        let argv: Vec<std::ffi::OsString> = args.into_iter().map(Into::into).collect();
        let code = kane::cli::run(&argv, &mut Vec::new(), &mut Vec::new());
        assert!((0..=2).contains(&code), "exit code {code}");
    }
}

#[test]
fn mutated_models_never_panic() {
    let cases: usize = std::env::var("KANE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let corpus = corpus();
    let dir = std::env::temp_dir().join(format!("kane-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    // Quiet the default hook: a panic is reported below with its input.
    std::panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    let batch = 250;
    for start in (0..cases).step_by(batch) {
        let corpus = corpus.clone();
        let dir = dir.clone();
        // A fresh thread per batch, so that each batch's expressions are freed.
        let found = std::thread::spawn(move || {
            let mut found = Vec::new();
            for case in start..(start + batch).min(cases) {
                let mut rng = Rng((case as u64).wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x5eed);
                let (name, text) = &corpus[rng.below(corpus.len())];
                let mutated = mutate(&mut rng, text);
                let run_cli = case % 40 == 0;
                let result = catch_unwind(AssertUnwindSafe(|| {
                    exercise(&mutated);
                    if run_cli {
                        let p = dir.join(format!("case{case}.kane"));
                        std::fs::write(&p, &mutated).expect("write");
                        cli(&p);
                        let _ = std::fs::remove_file(&p);
                    }
                }));
                if let Err(payload) = result {
                    let why = payload
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                        .unwrap_or_default();
                    found.push((case, name.clone(), why, mutated));
                }
            }
            found
        })
        .join()
        .expect("the batch thread itself does not panic");
        failures.extend(found);
    }
    let _ = std::panic::take_hook();
    let _ = std::fs::remove_dir_all(&dir);
    if !failures.is_empty() {
        let shown: Vec<String> = failures
            .iter()
            .take(5)
            .map(|(case, name, why, text)| format!("case {case}, from {name}: {why}\n{text:?}"))
            .collect();
        panic!("{} of {cases} cases panicked:\n{}", failures.len(), shown.join("\n\n"));
    }
}

//! Grammar-aware fuzzing of the `kane` command: the gallery models with
//! tokens deleted, repeated, replaced and swapped, expressions nested past
//! the nesting limit, lines thousands of terms long, odd Unicode and bytes
//! that are not UTF-8. Every case runs `check`, `eom`, `gen`, `eval`,
//! `lin` and a short `simulate` in-process on a thread with the 8 MiB stack
//! of a program's main thread, so a stack overflow aborts the test as it
//! would abort `kane`. Each case must finish within [`CASE_LIMIT`], never
//! panic, and exit 0, or 1 with a diagnostic at `FILE:LINE:COL`. The one
//! exception: `eval`, `lin` and `simulate` may fail on numbers rather than
//! the source (a singular mass matrix, a run that diverges), with
//! `error: ...` and no location.
//!
//! `KANE_FUZZ_CASES` sets the number of cases (default 150, about 30 s in a
//! debug build; the full run is `KANE_FUZZ_CASES=100000 cargo test
//! --release --test fuzz`, 39 minutes on a 2-vCPU machine).

mod common;

use common::Rng;
use kane::dsl::lexer::{Tok, lex};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// The time one case may take for all six commands.
const CASE_LIMIT: Duration = Duration::from_secs(10);

/// The seed corpus: every gallery model small enough to build quickly.
fn corpus() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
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

/// Tokens that replace or join the file's own.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    "'",
    ",",
    ":",
    "=",
    "+",
    "-",
    "*",
    "/",
    "^",
    ".",
    "\n",
    "x",
    "N",
    "N.x",
    "q",
    "u",
    "0",
    "1",
    "1e400",
    "1e-400",
    "99999999999999999999",
    "0.5",
    "for",
    "end",
    "in",
    "model",
    "point",
    "frame",
    "constant",
    "output",
    "dependent",
    "constraint",
    "include",
    "\"x.kane\"",
    "sin",
    "dt",
    "pos",
    "vel",
    "#",
];

/// Characters and bytes a lexer meets in the wild.
const ODD: &[&[u8]] = &[
    "\u{feff}".as_bytes(),
    "\u{200b}".as_bytes(),
    "\u{202e}".as_bytes(),
    "e\u{301}".as_bytes(),
    "\u{1F600}".as_bytes(),
    "\u{2028}".as_bytes(),
    "\u{85}".as_bytes(),
    "\u{fffd}".as_bytes(),
    b"\0",
    b"\r",
    b"\t",
    b"\x0b",
    b"\xff",
    b"\xc3",
    b"\xed\xa0\x80",
    b"\xf4\x90\x80\x80",
];

/// The byte ranges of the tokens of `text`, line breaks and all.
fn tokens(text: &str) -> Vec<std::ops::Range<usize>> {
    let (toks, _) = lex(kane::dsl::FileId(0), text);
    toks.iter()
        .filter(|t| t.tok != Tok::Eof)
        .map(|t| t.span.range())
        .collect()
}

/// `open` repeated `n` times around `x`, closed by `close`.
fn nest(open: &str, x: &str, close: &str, n: usize) -> String {
    format!("{}{x}{}", open.repeat(n), close.repeat(n))
}

/// Around the nesting limit (256), often past it.
fn depth(rng: &mut Rng) -> usize {
    [1, 200, 256, 257, 300, 5_000][rng.below(6)]
}

fn mutate(rng: &mut Rng, text: &str) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(3) {
        let n = bytes.len().max(1);
        let at = rng.below(n + 1).min(bytes.len());
        match rng.below(10) {
            // Token-level edits, while the text is still UTF-8.
            0..=3 if std::str::from_utf8(&bytes).is_ok() => {
                let s = String::from_utf8(bytes).expect("checked");
                bytes = mutate_tokens(rng, &s).into_bytes();
            }
            4 => {
                let x = ["l", "q", "N.x", "sin(q)", "q{1}"][rng.below(5)];
                let d = depth(rng);
                let e = match rng.below(5) {
                    0 => nest("(", x, ")", d),
                    1 => nest("-", x, "", d),
                    2 => format!("{}{x}", "q^".repeat(d)),
                    3 => nest("sin(", x, ")", d),
                    _ => format!("N{}", ".x".repeat(d)),
                };
                bytes.extend(format!("\noutput deep = {e}\n").bytes());
            }
            5 => {
                // A long line: a sum, a product or a vector sum.
                let terms = 1 + rng.below(3_000);
                let term = ["l*q", "q", "2", "N.x", "sin(q)"][rng.below(5)];
                let op = [" + ", " - ", "*", "/"][rng.below(4)];
                bytes.extend(format!("\noutput long = {}\n", vec![term; terms].join(op)).bytes());
            }
            6 => {
                let odd = ODD[rng.below(ODD.len())];
                bytes.splice(at..at, odd.iter().copied());
            }
            7 => {
                let d = [2, 257, 1_000][rng.below(3)];
                let body = ["", "constant k{i} = i\n", "output o = q\n"][rng.below(3)];
                let bounds = ["1:3", "1:10000", "-9223372036854775807:9223372036854775807"][rng.below(3)];
                let loops = nest(&format!("for i in {bounds}\n"), body, "end\n", d);
                bytes.splice(at..at, loops.bytes());
            }
            8 => bytes.truncate(at),
            _ => {
                if let Some(b) = bytes.get_mut(at) {
                    *b = (rng.next_u64() & 0xff) as u8;
                }
            }
        }
    }
    bytes
}

fn mutate_tokens(rng: &mut Rng, text: &str) -> String {
    let toks = tokens(text);
    if toks.is_empty() {
        return text.to_owned();
    }
    let pick = |rng: &mut Rng| toks[rng.below(toks.len())].clone();
    let t = pick(rng);
    let mut s = text.to_owned();
    match rng.below(5) {
        0 => s.replace_range(t, ""),
        1 => {
            let copy = s[t.clone()].to_owned();
            s.insert_str(t.start, &format!("{copy} "));
        }
        2 => s.replace_range(t, TOKENS[rng.below(TOKENS.len())]),
        3 => s.insert_str(t.start, &format!("{} ", TOKENS[rng.below(TOKENS.len())])),
        _ => {
            let u = pick(rng);
            let (a, b) = if t.start <= u.start { (t, u) } else { (u, t) };
            if a.end <= b.start {
                let (x, y) = (s[a.clone()].to_owned(), s[b.clone()].to_owned());
                s.replace_range(b, &x);
                s.replace_range(a, &y);
            }
        }
    }
    s
}

/// One command's exit code and standard error.
struct Outcome {
    command: &'static str,
    code: i32,
    stderr: String,
}

fn run_all(path: &Path) -> Vec<Outcome> {
    let p = path.as_os_str();
    let run = path.with_extension("run");
    let run = run.to_str().expect("utf-8");
    let commands: [(&'static str, &[&str]); 6] = [
        ("check", &[]),
        ("eom", &[]),
        ("gen", &[]),
        ("eval", &["--json"]),
        ("lin", &["--json"]),
        // A short run on a small budget: a mutated model may be stiff.
        (
            "simulate",
            &["--until", "0.05", "--max-steps", "500", "--json", "-o", run],
        ),
    ];
    commands
        .iter()
        .map(|(command, extra)| {
            let mut argv: Vec<OsString> = vec!["kane".into(), (*command).into(), p.to_owned()];
            argv.extend(extra.iter().map(OsString::from));
            let mut err = Vec::new();
            let code = kane::cli::run(&argv, &mut std::io::sink(), &mut err);
            Outcome {
                command,
                code,
                stderr: String::from_utf8_lossy(&err).into_owned(),
            }
        })
        .collect()
}

/// Whether `stderr` points into the file at `name:LINE:COL`.
fn located(stderr: &str, name: &str) -> bool {
    stderr.lines().filter_map(|l| l.split_once("--> ")).any(|(_, at)| {
        let mut parts = at.rsplitn(3, ':');
        let (col, line, file) = (parts.next(), parts.next(), parts.next());
        let number = |x: Option<&str>| x.is_some_and(|x| !x.is_empty() && x.bytes().all(|b| b.is_ascii_digit()));
        number(col) && number(line) && file.is_some_and(|f| f.ends_with(name))
    })
}

/// What is wrong with a case's outcomes, if anything.
fn judge(outcomes: &[Outcome], name: &str) -> Option<String> {
    outcomes.iter().find_map(|o| {
        let why = match o.code {
            0 => return None,
            1 if located(&o.stderr, name) => return None,
            // Numbers, not the source: a singular matrix, a failed solve.
            1 if matches!(o.command, "eval" | "lin" | "simulate") && o.stderr.starts_with("error: ") => return None,
            1 => "exit 1 without FILE:LINE:COL",
            _ => "an exit code other than 0 or 1",
        };
        Some(format!("`kane {}`: {why} (exit {}):\n{}", o.command, o.code, o.stderr))
    })
}

/// Runs one case on a thread of its own, with a main thread's stack,
/// within [`CASE_LIMIT`].
fn run_case(dir: &Path, case: usize, bytes: Vec<u8>) -> Result<(), String> {
    let path: PathBuf = dir.join(format!("case{case}.kane"));
    std::fs::write(&path, &bytes).expect("write");
    let (send, receive) = mpsc::channel();
    let name = path.file_name().and_then(|n| n.to_str()).expect("utf-8").to_owned();
    let worker_path = path.clone();
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let outcome = std::panic::catch_unwind(|| run_all(&worker_path));
            let _ = send.send(outcome);
        })
        .expect("thread");
    let verdict = match receive.recv_timeout(CASE_LIMIT) {
        Ok(Ok(outcomes)) => judge(&outcomes, &name).map_or(Ok(()), Err),
        Ok(Err(payload)) => Err(format!(
            "panicked: {}",
            payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default()
        )),
        // The thread is left running; the test fails anyway.
        Err(_) => Err(format!("took more than {CASE_LIMIT:?}")),
    };
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_dir_all(path.with_extension("run"));
    verdict
}

#[test]
fn mutated_models_fail_cleanly() {
    let cases: usize = std::env::var("KANE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(150);
    let corpus = corpus();
    let dir = std::env::temp_dir().join(format!("kane-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    // Quiet the default hook: a panic is reported below with its input.
    std::panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    for case in 0..cases {
        let mut rng = Rng((case as u64).wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x5eed);
        let (name, text) = &corpus[rng.below(corpus.len())];
        let bytes = mutate(&mut rng, text);
        if let Err(why) = run_case(&dir, case, bytes.clone()) {
            let shown = String::from_utf8_lossy(&bytes);
            let shown: String = shown.chars().take(2_000).collect();
            failures.push(format!("case {case}, from {name}: {why}\n{shown:?}"));
            if why.starts_with("took") {
                break;
            }
        }
    }
    let _ = std::panic::take_hook();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} of {cases} cases failed:\n{}",
        failures.len(),
        failures.iter().take(5).cloned().collect::<Vec<_>>().join("\n\n")
    );
}

//! Deep and long expressions through every command, on a thread with the
//! 8 MiB stack of a program's main thread: a flat sum of 100,000 terms
//! works, nesting past the limit and numbers that overflow are located
//! errors, and nothing overflows the stack.

use std::path::PathBuf;

const COMMANDS: [&str; 5] = ["check", "eom", "gen", "eval", "lin"];

/// Writes `extra` after the pendulum and runs every command on it:
/// (command, exit code, stderr).
fn run_all(name: &str, extra: &str) -> Vec<(&'static str, i32, String)> {
    let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/pendulum.kane")).expect("model");
    let dir = std::env::temp_dir().join(format!("kane-deep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path: PathBuf = dir.join(name);
    std::fs::write(&path, format!("{base}{extra}")).expect("write");
    let out = std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            COMMANDS
                .iter()
                .map(|c| {
                    let argv: Vec<std::ffi::OsString> = ["kane", c, path.to_str().expect("utf-8")]
                        .into_iter()
                        .map(Into::into)
                        .collect();
                    let mut err = Vec::new();
                    let code = kane::cli::run(&argv, &mut std::io::sink(), &mut err);
                    (*c, code, String::from_utf8(err).expect("utf-8"))
                })
                .collect()
        })
        .expect("thread")
        .join()
        .expect("no panic");
    let _ = std::fs::remove_dir_all(&dir);
    out
}

/// The line `extra` starts on.
const LINE: usize = 17;

#[test]
fn a_flat_sum_of_100000_terms_works_everywhere() {
    let sum = vec!["l*q"; 100_000].join(" + ");
    let product = vec!["l"; 100_000].join("*");
    for (c, code, err) in run_all("flat.kane", &format!("output s = {sum}\noutput p = {product}\n")) {
        assert_eq!(code, 0, "`kane {c}`: {err}");
    }
}

#[test]
fn nesting_past_the_limit_is_located_in_every_command() {
    let e = format!("{}l{}", "(".repeat(300), ")".repeat(300));
    for (c, code, err) in run_all("deep.kane", &format!("output o = {e}\n")) {
        assert_eq!(code, 1, "`kane {c}`");
        assert!(
            err.contains(&format!("deep.kane:{LINE}:268")) && err.contains("too-deep"),
            "`kane {c}`: {err}"
        );
    }
}

#[test]
fn a_number_that_overflows_while_folding_is_located() {
    let product = vec!["2"; 2_000].join("*");
    for (c, code, err) in run_all("overflow.kane", &format!("output o = q*{product}\n")) {
        if c == "check" {
            // Nothing is folded before the equations are formed.
            assert_eq!(code, 0, "{err}");
            continue;
        }
        assert_eq!(code, 1, "`kane {c}`");
        assert!(err.contains(&format!("overflow.kane:{LINE}:12")), "`kane {c}`: {err}");
        assert!(err.contains("too large for a 64-bit float"), "`kane {c}`: {err}");
    }
}

//! `kane_codegen::compile::models` in a real `cargo build`: a mistake in a
//! `.kane` file fails the build with the rendered diagnostic, fixing it makes
//! the build succeed and the generated module compute the right equations,
//! and breaking a file the model includes fails the build again.
//!
//! The crate in `tests/fixtures/build_crate` is copied under
//! `CARGO_TARGET_TMPDIR` and built with its own target folder there, which
//! later runs reuse, so only the first run compiles `kane-codegen` and its
//! dependencies. The copy gets kane's `Cargo.lock`, so the build needs no
//! network (`--offline`) and uses the crate versions kane is tested with.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const WORKSPACE: &str = env!("CARGO_MANIFEST_DIR");

/// The model, with the bob in an included file so that the last step can
/// change only the included file.
const PENDULUM: &str = "\
# A simple pendulum whose bob is in an included file.
model pendulum
constant m = 1 [kg], length = 0.5 [m], g = 9.81 [m/s^2]
coordinate q
speed u
newtonian N
frame A = rotate(N, z, q)
point P = No - length*A.y
include \"bob.kane\"
gravity = -g*N.y
";

const BOB: &str = "particle P mass m\n";

/// What one diagnostic must show.
struct Expected<'a> {
    /// The text of the file that `location` names.
    file: &'a str,
    headline: &'a str,
    /// `FILE:LINE:COL`, as the build script is given the path.
    location: &'a str,
    /// The source line the diagnostic quotes.
    source: &'a str,
    /// The part of `source` that the carets must mark.
    marked: &'a str,
    help: &'a str,
}

#[test]
fn a_model_error_fails_cargo_build_and_its_fix_builds() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("build_failure");
    let krate = root.join("crate");
    let target = root.join("target");
    scaffold(&krate);
    let pendulum = krate.join("models/pendulum.kane");
    let bob = krate.join("models/bob.kane");

    // 1. A misspelt constant in the model's own file.
    let typo = PENDULUM.replacen("No - length*", "No - lenght*", 1);
    assert_ne!(typo, PENDULUM, "the typo must change the model");
    write(&pendulum, &typo);
    write(&bob, BOB);
    let out = cargo(&krate, &target, &["build"]);
    expect_build_script_failure(
        &out,
        &Expected {
            file: &typo,
            headline: "error[unknown-name]: unknown name `lenght`",
            location: "models/pendulum.kane:8:16",
            source: "point P = No - lenght*A.y",
            marked: "lenght",
            help: "= help: did you mean `length`?",
        },
    );

    // 2. Fixed: the build succeeds, and the generated equations are the
    // pendulum's (the fixture's own test checks them).
    write(&pendulum, PENDULUM);
    let out = cargo(&krate, &target, &["build"]);
    assert!(out.status.success(), "the fixed model must build:\n{}", stderr(&out));
    let out = cargo(&krate, &target, &["test", "--lib"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("test tests::is_the_closed_form_pendulum ... ok"),
        "the generated pendulum must pass the fixture's test:\n{stdout}\n{}",
        stderr(&out)
    );

    // 3. After a successful build, Cargo reruns the build script only for
    // the files it was told to watch. (Step 2 does not show this: a build
    // script that failed always runs again.) Changing only the included file
    // must fail the build again.
    let bob_typo = BOB.replacen("mass m", "mass M", 1);
    assert_ne!(bob_typo, BOB, "the typo must change the included file");
    write(&bob, &bob_typo);
    let out = cargo(&krate, &target, &["build"]);
    expect_build_script_failure(
        &out,
        &Expected {
            file: &bob_typo,
            headline: "error[unknown-name]: unknown name `M`",
            location: "models/bob.kane:1:17",
            source: "particle P mass M",
            marked: "M",
            help: "= help: did you mean `m`?",
        },
    );
}

/// A fresh copy of the fixture crate at `krate`, pointing at this workspace.
fn scaffold(krate: &Path) {
    match std::fs::remove_dir_all(krate) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => panic!("cannot remove {}: {e}", krate.display()),
        _ => {}
    }
    let fixture = Path::new(WORKSPACE).join("tests/fixtures/build_crate");
    let read = |name: &str| {
        let p = fixture.join(name);
        std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()))
    };
    // Escaped for a TOML basic string, in case the checkout's path has a
    // backslash or a quote in it.
    let workspace = WORKSPACE.replace('\\', "\\\\").replace('"', "\\\"");
    write(
        &krate.join("Cargo.toml"),
        &read("Cargo.toml.in").replace("@KANE@", &workspace),
    );
    for name in ["build.rs", "src/lib.rs"] {
        write(&krate.join(name), &read(name));
    }
    let lock = Path::new(WORKSPACE).join("Cargo.lock");
    std::fs::copy(&lock, krate.join("Cargo.lock")).unwrap_or_else(|e| panic!("cannot copy {}: {e}", lock.display()));
}

fn write(path: &Path, text: &str) {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    }
    std::fs::write(path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

/// Runs `cargo ARGS --offline` in `krate`, with the Cargo that runs this
/// test.
fn cargo(krate: &Path, target: &Path, args: &[&str]) -> Output {
    let cargo = std::env::var_os("CARGO").map_or_else(|| PathBuf::from("cargo"), PathBuf::from);
    Command::new(&cargo)
        .args(args)
        .arg("--offline")
        .current_dir(krate)
        // Kept between runs, so that only the first compiles kane-codegen's
        // dependencies.
        .env("CARGO_TARGET_DIR", target)
        // The diagnostics are matched as plain text.
        .env("CARGO_TERM_COLOR", "never")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", cargo.display()))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The build failed in the build script, and its stderr shows `expected`:
/// the headline, then the location, the numbered source line with carets
/// under exactly `marked`, and the help.
#[track_caller]
fn expect_build_script_failure(out: &Output, expected: &Expected) {
    // The expectation itself must agree with the file written, so that an
    // edit to the model cannot leave it pointing at the wrong place.
    let mut parts = expected.location.rsplitn(3, ':');
    let (Some(col), Some(line), Some(_)) = (parts.next(), parts.next(), parts.next()) else {
        panic!("`{}` is not FILE:LINE:COL", expected.location);
    };
    let (line, col): (usize, usize) = (line.parse().expect("LINE"), col.parse().expect("COL"));
    assert_eq!(
        expected.file.lines().nth(line - 1),
        Some(expected.source),
        "line {line} of the file written"
    );
    assert!(
        expected
            .source
            .get(col - 1..)
            .is_some_and(|s| s.starts_with(expected.marked)),
        "column {col} of `{}` must start `{}`",
        expected.source,
        expected.marked
    );

    let stderr = stderr(out);
    assert!(!out.status.success(), "the build must fail:\n{stderr}");
    assert!(
        stderr.contains("failed to run custom build command for `kane-build-fixture"),
        "the build script must be what failed:\n{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    let Some(start) = lines.iter().position(|l| l.trim() == expected.headline) else {
        panic!("no line `{}` in:\n{stderr}", expected.headline);
    };
    // Up to the next diagnostic, or Cargo's own next message.
    let end = lines[start + 1..]
        .iter()
        .position(|l| l.trim_start().starts_with("error") || l.trim_start().starts_with("warning"))
        .map_or(lines.len(), |k| start + 1 + k);
    let diagnostic = &lines[start..end];
    assert_eq!(
        diagnostic.get(1).map(|l| l.trim()),
        Some(format!("--> {}", expected.location).as_str()),
        "the location must follow the headline:\n{stderr}"
    );
    let quoted = format!("{line} | {}", expected.source);
    let Some(s) = diagnostic.iter().position(|l| l.trim() == quoted) else {
        panic!("no source line `{quoted}` in the diagnostic:\n{stderr}");
    };
    // The carets' column in the output, not in the file: the gutter shifts it.
    let column = diagnostic[s].rfind(expected.source).expect("found above") + col - 1;
    let carets = diagnostic.get(s + 1).copied().unwrap_or("");
    let under = "^".repeat(expected.marked.len());
    assert!(
        carets
            .get(..column)
            .is_some_and(|gutter| gutter.trim_end().ends_with('|'))
            && carets
                .get(column..)
                .is_some_and(|rest| rest.starts_with(&under) && !rest[under.len()..].starts_with('^')),
        "carets must mark exactly `{}`:\n{}\n{carets}\n\nin all of:\n{stderr}",
        expected.marked,
        diagnostic[s]
    );
    assert!(
        diagnostic[s + 2..].iter().any(|l| l.trim() == expected.help),
        "no `{}` after the source line:\n{stderr}",
        expected.help
    );
}

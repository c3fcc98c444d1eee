//! Reviewable snapshots of the knee models' generated equations. Their full
//! listings run to 50-90 KB, too long to review as a diff, so each model's
//! snapshot is a summary: its state, the operations of each generated
//! function, its constraints as the listing writes them, and a hash of the
//! whole listing, so that any change to an equation shows. `cargo insta
//! review` shows the change; `kane eom models/NAME.kane` prints the listing.

use std::fmt::Write;

const MODELS: [&str; 3] = ["extension", "extension_normal_angle", "dkb"];

fn read(file: &str) -> String {
    let path = std::path::Path::new(env!("OUT_DIR")).join(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// 64-bit FNV-1a: a fixed hash, the same on every machine and toolchain.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn summary(model: &str) -> String {
    let listing = read(&format!("{model}.eom.txt"));
    let code = read(&format!("{model}.rs"));
    let mut s = String::new();
    for line in listing.lines().take_while(|l| !l.starts_with("shared terms")) {
        if !line.is_empty() {
            writeln!(s, "{line}").unwrap();
        }
    }
    let shared = listing.lines().filter(|l| l.starts_with("  $")).count();
    writeln!(s, "shared terms: {shared}").unwrap();
    writeln!(
        s,
        "listing: {} lines, FNV-1a {:016x}",
        listing.lines().count(),
        fnv1a(&listing)
    )
    .unwrap();
    writeln!(s, "operations after common-subexpression elimination:").unwrap();
    let mut ops = None;
    for line in code.lines() {
        if let Some(at) = line.find(" operations after common-subexpression elimination") {
            let head = &line[..at];
            ops = head.rsplit('(').next().map(str::to_owned);
        } else if let (Some(n), Some(rest)) = (&ops, line.strip_prefix("pub fn ")) {
            let name = rest.split('(').next().unwrap_or(rest);
            writeln!(s, "  {name}: {n}").unwrap();
            ops = None;
        }
    }
    writeln!(s, "constraints:").unwrap();
    for line in listing.lines() {
        if line.contains(" (configuration): ") || line.contains(" (motion): ") {
            writeln!(s, "{line}").unwrap();
        }
    }
    s
}

#[test]
fn the_knee_models_equations_are_as_reviewed() {
    for model in MODELS {
        insta::assert_snapshot!(model, summary(model));
    }
}

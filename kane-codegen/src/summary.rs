//! A model's summary for review: what a snapshot of a large model holds
//! instead of its whole listing, which runs to tens or hundreds of
//! kilobytes and cannot be read as a diff.
//!
//! It has the model's constants with their defaults, its state, the size
//! of its listing and a fixed hash of it (so that any change to any
//! equation shows), the operations of each generated function, a sample
//! of entries (the first and last diagonal entries of `M` and entries of
//! `f`, as the listing writes them) and every constraint.

use std::fmt::Write as _;

/// Listings up to this many bytes are reviewed whole; longer ones by
/// their summary.
pub const WHOLE_LISTING: usize = 20_000;

/// Sample entries are cut to this many characters.
const SAMPLE: usize = 200;

/// 64-bit FNV-1a: a fixed hash, the same on every machine and toolchain.
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The summary of a model whose listing is `listing` and whose generated
/// functions take `operations`.
pub fn summary(listing: &str, operations: &[(String, usize)]) -> String {
    let mut s = String::new();
    let mut w = |line: &str| {
        s.push_str(line);
        s.push('\n');
    };
    // The head: the model's name, its constants and its state.
    for line in listing.lines().take_while(|l| !l.starts_with("shared terms")) {
        if !line.is_empty() {
            w(line);
        }
    }
    let shared = listing.lines().filter(|l| l.starts_with("  $")).count();
    w(&format!("shared terms: {shared}"));
    w(&format!(
        "listing: {} lines, {} bytes, FNV-1a {:016x}",
        listing.lines().count(),
        listing.len(),
        fnv1a(listing)
    ));
    w("operations after common-subexpression elimination:");
    for (name, n) in operations {
        w(&format!("  {name}: {n}"));
    }
    w("sample entries:");
    for line in sample(listing) {
        w(&line);
    }
    let constraints: Vec<&str> = listing
        .lines()
        .filter(|l| l.contains(" (configuration): ") || l.contains(" (motion): "))
        .collect();
    if !constraints.is_empty() {
        w("constraints:");
        for line in constraints {
            w(&cut(line));
        }
    }
    s
}

/// `M[0,0]`, the last diagonal entry of `M`, `f[0]` and the last `f`.
fn sample(listing: &str) -> Vec<String> {
    let lines: Vec<&str> = listing.lines().collect();
    let mass: Vec<&str> = lines
        .iter()
        .copied()
        .filter(|l| {
            l.strip_prefix("  M[")
                .and_then(|r| r.split_once(']'))
                .and_then(|(ix, _)| ix.split_once(','))
                .is_some_and(|(r, c)| r == c)
        })
        .collect();
    let forcing: Vec<&str> = lines.iter().copied().filter(|l| l.starts_with("  f[")).collect();
    let mut out = Vec::new();
    for group in [mass, forcing] {
        let ends = [group.first(), group.last()];
        for (k, line) in ends.into_iter().flatten().enumerate() {
            if k == 0 || group.len() > 1 {
                out.push(cut(line));
            }
        }
    }
    out
}

/// `line`, cut to [`SAMPLE`] characters with its full length said.
fn cut(line: &str) -> String {
    let n = line.chars().count();
    if n <= SAMPLE {
        return line.to_owned();
    }
    let head: String = line.chars().take(SAMPLE).collect();
    let mut s = head;
    write!(s, " ... ({n} characters)").expect("a String takes every write");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const LISTING: &str = "model m\n\nconstants:\n  g [m/s^2] = 9.81\n\ncoordinates: q1, q2\nspeeds: u1, u2\n\nshared terms:\n  $0a1b2 = cos(q1)*l\n\nkinematical differential equations:\n  q1' = u1\n  q2' = u2\n\nmass matrix M (M u' = f + A^T lambda), upper triangle:\n  M[0,0] = 2\n  M[0,1] = $0a1b2\n  M[1,1] = 3\n\nforcing f:\n  f[0] = -g\n  f[1] = 0\n";

    #[test]
    fn a_summary_has_the_head_the_sizes_the_hash_and_the_diagonal_ends() {
        let s = summary(LISTING, &[("mass_forcing".into(), 7)]);
        let want = format!(
            "model m\nconstants:\n  g [m/s^2] = 9.81\ncoordinates: q1, q2\nspeeds: u1, u2\nshared terms: 1\nlisting: 23 lines, {} bytes, FNV-1a {:016x}\noperations after common-subexpression elimination:\n  mass_forcing: 7\nsample entries:\n  M[0,0] = 2\n  M[1,1] = 3\n  f[0] = -g\n  f[1] = 0\n",
            LISTING.len(),
            fnv1a(LISTING)
        );
        assert_eq!(s, want);
    }

    #[test]
    fn a_changed_equation_changes_the_hash() {
        let edited = LISTING.replace("f[1] = 0", "f[1] = -c*u2");
        assert_ne!(summary(LISTING, &[]), summary(&edited, &[]));
        // FNV-1a's published test vector.
        assert_eq!(fnv1a("a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn long_entries_are_cut_with_their_length() {
        let long = format!("  f[0] = {}", "x + ".repeat(100));
        let c = cut(&long);
        assert!(c.ends_with(&format!(" ... ({} characters)", long.len())), "{c}");
        assert!(c.len() < long.len());
    }
}

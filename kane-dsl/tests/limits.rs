//! The resource limits: deep nesting, long expressions, loops, file sizes,
//! odd encodings and out-of-range numbers all end in a located diagnostic
//! (or in success), never in a crash, a hang or gigabytes.

use kane_dsl::limits::{MAX_DIAGNOSTICS, MAX_ERRORS, MAX_NESTING};
use kane_dsl::{Checked, check_file, check_text};
use std::time::{Duration, Instant};

#[path = "support/base.rs"]
mod base;
use base::{BASE, LINE};

/// Checks on a thread with the 8 MiB stack of a program's main thread
/// (test threads have 2 MiB), failing if it takes longer than `limit`.
fn check_within(text: String, limit: Duration) -> Checked {
    let start = Instant::now();
    let checked = std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || check_text("case.kane", &text))
        .expect("thread")
        .join()
        .expect("no panic");
    assert!(start.elapsed() < limit, "took {:?}", start.elapsed());
    checked
}

fn check(extra: &str) -> Checked {
    check_within(format!("{BASE}{extra}"), Duration::from_secs(20))
}

/// The codes and `LINE:COL`s of the errors.
fn errors(c: &Checked) -> Vec<(&'static str, String)> {
    c.errors()
        .map(|d| {
            let (l, col) = c.sources.line_col(d.primary.0);
            (d.code, format!("{l}:{col}"))
        })
        .collect()
}

fn assert_clean(c: &Checked) {
    assert!(c.errors().next().is_none(), "{}", c.render());
}

/// `open` repeated `n` times around `x`, closed by `close`.
fn nest(open: &str, x: &str, close: &str, n: usize) -> String {
    format!("{}{x}{}", open.repeat(n), close.repeat(n))
}

#[test]
fn nesting_up_to_the_limit_is_accepted() {
    let n = MAX_NESTING;
    for e in [
        nest("(", "l", ")", n),
        nest("sin(", "q", ")", n),
        nest("-", "l", "", n),
        // g has no unit: a power of a length by a length is a dimension error.
        format!("{}g", "g^".repeat(n)),
    ] {
        assert_clean(&check(&format!("output o = {e}\n")));
    }
}

#[test]
fn nesting_past_the_limit_is_reported_where_it_is_passed() {
    let n = MAX_NESTING;
    // `output o = ` is 11 columns; the 257th opener is at column 12 + 256
    // for one-character openers.
    let col = 12 + n;
    for (e, at) in [
        (nest("(", "l", ")", n + 1), col),
        (nest("-", "l", "", n + 1), col),
        (nest("(-", "l", ")", n / 2 + 1), col),
        (format!("{}l", "l^".repeat(n + 1)), 12 + 2 * n + 1),
        (nest("sin(", "q", ")", n + 1), 12 + 4 * n + 3),
        (format!("N{}", ".x".repeat(n + 1)), 13 + 2 * n),
        (nest("l{", "1", "}", n + 1), 12 + 2 * n + 1),
    ] {
        let c = check(&format!("output o = {e}\n"));
        assert_eq!(errors(&c), [("too-deep", format!("{LINE}:{at}"))], "{e:.40}...");
    }
}

#[test]
fn far_too_deep_input_is_reported_once() {
    for (e, at) in [
        (nest("(", "l", ")", 100_000), 12 + MAX_NESTING),
        (nest("-", "l", "", 100_000), 12 + MAX_NESTING),
        (format!("{}l", "l^".repeat(100_000)), 12 + 2 * MAX_NESTING + 1),
    ] {
        let c = check(&format!("output o = {e}\n"));
        assert_eq!(errors(&c), [("too-deep", format!("{LINE}:{at}"))]);
    }
}

#[test]
fn loops_nest_up_to_the_limit() {
    let ok = format!(
        "{}output o = l\n{}",
        "for i in 1:1\n".repeat(MAX_NESTING),
        "end\n".repeat(MAX_NESTING)
    );
    assert_clean(&check(&ok));
    let deep = format!(
        "{}{}",
        "for i in 1:1\n".repeat(MAX_NESTING + 1),
        "end\n".repeat(MAX_NESTING + 1)
    );
    let c = check(&deep);
    let first = errors(&c)[0].clone();
    assert_eq!(first, ("too-deep", format!("{}:1", LINE + MAX_NESTING)));
}

#[test]
fn a_long_flat_sum_is_legitimate() {
    let terms = 100_000;
    let sum = vec!["l*q"; terms].join(" + ");
    let product = vec!["l"; terms].join("*");
    let constant = vec!["l*g"; terms].join(" - ");
    let c = check(&format!(
        "output s = {sum}\noutput p = {product} / l\nconstant c = {constant}\n"
    ));
    assert_clean(&c);
    let model = c.model.expect("a model");
    let kane_dsl::model::ExprKind::Chain(_, rest) = &model.outputs[0].value.kind else {
        panic!("a chain");
    };
    assert_eq!(rest.len(), terms - 1);
}

#[test]
fn a_flat_sum_checks_on_a_small_stack() {
    // Nothing recurses per term: a test thread's 2 MiB is plenty.
    let c = check_text(
        "case.kane",
        &format!("{BASE}output s = {}\n", vec!["q"; 100_000].join(" - ")),
    );
    assert_clean(&c);
}

#[test]
fn chains_keep_their_type_errors_where_they_were() {
    let c = check("output o = l + l*N.x - l\n");
    assert_eq!(errors(&c), [("type-mismatch", format!("{LINE}:12"))]);
    let span = c.errors().next().expect("an error").primary.0;
    assert_eq!(c.sources.slice(span), "l + l*N.x");
}

#[test]
fn loop_iterations_are_limited_in_total() {
    // Each loop is within the per-loop limit; together they are 10^8.
    let c = check("for i in 1:10000\nfor j in 1:10000\nforce on P = j*N.x\nend\nend\n");
    assert_eq!(errors(&c), [("too-many-iterations", format!("{}:10", LINE + 1))]);
    // 1000 × 100 = 100,000 (the limit) plus the outer 1000 iterations.
    let c = check("for i in 1:1000\nfor j in 1:100\nend\nend\n");
    assert_eq!(errors(&c)[0].0, "too-many-iterations");
    assert_clean(&check("for i in 1:1000\nfor j in 1:99\nend\nend\n"));
}

#[test]
fn a_loop_cannot_multiply_an_expression_into_gigabytes() {
    // 20 kB repeated 10,000 times.
    let sum = vec!["l"; 10_000].join("+");
    let c = check(&format!("for i in 1:10000\noutput o{{i}} = {sum}\nend\n"));
    let e = errors(&c);
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].0, "too-large");
    assert!(e[0].1.starts_with(&format!("{}:", LINE + 1)), "{e:?}");
    // Families of new names, 10,000 each.
    let c = check("for i in 1:10000\nconstant x{10000*i:10000*i+9999}\nend\n");
    assert_eq!(errors(&c), [("too-large", format!("{}:10", LINE + 1))]);
}

#[test]
fn a_file_cannot_hold_a_tree_of_gigabytes() {
    // One line of 1,000,001 operands: stopped while parsing, not after.
    let sum = vec!["l"; 1_000_001].join("+");
    let c = check_within(format!("{BASE}output o = {sum}\n"), Duration::from_secs(30));
    // The limit is per file, so it is reached a few operands early.
    let e = errors(&c);
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(e[0].0, "too-large");
    let col: usize = e[0]
        .1
        .strip_prefix(&format!("{LINE}:"))
        .expect("the line")
        .parse()
        .expect("a column");
    assert!((12 + 2 * 999_900..12 + 2 * 1_000_000).contains(&col), "{col}");
}

#[test]
fn names_generated_rust_cannot_spell_are_refused() {
    for name in ["self", "Self", "super", "crate", "_"] {
        let c = check(&format!("constant {name} = 1\n"));
        assert_eq!(errors(&c), [("reserved-name", format!("{LINE}:10"))], "{name}");
    }
    assert_clean(&check("constant _a = 1, type = 2, fn = 3\noutput o = _a*type*fn*q\n"));
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let c = check_text("bom.kane", &format!("\u{feff}{BASE}"));
    assert_clean(&c);
    let c = check_text("bom.kane", &format!("\u{feff}{BASE}output o = zz\n"));
    assert_eq!(errors(&c), [("unknown-name", format!("{LINE}:12"))]);
    assert!(c.render().contains("bom.kane:11:12"), "{}", c.render());
}

#[test]
fn out_of_range_numbers_are_errors_at_the_literal() {
    let c = check("output a = 1e400*l\noutput b = 2.5e-400\noutput c = 1e308 + 1e-310 + 0e-999\n");
    assert_eq!(
        errors(&c),
        [
            ("number-range", format!("{LINE}:12")),
            ("number-range", format!("{}:12", LINE + 1))
        ]
    );
    let c = check_text("inf.kane", &BASE.replace("l = 1 [m]", "l = 1e400 [m]"));
    assert_eq!(errors(&c), [("number-range", "2:27".to_owned())]);
}

#[test]
fn a_long_unknown_name_is_reported_quickly() {
    let long = "a".repeat(100_000);
    let text = format!("{BASE}constant {long} = 1\noutput o = {}b\n", &long[1..]);
    let c = check_within(text, Duration::from_secs(5));
    assert_eq!(errors(&c), [("unknown-name", format!("{}:12", LINE + 1))]);
}

#[test]
fn many_errors_are_cut_short() {
    let c = check_within(
        format!("{BASE}{}", "output o = zz\n".repeat(50_000)),
        Duration::from_secs(20),
    );
    assert_eq!(c.diagnostics.len(), MAX_DIAGNOSTICS + 1);
    let last = c.diagnostics.last().expect("a summary");
    assert_eq!(last.code, "too-many-diagnostics");
    // Checking stopped at the limit of errors; all but the first 100 are cut.
    let more = format!("{} more", MAX_ERRORS - MAX_DIAGNOSTICS);
    assert!(last.message.starts_with(&more), "{}", last.message);
    // Far-away duplicates render without walking the file between.
    let text = format!("{BASE}{}", "constant l = 2\n".repeat(100_000));
    let start = Instant::now();
    let c = check_within(text, Duration::from_secs(20));
    assert!(c.render().contains("first defined here"));
    assert!(start.elapsed() < Duration::from_secs(20));
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("kane-limits-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let dir = temp_dir("files");
    let big = dir.join("big.kane");
    let file = std::fs::File::create(&big).expect("create");
    file.set_len(kane_dsl::limits::MAX_FILE_BYTES + 1)
        .expect("a sparse file");
    let root = dir.join("root.kane");
    std::fs::write(
        &root,
        format!("{BASE}include \"/dev/zero\"\ninclude \"big.kane\"\ninclude \".\"\n"),
    )
    .expect("write");
    let start = Instant::now();
    let c = check_file(&root).expect("readable");
    assert!(start.elapsed() < Duration::from_secs(5));
    assert_eq!(
        errors(&c),
        [
            ("include-missing", format!("{LINE}:9")),
            ("include-missing", format!("{}:9", LINE + 1)),
            ("include-missing", format!("{}:9", LINE + 2))
        ]
    );
    let text = c.render();
    assert!(
        text.contains("not a regular file") && text.contains("larger than the limit of 16 MiB"),
        "{text}"
    );
    let e = check_file(&big).err().expect("too large");
    assert!(e.to_string().contains("16 MiB"), "{e}");
    assert!(check_file(std::path::Path::new("/dev/zero")).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_file_that_is_not_utf8_is_one_located_error() {
    let dir = temp_dir("utf8");
    let root = dir.join("bytes.kane");
    let mut bytes = format!("\u{feff}{BASE}output o = l").into_bytes();
    bytes.extend([0xff, 0xfe, b'\n']);
    std::fs::write(&root, bytes).expect("write");
    let c = check_file(&root).expect("readable");
    assert_eq!(errors(&c), [("not-utf8", format!("{LINE}:13"))]);
    assert_eq!(c.diagnostics.len(), 1, "{}", c.render());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn includes_nest_at_most_the_limit() {
    let dir = temp_dir("includes");
    let depth = kane_dsl::limits::MAX_INCLUDE_DEPTH;
    // f0 includes f1, which includes f2, ...: one file more than allowed.
    for i in 0..=depth + 1 {
        let body = if i <= depth {
            format!("include \"f{}.kane\"\n", i + 1)
        } else {
            String::new()
        };
        std::fs::write(dir.join(format!("f{i}.kane")), body).expect("write");
    }
    std::fs::write(dir.join("root.kane"), format!("{BASE}include \"f0.kane\"\n")).expect("write");
    let c = check_file(&dir.join("root.kane")).expect("readable");
    let e: Vec<_> = c.errors().collect();
    assert_eq!(e.len(), 1, "{}", c.render());
    assert_eq!(e[0].code, "include-depth");
    assert!(
        c.sources
            .locate(e[0].primary.0)
            .ends_with(&format!("f{}.kane:1:9", depth - 1)),
        "{}",
        c.render()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

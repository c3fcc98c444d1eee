//! The equations listing as a reviewer reads it: shared terms named by
//! what they are, so an edit renames only what it changes; the constants
//! with their defaults; decimals as the model writes them; and the same
//! indices, and the model's lines, beside each entry in the generated code.

use kane_codegen::model::build;

const DOUBLE_PENDULUM: &str = include_str!("../../models/double_pendulum.kane");

/// The listing and the generated code of a model given as text.
fn compiled(text: &str) -> (String, String) {
    let checked = kane_dsl::check_text("model.kane", text);
    assert_eq!(checked.errors().count(), 0, "{}", checked.render());
    let b = build(checked.model.as_ref().expect("no errors")).expect("builds");
    let code = kane_codegen::emit::emit(&b, &checked.sources).expect("emits");
    (b.listing(), code)
}

/// The lines of `old` missing from `new` and those of `new` missing from
/// `old`, by a longest common subsequence: what a line diff shows.
fn diff<'a>(old: &'a str, new: &'a str) -> (Vec<&'a str>, Vec<&'a str>) {
    let (a, b): (Vec<&str>, Vec<&str>) = (old.lines().collect(), new.lines().collect());
    let mut lcs = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for i in (0..a.len()).rev() {
        for j in (0..b.len()).rev() {
            lcs[i][j] = if a[i] == b[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let (mut i, mut j, mut removed, mut added) = (0, 0, Vec::new(), Vec::new());
    while i < a.len() || j < b.len() {
        if i < a.len() && j < b.len() && a[i] == b[j] {
            (i, j) = (i + 1, j + 1);
        } else if j < b.len() && (i == a.len() || lcs[i][j + 1] >= lcs[i + 1][j]) {
            added.push(b[j]);
            j += 1;
        } else {
            removed.push(a[i]);
            i += 1;
        }
    }
    (removed, added)
}

#[test]
fn adding_a_damper_changes_only_the_lines_it_acts_on() {
    let (old, _) = compiled(DOUBLE_PENDULUM);
    let damped = DOUBLE_PENDULUM.replace(
        "gravity = -g*N.y",
        "gravity = -g*N.y\nconstant c = 0.4 [N*s/m]\ndamper between No and P2 coefficient c",
    );
    let (new, _) = compiled(&damped);
    let (removed, added) = diff(&old, &new);
    // The damper's force acts on both speeds: its generalized active
    // forces and the forcing change, and nothing else that was there.
    let acted_on = |l: &&str| l.starts_with("  F[") || l.starts_with("  f[");
    assert!(
        removed.iter().all(acted_on),
        "lines that changed though the damper does not act there: {removed:#?}"
    );
    assert_eq!(removed.len(), 4, "F[0], F[1], f[0], f[1]: {removed:#?}");
    // What is added: those four, the constant, and shared terms of the
    // damper's own (its length and rate) that were not there before.
    let old_names: Vec<&str> = old
        .lines()
        .filter_map(|l| l.strip_prefix("  $")?.split(' ').next())
        .collect();
    for line in &added {
        let new_term = line
            .strip_prefix("  $")
            .and_then(|t| t.split(' ').next())
            .is_some_and(|name| !old_names.contains(&name));
        assert!(
            acted_on(line) || *line == "  c [N*s/m] = 0.4" || new_term,
            "an unexpected line: {line}"
        );
    }
    assert!(
        added.iter().any(|l| l.starts_with("  $")),
        "the damper shares terms: {added:#?}"
    );
}

#[test]
fn a_changed_default_changes_the_listing() {
    let (old, _) = compiled(DOUBLE_PENDULUM);
    let (new, _) = compiled(&DOUBLE_PENDULUM.replace("constant g = 9.81", "constant g = 9.80665"));
    assert_eq!(
        diff(&old, &new),
        (vec!["  g [m/s^2] = 9.81"], vec!["  g [m/s^2] = 9.80665"])
    );
}

#[test]
fn decimals_print_as_written_and_fractions_as_fractions() {
    let model = "constant m = 2 [kg], l = 0.75 [m]
coordinate q
speed u
newtonian N
frame A = rotate(N, z, q)
point P = No - l*A.y
particle P mass m
gravity = -9.81*N.y
torque on A = -(1/3)*u*N.z
";
    let (listing, code) = compiled(model);
    assert!(listing.contains("  l [m] = 0.75\n"), "{listing}");
    // The weight's generalized force, -9.81 m l sin(q), keeps its decimal,
    // and the torque's third stays a third.
    assert!(listing.contains("f[0] = -u/3 - 9.81*l*m*sin(q)"), "{listing}");
    assert!(!listing.contains("981"), "{listing}");
    // The code's numbers are f64 literals of the same values.
    assert!(code.contains("9.81"), "{code}");
}

#[test]
fn the_listing_and_the_code_index_every_entry_alike_and_cite_its_lines() {
    let (listing, code) = compiled(DOUBLE_PENDULUM);
    let listed: Vec<String> = listing
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("M[")?
                .split_once(']')
                .map(|(ix, _)| ix.replace(',', ", "))
        })
        .collect();
    let assigned: Vec<String> = code
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("m[(")?
                .split_once(")]")
                .map(|(ix, _)| ix.to_owned())
        })
        .collect();
    // The code assigns the upper triangle, each entry with its mirror.
    assert_eq!(listed, ["0, 0", "0, 1", "1, 1"]);
    assert_eq!(assigned, ["0, 0", "0, 1", "1, 0", "1, 1"]);
    // The first rod's particle (line 16) moves with u1 alone, the second's
    // (line 17) with both; gravity (line 18) weighs on both.
    for comment in [
        "// M[0,0]: from `model.kane` lines 16, 17",
        "// M[0,1] and M[1,0]: from `model.kane` line 17",
        "// M[1,1]: from `model.kane` line 17",
        "// f[0]: from `model.kane` lines 16, 17, 18",
        "// f[1]: from `model.kane` lines 17, 18",
    ] {
        assert!(code.contains(comment), "{comment} in\n{code}");
    }
}

#[test]
fn a_listing_does_not_depend_on_what_the_process_built_before() {
    let (alone, _) = compiled(DOUBLE_PENDULUM);
    let _ = compiled(&DOUBLE_PENDULUM.replace("gravity = -g*N.y", "gravity = -g*N.x"));
    assert_eq!(compiled(DOUBLE_PENDULUM).0, alone);
}

#[test]
fn a_vector_lets_plain_component_does_not_rename_that_expression_elsewhere() {
    // A damper torque written with a vector let whose A.x component is
    // just `cos(q1)`: the constraint-free pendulum's other entries keep
    // printing `cos(q1)`, not the let's label.
    let (old, _) = compiled(DOUBLE_PENDULUM);
    let with_let = DOUBLE_PENDULUM.replace(
        "gravity = -g*N.y",
        "gravity = -g*N.y\nconstant c = 0.4 [N*m*s]\nlet axis = cos(q1)*N.x + (1 + q1^2)*N.y\ntorque on A = -c*u1*dot(axis, N.y)*N.z",
    );
    let (new, _) = compiled(&with_let);
    // Listed by its value, and printed as itself where it appears.
    assert!(new.contains("  let axis[N.x] = cos(q1)\n"), "{new}");
    let in_use = new.lines().filter(|l| !l.starts_with("  let "));
    assert!(in_use.clone().all(|l| !l.contains("axis[N.x]")), "{new}");
    // The compound component is named, and used by its name.
    assert!(in_use.clone().any(|l| l.contains("axis[N.y]")), "{new}");
    // Only the forcing of q1's speed, the new constant and terms change.
    let (removed, _) = diff(&old, &new);
    assert!(
        removed
            .iter()
            .all(|l| l.starts_with("  F[0]") || l.starts_with("  f[0]") || l.starts_with("  $")),
        "{removed:#?}"
    );
}

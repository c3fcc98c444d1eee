//! The translated statements in an order `.kane` accepts.
//!
//! AUTOLEV lets a point be declared after a position uses it, or a body's
//! mass come before its frame is oriented; `.kane` wants every name
//! defined before the line that uses it. Each statement keeps its place
//! unless it needs a name defined further down: then it waits until that
//! name is defined.

use std::collections::HashSet;

/// One or more output lines with the names they define and use.
pub struct Item {
    /// The place in the AUTOLEV file (a statement's index).
    pub key: usize,
    /// The `.kane` lines.
    pub lines: Vec<String>,
    /// The `.kane` names these lines define.
    pub defines: Vec<String>,
    /// The `.kane` names these lines use.
    pub needs: Vec<String>,
}

/// The items' lines, each after the items defining what it needs. An item
/// in a cycle (which `kane check` then reports) keeps its turn at the end.
pub fn render(mut items: Vec<Item>) -> String {
    items.sort_by_key(|i| i.key);
    let known: HashSet<&str> = items
        .iter()
        .flat_map(|i| i.defines.iter().map(String::as_str))
        .collect();
    let mut defined: HashSet<String> = HashSet::new();
    let mut waiting: Vec<&Item> = Vec::new();
    let mut out = String::new();
    let ready = |i: &Item, defined: &HashSet<String>| {
        i.needs
            .iter()
            .all(|n| !known.contains(n.as_str()) || defined.contains(n) || i.defines.contains(n))
    };
    let put = |i: &Item, defined: &mut HashSet<String>, out: &mut String| {
        for l in &i.lines {
            out.push_str(l);
            out.push('\n');
        }
        defined.extend(i.defines.iter().cloned());
    };
    for item in &items {
        if !ready(item, &defined) {
            waiting.push(item);
            continue;
        }
        put(item, &mut defined, &mut out);
        while let Some(k) = waiting.iter().position(|w| ready(w, &defined)) {
            let w = waiting.remove(k);
            put(w, &mut defined, &mut out);
        }
    }
    for w in waiting {
        put(w, &mut defined, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn item(key: usize, line: &str, defines: &[&str], needs: &[&str]) -> Item {
        let s = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect();
        Item {
            key,
            lines: vec![line.into()],
            defines: s(defines),
            needs: s(needs),
        }
    }

    #[test]
    fn a_statement_waits_for_what_it_uses() {
        let text = render(vec![
            item(0, "newtonian N", &["N", "No"], &[]),
            item(1, "point P = O + N.x", &["P"], &["O", "N"]),
            item(2, "# a comment", &[], &[]),
            item(3, "point O = No", &["O"], &["No"]),
            item(4, "gravity = -g*N.y", &[], &["g", "N"]),
        ]);
        assert_eq!(
            text,
            "newtonian N\n# a comment\npoint O = No\npoint P = O + N.x\ngravity = -g*N.y\n"
        );
    }

    #[test]
    fn a_cycle_keeps_its_turn_at_the_end() {
        let text = render(vec![
            item(0, "a", &["A"], &["B"]),
            item(1, "b", &["B"], &["A"]),
            item(2, "c", &[], &[]),
        ]);
        assert_eq!(text, "c\na\nb\n");
    }
}

//! The translated statements in an order `.kane` accepts.
//!
//! AUTOLEV lets a point be declared after a position uses it, or a body's
//! mass come before its frame is oriented; `.kane` wants every name
//! defined before the line that uses it. Each statement keeps its place
//! unless it needs a name defined further down: then it waits until that
//! name is defined.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet};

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
    // How many names each item still waits for, and who waits for a name:
    // a definition wakes only its waiters, so the order costs the number
    // of uses, not the product of statements and waiting ones.
    let mut missing: Vec<usize> = vec![0; items.len()];
    let mut waiters: HashMap<&str, Vec<usize>> = HashMap::new();
    for (i, item) in items.iter().enumerate() {
        let needs: HashSet<&str> = item
            .needs
            .iter()
            .map(String::as_str)
            .filter(|n| known.contains(n) && !item.defines.iter().any(|d| d == n))
            .collect();
        missing[i] = needs.len();
        for n in needs {
            waiters.entry(n).or_default().push(i);
        }
    }
    let mut defined: HashSet<&str> = HashSet::new();
    let mut done = vec![false; items.len()];
    let mut out = String::new();
    let mut next = 0;
    // Ready items, earliest first; an item becomes ready when the last
    // name it waits for is defined, or when its turn comes and it waits
    // for none.
    let mut ready: BinaryHeap<Reverse<usize>> = BinaryHeap::new();
    loop {
        while next < items.len() && ready.is_empty() {
            if missing[next] == 0 {
                ready.push(Reverse(next));
            }
            next += 1;
        }
        // Each item is pushed once: at its turn, or when the last name it
        // waits for is defined after its turn.
        let Some(Reverse(i)) = ready.pop() else { break };
        done[i] = true;
        for l in &items[i].lines {
            out.push_str(l);
            out.push('\n');
        }
        for d in &items[i].defines {
            if defined.insert(d.as_str()) {
                for &w in waiters.get(d.as_str()).map_or(&[][..], Vec::as_slice) {
                    missing[w] -= 1;
                    // A waiter whose turn has passed goes now; one further
                    // down waits for its turn.
                    if missing[w] == 0 && w < next {
                        ready.push(Reverse(w));
                    }
                }
            }
        }
    }
    for (i, item) in items.iter().enumerate() {
        if !done[i] {
            for l in &item.lines {
                out.push_str(l);
                out.push('\n');
            }
        }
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
    fn waiters_come_out_in_their_order() {
        let text = render(vec![
            item(0, "b", &[], &["A"]),
            item(1, "c", &[], &["A"]),
            item(2, "x", &[], &[]),
            item(3, "a", &["A"], &[]),
            item(4, "d", &[], &["A"]),
        ]);
        assert_eq!(text, "x\na\nb\nc\nd\n");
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

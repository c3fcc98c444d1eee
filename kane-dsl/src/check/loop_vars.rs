//! The values of the enclosing loops' variables while a loop is unrolled.

use std::collections::HashMap;

/// Each name's values, innermost last. Loops nest up to the nesting limit
/// and a body is checked once per iteration, so a name is found by hash,
/// not by scanning every enclosing loop (a model nesting 256 loops around
/// an output statement took seconds that way).
#[derive(Debug, Default)]
pub(super) struct LoopVars {
    values: HashMap<String, Vec<i64>>,
    order: Vec<String>,
}

impl LoopVars {
    /// Enters a loop whose variable `name` has the value `value`.
    pub(super) fn push(&mut self, name: &str, value: i64) {
        self.values.entry(name.to_owned()).or_default().push(value);
        self.order.push(name.to_owned());
    }

    /// Leaves the innermost loop.
    pub(super) fn pop(&mut self) {
        let Some(name) = self.order.pop() else { return };
        if let Some(stack) = self.values.get_mut(&name) {
            stack.pop();
            if stack.is_empty() {
                self.values.remove(&name);
            }
        }
    }

    /// The innermost loop variable called `name`, if any.
    pub(super) fn get(&self, name: &str) -> Option<i64> {
        self.values.get(name).and_then(|s| s.last().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_inner_loop_shadows_an_outer_one_until_it_ends() {
        let mut v = LoopVars::default();
        v.push("i", 1);
        v.push("j", 5);
        v.push("i", 2);
        assert_eq!((v.get("i"), v.get("j"), v.get("k")), (Some(2), Some(5), None));
        v.pop();
        assert_eq!(v.get("i"), Some(1));
        v.pop();
        v.pop();
        assert_eq!((v.get("i"), v.get("j")), (None, None));
    }
}

//! The whole model's listing, as `kane eom` prints it and `build.rs`
//! writes it: its name, its constants with their defaults, and the
//! equations. The defaults are in it so that changing one changes the
//! listing, and with it the listing's snapshot.

use super::Built;
use std::fmt::Write as _;

impl Built {
    /// The listing: `model NAME`, the constants and the equations.
    pub fn listing(&self) -> String {
        let mut s = format!("model {}\n\n", self.name);
        if !self.constants.is_empty() {
            s.push_str("constants:\n");
            for k in 0..self.constants.len() {
                let decl = &self.declared.constants[k];
                let unit = decl.unit.as_ref().map_or(String::new(), |u| format!(" [{u}]"));
                let si = if self.converted(k) { " (in SI)" } else { "" };
                let value = self
                    .default_text(k)
                    .unwrap_or_else(|| "(no default: it must be set)".into());
                writeln!(s, "  {}{unit} = {value}{si}", decl.name).expect("a String takes every write");
            }
            s.push('\n');
        }
        write!(s, "{}", self.equations).expect("a String takes every write");
        s
    }

    /// Constant `k`'s default as text: a number as a decimal where it is
    /// one (`9.81`, never `981/100`), else its expression.
    pub(crate) fn default_text(&self, k: usize) -> Option<String> {
        let e = self.defaults[k]?;
        Some(
            e.as_number()
                .and_then(|n| n.as_decimal())
                .unwrap_or_else(|| e.to_string()),
        )
    }

    /// Whether constant `k` is written in a unit other than SI, so that its
    /// default (which is in SI) reads in another unit than the model's.
    pub(crate) fn converted(&self, k: usize) -> bool {
        self.declared.constants[k]
            .unit
            .as_ref()
            .is_some_and(|u| kane_dsl::units::Unit::parse(u).is_ok_and(|u| !u.is_si()))
    }
}

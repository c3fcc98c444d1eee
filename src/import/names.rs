//! AUTOLEV's names and what they stand for in `.kane`.
//!
//! AUTOLEV ignores case and `.kane` does not, so every name is looked up
//! in upper case and written as it was first declared. A body `A` is a
//! frame `A` with a mass centre `AO`, a Newtonian frame `N` has the origin
//! `NO`; in `.kane` these are `Ao` and `No`.

use std::collections::HashMap;

/// What a name is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A `constant`.
    Constant,
    /// A `coordinate`.
    Coordinate,
    /// A `speed`.
    Speed,
    /// A scalar `input`.
    Input,
    /// The Newtonian frame.
    Newtonian,
    /// A frame.
    Frame,
    /// A body: its frame has its name.
    Body,
    /// A point.
    Point,
    /// A particle: its point has its name.
    Particle,
}

impl Role {
    /// Whether the name works where a frame is wanted.
    pub fn is_frame(self) -> bool {
        matches!(self, Role::Newtonian | Role::Frame | Role::Body)
    }

    /// Whether the name works where a point is wanted.
    pub fn is_point(self) -> bool {
        matches!(self, Role::Point | Role::Particle)
    }

    /// Whether the name is a scalar.
    pub fn is_scalar(self) -> bool {
        matches!(self, Role::Constant | Role::Coordinate | Role::Speed | Role::Input)
    }
}

/// The names `.kane` gives a meaning to (and Rust has no spelling for),
/// which a translated name must not take.
const RESERVED: &[&str] = &[
    "pi", "t", "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "ln", "sqrt", "abs", "sign", "dot",
    "cross", "mag", "unit", "pos", "vel", "acc", "omega", "alpha", "dt", "self", "Self", "super", "crate", "_",
];

/// The names declared so far.
#[derive(Default)]
pub struct Names {
    by_upper: HashMap<String, (String, Role)>,
    taken: std::collections::HashSet<String>,
    /// The Newtonian frame's `.kane` name.
    pub newtonian: Option<String>,
}

impl Names {
    /// How many names are declared.
    pub fn count(&self) -> usize {
        self.by_upper.len()
    }

    /// The `.kane` name and role of an AUTOLEV name.
    pub fn get(&self, autolev: &str) -> Option<(&str, Role)> {
        self.by_upper
            .get(&autolev.to_ascii_uppercase())
            .map(|(k, r)| (k.as_str(), *r))
    }

    /// The role of an AUTOLEV name.
    pub fn role(&self, autolev: &str) -> Option<Role> {
        self.get(autolev).map(|(_, r)| r)
    }

    /// The `.kane` name of an AUTOLEV name.
    pub fn kane(&self, autolev: &str) -> Option<String> {
        self.get(autolev).map(|(k, _)| k.to_owned())
    }

    /// Declares `autolev` (as `kane`, or as written when `kane` is
    /// `None`) and returns its `.kane` name; `Err` names the earlier role
    /// of a name declared twice.
    pub fn declare(&mut self, autolev: &str, kane: Option<&str>, role: Role) -> Result<String, Role> {
        let upper = autolev.to_ascii_uppercase();
        if let Some((_, r)) = self.by_upper.get(&upper) {
            return Err(*r);
        }
        let name = self.fresh(kane.unwrap_or(autolev));
        self.by_upper.insert(upper, (name.clone(), role));
        Ok(name)
    }

    /// `want`, or `want_`, `want__`, ... : the first spelling that is
    /// neither reserved nor taken. Names the translation makes up
    /// (multipliers, outputs, speeds for `Q''`) come from here too.
    pub fn fresh(&mut self, want: &str) -> String {
        let mut name = want.to_owned();
        while RESERVED.contains(&name.as_str()) || self.taken.contains(&name.to_ascii_uppercase()) {
            name.push('_');
        }
        self.taken.insert(name.to_ascii_uppercase());
        name
    }

    /// Splits `rest` (as `O_AO` of `P_O_AO>`) at the `_` where both sides
    /// are declared names of the wanted kinds; names may hold `_`
    /// themselves, so every split is tried.
    pub fn split(&self, rest: &str, first: fn(Role) -> bool, second: fn(Role) -> bool) -> Option<(String, String)> {
        rest.match_indices('_').find_map(|(i, _)| {
            let (a, b) = (&rest[..i], &rest[i + 1..]);
            let ok = self.role(a).is_some_and(first) && self.role(b).is_some_and(second);
            ok.then(|| (a.to_owned(), b.to_owned()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookups_ignore_case_and_keep_the_declared_spelling() {
        let mut n = Names::default();
        assert_eq!(n.declare("Theta", None, Role::Coordinate), Ok("Theta".into()));
        assert_eq!(n.kane("THETA").as_deref(), Some("Theta"));
        assert_eq!(n.declare("theta", None, Role::Speed), Err(Role::Coordinate));
    }

    #[test]
    fn reserved_and_taken_names_get_an_underscore() {
        let mut n = Names::default();
        assert_eq!(n.declare("alpha", None, Role::Speed), Ok("alpha_".into()));
        assert_eq!(n.declare("Q1_rate", None, Role::Speed), Ok("Q1_rate".into()));
        assert_eq!(n.fresh("Q1_RATE"), "Q1_RATE_");
    }

    #[test]
    fn splits_try_every_underscore() {
        let mut n = Names::default();
        n.declare("P_1", None, Role::Point).expect("new");
        n.declare("BO", Some("Bo"), Role::Point).expect("new");
        n.declare("N", None, Role::Newtonian).expect("new");
        assert_eq!(
            n.split("P_1_BO", Role::is_point, Role::is_point),
            Some(("P_1".into(), "BO".into()))
        );
        assert_eq!(
            n.split("BO_N", Role::is_point, Role::is_frame),
            Some(("BO".into(), "N".into()))
        );
        assert_eq!(n.split("BO_P_1", Role::is_point, Role::is_frame), None);
    }
}

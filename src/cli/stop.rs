//! `--stop-when NAME<VALUE` and `NAME>VALUE`: a quantity of the model
//! crossing a value, as the runtime's stop events take it (a function
//! that becomes non-negative).

use super::Failure;

/// What a condition watches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quantity {
    /// Component `i` of the state `(q, u)`.
    State(usize),
    /// Multiplier `k`.
    Multiplier(usize),
    /// Output value `j` (a scalar output).
    Output(usize),
}

/// One `--stop-when` condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// As written, for the summary's `stopped_by`.
    pub text: String,
    /// What it watches.
    pub quantity: Quantity,
    /// `+1` for `>`, `-1` for `<`.
    pub sign: f64,
    /// The value crossed.
    pub value: f64,
}

impl Condition {
    /// The event function: non-negative once the condition holds.
    pub fn g(&self, x: f64) -> f64 {
        self.sign * (x - self.value)
    }
}

/// The names a condition may watch, each with its quantity.
pub struct Watchable<'a> {
    /// `(name, quantity)` pairs.
    pub names: Vec<(&'a str, Quantity)>,
}

impl Watchable<'_> {
    /// Parses `text`.
    pub fn parse(&self, text: &str) -> Result<Condition, Failure> {
        let (at, sign) = match (text.find('<'), text.find('>')) {
            (Some(i), None) => (i, -1.0),
            (None, Some(i)) => (i, 1.0),
            _ => {
                return Err(Failure::Usage(format!(
                    "`--stop-when {text}`: expected NAME<VALUE or NAME>VALUE"
                )));
            }
        };
        let (name, value) = (text[..at].trim(), text[at + 1..].trim());
        let value: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| Failure::Usage(format!("`--stop-when {text}`: `{value}` is not a finite number")))?;
        let quantity = self
            .names
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, q)| *q)
            .ok_or_else(|| {
                let known: Vec<&str> = self.names.iter().map(|(n, _)| *n).collect();
                Failure::Usage(format!(
                    "`--stop-when {text}`: `{name}` is not a coordinate, speed, multiplier or scalar output; \
                     the names are {}",
                    known.join(", ")
                ))
            })?;
        Ok(Condition {
            text: text.trim().to_owned(),
            quantity,
            sign,
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Watchable<'static> {
        Watchable {
            names: vec![("q", Quantity::State(0)), ("normal", Quantity::Multiplier(0))],
        }
    }

    #[test]
    fn a_condition_fires_on_its_side_of_the_value() {
        let below = names().parse("q < -0.5").expect("parses");
        assert_eq!(
            (below.quantity, below.value, below.text.as_str()),
            (Quantity::State(0), -0.5, "q < -0.5")
        );
        assert!(below.g(-0.4) < 0.0 && below.g(-0.6) > 0.0);
        let above = names().parse("normal>0").expect("parses");
        assert_eq!(above.quantity, Quantity::Multiplier(0));
        assert!(above.g(-1.0) < 0.0 && above.g(1.0) > 0.0);
    }

    #[test]
    fn bad_conditions_say_what_is_wrong() {
        let msg = |t: &str| match names().parse(t) {
            Err(Failure::Usage(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(msg("q=1").contains("expected NAME<VALUE"));
        assert!(msg("q<1>2").contains("expected NAME<VALUE"));
        assert!(msg("q<x").contains("`x` is not a finite number"));
        assert!(msg("q<inf").contains("not a finite number"));
        assert!(msg("p>1").contains("the names are q, normal"));
    }
}

//! Units: what a `[unit]` annotation means in SI, as a factor and a
//! dimension in mass, length and time. Angles are dimensionless (radians
//! are 1, degrees π/180), as in SI.

/// Powers of mass, length and time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i32; 3]);

impl Dim {
    /// A pure number (or an angle).
    pub const NONE: Dim = Dim([0, 0, 0]);
    /// Mass.
    pub const MASS: Dim = Dim([1, 0, 0]);
    /// Length.
    pub const LENGTH: Dim = Dim([0, 1, 0]);
    /// Time.
    pub const TIME: Dim = Dim([0, 0, 1]);
    /// Force, `kg m/s^2`.
    pub const FORCE: Dim = Dim([1, 1, -2]);
    /// Torque, `N m`.
    pub const TORQUE: Dim = Dim([1, 2, -2]);

    /// `self * o`.
    pub fn times(self, o: Dim) -> Dim {
        Dim([0, 1, 2].map(|k| self.0[k] + o.0[k]))
    }

    /// `self / o`.
    pub fn over(self, o: Dim) -> Dim {
        self.times(o.pow(-1))
    }

    /// `self ^ n`.
    pub fn pow(self, n: i32) -> Dim {
        Dim(self.0.map(|x| x * n))
    }

    /// `self ^ (1/n)`, if every power divides.
    pub fn root(self, n: i32) -> Option<Dim> {
        self.0.iter().all(|x| x % n == 0).then(|| Dim(self.0.map(|x| x / n)))
    }
}

impl std::fmt::Display for Dim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if *self == Dim::NONE {
            return write!(f, "no dimension");
        }
        let mut parts = Vec::new();
        for (name, p) in ["kg", "m", "s"].iter().zip(self.0) {
            match p {
                0 => {}
                1 => parts.push(name.to_string()),
                p => parts.push(format!("{name}^{p}")),
            }
        }
        write!(f, "{}", parts.join(" "))
    }
}

/// A unit: its value in SI units, `num / den * π^pi`, and its dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unit {
    /// Numerator of the rational factor.
    pub num: i128,
    /// Denominator of the rational factor.
    pub den: i128,
    /// Power of π in the factor (degrees have π/180).
    pub pi: i32,
    /// Dimension.
    pub dim: Dim,
}

/// The units known by name: `(name, num, den, pi, dimension)`.
const UNITS: &[(&str, i128, i128, i32, Dim)] = &[
    ("1", 1, 1, 0, Dim::NONE),
    ("rad", 1, 1, 0, Dim::NONE),
    ("deg", 1, 180, 1, Dim::NONE),
    ("rev", 2, 1, 1, Dim::NONE),
    ("m", 1, 1, 0, Dim::LENGTH),
    ("km", 1000, 1, 0, Dim::LENGTH),
    ("cm", 1, 100, 0, Dim::LENGTH),
    ("mm", 1, 1000, 0, Dim::LENGTH),
    ("kg", 1, 1, 0, Dim::MASS),
    ("g", 1, 1000, 0, Dim::MASS),
    ("s", 1, 1, 0, Dim::TIME),
    ("ms", 1, 1000, 0, Dim::TIME),
    ("min", 60, 1, 0, Dim::TIME),
    ("h", 3600, 1, 0, Dim::TIME),
    ("Hz", 1, 1, 0, Dim([0, 0, -1])),
    ("N", 1, 1, 0, Dim::FORCE),
    ("kN", 1000, 1, 0, Dim::FORCE),
    ("J", 1, 1, 0, Dim([1, 2, -2])),
    ("W", 1, 1, 0, Dim([1, 2, -3])),
    ("Pa", 1, 1, 0, Dim([1, -1, -2])),
    ("MPa", 1_000_000, 1, 0, Dim([1, -1, -2])),
];

/// The names of the known units, for messages.
pub fn known() -> String {
    UNITS
        .iter()
        .map(|u| u.0)
        .filter(|n| *n != "1")
        .collect::<Vec<_>>()
        .join(" ")
}

fn gcd(a: i128, b: i128) -> i128 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

impl Unit {
    const ONE: Unit = Unit {
        num: 1,
        den: 1,
        pi: 0,
        dim: Dim::NONE,
    };

    /// Whether converting to SI changes nothing.
    pub fn is_si(&self) -> bool {
        self.num == self.den && self.pi == 0
    }

    fn times(self, o: Unit) -> Option<Unit> {
        let (num, den) = (self.num.checked_mul(o.num)?, self.den.checked_mul(o.den)?);
        let g = gcd(num, den).max(1);
        Some(Unit {
            num: num / g,
            den: den / g,
            pi: self.pi + o.pi,
            dim: self.dim.times(o.dim),
        })
    }

    fn pow(self, n: i32) -> Option<Unit> {
        let mut out = Unit::ONE;
        let base = if n < 0 {
            Unit {
                num: self.den,
                den: self.num,
                pi: -self.pi,
                dim: self.dim.pow(-1),
            }
        } else {
            self
        };
        for _ in 0..n.unsigned_abs() {
            out = out.times(base)?;
        }
        Some(out)
    }

    /// Parses a unit as the parser keeps it (`kg m^2/s`, `N*m`, `1/s`,
    /// `m/s^2`): factors separated by spaces or `*`, each a known name or
    /// `1` with an optional integer power, and at most one `/` after which
    /// every factor divides. The error names what is not understood.
    pub fn parse(text: &str) -> Result<Unit, String> {
        let mut out = Unit::ONE;
        let (top, bottom) = match text.split_once('/') {
            Some((a, b)) => (a, Some(b)),
            None => (text, None),
        };
        for (part, sign) in [(top, 1), (bottom.unwrap_or(""), -1)] {
            if part.contains('/') {
                return Err(format!("`{text}` has more than one `/`"));
            }
            for factor in part.split([' ', '*']).filter(|f| !f.is_empty()) {
                let (name, power) = match factor.split_once('^') {
                    Some((n, p)) => (
                        n,
                        p.parse::<i32>()
                            .ok()
                            .filter(|p| p.abs() <= 12)
                            .ok_or_else(|| format!("the power `{p}` of `{n}` is not a small whole number"))?,
                    ),
                    None => (factor, 1),
                };
                let Some(&(_, num, den, pi, dim)) = UNITS.iter().find(|u| u.0 == name) else {
                    return Err(format!("`{name}` is not a unit `kane` knows"));
                };
                let u = Unit { num, den, pi, dim }
                    .pow(power * sign)
                    .ok_or_else(|| format!("`{text}` is too large a factor"))?;
                out = out.times(u).ok_or_else(|| format!("`{text}` is too large a factor"))?;
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_parse_to_factors_and_dimensions() {
        let u = Unit::parse("kg m^2").expect("parses");
        assert_eq!((u.num, u.den, u.pi, u.dim), (1, 1, 0, Dim([1, 2, 0])));
        let u = Unit::parse("mm/s^2").expect("parses");
        assert_eq!((u.num, u.den, u.dim), (1, 1000, Dim([0, 1, -2])));
        let u = Unit::parse("deg/s").expect("parses");
        assert_eq!((u.num, u.den, u.pi, u.dim), (1, 180, 1, Dim([0, 0, -1])));
        assert_eq!(Unit::parse("N*m").expect("parses").dim, Dim::TORQUE);
        assert_eq!(Unit::parse("g cm^2").expect("parses").den, 10_000_000);
        assert_eq!(Unit::parse("1/s").expect("parses").dim, Dim([0, 0, -1]));
        assert!(Unit::parse("furlong").unwrap_err().contains("furlong"));
        assert!(Unit::parse("m/s/s").is_err());
    }
}

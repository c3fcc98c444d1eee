//! Numeric coefficients: exact rationals while they fit in `i64`, reals after.

use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};

/// A numeric constant inside an expression.
///
/// Rationals stay exact (so `3/10 + 0` prints as `3/10`, never
/// `0.30000000000000004`); an operation that would overflow `i64`, or that
/// involves a real, yields a real.
#[derive(Clone, Copy, Debug)]
pub enum Number {
    /// `num / den`, reduced, `den > 0`.
    Rational(i64, i64),
    /// A floating-point value (never NaN: constructors map NaN to a real NaN
    /// only through explicit [`Number::real`], which callers avoid).
    Real(f64),
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Number {
    /// Zero.
    pub const ZERO: Number = Number::Rational(0, 1);
    /// One.
    pub const ONE: Number = Number::Rational(1, 1);
    /// Minus one.
    pub const MINUS_ONE: Number = Number::Rational(-1, 1);

    /// An integer.
    pub fn int(n: i64) -> Number {
        Number::Rational(n, 1)
    }

    /// The exact rational `num / den`; `den` must be non-zero, or the result
    /// is a real infinity or NaN.
    pub fn rational(num: i64, den: i64) -> Number {
        Self::from_i128(num as i128, den as i128)
    }

    /// A real; integral values become exact integers so that `2.0 * x`
    /// and `2 * x` are one expression.
    pub fn real(x: f64) -> Number {
        if x.fract() == 0.0 && x.abs() < 9.0e15 {
            Number::Rational(x as i64, 1)
        } else {
            Number::Real(x)
        }
    }

    /// Parses a decimal literal (`12`, `0.3`, `1.5e-3`) exactly when it can.
    pub fn parse_decimal(text: &str) -> Option<Number> {
        let (mantissa, exp) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        let digits = format!("{int_part}{frac_part}");
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let scale = exp - frac_part.len() as i32;
        let exact = digits.parse::<i128>().ok().and_then(|n| {
            if scale >= 0 {
                10i128
                    .checked_pow(scale as u32)
                    .and_then(|p| n.checked_mul(p))
                    .map(|n| (n, 1))
            } else {
                10i128.checked_pow((-scale) as u32).map(|p| (n, p))
            }
        });
        match exact {
            Some((n, d)) => Some(Self::from_i128(n, d)),
            None => text.parse::<f64>().ok().map(Number::Real),
        }
    }

    fn from_i128(num: i128, den: i128) -> Number {
        if den == 0 {
            return Number::Real(num as f64 / 0.0);
        }
        let g = gcd(num, den).max(1);
        let (mut n, mut d) = (num / g, den / g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        match (i64::try_from(n), i64::try_from(d)) {
            (Ok(n), Ok(d)) => Number::Rational(n, d),
            _ => Number::Real(n as f64 / d as f64),
        }
    }

    /// The value as `f64`.
    pub fn to_f64(self) -> f64 {
        match self {
            Number::Rational(n, d) => n as f64 / d as f64,
            Number::Real(x) => x,
        }
    }

    /// True for exact zero or real zero.
    pub fn is_zero(self) -> bool {
        self.to_f64() == 0.0
    }

    /// True for exactly one.
    pub fn is_one(self) -> bool {
        matches!(self, Number::Rational(1, 1))
    }

    /// True if negative.
    pub fn is_negative(self) -> bool {
        self.to_f64() < 0.0
    }

    /// The integer value, if this is an exact integer.
    pub fn as_integer(self) -> Option<i64> {
        match self {
            Number::Rational(n, 1) => Some(n),
            _ => None,
        }
    }

    fn plus(self, other: Number) -> Number {
        match (self, other) {
            (Number::Rational(a, b), Number::Rational(c, d)) => {
                let (a, b, c, d) = (a as i128, b as i128, c as i128, d as i128);
                Self::from_i128(a * d + c * b, b * d)
            }
            _ => Number::real(self.to_f64() + other.to_f64()),
        }
    }

    fn times(self, other: Number) -> Number {
        match (self, other) {
            (Number::Rational(a, b), Number::Rational(c, d)) => {
                Self::from_i128(a as i128 * c as i128, b as i128 * d as i128)
            }
            _ => Number::real(self.to_f64() * other.to_f64()),
        }
    }

    /// `1 / self` (a real infinity for zero).
    pub fn recip(self) -> Number {
        match self {
            Number::Rational(n, d) => Self::from_i128(d as i128, n as i128),
            Number::Real(x) => Number::real(1.0 / x),
        }
    }

    /// `self ^ n` for an integer `n`, exact when it fits.
    pub fn powi(self, n: i64) -> Number {
        match self {
            Number::Rational(a, b) => {
                let e = n.unsigned_abs();
                let exact = u32::try_from(e).ok().and_then(|e| {
                    let p = (a as i128).checked_pow(e)?;
                    let q = (b as i128).checked_pow(e)?;
                    Some((p, q))
                });
                match exact {
                    Some((p, q)) if n >= 0 => Self::from_i128(p, q),
                    Some((p, q)) => Self::from_i128(q, p),
                    None => Number::real((a as f64 / b as f64).powf(n as f64)),
                }
            }
            Number::Real(x) => Number::real(x.powi(n as i32)),
        }
    }

    /// The exact `k`-th root of a non-negative rational when it is rational.
    pub fn exact_root(self, k: u32) -> Option<Number> {
        fn iroot(x: i64, k: u32) -> Option<i64> {
            if x < 0 {
                return None;
            }
            let r = (x as f64).powf(1.0 / k as f64).round() as i64;
            (r.max(0) - 1..=r + 1).find(|&c| c >= 0 && (c as i128).checked_pow(k) == Some(x as i128))
        }
        match self {
            Number::Rational(n, d) => Some(Number::Rational(iroot(n, k)?, iroot(d, k)?)),
            Number::Real(_) => None,
        }
    }

    fn key(self) -> (u8, i64, i64, u64) {
        match self {
            Number::Rational(n, d) => (0, n, d, 0),
            Number::Real(x) => (1, 0, 0, if x == 0.0 { 0 } else { x.to_bits() }),
        }
    }
}

impl std::ops::Add for Number {
    type Output = Number;
    fn add(self, other: Number) -> Number {
        self.plus(other)
    }
}

impl std::ops::Mul for Number {
    type Output = Number;
    fn mul(self, other: Number) -> Number {
        self.times(other)
    }
}

impl std::ops::Neg for Number {
    type Output = Number;
    fn neg(self) -> Number {
        self.times(Number::MINUS_ONE)
    }
}

impl PartialEq for Number {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for Number {}

impl Hash for Number {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}

impl PartialOrd for Number {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Number {
    fn cmp(&self, other: &Self) -> Ordering {
        self.to_f64()
            .total_cmp(&other.to_f64())
            .then_with(|| self.key().cmp(&other.key()))
    }
}

impl Number {
    /// The number as a decimal literal (`9.81`) when it has a finite one:
    /// a rational whose denominator has no prime factors but 2 and 5, as
    /// every decimal a model writes has.
    pub fn as_decimal(self) -> Option<String> {
        let Number::Rational(n, d) = self else {
            return None;
        };
        let mut rest = d;
        let (mut twos, mut fives) = (0u32, 0u32);
        while rest % 2 == 0 {
            rest /= 2;
            twos += 1;
        }
        while rest % 5 == 0 {
            rest /= 5;
            fives += 1;
        }
        if rest != 1 {
            return None;
        }
        let places = twos.max(fives);
        // n / d = n * (10^places / d) / 10^places, exactly.
        let scale = 10i128.checked_pow(places)? / d as i128;
        let digits = (n as i128).checked_mul(scale)?;
        if places == 0 {
            return Some(digits.to_string());
        }
        let sign = if digits < 0 { "-" } else { "" };
        let magnitude = digits.unsigned_abs().to_string();
        let width = places as usize + 1;
        let padded = format!("{magnitude:0>width$}");
        let (whole, fraction) = padded.split_at(padded.len() - places as usize);
        Some(format!("{sign}{whole}.{fraction}"))
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Number::Rational(n, 1) => write!(f, "{n}"),
            Number::Rational(n, d) => write!(f, "{n}/{d}"),
            Number::Real(x) => write!(f, "{x:?}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_exact() {
        assert_eq!(Number::parse_decimal("0.3"), Some(Number::rational(3, 10)));
        assert_eq!(Number::parse_decimal("1.5e-3"), Some(Number::rational(3, 2000)));
        assert_eq!(Number::parse_decimal("12e2"), Some(Number::int(1200)));
        assert_eq!(Number::parse_decimal("."), None);
        let sum = Number::parse_decimal("0.1").unwrap() + Number::parse_decimal("0.2").unwrap();
        assert_eq!(sum, Number::rational(3, 10));
        assert_eq!(sum.to_string(), "3/10");
    }

    #[test]
    fn decimals_print_as_written() {
        for text in ["9.81", "0.3", "-0.0045", "12", "1.5e-3", "0.125", "-2.5"] {
            let n = Number::parse_decimal(text.trim_start_matches('-')).unwrap();
            let n = if text.starts_with('-') { -n } else { n };
            let back: f64 = n.as_decimal().expect("a finite decimal").parse().unwrap();
            assert_eq!(back, text.parse::<f64>().unwrap(), "{text}");
        }
        assert_eq!(Number::rational(981, 100).as_decimal().as_deref(), Some("9.81"));
        assert_eq!(Number::rational(-9, 2000).as_decimal().as_deref(), Some("-0.0045"));
        assert_eq!(Number::rational(1, 3).as_decimal(), None);
        assert_eq!(Number::real(0.1).as_decimal(), None);
    }

    #[test]
    fn overflow_falls_back_to_real() {
        let big = Number::int(i64::MAX);
        let x = big * big;
        assert!(matches!(x, Number::Real(_)));
        assert!((x.to_f64() / (i64::MAX as f64).powi(2) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn powers_and_roots() {
        assert_eq!(Number::rational(2, 3).powi(-2), Number::rational(9, 4));
        assert_eq!(Number::rational(9, 4).exact_root(2), Some(Number::rational(3, 2)));
        assert_eq!(Number::int(2).exact_root(2), None);
    }
}

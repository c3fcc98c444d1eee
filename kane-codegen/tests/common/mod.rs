//! Small helpers shared by the mechanics tests.
#![allow(dead_code)]

use kane_codegen::{Expr, SymKind, Symbol};

/// A constant symbol and its expression.
pub fn constant(name: &str) -> (Symbol, Expr) {
    let s = Symbol::new(name, SymKind::Constant);
    (s, Expr::sym(s))
}

/// A coordinate and its expression.
pub fn coordinate(name: &str) -> (Symbol, Expr) {
    let s = Symbol::new(name, SymKind::Coordinate);
    (s, Expr::sym(s))
}

/// A speed and its expression.
pub fn speed(name: &str) -> (Symbol, Expr) {
    let s = Symbol::new(name, SymKind::Speed);
    (s, Expr::sym(s))
}

/// The unit coordinate axes as expression triples.
pub fn axis(i: usize) -> [Expr; 3] {
    kane_codegen::mech::rotation::unit_axis(i)
}

/// A deterministic pseudo-random stream in [-1, 1) (SplitMix64).
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Asserts `|a - b| <= tol * max(1, |b|)`.
pub fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * b.abs().max(1.0),
        "{what}: {a} vs {b} (diff {:e})",
        (a - b).abs()
    );
}

pub mod models;

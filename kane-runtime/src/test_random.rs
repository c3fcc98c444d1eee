//! Reproducible test matrices: entries uniform on [-1, 1) from a linear
//! congruential sequence, random enough to need pivoting and the same on
//! every machine.

/// The sequence from `seed`.
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

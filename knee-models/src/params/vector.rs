//! Fixed-length arrays of numbers read exactly: serde fills a `[f64; 3]`
//! from the first three elements of a TOML array and ignores a fourth, so
//! `com = [0.1, 0.2, 0.3, 0.4]` loaded as if the last were not there.

use serde::Deserialize;
use serde::de::{Deserializer, Error};

/// `[f64; N]` from an array of exactly `N` numbers.
pub fn exact<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    let found = v.len();
    v.try_into()
        .map_err(|_| D::Error::invalid_length(found, &format!("an array of {N} numbers").as_str()))
}

/// As [`exact`], for an optional array.
pub fn exact_option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    #[derive(Deserialize)]
    struct Exact<const N: usize>(#[serde(deserialize_with = "exact")] [f64; N]);
    Ok(Option::<Exact<N>>::deserialize(d)?.map(|e| e.0))
}

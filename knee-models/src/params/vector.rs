//! Fixed-length arrays of numbers read exactly: serde fills a `[f64; 3]`
//! from the first three elements of a TOML array and ignores a fourth, so
//! `com = [0.1, 0.2, 0.3, 0.4]` loaded as if the last were not there.
//!
//! Each function here is a `deserialize_with` for one container of such
//! arrays; all of them read through [`Exact`].

use std::collections::BTreeMap;

use serde::Deserialize;
use serde::de::{Deserializer, Error};

/// `[f64; N]` read from an array of exactly `N` numbers.
struct Exact<const N: usize>([f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Exact<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        let found = v.len();
        v.try_into()
            .map(Exact)
            .map_err(|_| D::Error::invalid_length(found, &format!("an array of {N} numbers").as_str()))
    }
}

/// `[f64; N]` from an array of exactly `N` numbers.
pub fn exact<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    Ok(Exact::<N>::deserialize(d)?.0)
}

/// As [`exact`], for an optional array.
pub fn exact_option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<[f64; N]>, D::Error> {
    Ok(Option::<Exact<N>>::deserialize(d)?.map(|e| e.0))
}

/// As [`exact`], for each array of an optional list (a spline's points).
pub fn exact_list_option<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    Ok(Option::<Vec<Exact<N>>>::deserialize(d)?.map(|v| v.into_iter().map(|e| e.0).collect()))
}

/// As [`exact`], for each value of a table (a body's named inertias).
pub fn exact_map<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<BTreeMap<String, [f64; N]>, D::Error> {
    Ok(BTreeMap::<String, Exact<N>>::deserialize(d)?
        .into_iter()
        .map(|(k, e)| (k, e.0))
        .collect())
}

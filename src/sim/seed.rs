//! The JSON form of a 64-bit seed: a number when JavaScript holds it exactly
//! (`≤ 2^53 − 1`, e.g. every preset's seed), otherwise its decimal digits as a string, so
//! that a seed survives `JSON.parse` and the wasm boundary unchanged. Both forms are read.
//! Used with `#[serde(with = "crate::sim::seed")]` on `u64` seed fields.

use serde::de::{self, Visitor};
use serde::{Deserializer, Serializer};

/// Largest integer a JavaScript number holds exactly, `2^53 − 1`.
pub const MAX_EXACT: u64 = (1 << 53) - 1;

/// Writes `seed` as a number up to [`MAX_EXACT`], else as a decimal string.
///
/// # Errors
/// What the serializer reports.
pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
    if *seed <= MAX_EXACT {
        s.serialize_u64(*seed)
    } else {
        s.collect_str(seed)
    }
}

/// Reads a seed written as a whole number in `0..2^64` or as its decimal digits.
///
/// # Errors
/// A negative, fractional or too large number, or a string that is not a `u64`.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    d.deserialize_any(SeedVisitor)
}

struct SeedVisitor;

impl Visitor<'_> for SeedVisitor {
    type Value = u64;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a seed: a whole number in 0..2^64 or its decimal digits as a string")
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
        u64::try_from(v).map_err(|_| E::custom(format!("seed {v} is negative")))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<u64, E> {
        // only numbers that are exactly the integer they show
        if v >= 0.0 && v.fract() == 0.0 && v <= MAX_EXACT as f64 {
            Ok(v as u64)
        } else {
            Err(E::custom(format!(
                "seed {v} is not a whole number in 0..=2^53-1 (write larger seeds as a string)"
            )))
        }
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
        v.parse()
            .map_err(|_| E::custom(format!("seed '{v}' is not a whole number in 0..2^64")))
    }
}

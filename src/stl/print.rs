//! Printer (SKELETON): `Display` for [`Formula`] such that `parse(print(f)) == f`.
use super::ast::Formula;
use std::fmt;

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self)
    }
}

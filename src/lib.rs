//! # riskstl
//!
//! Control design under risk-based Signal Temporal Logic (Safaoui et al.,
//! "Control Design for Risk-Based Signal Temporal Logic Specifications").
//!
//! (Crate docs and the end-to-end doctest are written once the pipeline is complete.)
#![warn(missing_docs)]

pub mod error;
pub mod milp;
pub mod mpc;
pub mod plot;
pub mod risk;
pub mod scenario;
pub mod sim;
pub mod stl;
pub mod system;
#[cfg(feature = "wasm")]
pub mod wasm;

pub use error::{Error, Result};

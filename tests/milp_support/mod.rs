//! Test and benchmark fixtures for the MILP layer (not part of the library's API):
//! a synthetic avoid/reach MILP ([`synthetic::avoid_reach`]), the paper's first MPC
//! step built with the public encoder ([`paper::paper_first_step`]) and the first step
//! of an STL planning suite instance ([`suite::first_step_of`]).
//!
//! Tests include it with `mod milp_support;`, benches with
//! `#[path = "../tests/milp_support/mod.rs"] mod milp_support;`.
#![allow(dead_code)]

pub mod paper;
pub mod suite;
pub mod synthetic;

//! # riskstl
//!
//! Control design under **risk-based Signal Temporal Logic**, after Safaoui, Lindemann,
//! Dimarogonas, Shames and Summers, *Control Design for Risk-Based Signal Temporal Logic
//! Specifications* (`../shared/paper/risk-based-stl-control.tex`).
//!
//! ## The maths in a paragraph
//!
//! A stochastic linear system `X_{t+1} = A_t X_t + B_t u_t + W_t` (eq. dts_lin_sys) must
//! satisfy an STL formula φ with bounded risk: `R((Ξ, 0) ⊭ φ) ≤ δ`, where the risk of
//! violation is defined recursively (Definition 1) from a risk measure ρ applied to the
//! affine predicate functions `α(X_t) = aᵀX_t + b` only. Theorem 1 pushes the bound down to
//! atomic constraints `ρ(−α(X_t)) ≤ δ` (for π) and `ρ(α(X_t)) ≤ δ` (for ¬π) joined by the
//! formula's own and/or structure over time. Writing `X_t = x̄_t + L_{t−1}(W − W̄)` (eq.
//! X_reform, x_det_sys) and using translation invariance turns each into a *tightened
//! deterministic predicate* on the mean trajectory (Definition 2); for the distributionally
//! robust VaR over the mean–covariance ambiguity set the margin is
//! `Δ‖Σ^{1/2} L_{t−1}ᵀ a‖₂`, `Δ = √((1−δ)/δ)` (Lemma 1). The tightened formula is then an
//! ordinary deterministic STL constraint, encoded as a mixed-integer linear program and
//! solved by our branch and bound (a warm-started dual simplex for the node LPs, Clarabel
//! for quadratic costs and as fallback) inside a receding-horizon MPC loop
//! (eq. mpc_prob), and checked by closed-loop Monte Carlo.
//!
//! ## Pipeline
//!
//! [`stl`] (text → [`stl::Spec`], NNF, `len(φ)`, robustness) → [`risk`] (measures,
//! Definition 1, Theorem 1, tightening) → [`system`] (dynamics, G/H/L, covariances,
//! disturbances) → [`milp`] (encoding, branch and bound, MPS) → [`mpc`] → [`sim`]
//! (closed loop, Monte Carlo, statistics) → [`scenario`] (JSON problems, presets) →
//! [`plot`] (SVG). The `riskstl` binary and the `wasm` facade are thin front ends.
//!
//! ## End to end
//!
//! A 1-D single integrator with Gaussian noise must reach `x ≥ 1` within 2 steps and stay
//! below 3 with risk at most δ = 0.2, spending as little input as possible:
//!
//! ```
//! use nalgebra::{DMatrix, DVector};
//! use riskstl::milp::encode::{encode, EncodeSettings, HorizonProblem, StlCost};
//! use riskstl::milp::{BranchAndBound, MilpSolver, SolveStatus};
//! use riskstl::risk::{tighten, TighteningSettings};
//! use riskstl::stl::{parse, robustness, ParseOptions, Trace};
//! use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
//!
//! let opts = ParseOptions { variables: Some(vec!["x".into()]), ..Default::default() };
//! let spec = parse("F[0,2] x >= 1 & G[0,2] x <= 3", &opts).unwrap();
//! let phi = spec.formula.nnf();
//! assert_eq!(phi.horizon(), 2); // len(φ)
//!
//! let sys = LinearSystem::new(
//!     vec!["x".into()], vec!["u".into()],
//!     DMatrix::from_element(1, 1, 1.0), DMatrix::from_element(1, 1, 1.0), 1.0,
//! ).unwrap()
//! .with_state_bounds(vec![(-10.0, 10.0)]).unwrap()
//! .with_input_bounds(vec![(-2.0, 2.0)]).unwrap();
//! let noise = Disturbance::new(
//!     DVector::zeros(1), DMatrix::from_element(1, 1, 0.01), NoiseModel::Gaussian,
//! ).unwrap();
//!
//! // Lemma 1: after k steps σ = 0.1·√k and Δ = √(0.8/0.2) = 2.
//! let settings = TighteningSettings { default_delta: 0.2, ..Default::default() };
//! let tight = tighten(&phi, &sys, &noise, &settings, 0).unwrap();
//! let m2 = tight.margins.iter().find(|m| m.step == 2).unwrap().margin;
//! assert!((m2 - 2.0 * 0.1 * 2f64.sqrt()).abs() < 1e-12);
//!
//! // Encode the tightened formula from x0 = 0 and minimise Σ|u|.
//! let past = vec![vec![0.0]];
//! let problem = HorizonProblem {
//!     formula: &tight.formula, system: &sys, past: &past, horizon: 2, offset: None,
//! };
//! let cost = StlCost { input_l1: 1.0, ..Default::default() };
//! let milp = encode(&problem, &cost, &EncodeSettings::default()).unwrap();
//! let sol = BranchAndBound::default().solve(&milp.problem, None).unwrap();
//! assert_eq!(sol.status, SolveStatus::Optimal);
//!
//! // Reaching x ≥ 1 + m_k at step k costs 1 + m_k; the cheapest is step 1 (m_1 = 0.2).
//! let x = sol.x.unwrap();
//! assert!((sol.objective.unwrap() - 1.2).abs() < 1e-5);
//! // The plan satisfies the tightened formula on the mean trajectory.
//! let states = milp.states(&x);
//! let trace = Trace::from_rows(vec!["x".into()], &states).unwrap();
//! assert!(robustness(&tight.formula, &trace, 0).unwrap() >= -1e-6);
//! ```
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

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

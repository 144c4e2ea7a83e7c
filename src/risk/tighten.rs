//! Risk-tightened predicates (SKELETON).
use super::measures::RiskError;
use crate::stl::Formula;
use crate::system::{Disturbance, LinearSystem};
use serde::{Deserialize, Serialize};

/// How margins are computed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TighteningMethod {
    /// Lemma 1: Δ‖Σ^{1/2} L^T a‖ with Δ = √((1−δ)/δ).
    #[default]
    DrVar,
    /// Gaussian chance constraint Φ⁻¹(1−δ)·σ.
    GaussVar,
    /// Gaussian CVaR margin.
    GaussCvar,
    /// Empirical quantile from sampled disturbances.
    Empirical,
}

/// Tightening settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TighteningSettings {
    /// Method.
    pub method: TighteningMethod,
    /// δ for predicates without their own bound.
    pub default_delta: f64,
    /// Stop growing the margin after this many prediction steps (the paper: 1 s).
    pub saturate_after_steps: Option<usize>,
    /// Seed and sample count for the empirical method.
    pub seed: u64,
    /// Samples for the empirical method.
    pub samples: usize,
}

impl Default for TighteningSettings {
    fn default() -> Self {
        TighteningSettings {
            method: TighteningMethod::DrVar,
            default_delta: 0.1,
            saturate_after_steps: None,
            seed: 0,
            samples: 10_000,
        }
    }
}

/// The margin of one predicate at one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MarginEntry {
    /// The predicate as written (its text).
    pub predicate: String,
    /// Absolute step.
    pub step: usize,
    /// Margin.
    pub margin: f64,
}

/// A tightened formula on the mean trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tightened {
    /// Deterministic formula with margins on every predicate (no `NotPred` left).
    pub formula: Formula,
    /// All margins.
    pub margins: Vec<MarginEntry>,
}

/// Tighten an NNF formula for the system started at the known state of step `t0`: the
/// margin at absolute step τ depends on the prediction-error covariance of τ − t0 steps.
///
/// # Errors
/// [`RiskError`] for δ outside (0, 1) or invalid settings.
pub fn tighten(
    _formula: &Formula,
    _system: &LinearSystem,
    _disturbance: &Disturbance,
    _settings: &TighteningSettings,
    _t0: usize,
) -> Result<Tightened, RiskError> {
    todo!("tighten")
}

//! Risk measures (SKELETON).
use serde::{Deserialize, Serialize};

/// Errors of the risk layer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RiskError {
    /// δ outside its allowed range.
    #[error("risk bound delta = {0} is outside (0, 1)")]
    Delta(f64),
    /// Anything else invalid.
    #[error("{0}")]
    Invalid(String),
}

/// A risk measure of Section II.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RiskMeasure {
    /// E[X]
    Expectation,
    /// ess sup X
    WorstCase,
    /// E[X] + λ Var[X]
    MeanVariance {
        /// λ > 0
        lambda: f64,
    },
    /// VaR_δ
    Var {
        /// δ ∈ (0, 1]
        delta: f64,
    },
    /// CVaR_δ
    Cvar {
        /// δ ∈ (0, 1]
        delta: f64,
    },
    /// EVaR_δ
    Evar {
        /// δ ∈ (0, 1]
        delta: f64,
    },
}

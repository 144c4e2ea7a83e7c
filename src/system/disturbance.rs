//! Disturbance models and seeded samplers (SKELETON).
use nalgebra::{DMatrix, DVector};

/// The distribution family of `W_t`.
#[derive(Clone, Debug, PartialEq)]
pub enum NoiseModel {
    /// Gaussian with the given mean and covariance.
    Gaussian,
    /// Multivariate Student-t with `nu` degrees of freedom scaled to the given covariance.
    StudentT {
        /// Degrees of freedom (> 2 for a finite covariance).
        nu: f64,
    },
    /// Uniform with the given mean and covariance (independent coordinates through a
    /// covariance square root).
    Uniform,
    /// Resampling of given samples (each of the state dimension).
    Empirical {
        /// The samples.
        samples: Vec<Vec<f64>>,
    },
}

/// An i.i.d. additive disturbance `W_t` with known first two moments.
#[derive(Clone, Debug, PartialEq)]
pub struct Disturbance {
    /// Mean `W̄`.
    pub mean: DVector<f64>,
    /// Covariance `Σ_W`.
    pub cov: DMatrix<f64>,
    /// Family.
    pub model: NoiseModel,
}

/// A seeded sampler: same seed, same numbers on every platform.
pub struct DisturbanceSampler {
    _private: (),
}

impl DisturbanceSampler {
    /// The next sample.
    pub fn sample(&mut self) -> DVector<f64> {
        todo!()
    }
}

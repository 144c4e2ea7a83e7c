//! Disturbance models `W_t` of eq. (dts_lin_sys): i.i.d. with mean `W̄` and covariance
//! `Σ_W` (the moment ambiguity set of Section IV), and a distribution family used by the
//! seeded samplers of [`super::sampler`].
//!
//! Validation ([`Disturbance::new`]): dimensions agree, entries finite, `Σ_W` symmetric
//! positive semidefinite within [`super::linalg::COV_TOLERANCE`] (relative 1e-9), Student-t
//! needs a finite `ν > 2` (otherwise the covariance does not exist), empirical samples must
//! be non-empty, finite, of the right dimension, and the given mean/covariance must be
//! their sample moments (population covariance, divisor N), see [`Disturbance::empirical`].
//!
//! [`Disturbance::coarsen`] gives the noise aggregated over `n` system steps,
//! `Σ_{i<n} A^i W_i` (mean `Σ A^i W̄`, covariance `Σ A^i Σ_W A^{iᵀ}`), for a controller
//! that runs at `n` times the system step.
use super::linalg::{check_covariance, fixed_matvec, sample_moments, COV_TOLERANCE};
use super::linear::{LinearSystem, SystemError};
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
    mean: DVector<f64>,
    /// Covariance `Σ_W`.
    cov: DMatrix<f64>,
    /// Family.
    model: NoiseModel,
}

impl Disturbance {
    /// A validated disturbance.
    ///
    /// # Errors
    /// [`SystemError`] on mismatched dimensions, non-finite entries, a covariance that is
    /// not symmetric PSD (within the documented tolerance), `ν ≤ 2` or non-finite `ν`,
    /// or empirical samples that are empty, of the wrong length, or whose moments are not
    /// the given mean and covariance.
    ///
    /// # Example
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use riskstl::system::{Disturbance, NoiseModel};
    /// let d = Disturbance::new(DVector::zeros(2), DMatrix::identity(2, 2),
    ///     NoiseModel::StudentT { nu: 3.0 }).unwrap();
    /// assert!(Disturbance::new(DVector::zeros(2), DMatrix::identity(2, 2),
    ///     NoiseModel::StudentT { nu: 2.0 }).is_err());
    /// # let _ = d;
    /// ```
    pub fn new(
        mean: DVector<f64>,
        cov: DMatrix<f64>,
        model: NoiseModel,
    ) -> Result<Self, SystemError> {
        let n = mean.len();
        if let Some(i) = mean.iter().position(|v| !v.is_finite()) {
            return Err(SystemError::NonFinite(format!(
                "disturbance.mean: entry {i} is {}",
                mean[i]
            )));
        }
        check_covariance("disturbance.cov", &cov, n)?;
        match &model {
            NoiseModel::StudentT { nu } if !(nu.is_finite() && *nu > 2.0) => {
                return Err(SystemError::Invalid(format!(
                    "disturbance.distribution: Student-t needs nu > 2 for a finite \
                     covariance, got {nu}"
                )));
            }
            NoiseModel::Empirical { samples } => check_empirical(samples, &mean, &cov)?,
            _ => {}
        }
        Ok(Disturbance { mean, cov, model })
    }

    /// Mean `W̄` (one entry per state).
    pub fn mean(&self) -> &DVector<f64> {
        &self.mean
    }

    /// Covariance `Σ_W` (symmetric positive semidefinite, `n × n`).
    pub fn cov(&self) -> &DMatrix<f64> {
        &self.cov
    }

    /// Distribution family.
    pub fn model(&self) -> &NoiseModel {
        &self.model
    }

    /// The empirical distribution of `samples` (resampled uniformly); mean and covariance
    /// are the sample moments (covariance with divisor `N`, the exact covariance of
    /// resampling).
    ///
    /// # Errors
    /// [`SystemError`] when `samples` is empty, the lengths differ, or an entry is not
    /// finite.
    pub fn empirical(samples: Vec<Vec<f64>>) -> Result<Self, SystemError> {
        let vectors = empirical_vectors(&samples, None)?;
        let n = vectors.first().map_or(0, |v| v.len());
        let (mean, cov) = sample_moments(&vectors, n);
        Disturbance::new(mean, cov, NoiseModel::Empirical { samples })
    }

    /// Zero mean, covariance `variance·I` on the states `indices` and zero elsewhere,
    /// e.g. "variance 0.005 on the velocity states only".
    ///
    /// # Errors
    /// [`SystemError`] when an index is `≥ n` or repeated, `variance` is negative or not
    /// finite, or the model is invalid (see [`Disturbance::new`]).
    pub fn on_states(
        n: usize,
        indices: &[usize],
        variance: f64,
        model: NoiseModel,
    ) -> Result<Self, SystemError> {
        if !(variance.is_finite() && variance >= 0.0) {
            return Err(SystemError::Invalid(format!(
                "variance must be finite and non-negative, got {}",
                crate::stl::print::short(variance)
            )));
        }
        let mut cov = DMatrix::zeros(n, n);
        let mut seen = vec![false; n];
        for &i in indices {
            if i >= n {
                return Err(SystemError::Dimension(format!(
                    "state index {i} out of range (n = {n})"
                )));
            }
            // (a zero variance leaves the diagonal 0, so it cannot tell a repeat)
            if std::mem::replace(&mut seen[i], true) {
                return Err(SystemError::Invalid(format!("state index {i} repeated")));
            }
            cov[(i, i)] = variance;
        }
        Disturbance::new(DVector::zeros(n), cov, model)
    }

    /// Dimension of `W_t`.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The noise aggregated over `n` steps of a time-invariant `sys` started at step 0,
    /// see [`coarsen_from`](Self::coarsen_from).
    ///
    /// # Errors
    /// As [`coarsen_from`](Self::coarsen_from).
    pub fn coarsen(&self, sys: &LinearSystem, n: usize) -> Result<Self, SystemError> {
        self.coarsen_from(sys, n, 0)
    }

    /// The noise `Σ_{i<n} Φ(t0+n, t0+i+1) W_{t0+i}` that `n` steps of `sys` from step `t0`
    /// add to the state: mean `Σ Φ W̄`, covariance `Σ Φ Σ_W Φᵀ` (exact for independent
    /// `W_t`). The family is kept (exact for Gaussian; for Student-t and uniform the
    /// result is the same family with the exact moments, an approximation of the true
    /// law of the sum); an empirical family becomes Gaussian with the exact moments.
    ///
    /// # Errors
    /// [`SystemError`] when `n == 0` or the dimension differs from the system's.
    pub fn coarsen_from(
        &self,
        sys: &LinearSystem,
        n: usize,
        t0: usize,
    ) -> Result<Self, SystemError> {
        if n == 0 {
            return Err(SystemError::Invalid("coarsen: n must be at least 1".into()));
        }
        sys.check_state("disturbance.mean", &self.mean)?;
        let mut mean = DVector::zeros(self.dim());
        for i in 0..n {
            mean = fixed_matvec(sys.a_at(t0 + i), &mean) + &self.mean;
        }
        let cov = sys.prediction_covariance(&self.cov, t0, n)?;
        let model = match &self.model {
            NoiseModel::Empirical { .. } => NoiseModel::Gaussian,
            other => other.clone(),
        };
        Disturbance::new(mean, cov, model)
    }
}

/// The samples as vectors, all of length `n` (or of the first sample's length).
pub(crate) fn empirical_vectors(
    samples: &[Vec<f64>],
    n: Option<usize>,
) -> Result<Vec<DVector<f64>>, SystemError> {
    let Some(first) = samples.first() else {
        return Err(SystemError::Invalid(
            "disturbance.distribution.empirical: no samples".into(),
        ));
    };
    let n = n.unwrap_or(first.len());
    let mut out = Vec::with_capacity(samples.len());
    for (k, s) in samples.iter().enumerate() {
        if s.len() != n {
            return Err(SystemError::Dimension(format!(
                "disturbance.distribution.empirical: sample {k} has {} entries, expected {n}",
                s.len()
            )));
        }
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(SystemError::NonFinite(format!(
                "disturbance.distribution.empirical: sample {k} entry {i} is {}",
                s[i]
            )));
        }
        out.push(DVector::from_column_slice(s));
    }
    Ok(out)
}

/// Errors unless the samples are valid and their moments are `mean` and `cov`.
fn check_empirical(
    samples: &[Vec<f64>],
    mean: &DVector<f64>,
    cov: &DMatrix<f64>,
) -> Result<(), SystemError> {
    let n = mean.len();
    let vectors = empirical_vectors(samples, Some(n))?;
    let (m, c) = sample_moments(&vectors, n);
    let scale = |x: f64| COV_TOLERANCE * x.abs().max(1.0);
    let mean_scale = mean.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    if (&m - mean).abs().max() > scale(mean_scale) {
        return Err(SystemError::Invalid(
            "disturbance.mean: not the mean of the empirical samples".into(),
        ));
    }
    let cov_scale = cov.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    if (&c - cov).abs().max() > scale(cov_scale) {
        return Err(SystemError::Invalid(
            "disturbance.cov: not the covariance (divisor N) of the empirical samples".into(),
        ));
    }
    Ok(())
}

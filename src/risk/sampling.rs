//! Seeded sampling used by the empirical tightening method and the statistical tests:
//! uniform and standard normal variates from ChaCha8 bits, gamma variates, and i.i.d.
//! disturbances `W_t = W̄ + S ξ_t` of a [`Disturbance`] where `S Sᵀ = Σ_W` is a
//! semidefinite Cholesky factor and `ξ_t` has zero mean and identity covariance.
//!
//! Only `+ − × ÷ √` and `libm` are used, so a seed gives the same numbers natively and on
//! wasm32. (Interim: the system module's `DisturbanceSampler` is meant to supersede
//! this once it lands.)
//!
//! * normal: Box–Muller `√(−2 ln u₁) cos(2π u₂)` (and the paired `sin`);
//! * Student-t with `ν > 2`: `ξ = Z √((ν − 2)/V)`, `V ~ χ²_ν = 2 Gamma(ν/2)` (Marsaglia–
//!   Tsang), scaled to unit variance; one `V` per draw (multivariate t);
//! * uniform: independent `U(−√3, √3)` coordinates (unit variance);
//! * empirical: uniform resampling of the given samples (which are used as they are).
use super::measures::RiskError;
use crate::system::{Disturbance, NoiseModel};
use nalgebra::{DMatrix, DVector};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded source of uniform, normal and gamma variates.
pub struct Variates {
    rng: ChaCha8Rng,
    spare_normal: Option<f64>,
}

impl Variates {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Variates {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare_normal: None,
        }
    }

    /// Uniform on the open interval `(0, 1)` (53 random bits, offset by half an ulp).
    pub fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A uniform index in `0..n` (`n > 0`), by rejection (no modulo bias).
    pub fn index(&mut self, n: usize) -> usize {
        let n64 = n.max(1) as u64;
        let zone = u64::MAX - u64::MAX % n64;
        loop {
            let v = self.rng.next_u64();
            if v < zone {
                return (v % n64) as usize;
            }
        }
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        let r = libm::sqrt(-2.0 * libm::log(self.uniform()));
        let theta = 2.0 * std::f64::consts::PI * self.uniform();
        self.spare_normal = Some(r * libm::sin(theta));
        r * libm::cos(theta)
    }

    /// Gamma(shape, 1) for `shape > 0` (Marsaglia & Tsang 2000; boosted for shape < 1).
    pub fn gamma(&mut self, shape: f64) -> f64 {
        if shape < 1.0 {
            let u = self.uniform();
            return self.gamma(shape + 1.0) * libm::pow(u, 1.0 / shape);
        }
        let d = shape - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let x = self.normal();
            let v = 1.0 + c * x;
            if v <= 0.0 {
                continue;
            }
            let v = v * v * v;
            let u = self.uniform();
            if libm::log(u) < 0.5 * x * x + d - d * v + d * libm::log(v) {
                return d * v;
            }
        }
    }
}

/// A lower-triangular `S` with `S Sᵀ = Σ` for a symmetric positive semidefinite `Σ`
/// (Cholesky that skips numerically zero pivots, so singular covariances, e.g. noise on
/// the velocity states only, are accepted).
///
/// # Errors
/// [`RiskError::Invalid`] if `Σ` is not square, not symmetric (relative tolerance 1e-9)
/// or has a negative pivot beyond the tolerance `1e-12 · max|Σ_ii|`.
pub fn psd_factor(cov: &DMatrix<f64>) -> Result<DMatrix<f64>, RiskError> {
    let n = cov.nrows();
    if cov.ncols() != n {
        return Err(RiskError::Invalid("covariance is not square".into()));
    }
    let scale = (0..n).map(|i| cov[(i, i)].abs()).fold(0.0, f64::max);
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    for i in 0..n {
        for j in 0..i {
            if !cov[(i, j)].is_finite() || (cov[(i, j)] - cov[(j, i)]).abs() > 1e-9 * scale {
                return Err(RiskError::Invalid("covariance is not symmetric".into()));
            }
        }
    }
    let mut s = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        let d = cov[(j, j)] - (0..j).map(|k| s[(j, k)] * s[(j, k)]).sum::<f64>();
        if d < -tol * 1e3 || !d.is_finite() {
            return Err(RiskError::Invalid(
                "covariance is not positive semidefinite".into(),
            ));
        }
        if d <= tol {
            continue;
        }
        let root = d.sqrt();
        s[(j, j)] = root;
        for i in j + 1..n {
            let off = cov[(i, j)] - (0..j).map(|k| s[(i, k)] * s[(j, k)]).sum::<f64>();
            s[(i, j)] = off / root;
        }
    }
    Ok(s)
}

/// A seeded i.i.d. sampler of a [`Disturbance`].
pub struct NoiseSampler {
    variates: Variates,
    mean: DVector<f64>,
    factor: DMatrix<f64>,
    model: NoiseModel,
}

impl NoiseSampler {
    /// A sampler with the given seed.
    ///
    /// # Errors
    /// [`RiskError::Invalid`] for a mean/covariance size mismatch, a covariance that is
    /// not PSD, `ν ≤ 2`, or empirical samples of the wrong dimension or none at all.
    pub fn new(disturbance: &Disturbance, seed: u64) -> Result<Self, RiskError> {
        let n = disturbance.mean.len();
        if disturbance.cov.nrows() != n || disturbance.cov.ncols() != n {
            return Err(RiskError::Invalid(format!(
                "disturbance mean has {n} entries but the covariance is {}x{}",
                disturbance.cov.nrows(),
                disturbance.cov.ncols()
            )));
        }
        match &disturbance.model {
            NoiseModel::StudentT { nu } if !(*nu > 2.0 && nu.is_finite()) => {
                return Err(RiskError::Invalid(format!(
                    "Student-t needs nu > 2 for a finite covariance (nu = {nu})"
                )));
            }
            NoiseModel::Empirical { samples }
                if samples.is_empty() || samples.iter().any(|s| s.len() != n) =>
            {
                return Err(RiskError::Invalid(format!(
                    "empirical disturbance needs samples of dimension {n}"
                )));
            }
            _ => {}
        }
        Ok(NoiseSampler {
            variates: Variates::new(seed),
            mean: disturbance.mean.clone(),
            factor: psd_factor(&disturbance.cov)?,
            model: disturbance.model.clone(),
        })
    }

    /// The next `W_t`.
    pub fn sample(&mut self) -> DVector<f64> {
        let n = self.mean.len();
        let xi = match &self.model {
            NoiseModel::Empirical { samples } => {
                let k = self.variates.index(samples.len());
                return DVector::from_iterator(n, samples[k].iter().copied());
            }
            NoiseModel::Gaussian => DVector::from_fn(n, |_, _| self.variates.normal()),
            NoiseModel::Uniform => {
                let r3 = 3.0f64.sqrt();
                DVector::from_fn(n, |_, _| r3 * (2.0 * self.variates.uniform() - 1.0))
            }
            NoiseModel::StudentT { nu } => {
                let v = 2.0 * self.variates.gamma(0.5 * nu);
                let scale = ((nu - 2.0) / v).sqrt();
                DVector::from_fn(n, |_, _| scale * self.variates.normal())
            }
        };
        &self.mean + &self.factor * xi
    }
}

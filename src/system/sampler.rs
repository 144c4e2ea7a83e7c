//! Seeded disturbance samplers: same seed, same numbers natively and on wasm32.
//!
//! Bits come from ChaCha8 (`rand_chacha`, `seed_from_u64`); uniforms are
//! `(⌊b/2¹¹⌋ + ½)·2⁻⁵³ ∈ (0, 1)`; only `+ − × / sqrt` and `libm` are used. With `S` the
//! pivoted-Cholesky factor of `Σ_W` ([`super::psd_factor`], `S Sᵀ = Σ_W`):
//! * Gaussian: `W̄ + S z`, `z` standard normal by the Marsaglia polar method.
//! * Student-t (ν > 2): `W̄ + S z · sqrt((ν − 2)/χ²_ν)`, i.e. a multivariate t with scale
//!   `Σ_W (ν − 2)/ν`, whose covariance is `Σ_W`; `χ²_ν = 2·Gamma(ν/2)` by Marsaglia–Tsang.
//! * Uniform: `W̄ + S u`, `u_i ~ U(−√3, √3)` independent (unit variance).
//! * Empirical: one of the samples, chosen uniformly (index by the multiply-high of a
//!   64-bit word, bias below `N/2⁶⁴`).
use super::disturbance::{empirical_vectors, Disturbance, NoiseModel};
use super::linalg::psd_factor;
use super::linear::SystemError;
use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// What one draw does.
enum Kind {
    Gaussian,
    StudentT { nu: f64 },
    Uniform,
    Empirical(Vec<DVector<f64>>),
}

/// A seeded sampler: same seed, same numbers on every platform.
pub struct DisturbanceSampler {
    rng: ChaCha8Rng,
    mean: DVector<f64>,
    factor: DMatrix<f64>,
    kind: Kind,
    spare_normal: Option<f64>,
    buf: Vec<f64>,
}

impl Disturbance {
    /// A sampler seeded with `seed`.
    ///
    /// # Errors
    /// [`SystemError`] if the covariance has no square root; a [`Disturbance`] can only be
    /// built validated ([`Disturbance::new`]), so in practice this does not happen.
    ///
    /// # Example
    /// ```
    /// use riskstl::system::presets::paper_disturbance;
    /// let d = paper_disturbance().unwrap();
    /// let (mut a, mut b) = (d.sampler(7).unwrap(), d.sampler(7).unwrap());
    /// assert_eq!(a.sample(), b.sample());
    /// assert_eq!(a.sample()[0], 0.0); // no noise on positions
    /// ```
    pub fn sampler(&self, seed: u64) -> Result<DisturbanceSampler, SystemError> {
        let kind = match self.model() {
            NoiseModel::Gaussian => Kind::Gaussian,
            NoiseModel::StudentT { nu } => Kind::StudentT { nu: *nu },
            NoiseModel::Uniform => Kind::Uniform,
            NoiseModel::Empirical { samples } => {
                Kind::Empirical(empirical_vectors(samples, Some(self.dim()))?)
            }
        };
        let factor = match kind {
            Kind::Empirical(_) => DMatrix::zeros(self.dim(), 0),
            _ => psd_factor(self.cov())?,
        };
        Ok(DisturbanceSampler {
            rng: ChaCha8Rng::seed_from_u64(seed),
            mean: self.mean().clone(),
            factor,
            kind,
            spare_normal: None,
            buf: Vec::new(),
        })
    }
}

impl DisturbanceSampler {
    /// The next sample.
    pub fn sample(&mut self) -> DVector<f64> {
        if let Kind::Empirical(samples) = &self.kind {
            let n = samples.len() as u64;
            let i = ((u128::from(self.rng.next_u64()) * u128::from(n)) >> 64) as usize;
            return samples[i].clone();
        }
        let mut z = std::mem::take(&mut self.buf);
        z.clear();
        let r = self.factor.ncols();
        match self.kind {
            Kind::Gaussian => z.extend((0..r).map(|_| self.normal())),
            Kind::StudentT { nu } => {
                z.extend((0..r).map(|_| self.normal()));
                let chi2 = 2.0 * self.gamma(nu / 2.0);
                let k = ((nu - 2.0) / chi2).sqrt();
                z.iter_mut().for_each(|v| *v *= k);
            }
            Kind::Uniform => {
                let h = 3.0_f64.sqrt();
                z.extend((0..r).map(|_| h * (2.0 * self.uniform() - 1.0)));
            }
            Kind::Empirical(_) => {}
        }
        let out = self.combine(&z);
        self.buf = z;
        out
    }

    /// `n` samples.
    pub fn samples(&mut self, n: usize) -> Vec<DVector<f64>> {
        (0..n).map(|_| self.sample()).collect()
    }

    /// `W̄ + S z` with a fixed summation order.
    fn combine(&self, z: &[f64]) -> DVector<f64> {
        let mut out = self.mean.clone();
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (c, zc) in z.iter().enumerate() {
                acc += self.factor[(i, c)] * zc;
            }
            *o += acc;
        }
        out
    }

    /// Uniform in the open interval (0, 1), 53 random bits.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// Standard normal, Marsaglia polar method.
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.uniform() - 1.0;
            let v = 2.0 * self.uniform() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let k = (-2.0 * libm::log(s) / s).sqrt();
                self.spare_normal = Some(v * k);
                return u * k;
            }
        }
    }

    /// Gamma(shape, 1) by Marsaglia–Tsang (shape ≥ 1; smaller shapes by the
    /// `Gamma(a+1)·U^{1/a}` boost).
    fn gamma(&mut self, shape: f64) -> f64 {
        if shape < 1.0 {
            let g = self.gamma(shape + 1.0);
            return g * libm::pow(self.uniform(), 1.0 / shape);
        }
        let d = shape - 1.0 / 3.0;
        let c = 1.0 / (9.0 * d).sqrt();
        loop {
            let x = self.normal();
            let t = 1.0 + c * x;
            if t <= 0.0 {
                continue;
            }
            let v = t * t * t;
            let u = self.uniform();
            if libm::log(u) < 0.5 * x * x + d - d * v + d * libm::log(v) {
                return d * v;
            }
        }
    }
}

//! Test support (moved out of the library, issue 14): seeded scalar variates for Monte
//! Carlo checks of the risk layer (tests, and benches/risk.rs by `#[path]`):
//! uniform on `(0, 1)`, uniform indices, standard normal (Box–Muller
//! `√(−2 ln u₁) cos(2π u₂)` and the paired `sin`) from ChaCha8 bits. Only `+ − × ÷ √`
//! and `libm` are used, so a seed gives the same numbers natively and on wasm32.
//! Disturbance vectors come from the system layer (`riskstl::system::Disturbance::sampler`).
#![allow(dead_code)]
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded source of uniform and normal variates.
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
}

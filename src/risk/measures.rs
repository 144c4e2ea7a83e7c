//! Risk measures of Section II evaluated on the empirical distribution of a sample.
//!
//! For samples `x_1 … x_N` (each with probability `1/N`) and sorted values
//! `x_(1) ≤ … ≤ x_(N)`:
//!
//! * expectation `E X = (1/N) Σ x_i`; worst case `ess sup X = x_(N)`;
//! * mean–variance `MV_λ(X) = E X + λ Var X` (population variance, `λ > 0`);
//! * `VaR_δ(X) = inf{t : P(X ≤ t) ≥ 1 − δ} = x_(k)` with `k = ⌈N(1 − δ)⌉`, and `−∞` when
//!   `k = 0` (only at `δ = 1`);
//! * `CVaR_δ(X) = inf_t { t + E[X − t]₊ / δ }` (Rockafellar–Uryasev), a convex piecewise
//!   linear function of `t` whose minimum is attained at `t = VaR_δ(X)`; it is evaluated
//!   exactly there (and at the neighbouring order statistics, taking the least value);
//! * `EVaR_δ(X) = inf_{z > 0} z⁻¹ ln(M_X(z)/δ)` with `M_X(z) = E e^{zX}` (the paper writes
//!   `α` for `δ`), minimised numerically, see [`evar_from_samples`];
//! * DR-VaR / DR-CVaR over the mean–covariance ambiguity set fitted to the sample:
//!   `E X + √((1 − δ)/δ) · std X` (see [`super::gaussian::dr_var`]).
//!
//! `δ` must lie in `(0, 1]` ([`RiskError::Delta`] otherwise).
use super::gaussian::{check_delta, dr_factor};
use serde::{Deserialize, Serialize};

/// Errors of the risk layer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RiskError {
    /// δ outside its allowed range: `(0, 1]` for a risk measure ([`super::gaussian::check_delta`]),
    /// `(0, 1)` for a tightened predicate ([`super::tighten()`]).
    #[error(
        "risk bound delta = {} is outside (0, 1] (a tightened predicate needs delta < 1)",
        crate::stl::print::short(*.0)
    )]
    Delta(f64),
    /// Anything else invalid.
    #[error("{0}")]
    Invalid(String),
    /// An invalid system or disturbance (from the system layer).
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
}

/// A risk measure of Section II.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum RiskMeasure {
    /// `E[X]`
    Expectation,
    /// ess sup X
    WorstCase,
    /// `E[X] + λ Var[X]`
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
    /// Distributionally robust VaR over the set of distributions with the same mean and
    /// variance: `μ + √((1 − δ)/δ) σ` (Calafiore & El Ghaoui 2006).
    DrVar {
        /// δ ∈ (0, 1]
        delta: f64,
    },
    /// Distributionally robust CVaR over the same set (equal to DR-VaR).
    DrCvar {
        /// δ ∈ (0, 1]
        delta: f64,
    },
}

impl RiskMeasure {
    /// Check the parameters (`δ ∈ (0, 1]`, `λ > 0` finite).
    ///
    /// # Errors
    /// [`RiskError::Delta`] or [`RiskError::Invalid`].
    pub fn validate(&self) -> Result<(), RiskError> {
        match *self {
            RiskMeasure::Expectation | RiskMeasure::WorstCase => Ok(()),
            RiskMeasure::MeanVariance { lambda } => {
                if lambda.is_finite() && lambda > 0.0 {
                    Ok(())
                } else {
                    Err(RiskError::Invalid(format!(
                        "mean-variance lambda = {lambda} must be finite and > 0"
                    )))
                }
            }
            RiskMeasure::Var { delta }
            | RiskMeasure::Cvar { delta }
            | RiskMeasure::Evar { delta }
            | RiskMeasure::DrVar { delta }
            | RiskMeasure::DrCvar { delta } => check_delta(delta),
        }
    }

    /// The measure of the empirical distribution of `samples` (each with weight `1/N`).
    ///
    /// # Errors
    /// [`RiskError::Delta`] / [`RiskError::Invalid`] for bad parameters, an empty sample
    /// or a non-finite sample value.
    ///
    /// ```
    /// use riskstl::risk::RiskMeasure;
    /// let x = [1.0, 2.0, 3.0, 4.0];
    /// assert_eq!(RiskMeasure::Var { delta: 0.25 }.from_samples(&x).unwrap(), 3.0);
    /// assert_eq!(RiskMeasure::Cvar { delta: 0.5 }.from_samples(&x).unwrap(), 3.5);
    /// ```
    pub fn from_samples(&self, samples: &[f64]) -> Result<f64, RiskError> {
        self.validate()?;
        if samples.is_empty() {
            return Err(RiskError::Invalid("empty sample".into()));
        }
        if let Some(bad) = samples.iter().find(|v| !v.is_finite()) {
            return Err(RiskError::Invalid(format!(
                "non-finite sample value {}",
                crate::stl::print::short(*bad)
            )));
        }
        Ok(match *self {
            RiskMeasure::Expectation => mean(samples),
            RiskMeasure::WorstCase => samples.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            RiskMeasure::MeanVariance { lambda } => {
                let (m, v) = mean_var(samples);
                m + lambda * v
            }
            RiskMeasure::Var { delta } => var_sorted(&sorted(samples), delta),
            RiskMeasure::Cvar { delta } => cvar_sorted(&sorted(samples), delta),
            RiskMeasure::Evar { delta } => evar_from_samples(samples, delta),
            RiskMeasure::DrVar { delta } | RiskMeasure::DrCvar { delta } => {
                let (m, v) = mean_var(samples);
                m + dr_factor(delta) * v.sqrt()
            }
        })
    }
}

fn sorted(samples: &[f64]) -> Vec<f64> {
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

/// Sample mean (pairwise-free plain sum; fine for the sizes used here).
fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Mean and population variance (two-pass).
fn mean_var(x: &[f64]) -> (f64, f64) {
    let m = mean(x);
    let v = x.iter().map(|&v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64;
    (m, v)
}

/// `k = ⌈N(1 − δ)⌉` (1-based order statistic of VaR), guarded against the rounding of
/// `N(1 − δ)` just above an integer.
fn var_rank(n: usize, delta: f64) -> usize {
    let target = n as f64 * (1.0 - delta);
    // Relative slack 1e-12 ≫ the rounding error (~1e-16) of the product.
    let k = (target - 1e-12 * target.max(1.0)).ceil();
    (k.max(0.0) as usize).min(n)
}

/// VaR on sorted data.
fn var_sorted(s: &[f64], delta: f64) -> f64 {
    match var_rank(s.len(), delta) {
        0 => f64::NEG_INFINITY,
        k => s[k - 1],
    }
}

/// The Rockafellar–Uryasev objective `t + (1/(Nδ)) Σ (x_i − t)₊`.
fn ru_objective(s: &[f64], delta: f64, t: f64) -> f64 {
    let excess: f64 = s.iter().map(|&x| (x - t).max(0.0)).sum();
    t + excess / (s.len() as f64 * delta)
}

/// CVaR on sorted data: the RU objective at the minimising order statistic.
fn cvar_sorted(s: &[f64], delta: f64) -> f64 {
    let k = var_rank(s.len(), delta).max(1);
    let lo = k.saturating_sub(2);
    let hi = (k + 1).min(s.len());
    s[lo..hi]
        .iter()
        .map(|&t| ru_objective(s, delta, t))
        .fold(f64::INFINITY, f64::min)
}

/// `EVaR_δ` of the empirical distribution.
///
/// With `y = x − x̄` and `t = 1/z`, `g(t) = t (LSE(y/t) − ln(Nδ))` (log-sum-exp, shifted by
/// its maximum so that it never overflows) is the perspective of a convex function, hence
/// convex in `t` and unimodal in `s = ln t`. The minimum over `s` is bracketed on a
/// logarithmic grid spanning 40 decades around the data scale and refined by golden
/// section search; the limits `t → 0` (value `max y`) and, for `δ = 1`, `t → ∞` (value
/// `E y = 0`) are compared explicitly. The result is `x̄ + min g`.
///
/// Callers must pass a non-empty finite sample and `δ ∈ (0, 1]` (as
/// [`RiskMeasure::from_samples`] guarantees).
pub fn evar_from_samples(samples: &[f64], delta: f64) -> f64 {
    let m = mean(samples);
    let y: Vec<f64> = samples.iter().map(|&v| v - m).collect();
    let ymax = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ymin = y.iter().copied().fold(f64::INFINITY, f64::min);
    let range = ymax - ymin;
    if range <= 0.0 || delta >= 1.0 {
        // Constant sample, or EVaR_1 = E X (g decreases to E y as t → ∞).
        return m;
    }
    let log_n_delta = libm::log(y.len() as f64 * delta);
    let g = |s: f64| {
        let t = libm::exp(s);
        let lse = ymax / t + libm::log(y.iter().map(|&v| libm::exp((v - ymax) / t)).sum::<f64>());
        t * (lse - log_n_delta)
    };
    let centre = libm::log(range);
    let (lo_s, hi_s) = (centre - 46.0, centre + 46.0);
    const GRID: usize = 80;
    let step = (hi_s - lo_s) / GRID as f64;
    let mut best = (0usize, f64::INFINITY);
    for i in 0..=GRID {
        let v = g(lo_s + step * i as f64);
        if v < best.1 {
            best = (i, v);
        }
    }
    let a = lo_s + step * best.0.saturating_sub(1) as f64;
    let b = lo_s + step * (best.0 + 1).min(GRID) as f64;
    let refined = golden_section(g, a, b, 200);
    m + refined.min(best.1).min(ymax)
}

/// Golden-section search for the minimum value of a unimodal `f` on `[a, b]`.
fn golden_section(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, iters: usize) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..iters {
        if (b - a).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs())) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - INV_PHI * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + INV_PHI * (b - a);
            fd = f(d);
        }
    }
    fc.min(fd)
}

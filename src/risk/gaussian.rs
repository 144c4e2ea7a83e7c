//! The standard normal distribution and closed-form risk measures of a scalar Gaussian
//! `X ~ N(μ, σ²)` (Section II of the paper), plus the distributionally robust VaR/CVaR over
//! the mean–variance ambiguity set `{P : E[X] = μ, Var[X] = σ²}`.
//!
//! * `Φ(x) = ½ erfc(−x/√2)`, `φ(x) = e^{−x²/2}/√(2π)` (through `libm`, so the numbers are
//!   the same natively and on wasm32).
//! * `Φ⁻¹(p)`: P. J. Acklam's rational approximation (relative error < 1.15e-9) followed
//!   by one Halley step on `Φ(x) − p`, which brings it to near machine precision.
//! * `VaR_δ(X) = μ + σ Φ⁻¹(1 − δ)`,
//!   `CVaR_δ(X) = μ + σ φ(Φ⁻¹(1 − δ))/δ`,
//!   `EVaR_δ(X) = μ + σ √(−2 ln δ)` (Ahmadi-Javid 2012, the infimum of
//!   `z⁻¹ ln(M_X(z)/δ)` with `M_X(z) = e^{zμ + z²σ²/2}`, attained at `z = √(−2 ln δ)/σ`).
//! * DR-VaR: `sup_P VaR_δ(X) = μ + √((1 − δ)/δ) σ` over all `P` with the given mean and
//!   variance (Calafiore & El Ghaoui 2006, Theorem 3.1, the one-sided Chebyshev/Cantelli
//!   bound, used in Lemma 1 of the paper). DR-CVaR over the same set is equal to DR-VaR
//!   (Zymler, Kuhn & Rustem 2013, "Worst-case value-at-risk of nonlinear portfolios",
//!   Management Science 59(1), which shows that worst-case VaR and worst-case CVaR coincide
//!   for mean–covariance ambiguity sets; for a linear loss see also Lotfi & Zenios 2018,
//!   EJOR 269, Proposition 1 and Remark 6), so [`dr_cvar`] returns the same number.
//!
//! All functions take `δ ∈ (0, 1]` and `σ ≥ 0`; `δ = 1` gives `VaR_1 = −∞` when `σ > 0`
//! (the infimum of the definition is over all `t`, since `P(X ≤ t) ≥ 0` always holds).
use super::measures::RiskError;

const SQRT_2: f64 = std::f64::consts::SQRT_2;
/// `√(2π)`
const SQRT_2PI: f64 = 2.506_628_274_631_000_7;

/// The standard normal density `φ(x)`.
///
/// ```
/// let v = riskstl::risk::gaussian::normal_pdf(0.0);
/// assert!((v - 0.398_942_280_401_432_7).abs() < 1e-15);
/// ```
pub fn normal_pdf(x: f64) -> f64 {
    libm::exp(-0.5 * x * x) / SQRT_2PI
}

/// The standard normal distribution function `Φ(x)`.
///
/// ```
/// let v = riskstl::risk::gaussian::normal_cdf(1.959_963_984_540_054);
/// assert!((v - 0.975).abs() < 1e-15);
/// ```
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// The standard normal quantile `Φ⁻¹(p)`; `±∞` at `p = 1` / `p = 0`, NaN outside `[0, 1]`.
///
/// ```
/// let z = riskstl::risk::gaussian::normal_quantile(0.95);
/// assert!((z - 1.644_853_626_951_472_2).abs() < 1e-13);
/// ```
pub fn normal_quantile(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let x = acklam(p);
    // One Halley step on f(x) = Φ(x) − p, computed with the tail-accurate erfc.
    let e = if x < 0.0 {
        normal_cdf(x) - p
    } else {
        (1.0 - p) - 0.5 * libm::erfc(x / SQRT_2)
    };
    let u = e * SQRT_2PI * libm::exp(0.5 * x * x);
    x - u / (1.0 + 0.5 * x * u)
}

/// Acklam's rational approximation of `Φ⁻¹` on `(0, 1)`.
fn acklam(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.024_25;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < P_LOW {
        tail(libm::sqrt(-2.0 * libm::log(p)))
    } else if p > 1.0 - P_LOW {
        -tail(libm::sqrt(-2.0 * libm::log(1.0 - p)))
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// Check `δ ∈ (0, 1]`.
///
/// # Errors
/// [`RiskError::Delta`] otherwise (including NaN).
pub fn check_delta(delta: f64) -> Result<(), RiskError> {
    if delta > 0.0 && delta <= 1.0 {
        Ok(())
    } else {
        Err(RiskError::Delta(delta))
    }
}

fn check(mu: f64, sigma: f64, delta: f64) -> Result<(), RiskError> {
    check_delta(delta)?;
    if !mu.is_finite() || !sigma.is_finite() || sigma < 0.0 {
        return Err(RiskError::Invalid(format!(
            "Gaussian parameters must be finite with sigma >= 0 (mu = {mu}, sigma = {sigma})"
        )));
    }
    Ok(())
}

/// `VaR_δ` of `N(μ, σ²)`: `μ + σ Φ⁻¹(1 − δ)`.
///
/// # Errors
/// [`RiskError::Delta`] for `δ ∉ (0, 1]`, [`RiskError::Invalid`] for non-finite or
/// negative parameters.
pub fn var(mu: f64, sigma: f64, delta: f64) -> Result<f64, RiskError> {
    check(mu, sigma, delta)?;
    if sigma == 0.0 {
        return Ok(mu);
    }
    Ok(mu + sigma * normal_quantile(1.0 - delta))
}

/// `CVaR_δ` of `N(μ, σ²)`: `μ + σ φ(Φ⁻¹(1 − δ))/δ`.
///
/// # Errors
/// As [`var`].
///
/// ```
/// // CVaR_1 is the mean.
/// let c = riskstl::risk::gaussian::cvar(2.0, 3.0, 1.0).unwrap();
/// assert!((c - 2.0).abs() < 1e-12);
/// ```
pub fn cvar(mu: f64, sigma: f64, delta: f64) -> Result<f64, RiskError> {
    check(mu, sigma, delta)?;
    Ok(mu + sigma * cvar_factor(delta))
}

/// `φ(Φ⁻¹(1 − δ))/δ`, the CVaR of a standard normal (0 at `δ = 1`).
pub fn cvar_factor(delta: f64) -> f64 {
    if delta >= 1.0 {
        return 0.0;
    }
    normal_pdf(normal_quantile(1.0 - delta)) / delta
}

/// `EVaR_δ` of `N(μ, σ²)`: `μ + σ √(−2 ln δ)`.
///
/// # Errors
/// As [`var`].
pub fn evar(mu: f64, sigma: f64, delta: f64) -> Result<f64, RiskError> {
    check(mu, sigma, delta)?;
    Ok(mu + sigma * libm::sqrt(-2.0 * libm::log(delta)))
}

/// `√((1 − δ)/δ)`, the Lemma 1 factor `Δ`.
pub fn dr_factor(delta: f64) -> f64 {
    libm::sqrt((1.0 - delta) / delta)
}

/// Distributionally robust VaR over `{P : E X = μ, Var X = σ²}`: `μ + √((1 − δ)/δ) σ`
/// (Calafiore & El Ghaoui 2006).
///
/// # Errors
/// As [`var`].
///
/// ```
/// let v = riskstl::risk::gaussian::dr_var(0.0, 1.0, 0.1).unwrap();
/// assert!((v - 3.0).abs() < 1e-12);
/// ```
pub fn dr_var(mu: f64, sigma: f64, delta: f64) -> Result<f64, RiskError> {
    check(mu, sigma, delta)?;
    Ok(mu + dr_factor(delta) * sigma)
}

/// Distributionally robust CVaR over the same set; equal to [`dr_var`] (Zymler, Kuhn &
/// Rustem 2013; Lotfi & Zenios 2018, Proposition 1).
///
/// # Errors
/// As [`var`].
pub fn dr_cvar(mu: f64, sigma: f64, delta: f64) -> Result<f64, RiskError> {
    dr_var(mu, sigma, delta)
}

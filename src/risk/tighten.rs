//! Risk-tightened predicates: Definition 2, Corollary 1 and Lemma 1 of the paper.
//!
//! With `X_τ = x̄_τ + X̂_τ` (eq. X_sum), the nominal `x̄` following the mean system
//! (eq. x_det_sys, where the disturbance mean `W̄` enters) and `X̂_τ = L_{τ−1}(W − W̄)`
//! (eq. X_0mean), an affine predicate `α(x) = aᵀx + b` gives, by translation invariance
//! (eq. det_affine_pred),
//!
//! * `π` (risk `ρ(−α(X_τ)) ≤ δ`)  → `π̄ = { aᵀx̄_τ + b − m_τ ≥ 0 }`,
//! * `¬π` (risk `ρ(α(X_τ)) ≤ δ`) → `π̄ = { −aᵀx̄_τ − b − m_τ ≥ 0 }` (the `+` case of
//!   Definition 2: the predicate with coefficients and constant negated),
//!
//! so the tightened formula has the structure of the input with every `NotPred` turned
//! into a `Pred` (Corollary 1) and a margin vector indexed by absolute step on every
//! predicate, which the deterministic robustness and the MILP encoding consume unchanged.
//!
//! For a predicate at absolute step `τ` and a known state at `t0`, `k = τ − t0`
//! (saturated: `k' = min(k, saturate_after_steps)`); `k' = 0` gives margin 0. Otherwise
//! `Σ_k` is the covariance of the prediction error after `k` steps,
//! `Σ_0 = 0, Σ_{j+1} = A_{t0+j} Σ_j A_{t0+j}ᵀ + Σ_W`, which equals `L Σ_{W_{0:k−1}} Lᵀ`
//! for independent `W`, so `σ = √(a'ᵀ Σ_k a') = ‖Σ_W^{1/2} Lᵀ a'‖₂` (with `a'` the
//! possibly negated coefficients) and the margin is
//!
//! * [`TighteningMethod::DrVar`] (Lemma 1): `√((1 − δ)/δ) σ`,
//! * [`TighteningMethod::GaussVar`]: `Φ⁻¹(1 − δ) σ` (Gaussian chance constraint),
//! * [`TighteningMethod::GaussCvar`]: `φ(Φ⁻¹(1 − δ))/δ · σ` (Gaussian CVaR),
//! * [`TighteningMethod::Empirical`]: `VaR_δ(−a'ᵀX̂_k)` over `samples` simulated
//!   disturbance sequences (seeded), i.e. the `(1 − δ)` quantile.
//!
//! The bound of each predicate is `pred.delta.unwrap_or(settings.default_delta)` and must
//! lie in `(0, 1)`.
use super::gaussian::{cvar_factor, dr_factor, normal_quantile};
use super::measures::{RiskError, RiskMeasure};
use super::walk::{checked_horizon, not_nnf, too_deep, MAX_DEPTH};
use crate::stl::{Formula, Predicate};
use crate::system::{check_covariance, Disturbance, LinearSystem};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How margins are computed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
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
/// Each predicate gets a margin vector of length `t0 + len(φ) + 1` (entries before `t0`
/// are 0); a margin `m₀` already present on an input predicate is kept (as `−m₀` under
/// negation) and the new one is added. `margins` lists
/// every predicate (in formula order, as written, printed with the system's variable
/// names) at steps `t0 ..= t0 + len(φ)`.
///
/// # Errors
/// [`RiskError::Delta`] for a δ outside (0, 1); [`RiskError::Invalid`] for a formula not
/// in NNF, nested too deeply or with a horizon beyond [`super::walk::MAX_HORIZON`], a variable index
/// outside the state, mismatched system /
/// disturbance dimensions, a covariance that is not PSD, or zero empirical samples.
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use riskstl::risk::{tighten, TighteningSettings};
/// use riskstl::stl::{Formula, Interval, Predicate};
/// use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
/// let sys = LinearSystem {
///     variables: vec!["x".into()], inputs: vec!["u".into()],
///     a: vec![DMatrix::from_element(1, 1, 1.0)], b: vec![DMatrix::from_element(1, 1, 1.0)],
///     dt: 1.0, state_bounds: vec![], input_bounds: vec![],
/// };
/// let w = Disturbance { mean: DVector::zeros(1), cov: DMatrix::from_element(1, 1, 1.0),
///     model: NoiseModel::Gaussian };
/// let p = Predicate { coeffs: vec![(0, 1.0)], constant: 0.0, margin: vec![], delta: None,
///     origin: None };
/// let f = Formula::Always(Interval { a: 0, b: 1 }, Box::new(Formula::Pred(p)));
/// let t = tighten(&f, &sys, &w, &TighteningSettings::default(), 0).unwrap();
/// // k = 1: sigma = 1, Delta = sqrt(0.9 / 0.1) = 3.
/// assert!((t.margins[1].margin - 3.0).abs() < 1e-12);
/// ```
pub fn tighten(
    formula: &Formula,
    system: &LinearSystem,
    disturbance: &Disturbance,
    settings: &TighteningSettings,
    t0: usize,
) -> Result<Tightened, RiskError> {
    check_bound(settings.default_delta)?;
    let n = check_system(system, disturbance)?;
    let h = checked_horizon(formula, t0)?;
    let k_max = settings.saturate_after_steps.map_or(h, |s| s.min(h));
    let spread = match settings.method {
        TighteningMethod::Empirical => {
            Spread::Samples(error_samples(system, disturbance, settings, t0, k_max)?)
        }
        _ => Spread::Covariances(system.prediction_covariances(&disturbance.cov, t0, k_max)?),
    };
    let mut ctx = Ctx {
        n,
        names: &system.variables,
        dt: system.dt,
        t0,
        last_step: t0 + h,
        settings,
        spread,
        margins: Vec::new(),
    };
    let formula = ctx.rewrite(formula, 0)?;
    Ok(Tightened {
        formula,
        margins: ctx.margins,
    })
}

/// The risk bound of a predicate must be in the open interval (0, 1).
fn check_bound(delta: f64) -> Result<(), RiskError> {
    if delta > 0.0 && delta < 1.0 {
        Ok(())
    } else {
        Err(RiskError::Delta(delta))
    }
}

/// Dimensions of `A_t` (all n×n), of the variables and of the disturbance.
fn check_system(system: &LinearSystem, w: &Disturbance) -> Result<usize, RiskError> {
    let n = system.variables.len();
    if system.a.is_empty() {
        return Err(RiskError::Invalid("system has no A matrix".into()));
    }
    if system.a.iter().any(|a| a.nrows() != n || a.ncols() != n) {
        return Err(RiskError::Invalid(format!(
            "every A_t must be {n}x{n} (the number of state variables)"
        )));
    }
    if w.mean.len() != n || w.cov.nrows() != n || w.cov.ncols() != n {
        return Err(RiskError::Invalid(format!(
            "disturbance must have dimension {n} (mean {}, covariance {}x{})",
            w.mean.len(),
            w.cov.nrows(),
            w.cov.ncols()
        )));
    }
    if system.a.iter().any(|a| a.iter().any(|v| !v.is_finite()))
        || w.cov.iter().chain(w.mean.iter()).any(|v| !v.is_finite())
    {
        return Err(RiskError::Invalid(
            "non-finite system or disturbance entry".into(),
        ));
    }
    check_covariance("disturbance covariance", &w.cov, n)?;
    Ok(n)
}

/// Simulated prediction errors `X̂_j` for `j = 0 ..= k` (`[j][sample]`).
fn error_samples(
    system: &LinearSystem,
    w: &Disturbance,
    settings: &TighteningSettings,
    t0: usize,
    k: usize,
) -> Result<Vec<Vec<DVector<f64>>>, RiskError> {
    if settings.samples == 0 {
        return Err(RiskError::Invalid(
            "the empirical method needs at least one sample".into(),
        ));
    }
    let n = w.mean.len();
    let mut sampler = w.sampler(settings.seed)?;
    let mut out = vec![Vec::with_capacity(settings.samples); k + 1];
    for _ in 0..settings.samples {
        let mut e = DVector::zeros(n);
        out[0].push(e.clone());
        for (j, slot) in out.iter_mut().enumerate().skip(1) {
            e = system.a_at(t0 + j - 1) * e + (sampler.sample() - &w.mean);
            slot.push(e.clone());
        }
    }
    Ok(out)
}

/// What the margins are computed from.
enum Spread {
    Covariances(Vec<DMatrix<f64>>),
    Samples(Vec<Vec<DVector<f64>>>),
}

struct Ctx<'a> {
    n: usize,
    names: &'a [String],
    dt: f64,
    t0: usize,
    last_step: usize,
    settings: &'a TighteningSettings,
    spread: Spread,
    margins: Vec<MarginEntry>,
}

impl Ctx<'_> {
    fn rewrite(&mut self, f: &Formula, depth: usize) -> Result<Formula, RiskError> {
        if depth > MAX_DEPTH {
            return Err(too_deep());
        }
        let d = depth + 1;
        Ok(match f {
            Formula::True => Formula::True,
            Formula::False => Formula::False,
            Formula::Pred(p) => Formula::Pred(self.tighten_pred(p, false, f)?),
            Formula::NotPred(p) => Formula::Pred(self.tighten_pred(p, true, f)?),
            Formula::And(cs) => Formula::And(self.rewrite_all(cs, d)?),
            Formula::Or(cs) => Formula::Or(self.rewrite_all(cs, d)?),
            Formula::Until(i, l, r) => Formula::Until(
                *i,
                Box::new(self.rewrite(l, d)?),
                Box::new(self.rewrite(r, d)?),
            ),
            Formula::Release(i, l, r) => Formula::Release(
                *i,
                Box::new(self.rewrite(l, d)?),
                Box::new(self.rewrite(r, d)?),
            ),
            Formula::Eventually(i, g) => Formula::Eventually(*i, Box::new(self.rewrite(g, d)?)),
            Formula::Always(i, g) => Formula::Always(*i, Box::new(self.rewrite(g, d)?)),
            Formula::Not(_) | Formula::Implies(_, _) => return Err(not_nnf()),
        })
    }

    fn rewrite_all(&mut self, cs: &[Formula], depth: usize) -> Result<Vec<Formula>, RiskError> {
        cs.iter().map(|c| self.rewrite(c, depth)).collect()
    }

    /// `π` → `π̄` (negated first when `negate`, the ¬π case), with margins.
    fn tighten_pred(
        &mut self,
        p: &Predicate,
        negate: bool,
        written: &Formula,
    ) -> Result<Predicate, RiskError> {
        let delta = p.delta.unwrap_or(self.settings.default_delta);
        check_bound(delta)?;
        if let Some(&(i, _)) = p.coeffs.iter().find(|(i, _)| *i >= self.n) {
            return Err(RiskError::Invalid(format!(
                "predicate uses variable index {i} but the system has {} states",
                self.n
            )));
        }
        let sign = if negate { -1.0 } else { 1.0 };
        let mut out = p.clone();
        out.coeffs = p.coeffs.iter().map(|&(i, c)| (i, sign * c)).collect();
        out.constant = sign * p.constant;
        let a = DVector::from_vec(out.dense(self.n));
        let text = written.display_with(self.names, self.dt).to_string();
        let mut margin = vec![0.0; self.last_step + 1];
        for (tau, m) in margin.iter_mut().enumerate().skip(self.t0) {
            let extra = self.margin(&a, tau - self.t0, delta)?;
            // ¬(α − m₀ ≥ 0) is −α + m₀ > 0: an existing margin changes sign with α.
            *m = sign * p.margin_at(tau) + extra;
            self.margins.push(MarginEntry {
                predicate: text.clone(),
                step: tau,
                margin: extra,
            });
        }
        out.margin = margin;
        Ok(out)
    }

    /// The margin of `a'ᵀ X̂` after `k` prediction steps.
    fn margin(&self, a: &DVector<f64>, k: usize, delta: f64) -> Result<f64, RiskError> {
        let k = self.settings.saturate_after_steps.map_or(k, |s| s.min(k));
        if k == 0 {
            return Ok(0.0);
        }
        match &self.spread {
            Spread::Covariances(covs) => {
                let cov = &covs[k.min(covs.len() - 1)];
                let sigma = (a.dot(&(cov * a))).max(0.0).sqrt();
                let factor = match self.settings.method {
                    TighteningMethod::GaussVar => normal_quantile(1.0 - delta),
                    TighteningMethod::GaussCvar => cvar_factor(delta),
                    _ => dr_factor(delta),
                };
                Ok(factor * sigma)
            }
            Spread::Samples(samples) => {
                let at_k = &samples[k.min(samples.len() - 1)];
                let values: Vec<f64> = at_k.iter().map(|e| -a.dot(e)).collect();
                RiskMeasure::Var { delta }.from_samples(&values)
            }
        }
    }
}

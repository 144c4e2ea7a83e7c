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
use crate::system::linalg::{fixed_congruence, fixed_matvec};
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
/// let sys = LinearSystem::new(vec!["x".into()], vec!["u".into()],
///     DMatrix::from_element(1, 1, 1.0), DMatrix::from_element(1, 1, 1.0), 1.0).unwrap();
/// let w = Disturbance::new(DVector::zeros(1), DMatrix::from_element(1, 1, 1.0),
///     NoiseModel::Gaussian).unwrap();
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
    let written = formula.predicates();
    if written.len().saturating_mul(h + 1) > MAX_MARGINS {
        return Err(RiskError::Invalid(format!(
            "{} predicates over {} steps exceed the limit of {MAX_MARGINS} margins \
             (predicates x (len + 1))",
            written.len(),
            h + 1
        )));
    }
    let mut atoms = Vec::with_capacity(written.len());
    for (p, negated) in written {
        let delta = p.delta.unwrap_or(settings.default_delta);
        check_bound(delta)?;
        if let Some(&(i, _)) = p.coeffs.iter().find(|(i, _)| *i >= n) {
            return Err(RiskError::Invalid(format!(
                "predicate uses variable index {i} but the system has {n} states"
            )));
        }
        let sign = if negated { -1.0 } else { 1.0 };
        let mut a = DVector::zeros(n);
        for &(i, c) in &p.coeffs {
            a[i] += sign * c;
        }
        atoms.push((a, delta));
    }
    let table = margin_table(system, disturbance, settings, t0, k_max, &atoms)?;
    let mut ctx = Ctx {
        names: system.variables(),
        dt: system.dt(),
        t0,
        last_step: t0 + h,
        table,
        next: 0,
        margins: Vec::with_capacity(atoms.len() * (h + 1)),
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
    let n = system.variables().len();
    if system.a_matrices().is_empty() {
        return Err(RiskError::Invalid("system has no A matrix".into()));
    }
    if system
        .a_matrices()
        .iter()
        .any(|a| a.nrows() != n || a.ncols() != n)
    {
        return Err(RiskError::Invalid(format!(
            "every A_t must be {n}x{n} (the number of state variables)"
        )));
    }
    if w.mean().len() != n || w.cov().nrows() != n || w.cov().ncols() != n {
        return Err(RiskError::Invalid(format!(
            "disturbance must have dimension {n} (mean {}, covariance {}x{})",
            w.mean().len(),
            w.cov().nrows(),
            w.cov().ncols()
        )));
    }
    if system
        .a_matrices()
        .iter()
        .any(|a| a.iter().any(|v| !v.is_finite()))
        || w.cov()
            .iter()
            .chain(w.mean().iter())
            .any(|v| !v.is_finite())
    {
        return Err(RiskError::Invalid(
            "non-finite system or disturbance entry".into(),
        ));
    }
    check_covariance("disturbance covariance", w.cov(), n)?;
    Ok(n)
}

/// Most empirical samples [`tighten`] draws (`TighteningSettings::samples`).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Most sampled state values the empirical method holds at once, `samples × states`
/// (2²⁶ values, 512 MiB): the samples advance one step at a time, so memory does not grow
/// with the horizon.
pub const MAX_SAMPLE_VALUES: usize = 1 << 26;

/// Most margins one call computes, `predicates × (len(φ) + 1)` (each is a [`MarginEntry`]
/// and an entry of a predicate's margin vector).
pub const MAX_MARGINS: usize = 2_000_000;

/// The margin table `[predicate][k]` for `k = 0 ..= k_max` prediction steps, computed one
/// step at a time: memory is one covariance (or one set of sampled states) plus the table.
fn margin_table(
    system: &LinearSystem,
    w: &Disturbance,
    settings: &TighteningSettings,
    t0: usize,
    k_max: usize,
    atoms: &[(DVector<f64>, f64)],
) -> Result<Vec<Vec<f64>>, RiskError> {
    let mut table = vec![vec![0.0; k_max + 1]; atoms.len()];
    if atoms.is_empty() || k_max == 0 {
        return Ok(table);
    }
    match settings.method {
        TighteningMethod::Empirical => {
            empirical_table(system, w, settings, t0, k_max, atoms, &mut table)?
        }
        _ => {
            let factor = |delta: f64| match settings.method {
                TighteningMethod::GaussVar => normal_quantile(1.0 - delta),
                TighteningMethod::GaussCvar => cvar_factor(delta),
                _ => dr_factor(delta),
            };
            let variances = variance_table(system, w.cov(), t0, k_max, atoms);
            for (i, (row, (_, delta))) in table.iter_mut().zip(atoms).enumerate() {
                let f = factor(*delta);
                for k in 1..=k_max {
                    let m = f * variances[i][k].max(0.0).sqrt();
                    if !m.is_finite() {
                        return Err(non_finite(k, variances[i][k]));
                    }
                    row[k] = m;
                }
            }
        }
    }
    Ok(table)
}

fn non_finite(k: usize, value: f64) -> RiskError {
    RiskError::Invalid(format!(
        "the prediction-error spread after {k} steps is not finite ({value}): the system \
         grows too fast for this horizon"
    ))
}

/// `a'ᵀ Σ_k a'` for every atom and `k ≤ k_max`. With one `A` and fewer atoms than
/// states, `Σ_k = Σ_{j<k} Aʲ Σ_W (Aʲ)ᵀ` gives `a'ᵀ Σ_k a' = Σ_{j<k} vⱼᵀ Σ_W vⱼ` with
/// `vⱼ = (Aᵀ)ʲ a'` (O(n²) per atom and step); otherwise the covariance recursion
/// (O(n³) per step).
fn variance_table(
    system: &LinearSystem,
    cov_w: &DMatrix<f64>,
    t0: usize,
    k_max: usize,
    atoms: &[(DVector<f64>, f64)],
) -> Vec<Vec<f64>> {
    let n = cov_w.nrows();
    let mut out = vec![vec![0.0; k_max + 1]; atoms.len()];
    if system.a_matrices().len() == 1 && atoms.len() < n {
        let at = system.a_matrices()[0].transpose();
        for (row, (a, _)) in out.iter_mut().zip(atoms) {
            let mut v = a.clone();
            let mut acc = 0.0;
            for slot in row.iter_mut().skip(1) {
                acc += v.dot(&fixed_matvec(cov_w, &v));
                *slot = acc;
                v = fixed_matvec(&at, &v);
            }
        }
        return out;
    }
    let mut p = DMatrix::zeros(n, n);
    for k in 1..=k_max {
        p = fixed_congruence(system.a_at(t0 + k - 1), &p) + cov_w;
        // Keep the result exactly symmetric (rounding can break it by an ulp).
        p = (&p + p.transpose()) * 0.5;
        for (row, (a, _)) in out.iter_mut().zip(atoms) {
            row[k] = a.dot(&fixed_matvec(&p, a));
        }
    }
    out
}

/// Empirical margins `VaR_δ(−a'ᵀX̂_k)`: `samples` prediction errors advanced one step at a
/// time (`X̂_0 = 0`, `X̂_{j+1} = A_{t0+j} X̂_j + W − W̄`).
fn empirical_table(
    system: &LinearSystem,
    w: &Disturbance,
    settings: &TighteningSettings,
    t0: usize,
    k_max: usize,
    atoms: &[(DVector<f64>, f64)],
    table: &mut [Vec<f64>],
) -> Result<(), RiskError> {
    let samples = settings.samples;
    let n = w.mean().len();
    if samples == 0 || samples > MAX_SAMPLES {
        return Err(RiskError::Invalid(format!(
            "the empirical method needs between 1 and {MAX_SAMPLES} samples (got {samples})"
        )));
    }
    if samples.saturating_mul(n.max(1)) > MAX_SAMPLE_VALUES {
        return Err(RiskError::Invalid(format!(
            "{samples} samples of {n} states exceed the limit of {MAX_SAMPLE_VALUES} sampled \
             values (samples x states)"
        )));
    }
    let mut sampler = w.sampler(settings.seed)?;
    let mut states = vec![0.0; samples * n];
    let mut values = vec![0.0; samples];
    let mut next = vec![0.0; n];
    for k in 1..=k_max {
        let a = system.a_at(t0 + k - 1);
        for e in states.chunks_exact_mut(n.max(1)).take(samples) {
            let d = sampler.sample();
            for (i, slot) in next.iter_mut().enumerate() {
                let mut acc = 0.0;
                for (j, ej) in e.iter().enumerate() {
                    acc += a[(i, j)] * ej;
                }
                *slot = acc + (d[i] - w.mean()[i]);
            }
            e.copy_from_slice(&next);
        }
        for (row, (a, delta)) in table.iter_mut().zip(atoms) {
            for (v, e) in values.iter_mut().zip(states.chunks_exact(n.max(1))) {
                *v = -e.iter().zip(a.iter()).map(|(x, c)| x * c).sum::<f64>();
            }
            row[k] = RiskMeasure::Var { delta: *delta }
                .from_samples(&values)
                .map_err(|_| non_finite(k, f64::NAN))?;
        }
    }
    Ok(())
}

struct Ctx<'a> {
    names: &'a [String],
    dt: f64,
    t0: usize,
    last_step: usize,
    /// `[predicate][k]`, predicates in [`Formula::predicates`] order.
    table: Vec<Vec<f64>>,
    /// The next predicate's row of `table`.
    next: usize,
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

    /// `π` → `π̄` (negated first when `negate`, the ¬π case), with margins. Predicates
    /// come in [`Formula::predicates`] order (left to right), the order of `table`.
    fn tighten_pred(
        &mut self,
        p: &Predicate,
        negate: bool,
        written: &Formula,
    ) -> Result<Predicate, RiskError> {
        let row = self
            .table
            .get(self.next)
            .ok_or_else(|| RiskError::Invalid("predicate count changed during the walk".into()))?;
        self.next += 1;
        let sign = if negate { -1.0 } else { 1.0 };
        let mut out = p.clone();
        out.coeffs = p.coeffs.iter().map(|&(i, c)| (i, sign * c)).collect();
        out.constant = sign * p.constant;
        let text = written.display_with(self.names, self.dt).to_string();
        let mut margin = vec![0.0; self.last_step + 1];
        for (tau, m) in margin.iter_mut().enumerate().skip(self.t0) {
            // k' = min(τ − t0, saturate_after_steps) = min(τ − t0, k_max)
            let extra = row[(tau - self.t0).min(row.len() - 1)];
            // ¬(α − m₀ ≥ 0) is −α + m₀ > 0: an existing margin changes sign with α.
            *m = sign * p.margin_at(tau) + extra;
            if !m.is_finite() {
                return Err(RiskError::Invalid(format!(
                    "margin of {text} at step {tau} is not finite"
                )));
            }
            self.margins.push(MarginEntry {
                predicate: text.clone(),
                step: tau,
                margin: extra,
            });
        }
        out.margin = margin;
        Ok(out)
    }
}

//! STL risk semantics, Definition 1 of the paper: the risk of violation
//! `R((Ξ, t) ⊭ φ)` of an NNF formula for a stochastic run `Ξ` and a risk measure `ρ`,
//!
//! * `R(⊤) = −∞`, `R(⊥) = +∞`, `R(π) = ρ(−α(X_t))`, `R(¬π) = ρ(α(X_t))`,
//! * `R(φ ∧ φ') = max`, `R(φ ∨ φ') = min`,
//! * `R(φ U[a,b] φ') = min_{i∈[a,b]} max(R(φ', t+i), max_{j∈[0,i]} R(φ, t+j))`,
//! * `R(φ R[a,b] φ') = max_{i∈[a,b]} min(R(φ', t+i), min_{j∈[0,i]} R(φ, t+j))`,
//!
//! with `F[a,b] φ = ⊤ U[a,b] φ` and `G[a,b] φ = ⊥ R[a,b] φ`. The value comes with the
//! atomic constraint (predicate, step, polarity) that determines it (the arg max / arg min
//! through the recursion; none for a value of ⊤ or ⊥). A predicate's margin, if any, is
//! part of it: `α(x) − margin(t)` is used.
//!
//! Two descriptions of `X_t` are provided: sample trajectories (the empirical
//! distribution, [`risk_of_violation`]), and per-step means and covariances
//! ([`risk_of_violation_moments`]) for which `α(X_t)` is treated as Gaussian
//! `N(aᵀμ_t + b, aᵀΣ_t a)` (expectation, mean–variance, VaR, CVaR, EVaR closed forms;
//! worst case `+∞` unless `σ = 0`) or, for the DR measures, as any distribution with
//! those moments. [`risk_with`] takes any atom oracle.
use super::gaussian;
use super::measures::{RiskError, RiskMeasure};
use super::walk::{checked_horizon, not_nnf, too_deep, MAX_DEPTH};
use crate::stl::{Formula, Interval, Predicate, Trace};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Which side of a predicate an atomic risk constraint measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Polarity {
    /// `π`: the risk is `ρ(−α(X_t))`.
    Positive,
    /// `¬π`: the risk is `ρ(α(X_t))`.
    Negative,
}

impl Polarity {
    /// The sign `s` such that the measured random variable is `s · α(X_t)`.
    pub fn sign(self) -> f64 {
        match self {
            Polarity::Positive => -1.0,
            Polarity::Negative => 1.0,
        }
    }
}

/// An atomic constraint: a predicate at an absolute step with a polarity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Atom {
    /// The predicate.
    pub predicate: Predicate,
    /// Absolute step.
    pub step: usize,
    /// `Positive` for `π`, `Negative` for `¬π`.
    pub polarity: Polarity,
}

/// A risk of violation and the atom that determines it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RiskValue {
    /// `R((Ξ, t) ⊭ φ)`; `−∞` / `+∞` for values of ⊤ / ⊥.
    pub value: f64,
    /// The deciding atom (`None` when the value comes from ⊤ or ⊥).
    pub atom: Option<Atom>,
}

/// Per-step first two moments of the state: `means[t]`, `covs[t]`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateMoments {
    /// `E X_t`.
    pub means: Vec<DVector<f64>>,
    /// `Cov X_t`.
    pub covs: Vec<DMatrix<f64>>,
}

/// Definition 1 on sample trajectories (each run weighted `1/N`).
///
/// # Errors
/// [`RiskError`] for bad measure parameters, no runs, a run shorter than the formula
/// needs, a variable index beyond a run's width, a non-NNF or too deep formula, or an
/// interval with `a > b`.
///
/// ```
/// use riskstl::risk::semantics::risk_of_violation;
/// use riskstl::risk::RiskMeasure;
/// use riskstl::stl::{Formula, Predicate, Trace};
/// // π = {x − 1 ≥ 0}; four runs with x_0 = 0, 1, 2, 3, so −α(X_0) = 1, 0, −1, −2.
/// let runs: Vec<Trace> = (0..4)
///     .map(|i| Trace::new(vec!["x".into()], vec![i as f64]))
///     .collect::<Result<_, _>>()
///     .unwrap();
/// let p = Predicate { coeffs: vec![(0, 1.0)], constant: -1.0, margin: vec![], delta: None,
///     origin: None };
/// let r = risk_of_violation(&Formula::Pred(p), &runs, &RiskMeasure::Cvar { delta: 0.5 }, 0)
///     .unwrap();
/// assert_eq!(r.value, 0.5); // the mean of the worse half {1, 0}
/// assert_eq!(r.atom.unwrap().step, 0);
/// ```
pub fn risk_of_violation(
    formula: &Formula,
    runs: &[Trace],
    measure: &RiskMeasure,
    t: usize,
) -> Result<RiskValue, RiskError> {
    measure.validate()?;
    if runs.is_empty() {
        return Err(RiskError::Invalid("no runs given".into()));
    }
    let mut values = Vec::with_capacity(runs.len());
    risk_with(formula, t, |p, step, pol| {
        values.clear();
        for (r, run) in runs.iter().enumerate() {
            let width = run.variables().len();
            check_width(p, width)?;
            if width == 0 || run.data().len() % width != 0 || step >= run.len() {
                return Err(RiskError::Invalid(format!(
                    "run {r} has {} steps but the formula needs step {step}",
                    run.len()
                )));
            }
            values.push(pol.sign() * p.value(run.row(step), step));
        }
        measure.from_samples(&values)
    })
}

fn check_width(p: &Predicate, width: usize) -> Result<(), RiskError> {
    match p.coeffs.iter().find(|(i, _)| *i >= width) {
        Some((i, _)) => Err(RiskError::Invalid(format!(
            "predicate uses variable index {i} but the state has {width} entries"
        ))),
        None => Ok(()),
    }
}

/// Definition 1 for a moment description of `X_t` (see the module docs).
///
/// # Errors
/// As [`risk_of_violation`], plus mismatched mean/covariance sizes or missing steps.
pub fn risk_of_violation_moments(
    formula: &Formula,
    moments: &StateMoments,
    measure: &RiskMeasure,
    t: usize,
) -> Result<RiskValue, RiskError> {
    measure.validate()?;
    risk_with(formula, t, |p, step, pol| {
        let (Some(mu), Some(cov)) = (moments.means.get(step), moments.covs.get(step)) else {
            return Err(RiskError::Invalid(format!(
                "moments given for {} steps but the formula needs step {step}",
                moments.means.len().min(moments.covs.len())
            )));
        };
        let n = mu.len();
        check_width(p, n)?;
        if cov.nrows() != n || cov.ncols() != n {
            return Err(RiskError::Invalid(format!(
                "covariance at step {step} is not {n}x{n}"
            )));
        }
        let a = DVector::from_vec(p.dense(n));
        let mean = pol.sign() * p.value(mu.as_slice(), step);
        let sigma = a.dot(&(cov * &a)).max(0.0).sqrt();
        gaussian_measure(measure, mean, sigma)
    })
}

/// A measure of `N(μ, σ²)` (or of the moment set, for the DR measures).
///
/// # Errors
/// [`RiskError`] for bad parameters.
pub fn gaussian_measure(measure: &RiskMeasure, mu: f64, sigma: f64) -> Result<f64, RiskError> {
    measure.validate()?;
    match *measure {
        RiskMeasure::Expectation => Ok(mu),
        RiskMeasure::WorstCase => Ok(if sigma > 0.0 { f64::INFINITY } else { mu }),
        RiskMeasure::MeanVariance { lambda } => Ok(mu + lambda * sigma * sigma),
        RiskMeasure::Var { delta } => gaussian::var(mu, sigma, delta),
        RiskMeasure::Cvar { delta } => gaussian::cvar(mu, sigma, delta),
        RiskMeasure::Evar { delta } => gaussian::evar(mu, sigma, delta),
        RiskMeasure::DrVar { delta } => gaussian::dr_var(mu, sigma, delta),
        RiskMeasure::DrCvar { delta } => gaussian::dr_cvar(mu, sigma, delta),
    }
}

/// Definition 1 with an arbitrary atom oracle `risk(predicate, step, polarity)`.
///
/// # Errors
/// Whatever the oracle returns, a non-NNF or too deep formula, a horizon beyond
/// [`super::walk::MAX_HORIZON`], or an interval `a > b`.
pub fn risk_with<F>(formula: &Formula, t: usize, mut risk: F) -> Result<RiskValue, RiskError>
where
    F: FnMut(&Predicate, usize, Polarity) -> Result<f64, RiskError>,
{
    checked_horizon(formula, t)?;
    let sig = signal(formula, t, 1, &mut risk, 0)?;
    let (value, atom) = sig.first().copied().unwrap_or((f64::NEG_INFINITY, None));
    Ok(RiskValue {
        value,
        atom: atom.map(|(p, step, polarity)| Atom {
            predicate: p.clone(),
            step,
            polarity,
        }),
    })
}

type AtomRef<'a> = Option<(&'a Predicate, usize, Polarity)>;
type Val<'a> = (f64, AtomRef<'a>);
type Signal<'a> = Vec<Val<'a>>;

/// The identity of max (`−∞`) or min (`+∞`).
fn identity<'a>(max: bool) -> Val<'a> {
    (
        if max {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        },
        None,
    )
}

/// `y` if it is strictly larger (`max`) / smaller (`!max`) than `x`, else `x` (so ties
/// keep the earlier atom).
fn pick<'a>(max: bool, x: Val<'a>, y: Val<'a>) -> Val<'a> {
    if (max && y.0 > x.0) || (!max && y.0 < x.0) {
        y
    } else {
        x
    }
}

/// The risk of `f` at steps `from .. from + count`.
fn signal<'a, F>(
    f: &'a Formula,
    from: usize,
    count: usize,
    risk: &mut F,
    depth: usize,
) -> Result<Signal<'a>, RiskError>
where
    F: FnMut(&Predicate, usize, Polarity) -> Result<f64, RiskError>,
{
    if depth > MAX_DEPTH {
        return Err(too_deep());
    }
    let d = depth + 1;
    let mut atom = |p: &'a Predicate, pol: Polarity| -> Result<Signal<'a>, RiskError> {
        (from..from + count)
            .map(|s| Ok((risk(p, s, pol)?, Some((p, s, pol)))))
            .collect()
    };
    match f {
        Formula::True => Ok(vec![identity(true); count]),
        Formula::False => Ok(vec![identity(false); count]),
        Formula::Pred(p) => atom(p, Polarity::Positive),
        Formula::NotPred(p) => atom(p, Polarity::Negative),
        Formula::And(cs) | Formula::Or(cs) => {
            // ∧ → max, ∨ → min.
            let max = matches!(f, Formula::And(_));
            let mut acc: Signal<'a> = vec![identity(max); count];
            for c in cs {
                let s = signal(c, from, count, risk, d)?;
                for (a, v) in acc.iter_mut().zip(s) {
                    *a = pick(max, *a, v);
                }
            }
            Ok(acc)
        }
        Formula::Until(i, l, r) | Formula::Release(i, l, r) => {
            check_interval(i)?;
            let ls = signal(l, from, count + i.b, risk, d)?;
            let rs = signal(r, from, count + i.b, risk, d)?;
            let until = matches!(f, Formula::Until(..));
            Ok(until_release(&ls, &rs, *i, count, until))
        }
        Formula::Eventually(i, g) | Formula::Always(i, g) => {
            // F = ⊤ U → min over the window; G = ⊥ R → max.
            check_interval(i)?;
            let gs = signal(g, from, count + i.b, risk, d)?;
            let max = matches!(f, Formula::Always(..));
            Ok((0..count)
                .map(|s| {
                    gs[s + i.a..=s + i.b]
                        .iter()
                        .fold(identity(max), |a, b| pick(max, a, *b))
                })
                .collect())
        }
        Formula::Not(_) | Formula::Implies(_, _) => Err(not_nnf()),
    }
}

fn check_interval(i: &Interval) -> Result<(), RiskError> {
    if i.a > i.b {
        return Err(RiskError::Invalid(format!(
            "interval [{}, {}] has a > b",
            i.a, i.b
        )));
    }
    Ok(())
}

/// Until (`min_i max(r_{s+i}, max_{j≤i} l_{s+j})`) or its dual Release (`max`/`min`
/// swapped), for `count` start steps from child signals of length `count + b`.
fn until_release<'a>(
    ls: &Signal<'a>,
    rs: &Signal<'a>,
    i: Interval,
    count: usize,
    until: bool,
) -> Signal<'a> {
    (0..count)
        .map(|s| {
            let mut running = identity(until);
            let mut best = identity(!until);
            for k in 0..=i.b {
                running = pick(until, running, ls[s + k]);
                if k >= i.a {
                    best = pick(!until, best, pick(until, rs[s + k], running));
                }
            }
            best
        })
        .collect()
}

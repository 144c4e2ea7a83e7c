//! Boolean and quantitative (robustness) semantics on discrete-time traces (Section III).
//!
//! Robustness follows the same min/max structure as the Boolean semantics: `ρ(π, t) =
//! α(x_t) − margin(t)`, `ρ(¬π) = −ρ(π)`, `ρ(⊤) = +∞`, `ρ(⊥) = −∞`, `∧`/`∨` are `min`/`max`,
//! `ρ(φ U[a,b] ψ, t) = max_{i∈[a,b]} min(ρ(ψ, t+i), min_{j∈[0,i]} ρ(φ, t+j))` and release is
//! its dual (`F`, `G` are `max`, `min` over `[t+a, t+b]`). So `ρ > 0` implies the formula
//! holds and `ρ < 0` that it is violated (at `ρ = 0` either can happen). The Boolean
//! semantics is computed by the same code on the values `±1`.
//!
//! Cost: every operator is O(n) in the trace length, independent of the interval width.
//! `F`/`G` use a monotone-deque sliding window. Until uses the lattice identity
//! `φ U[a,b] ψ = G[0,a] φ ∧ F[a,b] ψ ∧ (φ U ψ)(· + a)` where `φ U ψ` is the unbounded
//! until to the end of the trace, computed backwards by
//! `w(s) = min(ρφ(s), max(ρψ(s), w(s+1)))` (it holds in the two-element lattice, hence in
//! every distributive lattice, in particular `(ℝ, max, min)`); release is the dual.
//! Whole signals are computed in blocks of 16384 steps (plus the formula's horizon), so
//! the intermediate signals stay in cache and memory does not grow with the trace.
//!
//! The paper evaluates a formula at `t` on `x_t … x_{t+N}` with `N ≥ len(φ)`: a trace
//! with fewer than `t + len(φ) + 1` steps is an [`EvalError::TraceTooShort`]. The
//! evaluator recurses once per nesting level (parsed formulas are at most
//! [`super::ParseOptions::max_depth`] deep).

use super::ast::Formula;
use super::trace::Trace;
use super::window::{sliding, unbounded};

/// Evaluation error.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The trace is shorter than the formula needs (`t + len(φ) + 1` steps).
    #[error("trace has {have} steps but the formula needs {need}")]
    TraceTooShort {
        /// needed
        need: usize,
        /// available
        have: usize,
    },
    /// A hand-built formula has an interval with `a > b` (the parser never builds one).
    #[error("interval [{a}, {b}] is empty")]
    EmptyInterval {
        /// lower end
        a: usize,
        /// upper end
        b: usize,
    },
    /// The formula uses more state variables than the trace has columns.
    #[error("the formula uses {need} state variables but the trace has {have} columns")]
    VariableCountMismatch {
        /// needed (largest variable index + 1)
        need: usize,
        /// trace columns
        have: usize,
    },
}

/// Which semantics to compute.
#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Robust,
    Boolean,
}

/// Robustness at step `t`.
///
/// ```
/// use riskstl::stl::{parse, robustness, ParseOptions, Trace};
/// let spec = parse("F[0,2] x >= 1", &ParseOptions::default()).unwrap();
/// let trace = Trace::new(vec!["x".into()], vec![0.0, 3.0, 1.5, -2.0]).unwrap();
/// assert_eq!(robustness(&spec.formula, &trace, 0).unwrap(), 2.0);
/// assert_eq!(robustness(&spec.formula, &trace, 1).unwrap(), 2.0);
/// assert!(robustness(&spec.formula, &trace, 2).is_err()); // needs steps 2..=4
/// ```
///
/// # Errors
/// [`EvalError::TraceTooShort`] if the trace has fewer than `t + len(φ) + 1` steps,
/// [`EvalError::VariableCountMismatch`] if the formula uses more variables than the trace
/// has columns, [`EvalError::EmptyInterval`] for a hand-built interval with `a > b`.
pub fn robustness(f: &Formula, trace: &Trace, t: usize) -> Result<f64, EvalError> {
    at(f, trace, t, Mode::Robust)
}

/// Robustness at every step `t` where it is defined, `0 <= t < n - len(φ)`.
///
/// # Errors
/// As [`robustness`] at `t = 0`.
pub fn robustness_signal(f: &Formula, trace: &Trace) -> Result<Vec<f64>, EvalError> {
    let len = check(f, trace, 0)?;
    Ok(blocked(f, trace, len, Mode::Robust))
}

/// Boolean satisfaction at step `t`.
///
/// # Errors
/// As [`robustness`].
pub fn satisfied(f: &Formula, trace: &Trace, t: usize) -> Result<bool, EvalError> {
    Ok(at(f, trace, t, Mode::Boolean)? > 0.0)
}

/// Boolean satisfaction at every step where it is defined, `0 <= t < n - len(φ)`.
///
/// # Errors
/// As [`robustness`] at `t = 0`.
pub fn satisfied_signal(f: &Formula, trace: &Trace) -> Result<Vec<bool>, EvalError> {
    let len = check(f, trace, 0)?;
    let s = blocked(f, trace, len, Mode::Boolean);
    Ok(s.into_iter().map(|v| v > 0.0).collect())
}

/// Validate and return `len(φ)`.
fn check(f: &Formula, trace: &Trace, t: usize) -> Result<usize, EvalError> {
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        if let Formula::Until(iv, ..)
        | Formula::Release(iv, ..)
        | Formula::Eventually(iv, _)
        | Formula::Always(iv, _) = g
        {
            if iv.a > iv.b {
                return Err(EvalError::EmptyInterval { a: iv.a, b: iv.b });
            }
        }
        stack.extend(g.children());
    }
    let need_vars = f.variable_count();
    if need_vars > trace.variables().len() {
        return Err(EvalError::VariableCountMismatch {
            need: need_vars,
            have: trace.variables().len(),
        });
    }
    let len = f.horizon();
    let need = t.saturating_add(len).saturating_add(1);
    if trace.len() < need {
        return Err(EvalError::TraceTooShort {
            need,
            have: trace.len(),
        });
    }
    Ok(len)
}

fn at(f: &Formula, trace: &Trace, t: usize, mode: Mode) -> Result<f64, EvalError> {
    let len = check(f, trace, t)?;
    let s = signal(f, trace, t, len + 1, mode);
    Ok(s.first().copied().unwrap_or(f64::NAN))
}

/// Steps per block of [`blocked`].
const BLOCK: usize = 1 << 14;

/// The whole signal, computed block by block: block `[t0, t0 + k)` needs the samples
/// `[t0, t0 + k + len)`. Blocks keep the intermediate signals in cache; the overlap costs
/// `len` extra steps per block, and blocks are at least `len` long, so the total work
/// stays O(n) per operator. (The until identity holds for any end of the trace at or
/// after `t + b`, so cutting the trace at a block end does not change the values.)
fn blocked(f: &Formula, trace: &Trace, len: usize, mode: Mode) -> Vec<f64> {
    let total = trace.len() - len;
    let block = BLOCK.max(len);
    let mut out = Vec::with_capacity(total);
    let mut t0 = 0;
    while t0 < total {
        let k = block.min(total - t0);
        out.extend(signal(f, trace, t0, k + len, mode));
        t0 += k;
    }
    out
}

/// The semantics of `f` at `offset + k` for `k < count - len(f)`, using only the steps
/// `offset .. offset + count` of the trace (which must exist).
fn signal(f: &Formula, trace: &Trace, offset: usize, count: usize, mode: Mode) -> Vec<f64> {
    let sig = |g: &Formula| signal(g, trace, offset, count, mode);
    let (top, bottom) = match mode {
        Mode::Robust => (f64::INFINITY, f64::NEG_INFINITY),
        Mode::Boolean => (1.0, -1.0),
    };
    match f {
        Formula::True => vec![top; count],
        Formula::False => vec![bottom; count],
        Formula::Pred(p) | Formula::NotPred(p) => {
            let sign = if matches!(f, Formula::NotPred(_)) {
                -1.0
            } else {
                1.0
            };
            let n = trace.variables().len();
            trace.data()[offset * n..(offset + count) * n]
                .chunks_exact(n)
                .enumerate()
                .map(|(k, x)| {
                    let v = p.value(x, offset + k);
                    sign * match mode {
                        Mode::Robust => v,
                        Mode::Boolean if v >= 0.0 => 1.0,
                        Mode::Boolean => -1.0,
                    }
                })
                .collect()
        }
        Formula::Not(g) => negate(sig(g)),
        Formula::And(v) => fold(v.iter().map(sig), top, f64::min, count),
        Formula::Or(v) => fold(v.iter().map(sig), bottom, f64::max, count),
        Formula::Implies(a, b) => fold(
            [negate(sig(a)), sig(b)].into_iter(),
            bottom,
            f64::max,
            count,
        ),
        Formula::Eventually(iv, g) => sliding(&sig(g), iv.a, iv.b, true),
        Formula::Always(iv, g) => sliding(&sig(g), iv.a, iv.b, false),
        Formula::Until(iv, a, b) | Formula::Release(iv, a, b) => {
            let release = matches!(f, Formula::Release(..));
            let (phi, psi) = (sig(a), sig(b));
            let head = sliding(&phi, 0, iv.a, release); // G[0,a] phi (F for release)
            let reach = sliding(&psi, iv.a, iv.b, !release); // F[a,b] psi (G for release)
            let tail = unbounded(&phi, &psi, release);
            let m = phi.len().min(psi.len()).saturating_sub(iv.b);
            let combine = if release { f64::max } else { f64::min };
            (0..m)
                .map(|t| combine(combine(head[t], reach[t]), tail[t + iv.a]))
                .collect()
        }
    }
}

fn negate(mut v: Vec<f64>) -> Vec<f64> {
    for x in &mut v {
        *x = -*x;
    }
    v
}

/// Element-wise fold of the signals, truncated to the shortest.
fn fold(
    sigs: impl Iterator<Item = Vec<f64>>,
    unit: f64,
    op: fn(f64, f64) -> f64,
    count: usize,
) -> Vec<f64> {
    let mut acc: Option<Vec<f64>> = None;
    for s in sigs {
        acc = Some(match acc {
            None => s,
            Some(mut a) => {
                a.truncate(s.len());
                for (x, y) in a.iter_mut().zip(&s) {
                    *x = op(*x, *y);
                }
                a
            }
        });
    }
    acc.unwrap_or_else(|| vec![unit; count])
}

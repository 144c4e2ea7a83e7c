//! Small shared helpers for walking NNF formulas in the risk layer: the nesting bound,
//! the NNF check and `len(φ)` (Section III).
use super::measures::RiskError;
use crate::stl::Formula;

/// Deepest formula nesting the risk layer walks (guards the stack against hostile input).
pub const MAX_DEPTH: usize = crate::stl::parse::MAX_DEPTH_LIMIT;

/// Longest formula horizon `len(φ)` in steps that the risk layer evaluates or tightens
/// (every step costs memory: margins per predicate, risk signals).
pub const MAX_HORIZON: usize = 100_000;

/// Error for nesting deeper than [`MAX_DEPTH`].
pub(crate) fn too_deep() -> RiskError {
    RiskError::Invalid(format!("formula nesting deeper than {MAX_DEPTH}"))
}

/// Error for a node that negation normal form removes.
pub(crate) fn not_nnf() -> RiskError {
    RiskError::Invalid(
        "formula is not in negation normal form (Not/Implies): call Formula::nnf first".into(),
    )
}

/// `len(φ)` in steps: 0 for ⊤, ⊥, π, ¬π; max over ∧/∨; `b + max(len φ, len φ')` for U
/// and R (F and G as `⊤ U` / `⊥ R`), saturating at `usize::MAX`.
///
/// # Errors
/// [`RiskError::Invalid`] for non-NNF nodes or nesting beyond [`MAX_DEPTH`].
pub fn horizon(f: &Formula) -> Result<usize, RiskError> {
    horizon_at(f, 0)
}

fn horizon_at(f: &Formula, depth: usize) -> Result<usize, RiskError> {
    if depth > MAX_DEPTH {
        return Err(too_deep());
    }
    Ok(match f {
        Formula::True | Formula::False | Formula::Pred(_) | Formula::NotPred(_) => 0,
        Formula::And(cs) | Formula::Or(cs) => {
            let mut m = 0;
            for c in cs {
                m = m.max(horizon_at(c, depth + 1)?);
            }
            m
        }
        Formula::Until(i, l, r) | Formula::Release(i, l, r) => {
            (i.b).saturating_add(horizon_at(l, depth + 1)?.max(horizon_at(r, depth + 1)?))
        }
        Formula::Eventually(i, g) | Formula::Always(i, g) => {
            (i.b).saturating_add(horizon_at(g, depth + 1)?)
        }
        Formula::Not(_) | Formula::Implies(_, _) => return Err(not_nnf()),
    })
}

/// `len(φ)`, checked against [`MAX_HORIZON`] and against overflow of `t + len(φ) + 1`.
///
/// # Errors
/// [`RiskError::Invalid`] for non-NNF nodes, too deep nesting, or a horizon too long.
pub fn checked_horizon(f: &Formula, t: usize) -> Result<usize, RiskError> {
    let h = horizon(f)?;
    if h > MAX_HORIZON || t.checked_add(h + 1).is_none() {
        return Err(RiskError::Invalid(format!(
            "formula horizon {h} steps (from step {t}) exceeds the limit of {MAX_HORIZON}"
        )));
    }
    Ok(h)
}

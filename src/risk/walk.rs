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

/// `len(φ)` in steps ([`Formula::horizon`]) of an NNF formula whose nesting is within
/// [`MAX_DEPTH`].
///
/// # Errors
/// [`RiskError::Invalid`] for non-NNF nodes, nesting beyond [`MAX_DEPTH`] or an interval
/// with `a > b`.
pub fn horizon(f: &Formula) -> Result<usize, RiskError> {
    // the root is at nesting level 0, so MAX_DEPTH levels below it are allowed
    if f.depth() > MAX_DEPTH + 1 {
        return Err(too_deep());
    }
    if !f.is_nnf() {
        return Err(not_nnf());
    }
    // A JSON AST or a hand-built formula can hold an interval the parser rejects.
    let reversed = f.fold(|g: &Formula, kids: Vec<Option<(usize, usize)>>| {
        let own = match g {
            Formula::Until(i, _, _)
            | Formula::Release(i, _, _)
            | Formula::Eventually(i, _)
            | Formula::Always(i, _) => (i.a > i.b).then_some((i.a, i.b)),
            _ => None,
        };
        own.or_else(|| kids.into_iter().flatten().next())
    });
    if let Some((a, b)) = reversed {
        return Err(RiskError::Invalid(format!("interval [{a}, {b}] has a > b")));
    }
    Ok(f.horizon())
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

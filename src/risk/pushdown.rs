//! Theorem 1 of the paper: the STL risk constraint `R((Ξ, t) ⊭ φ) ≤ δ` as an and/or tree
//! over time of atomic risk constraints
//!
//! * `ρ(−α(X_τ)) ≤ δ` for `π` at step `τ` ([`Polarity::Positive`], eq. delta_minus_rho_minus),
//! * `ρ(α(X_τ)) ≤ δ` for `¬π` at step `τ` ([`Polarity::Negative`], eq. delta_minus_rho),
//!
//! following the eight cases of the proof: `∧ → ∧`, `∨ → ∨`,
//! `φ U[a,b] φ' → ⋁_{i∈[a,b]} (φ'@t+i ∧ ⋀_{j∈[0,i]} φ@t+j)`,
//! `φ R[a,b] φ' → ⋀_{i∈[a,b]} (φ'@t+i ∨ ⋁_{j∈[0,i]} φ@t+j)`; `⊤` (`−∞ ≤ δ`, always true)
//! and `⊥` (`+∞ ≤ δ`, always false) are simplified away (`x ∧ ⊤ = x`, `x ∨ ⊤ = ⊤`, …).
//!
//! Each atom carries its own bound `δ = pred.delta.unwrap_or(default_delta)`, so parts of
//! a formula can have different risk bounds (see docs/risk.md). With one δ everywhere the
//! tree holds exactly when `R(φ) ≤ δ` (Definition 1, [`super::semantics`]).
use super::measures::RiskError;
use super::semantics::Polarity;
use super::walk::{checked_horizon, not_nnf, too_deep, MAX_DEPTH};
use crate::stl::{Formula, Predicate};
use serde::{Deserialize, Serialize};

/// Largest tree [`push_down`] builds (the expansion of nested temporal operators grows
/// with the product of their interval lengths).
pub const MAX_NODES: usize = 1_000_000;

/// One atomic risk constraint `ρ(∓α(X_step)) ≤ delta`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AtomConstraint {
    /// The predicate `π`.
    pub predicate: Predicate,
    /// Absolute step.
    pub step: usize,
    /// `Positive`: `ρ(−α(X)) ≤ δ` (for `π`); `Negative`: `ρ(α(X)) ≤ δ` (for `¬π`).
    pub polarity: Polarity,
    /// The risk bound.
    pub delta: f64,
}

/// An and/or tree of atomic risk constraints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AtomTree {
    /// Always holds (only as the whole tree, after simplification).
    True,
    /// Never holds (only as the whole tree, after simplification).
    False,
    /// One atomic constraint.
    Atom(AtomConstraint),
    /// All children hold.
    And(Vec<AtomTree>),
    /// Some child holds.
    Or(Vec<AtomTree>),
}

impl AtomTree {
    /// Whether the tree holds when each atom's risk is given by `risk`
    /// (an atom holds iff `risk(atom) ≤ atom.delta`).
    ///
    /// # Errors
    /// Whatever `risk` returns.
    pub fn holds<F>(&self, risk: &mut F) -> Result<bool, RiskError>
    where
        F: FnMut(&AtomConstraint) -> Result<f64, RiskError>,
    {
        Ok(match self {
            AtomTree::True => true,
            AtomTree::False => false,
            AtomTree::Atom(a) => risk(a)? <= a.delta,
            AtomTree::And(cs) => {
                for c in cs {
                    if !c.holds(risk)? {
                        return Ok(false);
                    }
                }
                true
            }
            AtomTree::Or(cs) => {
                for c in cs {
                    if c.holds(risk)? {
                        return Ok(true);
                    }
                }
                false
            }
        })
    }

    /// Number of nodes.
    pub fn size(&self) -> usize {
        match self {
            AtomTree::And(cs) | AtomTree::Or(cs) => {
                1 + cs.iter().map(AtomTree::size).sum::<usize>()
            }
            _ => 1,
        }
    }

    /// All atoms, depth first.
    pub fn atoms(&self) -> Vec<&AtomConstraint> {
        let mut out = Vec::new();
        let mut stack = vec![self];
        while let Some(t) = stack.pop() {
            match t {
                AtomTree::Atom(a) => out.push(a),
                AtomTree::And(cs) | AtomTree::Or(cs) => stack.extend(cs.iter().rev()),
                _ => {}
            }
        }
        out
    }
}

/// Theorem 1: the tree of atomic constraints equivalent to `R((Ξ, t) ⊭ φ) ≤ δ`.
///
/// # Errors
/// [`RiskError::Delta`] for a non-finite bound; [`RiskError::Invalid`] for a non-NNF or
/// too deep formula, an interval `a > b`, a horizon beyond
/// [`super::walk::MAX_HORIZON`], or a tree beyond [`MAX_NODES`].
///
/// ```
/// use riskstl::risk::pushdown::{push_down, AtomTree};
/// use riskstl::stl::{Formula, Interval, Predicate};
/// let p = Predicate { coeffs: vec![(0, 1.0)], constant: 0.0, margin: vec![], delta: None,
///     origin: None };
/// let f = Formula::Eventually(Interval { a: 1, b: 2 }, Box::new(Formula::Pred(p)));
/// let AtomTree::Or(cs) = push_down(&f, 0.1, 0).unwrap() else { panic!() };
/// assert_eq!(cs.len(), 2); // the atom at step 1 or at step 2
/// ```
pub fn push_down(formula: &Formula, default_delta: f64, t: usize) -> Result<AtomTree, RiskError> {
    if !default_delta.is_finite() {
        return Err(RiskError::Delta(default_delta));
    }
    checked_horizon(formula, t)?;
    let mut budget = MAX_NODES;
    build(formula, default_delta, t, &mut budget, 0)
}

fn take(budget: &mut usize) -> Result<(), RiskError> {
    if *budget == 0 {
        return Err(RiskError::Invalid(format!(
            "push-down tree exceeds {MAX_NODES} nodes"
        )));
    }
    *budget -= 1;
    Ok(())
}

fn build(
    f: &Formula,
    dd: f64,
    t: usize,
    budget: &mut usize,
    depth: usize,
) -> Result<AtomTree, RiskError> {
    if depth > MAX_DEPTH {
        return Err(too_deep());
    }
    take(budget)?;
    let d = depth + 1;
    let atom = |p: &Predicate, polarity| -> Result<AtomTree, RiskError> {
        let delta = p.delta.unwrap_or(dd);
        if !delta.is_finite() {
            return Err(RiskError::Delta(delta));
        }
        Ok(AtomTree::Atom(AtomConstraint {
            predicate: p.clone(),
            step: t,
            polarity,
            delta,
        }))
    };
    Ok(match f {
        Formula::True => AtomTree::True,
        Formula::False => AtomTree::False,
        Formula::Pred(p) => atom(p, Polarity::Positive)?,
        Formula::NotPred(p) => atom(p, Polarity::Negative)?,
        Formula::And(cs) => and(cs
            .iter()
            .map(|c| build(c, dd, t, budget, d))
            .collect::<Result<_, _>>()?),
        Formula::Or(cs) => or(cs
            .iter()
            .map(|c| build(c, dd, t, budget, d))
            .collect::<Result<_, _>>()?),
        Formula::Until(i, l, r) | Formula::Release(i, l, r) => {
            if i.a > i.b {
                return Err(RiskError::Invalid(format!(
                    "interval [{}, {}] has a > b",
                    i.a, i.b
                )));
            }
            let until = matches!(f, Formula::Until(..));
            let mut outer = Vec::new();
            for k in i.a..=i.b {
                let mut inner = vec![build(r, dd, t + k, budget, d)?];
                for j in 0..=k {
                    inner.push(build(l, dd, t + j, budget, d)?);
                }
                outer.push(if until { and(inner) } else { or(inner) });
            }
            if until {
                or(outer)
            } else {
                and(outer)
            }
        }
        Formula::Eventually(i, g) | Formula::Always(i, g) => {
            if i.a > i.b {
                return Err(RiskError::Invalid(format!(
                    "interval [{}, {}] has a > b",
                    i.a, i.b
                )));
            }
            let cs = (i.a..=i.b)
                .map(|k| build(g, dd, t + k, budget, d))
                .collect::<Result<Vec<_>, _>>()?;
            if matches!(f, Formula::Eventually(..)) {
                or(cs)
            } else {
                and(cs)
            }
        }
        Formula::Not(_) | Formula::Implies(_, _) => return Err(not_nnf()),
    })
}

/// Conjunction with ⊤ dropped, ⊥ absorbing, singletons unwrapped.
fn and(cs: Vec<AtomTree>) -> AtomTree {
    if cs.contains(&AtomTree::False) {
        return AtomTree::False;
    }
    let mut kept: Vec<AtomTree> = cs.into_iter().filter(|c| *c != AtomTree::True).collect();
    match kept.len() {
        0 => AtomTree::True,
        1 => kept.pop().unwrap_or(AtomTree::True),
        _ => AtomTree::And(kept),
    }
}

/// Disjunction with ⊥ dropped, ⊤ absorbing, singletons unwrapped.
fn or(cs: Vec<AtomTree>) -> AtomTree {
    if cs.contains(&AtomTree::True) {
        return AtomTree::True;
    }
    let mut kept: Vec<AtomTree> = cs.into_iter().filter(|c| *c != AtomTree::False).collect();
    match kept.len() {
        0 => AtomTree::False,
        1 => kept.pop().unwrap_or(AtomTree::False),
        _ => AtomTree::Or(kept),
    }
}

//! Which parts of a formula carry a risk bound, and where they are checked.
//!
//! Following Theorem 1, a risk constraint on φ is pushed down to its atoms; on the
//! conjunctive skeleton of the NNF formula (∧ and □ nodes) every state formula
//! (predicates combined by ∧/∨, no temporal operator) is *required* at definite steps, so
//! its empirical violation frequency at each of those steps can be compared with δ: the
//! tightened controller bounds the probability of violating the predicate it relies on
//! at every step by δ, hence also that of the state formula. Any other node on that
//! skeleton (◇, U, R, a disjunction of temporal formulas) is checked once as a whole at
//! its step: e.g. `F[2,3] reach` counts the runs that never reach the goal.

use crate::stl::{Definition, Formula, Spec};
use serde::{Deserialize, Serialize};

/// Upper limit on the number of checked (unit, step) pairs of one formula.
pub const MAX_CHECK_UNITS: usize = 100_000;

/// How a risk-bounded part is checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CheckKind {
    /// A state formula at each step where the skeleton requires it.
    PerStep,
    /// A temporal subformula evaluated once at its step.
    PerRun,
}

/// A group of checked units sharing a definition name.
#[derive(Clone, Debug, PartialEq)]
pub struct RiskCheck {
    /// Definition name (the predicates' origin) or the predicate text.
    pub name: String,
    /// The smallest δ among its predicates.
    pub delta: f64,
    /// Per step or per run.
    pub kind: CheckKind,
    /// The formulas and the absolute step at which each must hold.
    pub units: Vec<(Formula, usize)>,
}

/// The definitions reported as sub-specifications, in negation normal form: those with a
/// temporal operator (a state formula such as `avoid1` is only meaningful at the steps
/// where the formula requires it; it is reported through its violation rate instead).
pub fn reported_definitions(spec: &Spec) -> Vec<Definition> {
    spec.definitions
        .iter()
        .filter(|d| !d.formula.is_state_formula())
        .map(|d| Definition {
            formula: d.formula.nnf(),
            ..d.clone()
        })
        .collect()
}

fn walk(f: &Formula, t: usize, out: &mut Vec<(Formula, usize, CheckKind)>) {
    if out.len() >= MAX_CHECK_UNITS {
        return;
    }
    match f {
        Formula::True | Formula::False => {}
        Formula::And(cs) => cs.iter().for_each(|c| walk(c, t, out)),
        Formula::Always(i, g) => (t + i.a..=t + i.b).for_each(|tau| walk(g, tau, out)),
        g if g.is_state_formula() => out.push((g.clone(), t, CheckKind::PerStep)),
        g => out.push((g.clone(), t, CheckKind::PerRun)),
    }
}

/// The risk-bounded checks of an NNF formula evaluated at step 0, grouped by name in
/// order of first appearance.
pub fn collect_checks(nnf: &Formula) -> Vec<RiskCheck> {
    let mut units = Vec::new();
    walk(nnf, 0, &mut units);
    let mut groups: Vec<RiskCheck> = Vec::new();
    for (f, t, kind) in units {
        let preds = f.predicates();
        let Some((first, _)) = preds.iter().find(|(p, _)| p.delta.is_some()) else {
            continue;
        };
        let delta = preds
            .iter()
            .filter_map(|(p, _)| p.delta)
            .fold(f64::INFINITY, f64::min);
        let name = first
            .origin
            .clone()
            .unwrap_or_else(|| "(unnamed)".to_string());
        match groups.iter_mut().find(|g| g.name == name && g.kind == kind) {
            Some(g) => {
                g.delta = g.delta.min(delta);
                g.units.push((f, t));
            }
            None => groups.push(RiskCheck {
                name,
                delta,
                kind,
                units: vec![(f, t)],
            }),
        }
    }
    // a name checked both ways: the per-run group gets a suffix so names stay unique
    let names: Vec<(String, CheckKind)> = groups.iter().map(|g| (g.name.clone(), g.kind)).collect();
    for g in &mut groups {
        let both = names.iter().any(|(n, k)| *n == g.name && *k != g.kind);
        if both && g.kind == CheckKind::PerRun {
            g.name.push_str(" (per run)");
        }
    }
    groups
}

//! Recovery from an irrecoverable past: forgive the observed violations of the safety
//! parts of the formula.
//!
//! The states of steps `0..=t` are fixed. When the disturbance has already pushed them
//! into violating a state formula that the conjunctive skeleton (∧, □) requires at a past
//! step τ ≤ t — the obstacle at step 4, say — every later problem is infeasible, although
//! the rest of the specification can still be met. The relaxed problem makes exactly those
//! (state formula, τ) pairs true by shifting the margins of their predicates at step τ
//! (`margin(τ) = α(x_τ) − 1` for π, `α(x_τ) + 1` for ¬π, so the fixed value is ±1); every
//! other step and every other part (◇, U, R) is untouched. The formula is in negation
//! normal form, so its state formulas are ∧/∨ trees of π and ¬π.

use crate::stl::{satisfied, Formula, Predicate, Trace};

/// Set the margin in force at step `tau` to `value`, leaving every other step as it was.
fn set_margin_at(p: &mut Predicate, tau: usize, value: f64) {
    let n = p.margin.len().max(tau + 2);
    let mut m: Vec<f64> = (0..n).map(|k| p.margin_at(k)).collect();
    m[tau] = value;
    p.margin = m;
}

/// Make every predicate of the state formula `f` hold at step `tau` with value +1 for π
/// (`margin = α(x) − 1`) and −1 for ¬π (`margin = α(x) + 1`).
fn force_true(f: &mut Formula, tau: usize, x: &[f64]) {
    for (p, negated) in f.predicates_mut() {
        let a = p.alpha(x);
        set_margin_at(p, tau, if negated { a + 1.0 } else { a - 1.0 });
    }
}

fn relax(f: &mut Formula, tau: usize, now: usize, trace: &Trace, changed: &mut bool) {
    match f {
        Formula::And(cs) => cs
            .iter_mut()
            .for_each(|c| relax(c, tau, now, trace, changed)),
        Formula::Always(i, g) => {
            let (a, b) = (tau + i.a, (tau + i.b).min(now));
            for s in a..=b {
                relax(g, s, now, trace, changed);
            }
        }
        g if g.is_state_formula()
            && tau <= now
            && tau < trace.len()
            && !satisfied(g, trace, tau).unwrap_or(true) =>
        {
            let x = trace.row(tau).to_vec();
            force_true(g, tau, &x);
            *changed = true;
        }
        _ => {}
    }
}

/// The formula with the observed violations at steps `<= now` of its required state
/// formulas forgiven, or `None` when the past violates none of them (or is not a trace:
/// a row without one finite value per variable, which the closed loop never passes).
pub fn relax_past(formula: &Formula, past: &[Vec<f64>], variables: &[String]) -> Option<Formula> {
    let now = past.len().checked_sub(1)?;
    let trace = Trace::from_rows(variables.to_vec(), past);
    debug_assert!(trace.is_ok(), "the past is a trace: {trace:?}");
    let trace = trace.ok()?;
    let mut f = formula.clone();
    let mut changed = false;
    relax(&mut f, 0, now, &trace, &mut changed);
    changed.then_some(f)
}

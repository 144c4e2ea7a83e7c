//! The MILP of one control step.

use super::relax::relax_past;
use super::{ControllerKind, MpcError};
use crate::milp::encode::{encode, HorizonProblem, StlMilp};
use crate::risk::tighten;
use crate::scenario::Prepared;
use crate::sim::closed_loop::simulate;
use crate::stl::{Formula, Predicate};

/// Last step of the plan made at control step `t`.
pub fn plan_end(p: &Prepared, t: usize) -> usize {
    p.steps.max(t + p.plan_steps.unwrap_or(0))
}

/// Numerical back-off of every predicate at future steps: the plan keeps
/// `α(x_τ) − margin(τ) ≥ BACK_OFF` (π) or `≤ −BACK_OFF` (¬π) for τ > t, so that solver
/// tolerances (feasibility 1e-6, integrality 1e-6 times big-M) cannot leave a planned
/// state a hair inside a forbidden set, where, once observed and fixed, it would make
/// every later problem infeasible.
pub const BACK_OFF: f64 = 1e-4;

fn back_off(formula: &Formula, t: usize) -> Formula {
    let mut f = formula.clone();
    let shift = |p: &mut Predicate, sign: f64| {
        let n = p.margin.len().max(t + 2);
        p.margin = (0..n)
            .map(|k| p.margin_at(k) + if k > t { sign * BACK_OFF } else { 0.0 })
            .collect();
    };
    let mut stack = vec![&mut f];
    while let Some(g) = stack.pop() {
        match g {
            Formula::Pred(p) => shift(p, 1.0),
            Formula::NotPred(p) => shift(p, -1.0),
            Formula::True | Formula::False => {}
            Formula::Not(h) | Formula::Eventually(_, h) | Formula::Always(_, h) => stack.push(h),
            Formula::And(cs) | Formula::Or(cs) => stack.extend(cs.iter_mut()),
            Formula::Implies(a, b) | Formula::Until(_, a, b) | Formula::Release(_, a, b) => {
                stack.push(a);
                stack.push(b);
            }
        }
    }
    f
}

/// Build the program of control step `t` given the observed states of steps `0..=t`.
///
/// # Errors
/// [`MpcError::Risk`] from the tightening or [`MpcError::Milp`] from the encoder.
pub fn build_step_problem(
    p: &Prepared,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
) -> Result<StlMilp, MpcError> {
    build(p, kind, t, past, false)?.ok_or(MpcError::StepOutOfRange {
        step: t,
        steps: p.steps,
    })
}

/// The problem of step `t` with the observed violations of the past forgiven
/// ([`relax_past`]); `None` when the past violates nothing.
///
/// # Errors
/// As [`build_step_problem`].
pub fn build_relaxed_problem(
    p: &Prepared,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
) -> Result<Option<StlMilp>, MpcError> {
    build(p, kind, t, past, true)
}

fn build(
    p: &Prepared,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
    relaxed: bool,
) -> Result<Option<StlMilp>, MpcError> {
    let tightened;
    let mut offset = None;
    let formula = match (kind, &p.control_disturbance) {
        (ControllerKind::Tightened, Some(d)) => {
            tightened = tighten(&p.formula, &p.control_system, d, &p.tightening, t)?;
            if d.mean.iter().any(|&m| m != 0.0) {
                offset = Some(d.mean.as_slice());
            }
            &tightened.formula
        }
        _ => &p.formula,
    };
    let backed_off = back_off(formula, t);
    let formula = &backed_off;
    let forgiven;
    let formula = if relaxed {
        match relax_past(formula, past, &p.system.variables) {
            Some(f) => {
                forgiven = f;
                &forgiven
            }
            None => return Ok(None),
        }
    } else {
        formula
    };
    let hp = HorizonProblem {
        formula,
        system: &p.control_system,
        past,
        horizon: plan_end(p, t),
        offset,
    };
    Ok(Some(encode(&hp, &p.cost, &p.encode)?))
}

/// The MILP of control step `t` of run 0 (the closed loop of run 0 is simulated up to
/// step `t` to obtain the observed past), e.g. for `riskstl milp export`.
///
/// # Errors
/// [`MpcError::StepOutOfRange`] for `t >= len φ`, else as [`build_step_problem`].
pub fn step_problem(p: &Prepared, kind: ControllerKind, t: usize) -> Result<StlMilp, MpcError> {
    if t >= p.steps {
        return Err(MpcError::StepOutOfRange {
            step: t,
            steps: p.steps,
        });
    }
    let run = simulate(p, kind, 0, t);
    build_step_problem(p, kind, t, &run.states)
}

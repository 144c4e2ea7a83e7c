//! [`MpcProblem`]: what the controller plans with, and the MILP of one control step.

use super::relax::relax_past;
use super::{ControllerKind, MpcError};
use crate::milp::encode::{encode, EncodeMode, EncodeSettings, HorizonProblem, StlCost, StlMilp};
use crate::milp::BnbSettings;
use crate::risk::{tighten, Tightened, TighteningSettings};
use crate::stl::Formula;
use crate::system::{Disturbance, LinearSystem};

/// Numerical back-off of every predicate at future steps: the plan keeps
/// `α(x_τ) − margin(τ) ≥ BACK_OFF` (π) or `≤ −BACK_OFF` (¬π) for τ > t, so that solver
/// tolerances (feasibility 1e-6, integrality 1e-6 times big-M) cannot leave a planned
/// state a hair inside a forbidden set, where, once observed and fixed, it would make
/// every later problem infeasible.
pub const BACK_OFF: f64 = 1e-4;

/// Objective weight of the robustness in the recovery problem (per metre of
/// robustness, against the cost's `Σ|u|` weight, typically 1).
pub const RECOVERY_ROBUSTNESS_WEIGHT: f64 = 10.0;

/// Objective weight of the state-box slack in the recovery problem, per unit of
/// violation and step: large against the robustness, so the plan re-enters the box as
/// fast as the inputs allow, then pursues the specification.
pub const RECOVERY_SLACK_WEIGHT: f64 = 1000.0;

/// The receding-horizon control problem of eq. mpc_prob: the control model, the
/// specification, the objective and the solver settings, all in control steps.
///
/// `scenario::Scenario::prepare` builds one from a scenario file; the fields are the
/// controller's whole input, so a new controller needs nothing else.
#[derive(Clone, Debug)]
pub struct MpcProblem {
    /// The control model: the system over one control period with the input held.
    pub system: LinearSystem,
    /// Its disturbance aggregated over one control period (`None`: deterministic; the
    /// tightened controller then plans as the nominal one).
    pub disturbance: Option<Disturbance>,
    /// The specification in negation normal form, risk bounds δ on its predicates, in
    /// the variables of [`MpcProblem::system`].
    pub formula: Formula,
    /// `len(φ)` in control steps: a run has this many control steps (solves).
    pub steps: usize,
    /// Additional plan length in control steps beyond the current step (`None`: plans
    /// end at `len(φ)`, a shrinking horizon).
    pub plan_steps: Option<usize>,
    /// The objective.
    pub cost: StlCost,
    /// Encoder settings.
    pub encode: EncodeSettings,
    /// Tightening settings of the Type 2 controller (Lemma 1 margins).
    pub tightening: TighteningSettings,
    /// Branch-and-bound limits of each solve.
    pub solver: BnbSettings,
}

impl MpcProblem {
    /// Last step of the plan made at control step `t`.
    pub fn plan_end(&self, t: usize) -> usize {
        self.steps.max(t + self.plan_steps.unwrap_or(0))
    }

    /// The risk-tightened formula and its margins for the control model started at
    /// control step `t0`, as the Type 2 controller uses them (`None` without a
    /// disturbance: nothing to tighten).
    ///
    /// # Errors
    /// What [`tighten()`] reports.
    pub fn tightened(&self, t0: usize) -> Result<Option<Tightened>, MpcError> {
        match &self.disturbance {
            None => Ok(None),
            Some(d) => Ok(Some(tighten(
                &self.formula,
                &self.system,
                d,
                &self.tightening,
                t0,
            )?)),
        }
    }
}

/// Every predicate moved [`BACK_OFF`] towards its safe side at the steps after `t`.
fn back_off(formula: &Formula, t: usize) -> Formula {
    let mut f = formula.clone();
    for (p, negated) in f.predicates_mut() {
        let sign = if negated { -1.0 } else { 1.0 };
        let n = p.margin.len().max(t + 2);
        p.margin = (0..n)
            .map(|k| p.margin_at(k) + if k > t { sign * BACK_OFF } else { 0.0 })
            .collect();
    }
    f
}

/// Build the program of control step `t` given the observed states of steps `0..=t`.
///
/// # Errors
/// [`MpcError::Risk`] from the tightening or [`MpcError::Milp`] from the encoder.
pub fn build_step_problem(
    p: &MpcProblem,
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
    p: &MpcProblem,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
) -> Result<Option<StlMilp>, MpcError> {
    build(p, kind, t, past, true)
}

/// The recovery problem of step `t`: the step problem made always feasible. The
/// specification (with the observed past violations forgiven, as in
/// [`build_relaxed_problem`]) is replaced by maximising its robustness, negative values
/// allowed (weight [`RECOVERY_ROBUSTNESS_WEIGHT`]), and every state bound at the future
/// steps is soft: `lo - s <= x <= hi + s`, `s >= 0` charged [`RECOVERY_SLACK_WEIGHT`] per
/// unit and step. The slack is non-zero only where the observed state has left the box
/// (a large disturbance) or must leave it before the inputs can bring it back.
///
/// # Errors
/// As [`build_step_problem`] (e.g. a missing bound when the inputs are unbounded too).
pub fn build_recovery_problem(
    p: &MpcProblem,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
) -> Result<StlMilp, MpcError> {
    let formula = step_formula(p, kind, t)?;
    let formula = relax_past(&formula, past, p.system.variables()).unwrap_or(formula);
    let soft = p.system.clone().without_state_bounds();
    let settings = EncodeSettings {
        mode: EncodeMode::Robustness {
            weight: RECOVERY_ROBUSTNESS_WEIGHT,
        },
        allow_negative_robustness: true,
        ..p.encode.clone()
    };
    let hp = HorizonProblem {
        formula: &formula,
        system: &soft,
        past,
        horizon: p.plan_end(t),
        offset: offset(p, kind),
    };
    let mut milp = encode(&hp, &p.cost, &settings)?;
    let prob = &mut milp.problem;
    for (tau, row) in milp.state_vars.iter().enumerate().skip(t + 1) {
        for (i, (&x, &(lo, hi))) in row.iter().zip(p.system.state_bounds()).enumerate() {
            if !lo.is_finite() && !hi.is_finite() {
                continue;
            }
            let s = prob.add_continuous(format!("slack[{tau}][{i}]"), 0.0, f64::INFINITY);
            prob.objective.push((s, RECOVERY_SLACK_WEIGHT));
            if hi.is_finite() {
                prob.add_le(
                    format!("soft-hi[{tau}][{i}]"),
                    vec![(x, 1.0), (s, -1.0)],
                    hi,
                );
            }
            if lo.is_finite() {
                prob.add_ge(format!("soft-lo[{tau}][{i}]"), vec![(x, 1.0), (s, 1.0)], lo);
            }
        }
    }
    Ok(milp)
}

/// The disturbance mean as the offset of the tightened controller's prediction.
fn offset(p: &MpcProblem, kind: ControllerKind) -> Option<&[f64]> {
    match (kind, &p.disturbance) {
        (ControllerKind::Tightened, Some(d)) if d.mean().iter().any(|&m| m != 0.0) => {
            Some(d.mean().as_slice())
        }
        _ => None,
    }
}

/// The (tightened for Type 2) formula of step `t`, backed off at the future steps.
fn step_formula(p: &MpcProblem, kind: ControllerKind, t: usize) -> Result<Formula, MpcError> {
    let tightened = match kind {
        ControllerKind::Tightened => p.tightened(t)?,
        ControllerKind::Nominal => None,
    };
    let formula = tightened.as_ref().map_or(&p.formula, |t| &t.formula);
    Ok(back_off(formula, t))
}

fn build(
    p: &MpcProblem,
    kind: ControllerKind,
    t: usize,
    past: &[Vec<f64>],
    relaxed: bool,
) -> Result<Option<StlMilp>, MpcError> {
    let backed_off = step_formula(p, kind, t)?;
    let formula = if relaxed {
        match relax_past(&backed_off, past, p.system.variables()) {
            Some(f) => f,
            None => return Ok(None),
        }
    } else {
        backed_off
    };
    let hp = HorizonProblem {
        formula: &formula,
        system: &p.system,
        past,
        horizon: p.plan_end(t),
        // a disturbance with a mean shifts the predicted mean trajectory
        offset: offset(p, kind),
    };
    Ok(Some(encode(&hp, &p.cost, &p.encode)?))
}

//! The risk–performance trade-off: the tightened controller's Monte Carlo for each of a
//! list of risk bounds δ of one definition, with the nominal controller once as the
//! reference.
//!
//! Every δ uses runs `0..N` with the same seed, so run `i` sees the same disturbance
//! sequence at every δ and in the nominal reference (common random numbers,
//! [`super::run_seed`]): differences between points are the controller's, not the
//! noise's. For each point: the empirical violation rate of the definition (its
//! [`ViolationStat`] as in `results.json`: the largest frequency over its checked steps)
//! with its 95% Wilson interval, the satisfaction rate of φ, the mean closed-loop cost
//! ([`closed_loop_cost`]) and the fallbacks.
//!
//! The layer above builds the problem of each δ (the scenario with
//! `risk_bounds.definitions[NAME] = δ`); the playground runs the same runs in its
//! workers and calls [`sweep_point`] on them, so both give the same numbers.

use super::report::{aggregate, ViolationStat};
use super::{ClosedLoopProblem, ControllerKind, MonteCarlo, RunResult, SimError};
use crate::milp::encode::StlCost;
use serde::{Deserialize, Serialize};

/// One controller run at one δ (or the nominal reference).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// The δ of the definition (`None` for the nominal reference).
    pub delta: Option<f64>,
    /// Runs.
    pub runs: usize,
    /// Runs that violate the definition at its worst checked step (`rate × runs`).
    pub violations: usize,
    /// The definition's violation frequency, as `violation_rate[NAME].rate` of the report.
    pub violation_rate: f64,
    /// 95% Wilson interval of `violation_rate`.
    pub violation_ci: [f64; 2],
    /// Runs satisfying φ.
    pub satisfied: usize,
    /// Satisfaction rate of φ.
    pub satisfied_rate: f64,
    /// 95% Wilson interval of the satisfaction rate.
    pub satisfied_ci: [f64; 2],
    /// Mean closed-loop cost over runs ([`closed_loop_cost`]).
    pub mean_cost: f64,
    /// Control steps that used a fallback.
    pub fallbacks: usize,
    /// Runs with at least one fallback.
    pub runs_with_fallback: usize,
}

/// The sweep: the definition, the runs and seed, the nominal reference and one point per δ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The swept definition.
    pub definition: String,
    /// Runs per point.
    pub runs: usize,
    /// The Monte Carlo seed shared by all points.
    #[serde(with = "super::seed")]
    pub seed: u64,
    /// The nominal controller (δ does not change it).
    pub nominal: SweepPoint,
    /// The tightened controller, one point per δ in the order given.
    pub points: Vec<SweepPoint>,
}

/// The objective of the MPC evaluated on the realised closed loop, with the applied
/// inputs and the realised state at each goal's step (the last control step by default):
/// `input_l1 · Σ_t |u_t|₁ + input_quadratic · Σ_t |u_t|² + Σ_goals weight · |x_T − point|₁`.
pub fn closed_loop_cost(cost: &StlCost, run: &RunResult) -> f64 {
    let mut c = 0.0;
    for s in &run.steps {
        c += cost.input_l1 * s.input.iter().map(|u| u.abs()).sum::<f64>();
        c += cost.input_quadratic * s.input.iter().map(|u| u * u).sum::<f64>();
    }
    for g in &cost.goals {
        let t = g
            .step
            .unwrap_or(run.states.len().saturating_sub(1))
            .min(run.states.len().saturating_sub(1));
        if let Some(x) = run.states.get(t) {
            let d: f64 = g
                .variables
                .iter()
                .zip(&g.point)
                .map(|(&i, &p)| (x.get(i).copied().unwrap_or(f64::NAN) - p).abs())
                .sum();
            c += g.weight * d;
        }
    }
    c
}

/// Why a definition cannot be swept: it carries no risk-bounded check in `p`.
fn unknown(p: &ClosedLoopProblem, definition: &str) -> SimError {
    let known: Vec<&str> = p.checks.iter().map(|c| c.name.as_str()).collect();
    SimError::InvalidRun {
        position: 0,
        reason: format!(
            "definition '{definition}' is not a risk-bounded part of the formula (those are: {})",
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        ),
    }
}

/// Whether `definition` is a risk-bounded part of `p` (a `violation_rate` key).
pub fn is_sweepable(p: &ClosedLoopProblem, definition: &str) -> bool {
    p.checks.iter().any(|c| c.name == definition)
}

/// Aggregates the runs of one point: `kind` runs of problem `p` (the problem of that δ).
///
/// # Errors
/// [`SimError::InvalidRun`] when `definition` is not a risk-bounded part of `p` or the
/// runs do not belong to `p` (as [`aggregate`]).
pub fn sweep_point(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    definition: &str,
    delta: Option<f64>,
    runs: &[RunResult],
) -> Result<SweepPoint, SimError> {
    let report = aggregate(p, kind, runs)?;
    let v: &ViolationStat = report
        .violation_rate
        .get(definition)
        .ok_or_else(|| unknown(p, definition))?;
    let n = runs.len();
    let rate = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let mean_cost = if n == 0 {
        0.0
    } else {
        runs.iter()
            .map(|r| closed_loop_cost(&p.mpc.cost, r))
            .sum::<f64>()
            / n as f64
    };
    Ok(SweepPoint {
        delta,
        runs: n,
        violations: (v.rate * n as f64).round() as usize,
        violation_rate: v.rate,
        violation_ci: v.ci,
        satisfied: report.satisfied,
        satisfied_rate: rate(report.satisfied),
        satisfied_ci: report.satisfied_ci,
        mean_cost,
        fallbacks: report.fallbacks,
        runs_with_fallback: report.runs_with_fallback,
    })
}

/// Runs the sweep: the nominal controller of `base` once, then for each δ the tightened
/// controller of `problem_of(δ)`, runs `0..runs` each. `progress(done, total)` after every
/// batch of runs (total = `runs × (1 + deltas)`); returning false cancels.
///
/// # Errors
/// [`SimError::InvalidRun`] when `definition` is not risk-bounded, [`SimError::Cancelled`]
/// when cancelled, what `problem_of` or a run reports.
pub fn run_sweep(
    base: &ClosedLoopProblem,
    definition: &str,
    deltas: &[f64],
    runs: usize,
    problem_of: &mut dyn FnMut(f64) -> Result<ClosedLoopProblem, SimError>,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Sweep, SimError> {
    if !is_sweepable(base, definition) {
        return Err(unknown(base, definition));
    }
    let total = runs * (1 + deltas.len());
    let mut done = 0;
    let mut batch = |p: ClosedLoopProblem,
                     kind: ControllerKind,
                     delta: Option<f64>,
                     done: &mut usize|
     -> Result<SweepPoint, SimError> {
        let mc = MonteCarlo::new(p);
        let offset = *done;
        let rs = mc.runs(kind, 0..runs, &mut |k| progress(offset + k, total))?;
        *done += runs;
        sweep_point(mc.problem(), kind, definition, delta, &rs)
    };
    let nominal = batch(base.clone(), ControllerKind::Nominal, None, &mut done)?;
    let mut points = Vec::with_capacity(deltas.len());
    for &d in deltas {
        let p = problem_of(d)?;
        points.push(batch(p, ControllerKind::Tightened, Some(d), &mut done)?);
    }
    Ok(Sweep {
        definition: definition.to_string(),
        runs,
        seed: base.seed,
        nominal,
        points,
    })
}

//! Aggregation of runs into a [`MonteCarloReport`] (through [`Aggregator`]) and the
//! two-controller experiment.

use super::aggregate::Aggregator;
use super::closed_loop::RunResult;
use super::first_step::FirstStepCache;
use super::monte_carlo::for_each_run;
use super::problem::ClosedLoopProblem;
use super::stats::Summary;
use super::violations::CheckKind;
use super::SimError;
use crate::mpc::ControllerKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;

/// Empirical violation frequency of one risk-bounded part against its δ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViolationStat {
    /// The risk bound.
    pub delta: f64,
    /// Per step (a state formula at each required step) or per run.
    pub kind: CheckKind,
    /// The largest frequency over the checked (unit, step) pairs: violating runs / runs.
    pub rate: f64,
    /// 95% Wilson interval of `rate`.
    pub ci: [f64; 2],
    /// The step at which `rate` is attained.
    pub step: usize,
    /// Violations over all checked pairs and runs / (pairs × runs).
    pub mean_rate: f64,
    /// Checked (unit, step) pairs per run.
    pub checks: usize,
    /// `rate <= delta`.
    pub within_delta: bool,
}

/// Aggregated results of one controller type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloReport {
    /// Controller type.
    pub controller: ControllerKind,
    /// Number of runs.
    pub runs: usize,
    /// Runs satisfying the formula.
    pub satisfied: usize,
    /// 95% Wilson interval of the satisfaction probability.
    pub satisfied_ci: [f64; 2],
    /// Satisfied count per named temporal definition (at step 0).
    pub subformulas: BTreeMap<String, usize>,
    /// 95% Wilson interval per named definition.
    pub subformulas_ci: BTreeMap<String, [f64; 2]>,
    /// Violation frequency per risk-bounded part, with its δ.
    pub violation_rate: BTreeMap<String, ViolationStat>,
    /// Control steps that used a fallback (all runs).
    pub fallbacks: usize,
    /// Runs with at least one fallback.
    pub runs_with_fallback: usize,
    /// Control steps per fallback kind (`"relaxed-past"`, `"recovery"`,
    /// `"previous-plan"`, `"zero-input"`; kinds that did not occur are left out).
    #[serde(default)]
    pub fallback_kinds: BTreeMap<String, usize>,
    /// Solver wall time per solve, milliseconds.
    pub solve_ms: Summary,
    /// Branch-and-bound nodes per solve.
    pub nodes: Summary,
    /// Robustness of the formula over runs.
    pub robustness: Summary,
}

/// Why `runs` cannot be aggregated as runs of `kind` of `p`, if they cannot: each must
/// be labelled `kind`, appear once, have one record per control step, one entry per
/// reported definition and one violation flag per checked unit.
pub(crate) fn check_runs(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    runs: &[RunResult],
) -> Result<(), SimError> {
    let bad = |position: usize, reason: String| Err(SimError::InvalidRun { position, reason });
    let mut seen = std::collections::BTreeSet::new();
    for (i, r) in runs.iter().enumerate() {
        if r.controller != kind {
            return bad(
                i,
                format!("is a {} run, not {}", r.controller.as_str(), kind.as_str()),
            );
        }
        if !seen.insert(r.run) {
            return bad(i, format!("run {} appears twice", r.run));
        }
        if r.steps.len() != p.mpc.steps {
            let n = r.steps.len();
            return bad(i, format!("has {n} step records, expected {}", p.mpc.steps));
        }
        let names_match = r.subformulas.len() == p.subformulas.len()
            && p.subformulas
                .iter()
                .all(|d| r.subformulas.contains_key(&d.name));
        if !names_match {
            let names: Vec<&String> = r.subformulas.keys().collect();
            return bad(
                i,
                format!("reports the definitions {names:?}, not those of the problem"),
            );
        }
        let shape: Vec<usize> = r.violations.iter().map(Vec::len).collect();
        let expected: Vec<usize> = p.checks.iter().map(|c| c.units.len()).collect();
        if shape != expected {
            return bad(
                i,
                format!("has violation flags of shape {shape:?}, expected {expected:?}"),
            );
        }
    }
    Ok(())
}

/// Aggregate runs of one controller type (in any order).
///
/// # Errors
/// [`SimError::InvalidRun`] when a run is of another controller type, repeats a run
/// index, or does not have the problem's shape (steps, definitions, checked units).
pub fn aggregate(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    runs: &[RunResult],
) -> Result<MonteCarloReport, SimError> {
    check_runs(p, kind, runs)?;
    let mut a = Aggregator::new(p, kind);
    runs.iter().for_each(|r| a.push_run(p, r));
    Ok(a.report())
}

/// The content of `results.json`: one report per controller type.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultsSummary {
    /// Type 1.
    pub nominal: MonteCarloReport,
    /// Type 2.
    pub tightened: MonteCarloReport,
}

/// Both controller types on the same disturbance realisations, with every run kept for
/// plotting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResults {
    /// Type 1 report.
    pub nominal: MonteCarloReport,
    /// Type 2 report.
    pub tightened: MonteCarloReport,
    /// Type 1 runs (ordered by run index).
    pub nominal_runs: Vec<RunResult>,
    /// Type 2 runs (ordered by run index).
    pub tightened_runs: Vec<RunResult>,
}

impl ExperimentResults {
    /// The two reports without the runs (the layout of `results.json`).
    pub fn summary(&self) -> ResultsSummary {
        ResultsSummary {
            nominal: self.nominal.clone(),
            tightened: self.tightened.clone(),
        }
    }
}

/// Run `runs` runs of each controller type (nominal first), sharing the first step
/// between the runs of each type. `progress(done)` counts runs of both types
/// (`0..=2 runs`); returning `false` cancels.
///
/// # Errors
/// As [`super::run_monte_carlo`].
pub fn run_experiment(
    p: &ClosedLoopProblem,
    runs: usize,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<ExperimentResults, SimError> {
    experiment_with(p, &FirstStepCache::default(), runs, progress)
}

pub(crate) fn experiment_with(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    runs: usize,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<ExperimentResults, SimError> {
    experiment_streaming(p, cache, 0..runs, usize::MAX, &mut |_| Ok(()), progress)
}

pub(crate) fn experiment_streaming(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    runs: Range<usize>,
    keep: usize,
    sink: &mut dyn FnMut(&RunResult) -> Result<(), SimError>,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<ExperimentResults, SimError> {
    let n = runs.len();
    let mut one = |kind: ControllerKind, offset: usize, progress: &mut dyn FnMut(usize) -> bool| {
        let mut agg = Aggregator::new(p, kind);
        let mut kept = Vec::with_capacity(keep.min(n));
        let mut shifted = |done: usize| progress(offset + done);
        for_each_run(p, cache, kind, runs.clone(), &mut shifted, &mut |r| {
            agg.push_run(p, &r);
            sink(&r)?;
            if kept.len() < keep {
                kept.push(r);
            }
            Ok(())
        })
        .map_err(|e| match e {
            SimError::Cancelled { completed } => SimError::Cancelled {
                completed: offset + completed,
            },
            other => other,
        })?;
        Ok::<_, SimError>((agg.report(), kept))
    };
    let (nominal, nominal_runs) = one(ControllerKind::Nominal, 0, progress)?;
    let (tightened, tightened_runs) = one(ControllerKind::Tightened, n, progress)?;
    Ok(ExperimentResults {
        nominal,
        tightened,
        nominal_runs,
        tightened_runs,
    })
}

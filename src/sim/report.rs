//! Aggregation of runs into a [`MonteCarloReport`] and the two-controller experiment.

use super::closed_loop::RunResult;
use super::first_step::FirstStepCache;
use super::monte_carlo::batch;
use super::problem::ClosedLoopProblem;
use super::stats::{wilson, Summary};
use super::violations::CheckKind;
use super::SimError;
use crate::mpc::{ControllerKind, StepRecord};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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
fn check_runs(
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
    let n = runs.len();
    let satisfied = runs.iter().filter(|r| r.satisfied).count();
    let mut subformulas = BTreeMap::new();
    let mut subformulas_ci = BTreeMap::new();
    for def in &p.subformulas {
        let k = runs.iter().filter(|r| r.subformulas[&def.name]).count();
        subformulas.insert(def.name.clone(), k);
        subformulas_ci.insert(def.name.clone(), wilson(k, n));
    }
    let mut violation_rate = BTreeMap::new();
    for (g, check) in p.checks.iter().enumerate() {
        let units = check.units.len();
        let counts: Vec<usize> = (0..units)
            .map(|j| runs.iter().filter(|r| r.violations[g][j]).count())
            .collect();
        let (worst, &k) = counts
            .iter()
            .enumerate()
            .max_by_key(|&(j, c)| (*c, std::cmp::Reverse(j)))
            .unwrap_or((0, &0));
        let rate = if n == 0 { 0.0 } else { k as f64 / n as f64 };
        let total: usize = counts.iter().sum();
        violation_rate.insert(
            check.name.clone(),
            ViolationStat {
                delta: check.delta,
                kind: check.kind,
                rate,
                ci: wilson(k, n),
                step: check.units.get(worst).map(|u| u.1).unwrap_or(0),
                mean_rate: if n * units == 0 {
                    0.0
                } else {
                    total as f64 / (n * units) as f64
                },
                checks: units,
                within_delta: rate <= check.delta,
            },
        );
    }
    // Step 0 is one solve shared by all runs (same known initial state): it is counted
    // once, from the first run, whichever run (or worker) actually computed it, so the
    // statistics do not depend on how the runs were split between threads or workers.
    let solves: Vec<&StepRecord> = runs
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.steps.iter().filter(move |s| s.t != 0 || i == 0))
        .filter(|s| s.status.is_some())
        .collect();
    Ok(MonteCarloReport {
        controller: kind,
        runs: n,
        satisfied,
        satisfied_ci: wilson(satisfied, n),
        subformulas,
        subformulas_ci,
        violation_rate,
        fallbacks: runs.iter().map(|r| r.fallbacks).sum(),
        runs_with_fallback: runs.iter().filter(|r| r.fallbacks > 0).count(),
        fallback_kinds: fallback_kinds(runs),
        solve_ms: Summary::of(&solves.iter().map(|s| s.solve_ms).collect::<Vec<_>>()),
        nodes: Summary::of(&solves.iter().map(|s| s.nodes as f64).collect::<Vec<_>>()),
        robustness: Summary::of(&runs.iter().map(|r| r.robustness).collect::<Vec<_>>()),
    })
}

/// Fallback steps of all runs by kind.
fn fallback_kinds(runs: &[RunResult]) -> BTreeMap<String, usize> {
    let mut kinds = BTreeMap::new();
    for f in runs
        .iter()
        .flat_map(|r| r.steps.iter().filter_map(|s| s.fallback))
    {
        *kinds.entry(f.as_str().to_string()).or_insert(0) += 1;
    }
    kinds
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
    let nominal_runs = batch(p, cache, ControllerKind::Nominal, 0..runs, progress)?;
    let mut offset = |done: usize| progress(runs + done);
    let tightened_runs =
        batch(p, cache, ControllerKind::Tightened, 0..runs, &mut offset).map_err(|e| match e {
            SimError::Cancelled { completed } => SimError::Cancelled {
                completed: runs + completed,
            },
            other => other,
        })?;
    Ok(ExperimentResults {
        nominal: aggregate(p, ControllerKind::Nominal, &nominal_runs)?,
        tightened: aggregate(p, ControllerKind::Tightened, &tightened_runs)?,
        nominal_runs,
        tightened_runs,
    })
}

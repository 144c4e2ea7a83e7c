//! The risk–performance trade-off: the tightened controller's Monte Carlo for each of a
//! list of risk bounds δ of one definition, with the nominal controller once as the
//! reference.
//!
//! Every δ uses runs `0..N` with the same seed, so run `i` sees the same disturbance
//! sequence at every δ and in the nominal reference (common random numbers,
//! [`super::run_seed`]): differences between points are the controller's, not the
//! noise's. For each point: the empirical violation rate of the definition (its
//! [`super::ViolationStat`] as in `results.json`: the largest frequency over its checked steps)
//! with its 95% Wilson interval, the satisfaction rate of φ, the mean closed-loop cost
//! ([`closed_loop_cost`]) and the fallbacks.
//!
//! The layer above builds the problem of each δ (the scenario with
//! `risk_bounds.definitions[NAME] = δ`); the playground runs the same runs in its
//! workers and calls [`sweep_point`] on them, and a sharded sweep folds its shards'
//! run records ([`super::sweep_shard`]): all three fold runs through one
//! [`SweepAccumulator`], so they give the same numbers.

use super::report::check_runs;
use super::stats::wilson;
use super::{ClosedLoopProblem, ControllerKind, MonteCarlo, RunResult, SimError};
use crate::milp::encode::StlCost;
use serde::{Deserialize, Serialize};
use std::ops::Range;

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

/// What a sweep point needs of one run ([`SweepAccumulator::stats`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRunStats {
    /// Run index.
    pub run: usize,
    /// The formula holds at step 0.
    pub satisfied: bool,
    /// Whether each checked unit of the swept definition was violated.
    pub violations: Vec<bool>,
    /// Steps that used a fallback.
    pub fallbacks: usize,
    /// [`closed_loop_cost`] of the run.
    pub cost: f64,
}

/// Folds the runs of one sweep point one at a time into its [`SweepPoint`], in the
/// memory of one counter per checked unit: the single-process sweep
/// ([`run_sweep_streaming`]), the playground ([`sweep_point`]) and the merge of sweep
/// shards ([`super::sweep_shard`]) all fold through it, in run order, so they give the
/// same numbers bit for bit.
#[derive(Clone, Debug)]
pub struct SweepAccumulator {
    delta: Option<f64>,
    /// Position of the swept definition in the problem's checks.
    check: usize,
    runs: usize,
    satisfied: usize,
    /// Violations per checked unit.
    units: Vec<usize>,
    fallbacks: usize,
    runs_with_fallback: usize,
    cost: f64,
}

impl SweepAccumulator {
    /// An empty point of `definition` in `p` (the problem of `delta`).
    ///
    /// # Errors
    /// [`SimError::InvalidRun`] when `definition` is not a risk-bounded part of `p`.
    pub fn new(
        p: &ClosedLoopProblem,
        definition: &str,
        delta: Option<f64>,
    ) -> Result<SweepAccumulator, SimError> {
        let check = p
            .checks
            .iter()
            .position(|c| c.name == definition)
            .ok_or_else(|| unknown(p, definition))?;
        Ok(SweepAccumulator {
            delta,
            check,
            runs: 0,
            satisfied: 0,
            units: vec![0; p.checks[check].units.len()],
            fallbacks: 0,
            runs_with_fallback: 0,
            cost: 0.0,
        })
    }

    /// Checked units of the swept definition (the length of [`SweepRunStats::violations`]).
    pub fn units(&self) -> usize {
        self.units.len()
    }

    /// What this point needs of run `r` of `p` (the point's problem).
    pub fn stats(&self, p: &ClosedLoopProblem, r: &RunResult) -> SweepRunStats {
        SweepRunStats {
            run: r.run,
            satisfied: r.satisfied,
            violations: r.violations.get(self.check).cloned().unwrap_or_default(),
            fallbacks: r.fallbacks,
            cost: closed_loop_cost(&p.mpc.cost, r),
        }
    }

    /// Fold in one run (flags beyond the definition's units are ignored: the callers
    /// check the shape).
    pub fn push(&mut self, r: &SweepRunStats) {
        self.runs += 1;
        self.satisfied += usize::from(r.satisfied);
        for (count, &v) in self.units.iter_mut().zip(&r.violations) {
            *count += usize::from(v);
        }
        self.fallbacks += r.fallbacks;
        self.runs_with_fallback += usize::from(r.fallbacks > 0);
        self.cost += r.cost;
    }

    /// The point of the runs folded in so far: the violation frequency at the worst
    /// checked unit, as `violation_rate[NAME]` of [`super::aggregate()`] (0 without units).
    pub fn point(&self) -> SweepPoint {
        let n = self.runs;
        let rate = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
        let worst = self.units.iter().copied().max().unwrap_or(0);
        SweepPoint {
            delta: self.delta,
            runs: n,
            violations: worst,
            violation_rate: rate(worst),
            violation_ci: wilson(worst, n),
            satisfied: self.satisfied,
            satisfied_rate: rate(self.satisfied),
            satisfied_ci: wilson(self.satisfied, n),
            mean_cost: if n == 0 { 0.0 } else { self.cost / n as f64 },
            fallbacks: self.fallbacks,
            runs_with_fallback: self.runs_with_fallback,
        }
    }
}

/// Aggregates the runs of one point: `kind` runs of problem `p` (the problem of that δ),
/// in the order given.
///
/// # Errors
/// [`SimError::InvalidRun`] when `definition` is not a risk-bounded part of `p` or the
/// runs do not belong to `p` (as [`super::aggregate()`]).
pub fn sweep_point(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    definition: &str,
    delta: Option<f64>,
    runs: &[RunResult],
) -> Result<SweepPoint, SimError> {
    check_runs(p, kind, runs)?;
    let mut acc = SweepAccumulator::new(p, definition, delta)?;
    for r in runs {
        acc.push(&acc.stats(p, r));
    }
    Ok(acc.point())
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
    let mut sink = |_: usize, _: &SweepRunStats| Ok(());
    run_sweep_streaming(
        base,
        definition,
        deltas,
        0..runs,
        problem_of,
        &mut sink,
        progress,
    )
}

/// [`run_sweep`] over the run indices `runs` (a shard of a sweep, [`super::sweep_shard`]),
/// as a stream: point 0 (the nominal controller) and then point `1 + j` (δ number `j`)
/// each run their runs in index order, each run's [`SweepRunStats`] is folded into its
/// point and handed to `sink(point, stats)`, and nothing else of a run is kept. Each
/// point solves its shared first step itself (once, for its first run).
///
/// # Errors
/// As [`run_sweep`], and the first error of `sink`.
pub fn run_sweep_streaming(
    base: &ClosedLoopProblem,
    definition: &str,
    deltas: &[f64],
    runs: Range<usize>,
    problem_of: &mut dyn FnMut(f64) -> Result<ClosedLoopProblem, SimError>,
    sink: &mut dyn FnMut(usize, &SweepRunStats) -> Result<(), SimError>,
    progress: &mut dyn FnMut(usize, usize) -> bool,
) -> Result<Sweep, SimError> {
    if !is_sweepable(base, definition) {
        return Err(unknown(base, definition));
    }
    let n = runs.len();
    let total = n * (1 + deltas.len());
    let mut point = |index: usize,
                     p: ClosedLoopProblem,
                     kind: ControllerKind,
                     delta: Option<f64>|
     -> Result<SweepPoint, SimError> {
        let mut acc = SweepAccumulator::new(&p, definition, delta)?;
        let mc = MonteCarlo::new(p);
        let offset = index * n;
        mc.for_each_run(
            kind,
            runs.clone(),
            &mut |k| progress(offset + k, total),
            &mut |r| {
                let stats = acc.stats(mc.problem(), &r);
                acc.push(&stats);
                sink(index, &stats)
            },
        )?;
        Ok(acc.point())
    };
    let nominal = point(0, base.clone(), ControllerKind::Nominal, None)?;
    let mut points = Vec::with_capacity(deltas.len());
    for (j, &d) in deltas.iter().enumerate() {
        let p = problem_of(d)?;
        points.push(point(1 + j, p, ControllerKind::Tightened, Some(d))?);
    }
    Ok(Sweep {
        definition: definition.to_string(),
        runs: n,
        seed: base.seed,
        nominal,
        points,
    })
}

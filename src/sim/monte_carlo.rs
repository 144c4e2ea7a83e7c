//! Monte Carlo over runs: in parallel natively (`parallel` feature, rayon), sequential
//! otherwise; results are ordered by run index and depend only on the problem and the
//! run index, not on the number of threads or on how runs are split into batches.
//!
//! [`MonteCarlo`] owns a problem and the first step it shares between runs
//! ([`super::first_step`]), so repeated calls (the playground's workers ask for one run
//! at a time) solve that step once. [`run_monte_carlo`] is one batch with its own cache.

use super::closed_loop::{run_with, RunResult};
use super::first_step::FirstStepCache;
use super::problem::ClosedLoopProblem;
use super::report::{experiment_with, ExperimentResults};
use super::SimError;
use crate::mpc::ControllerKind;
use std::ops::Range;

/// Most runs of one batch: [`crate::scenario`] allows at most this many runs per
/// controller type, and every run's record is kept in memory.
pub const MAX_RUNS: usize = 1_000_000;

/// A Monte Carlo runner: one problem and the first control step shared by its runs.
///
/// ```
/// use riskstl::mpc::ControllerKind;
/// use riskstl::scenario::preset;
/// use riskstl::sim::MonteCarlo;
/// let mut s = preset("reach-avoid").unwrap();
/// s.solver.node_limit = 5;
/// let mc = MonteCarlo::new(s.prepare().unwrap().problem);
/// let runs = mc.runs(ControllerKind::Nominal, 0..2, &mut |_| true).unwrap();
/// assert_eq!((runs[0].run, runs[1].run), (0, 1));
/// assert!(runs[1].steps[0].reused); // step 0 was solved once, for run 0
/// ```
#[derive(Debug)]
pub struct MonteCarlo {
    problem: ClosedLoopProblem,
    first_step: FirstStepCache,
}

impl MonteCarlo {
    /// A runner for `problem` (nothing is solved yet).
    pub fn new(problem: ClosedLoopProblem) -> Self {
        MonteCarlo {
            problem,
            first_step: FirstStepCache::default(),
        }
    }

    /// The problem.
    pub fn problem(&self) -> &ClosedLoopProblem {
        &self.problem
    }

    /// One closed-loop run ([`super::run_closed_loop`], sharing the first step).
    ///
    /// # Errors
    /// As [`super::run_closed_loop`].
    pub fn run(&self, kind: ControllerKind, run: usize) -> Result<RunResult, SimError> {
        run_with(&self.problem, &self.first_step, kind, run)
    }

    /// The runs `runs` of one controller type, as [`run_monte_carlo`].
    ///
    /// # Errors
    /// As [`run_monte_carlo`].
    pub fn runs(
        &self,
        kind: ControllerKind,
        runs: Range<usize>,
        progress: &mut dyn FnMut(usize) -> bool,
    ) -> Result<Vec<RunResult>, SimError> {
        batch(&self.problem, &self.first_step, kind, runs, progress)
    }

    /// Runs `0..runs` of each controller type (nominal first), as [`super::run_experiment`].
    ///
    /// # Errors
    /// As [`super::run_experiment`].
    pub fn experiment(
        &self,
        runs: usize,
        progress: &mut dyn FnMut(usize) -> bool,
    ) -> Result<ExperimentResults, SimError> {
        experiment_with(&self.problem, &self.first_step, runs, progress)
    }
}

/// Runs `runs` of one controller type. `progress(done)` is called after each run
/// (sequential) or each batch of runs (parallel, batches of twice the thread count); when
/// it returns `false` the remaining runs are skipped.
///
/// # Errors
/// [`SimError::TooManyRuns`] for more than [`MAX_RUNS`] runs, [`SimError::Cancelled`]
/// when `progress` returned `false` before all runs were done, else the first error of a
/// run ([`super::run_closed_loop`]).
pub fn run_monte_carlo(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    runs: Range<usize>,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<Vec<RunResult>, SimError> {
    batch(p, &FirstStepCache::default(), kind, runs, progress)
}

pub(crate) fn batch(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    kind: ControllerKind,
    runs: Range<usize>,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<Vec<RunResult>, SimError> {
    let total = runs.len();
    if total > MAX_RUNS {
        return Err(SimError::TooManyRuns {
            runs: total,
            limit: MAX_RUNS,
        });
    }
    let mut out = Vec::with_capacity(total);
    let mut next = runs.start;
    while next < runs.end {
        let end = next.saturating_add(batch_size()).min(runs.end);
        for r in run_batch(p, cache, kind, next..end) {
            out.push(r?);
        }
        next = end;
        if !progress(out.len()) && out.len() < total {
            return Err(SimError::Cancelled {
                completed: out.len(),
            });
        }
    }
    Ok(out)
}

#[cfg(feature = "parallel")]
fn batch_size() -> usize {
    2 * rayon::current_num_threads().max(1)
}

#[cfg(not(feature = "parallel"))]
fn batch_size() -> usize {
    1
}

/// The runs of one batch, in index order: in parallel with the `parallel` feature.
fn run_batch(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    kind: ControllerKind,
    runs: Range<usize>,
) -> Vec<Result<RunResult, SimError>> {
    let one = |i| run_with(p, cache, kind, i);
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        runs.into_par_iter().map(one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        runs.map(one).collect()
    }
}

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
use super::report::{experiment_streaming, experiment_with, ExperimentResults};
use super::SimError;
use crate::mpc::ControllerKind;
use std::ops::Range;

/// Most runs of one batch: [`crate::scenario`] allows at most this many runs per
/// controller type.
pub const MAX_RUNS: usize = 1_000_000;

/// Runs per controller type that a streaming experiment ([`MonteCarlo::experiment_streaming`],
/// the CLI's `experiment`) keeps in full for the figure: the first ones by run index.
/// Every other run is folded into the statistics ([`super::Aggregator`]) and handed to the
/// sink (e.g. `runs.json`), then dropped.
pub const FIGURE_RUNS: usize = 200;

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

    /// The runs `runs` of one controller type handed to `each` in index order as they
    /// are computed (one batch in memory at a time); progress and errors as
    /// [`run_monte_carlo`], and the first error of `each` stops.
    pub(crate) fn for_each_run(
        &self,
        kind: ControllerKind,
        runs: Range<usize>,
        progress: &mut dyn FnMut(usize) -> bool,
        each: &mut dyn FnMut(RunResult) -> Result<(), SimError>,
    ) -> Result<usize, SimError> {
        for_each_run(&self.problem, &self.first_step, kind, runs, progress, each)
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

    /// The runs `runs` of each controller type (nominal first) as a stream: each run is
    /// folded into its type's report and handed to `sink` in index order, and only the
    /// first `keep` runs of each type are kept (in `nominal_runs` / `tightened_runs`).
    /// The reports equal [`MonteCarlo::experiment`]'s for `runs = 0..n`; memory is
    /// bounded by `keep` runs plus the aggregation ([`super::Aggregator`]).
    /// `progress(done)` counts runs of both types (`0..=2 runs.len()`).
    ///
    /// # Errors
    /// As [`super::run_experiment`], and the first error of `sink`.
    pub fn experiment_streaming(
        &self,
        runs: Range<usize>,
        keep: usize,
        sink: &mut dyn FnMut(&RunResult) -> Result<(), SimError>,
        progress: &mut dyn FnMut(usize) -> bool,
    ) -> Result<ExperimentResults, SimError> {
        experiment_streaming(&self.problem, &self.first_step, runs, keep, sink, progress)
    }
}

/// Runs `runs` of one controller type. `progress(done)` is called after each run
/// (sequential) or each batch of runs (parallel, batches of eight times the thread
/// count); when it returns `false` the remaining runs are skipped.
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
    let mut out = Vec::with_capacity(runs.len().min(MAX_RUNS));
    for_each_run(p, cache, kind, runs, progress, &mut |r| {
        out.push(r);
        Ok(())
    })?;
    Ok(out)
}

/// The runs `runs` of one controller type handed to `each` in index order, as they are
/// computed (one batch of [`batch_size`] runs in memory at a time); progress and errors
/// as [`run_monte_carlo`], and the first error of `each` stops.
pub(crate) fn for_each_run(
    p: &ClosedLoopProblem,
    cache: &FirstStepCache,
    kind: ControllerKind,
    runs: Range<usize>,
    progress: &mut dyn FnMut(usize) -> bool,
    each: &mut dyn FnMut(RunResult) -> Result<(), SimError>,
) -> Result<usize, SimError> {
    let total = runs.len();
    if total > MAX_RUNS {
        return Err(SimError::TooManyRuns {
            runs: total,
            limit: MAX_RUNS,
        });
    }
    let mut done = 0;
    let mut next = runs.start;
    while next < runs.end {
        let end = next.saturating_add(batch_size()).min(runs.end);
        for r in run_batch(p, cache, kind, next..end) {
            each(r?)?;
            done += 1;
        }
        next = end;
        if !progress(done) && done < total {
            return Err(SimError::Cancelled { completed: done });
        }
    }
    Ok(done)
}

/// Runs of one parallel batch per thread. The threads wait for the slowest run of a
/// batch, and the paper's runs differ in cost by up to 10×: on 2 threads, batches of 4
/// runs kept them busy 1.82 s of CPU per wall second in `experiment paper --runs 100`,
/// batches of 16 and 32 runs 1.92 and 1.93 (2026-12-22, the same binary alternating).
#[cfg(feature = "parallel")]
const RUNS_PER_THREAD: usize = 8;

#[cfg(feature = "parallel")]
fn batch_size() -> usize {
    RUNS_PER_THREAD * rayon::current_num_threads().max(1)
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

/// `runs.json` written as the runs come: `{"nominal":[run, …],"tightened":[run, …]}`,
/// each run as compact JSON ([`RunResult`]), nominal runs first. Nothing but the writer's
/// buffer is held.
///
/// ```
/// use riskstl::mpc::ControllerKind;
/// use riskstl::scenario::preset;
/// use riskstl::sim::{MonteCarlo, RunsJson};
/// let mut s = preset("reach-avoid").unwrap();
/// s.solver.node_limit = 5;
/// let mc = MonteCarlo::new(s.prepare().unwrap().problem);
/// let mut out = RunsJson::new(Vec::new());
/// for kind in [ControllerKind::Nominal, ControllerKind::Tightened] {
///     out.push(&mc.run(kind, 0).unwrap()).unwrap();
/// }
/// let v: serde_json::Value = serde_json::from_slice(&out.finish().unwrap()).unwrap();
/// assert_eq!(v["tightened"][0]["run"], 0);
/// ```
pub struct RunsJson<W: std::io::Write> {
    w: W,
    /// Sections opened so far (0: none, 1: nominal, 2: tightened).
    section: u8,
    /// Runs in the open section.
    in_section: usize,
}

impl<W: std::io::Write> RunsJson<W> {
    /// A writer of `runs.json` into `w` (nothing written yet).
    pub fn new(w: W) -> Self {
        RunsJson {
            w,
            section: 0,
            in_section: 0,
        }
    }

    fn open(&mut self, section: u8) -> std::io::Result<()> {
        while self.section < section {
            let text: &[u8] = match self.section {
                0 => b"{\"nominal\":[",
                _ => b"],\"tightened\":[",
            };
            self.w.write_all(text)?;
            self.section += 1;
            self.in_section = 0;
        }
        Ok(())
    }

    /// Append a run (all nominal runs before the tightened ones).
    ///
    /// # Errors
    /// The writer's, and `InvalidInput` for a nominal run after a tightened one.
    pub fn push(&mut self, r: &RunResult) -> std::io::Result<()> {
        let section = match r.controller {
            ControllerKind::Nominal => 1,
            ControllerKind::Tightened => 2,
        };
        if section < self.section {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "runs.json: a nominal run after the tightened ones",
            ));
        }
        self.open(section)?;
        if self.in_section > 0 {
            self.w.write_all(b",")?;
        }
        serde_json::to_writer(&mut self.w, r)?;
        self.in_section += 1;
        Ok(())
    }

    /// Close the JSON document and return the writer.
    ///
    /// # Errors
    /// The writer's.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.open(2)?;
        self.w.write_all(b"]}")?;
        self.w.flush()?;
        Ok(self.w)
    }
}

//! Monte Carlo over runs: in parallel natively (`parallel` feature, rayon), sequential
//! otherwise; results are ordered by run index and depend only on the scenario and the
//! run index, not on the number of threads.

use super::closed_loop::{run_closed_loop, RunResult};
use crate::mpc::ControllerKind;
use crate::scenario::Prepared;
use std::ops::Range;

/// A Monte Carlo batch that did not complete.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The progress callback asked to stop.
    #[error("cancelled after {completed} runs")]
    Cancelled {
        /// Runs finished before stopping.
        completed: usize,
    },
}

/// Runs `runs` of one controller type. `progress(done)` is called after each run
/// (sequential) or each batch of runs (parallel, batches of twice the thread count); when
/// it returns `false` the remaining runs are skipped.
///
/// # Errors
/// [`SimError::Cancelled`] when `progress` returned `false` before all runs were done.
pub fn run_monte_carlo(
    p: &Prepared,
    kind: ControllerKind,
    runs: Range<usize>,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<Vec<RunResult>, SimError> {
    let total = runs.len();
    let mut out = Vec::with_capacity(total);
    let mut next = runs.start;
    while next < runs.end {
        let end = (next + batch_size()).min(runs.end);
        out.extend(run_batch(p, kind, next..end));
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

#[cfg(feature = "parallel")]
fn run_batch(p: &Prepared, kind: ControllerKind, runs: Range<usize>) -> Vec<RunResult> {
    use rayon::prelude::*;
    runs.into_par_iter()
        .map(|i| run_closed_loop(p, kind, i))
        .collect()
}

#[cfg(not(feature = "parallel"))]
fn run_batch(p: &Prepared, kind: ControllerKind, runs: Range<usize>) -> Vec<RunResult> {
    runs.map(|i| run_closed_loop(p, kind, i)).collect()
}

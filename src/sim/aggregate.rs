//! Aggregation as you go: an [`Aggregator`] folds the runs of one controller type one
//! at a time into the [`MonteCarloReport`] that [`super::aggregate()`] computes from a
//! list, with the same result (bit for bit) for the same runs, so a Monte Carlo batch or
//! a merge of shards ([`super::shard`]) never holds every run.
//!
//! What a run contributes is its [`RunStats`]: the outcome flags, the robustness and the
//! solves it counts. The memory held per controller type is
//! - the counters (satisfied, per definition, per checked unit, fallbacks);
//! - the robustness of every run, 8 bytes per run (the median and p95 are exact; at most
//!   [`super::MAX_RUNS`] runs, 8 MB);
//! - the node count of every solve as a histogram (one entry per distinct count);
//! - the solve time of every solve, 8 bytes each, up to [`EXACT_SOLVE_TIMES`] solves;
//!   beyond that the times go into a histogram of 12-bit-mantissa bins (a relative
//!   width of 2⁻¹², at most 4096 bins per octave), so the solve-time median and p95 are
//!   then within 0.025% of the exact ones (count, max and mean stay exact up to rounding).
//!
//! Step 0 is one solve shared by all runs (the same known initial state): it is counted
//! once, from the first run folded in, whichever run (or worker, or shard) actually
//! computed it, so the statistics do not depend on how the runs were split.

use super::closed_loop::RunResult;
use super::problem::ClosedLoopProblem;
use super::report::{MonteCarloReport, ViolationStat};
use super::stats::{wilson, Summary};
use crate::mpc::{ControllerKind, StepRecord};
use std::collections::BTreeMap;

/// Solve times kept exactly per controller type (8 MB); more are binned.
pub const EXACT_SOLVE_TIMES: usize = 1 << 20;

/// One counted solve: wall time and branch-and-bound nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solve {
    /// Solver wall time, milliseconds.
    pub solve_ms: f64,
    /// Branch-and-bound nodes.
    pub nodes: usize,
}

impl Solve {
    fn of(s: &StepRecord) -> Option<Solve> {
        s.status.map(|_| Solve {
            solve_ms: s.solve_ms,
            nodes: s.nodes,
        })
    }
}

/// What the aggregation needs of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunStats {
    /// Run index.
    pub run: usize,
    /// The formula holds at step 0.
    pub satisfied: bool,
    /// Robustness of the formula at step 0.
    pub robustness: f64,
    /// Satisfaction of each reported definition, in [`ClosedLoopProblem::subformulas`]
    /// order.
    pub subformulas: Vec<bool>,
    /// Per risk check, whether each unit was violated.
    pub violations: Vec<Vec<bool>>,
    /// Steps that used a fallback.
    pub fallbacks: usize,
    /// Those steps per fallback kind (`"recovery"`, ...).
    pub fallback_kinds: BTreeMap<String, usize>,
    /// The step-0 solve (`None`: no solve ran); counted only for the first run folded in.
    pub first_solve: Option<Solve>,
    /// The solves of steps 1 and later.
    pub solves: Vec<Solve>,
}

impl RunStats {
    /// The statistics of `r`, a run of `p` (definitions missing from `r` count as not
    /// satisfied; [`super::aggregate()`] checks the shape first).
    pub fn of(p: &ClosedLoopProblem, r: &RunResult) -> RunStats {
        RunStats {
            run: r.run,
            satisfied: r.satisfied,
            robustness: r.robustness,
            subformulas: p
                .subformulas
                .iter()
                .map(|d| r.subformulas.get(&d.name).copied().unwrap_or(false))
                .collect(),
            violations: r.violations.clone(),
            fallbacks: r.fallbacks,
            fallback_kinds: fallback_kinds(&r.steps),
            first_solve: r.steps.iter().find(|s| s.t == 0).and_then(Solve::of),
            solves: r
                .steps
                .iter()
                .filter(|s| s.t != 0)
                .filter_map(Solve::of)
                .collect(),
        }
    }
}

/// Fallback steps per kind.
fn fallback_kinds(steps: &[StepRecord]) -> BTreeMap<String, usize> {
    let mut kinds = BTreeMap::new();
    for f in steps.iter().filter_map(|s| s.fallback) {
        *kinds.entry(f.as_str().to_string()).or_insert(0) += 1;
    }
    kinds
}

/// Solve times: exact up to [`EXACT_SOLVE_TIMES`], then binned.
#[derive(Clone, Debug, Default)]
struct Times {
    exact: Vec<f64>,
    /// Bin (the top 12 mantissa bits of a non-negative time) -> count.
    bins: BTreeMap<u64, usize>,
    count: usize,
    sum: f64,
    max: f64,
}

/// Low bits dropped from an `f64` to form a bin.
const BIN_SHIFT: u32 = 40;

impl Times {
    fn push(&mut self, v: f64) {
        if !v.is_finite() {
            return; // as Summary::of
        }
        if self.bins.is_empty() && self.exact.len() < EXACT_SOLVE_TIMES {
            self.exact.push(v);
            return;
        }
        for x in std::mem::take(&mut self.exact) {
            self.bin(x);
        }
        self.bin(v);
    }

    fn bin(&mut self, v: f64) {
        let v = v.max(0.0);
        *self.bins.entry(v.to_bits() >> BIN_SHIFT).or_insert(0) += 1;
        self.count += 1;
        self.sum += v;
        self.max = self.max.max(v);
    }

    fn summary(&self) -> Summary {
        if self.bins.is_empty() {
            return Summary::of(&self.exact);
        }
        // a bin's value: the middle of its range
        let mid = |b: u64| f64::from_bits((b << BIN_SHIFT) | (1 << (BIN_SHIFT - 1)));
        let mut s = summary_of_counts(self.bins.iter().map(|(&b, &c)| (mid(b), c)), self.count);
        s.max = self.max;
        s.mean = self.sum / self.count as f64;
        s
    }
}

/// [`Summary::of`] a sample given as ascending `(value, count)` pairs with `n` values in
/// all (the mean is the count-weighted sum in that order over `n`).
fn summary_of_counts(sorted: impl Iterator<Item = (f64, usize)> + Clone, n: usize) -> Summary {
    if n == 0 {
        return Summary::default();
    }
    // the k-th smallest value (0-based)
    let nth = |k: usize| {
        let mut seen = 0;
        for (v, c) in sorted.clone() {
            seen += c;
            if k < seen {
                return v;
            }
        }
        f64::NAN
    };
    let median = if n % 2 == 1 {
        nth(n / 2)
    } else {
        (nth(n / 2 - 1) + nth(n / 2)) / 2.0
    };
    let rank = (95 * n).div_ceil(100).max(1);
    let sum: f64 = sorted.clone().map(|(v, c)| v * c as f64).sum();
    Summary {
        count: n,
        median,
        p95: nth(rank - 1),
        max: nth(n - 1),
        mean: sum / n as f64,
    }
}

/// Folds runs of one controller type into its [`MonteCarloReport`].
///
/// ```
/// use riskstl::mpc::ControllerKind;
/// use riskstl::scenario::preset;
/// use riskstl::sim::{aggregate, Aggregator, MonteCarlo};
/// let mut s = preset("reach-avoid").unwrap();
/// s.solver.node_limit = 5;
/// let mc = MonteCarlo::new(s.prepare().unwrap().problem);
/// let runs = mc.runs(ControllerKind::Nominal, 0..3, &mut |_| true).unwrap();
/// let mut a = Aggregator::new(mc.problem(), ControllerKind::Nominal);
/// runs.iter().for_each(|r| a.push_run(mc.problem(), r));
/// assert_eq!(a.report(), aggregate(mc.problem(), ControllerKind::Nominal, &runs).unwrap());
/// ```
#[derive(Clone, Debug)]
pub struct Aggregator {
    kind: ControllerKind,
    /// Definition names (report keys), in problem order.
    names: Vec<String>,
    /// Per check: name, δ, kind, the step of each unit.
    checks: Vec<(String, f64, super::CheckKind, Vec<usize>)>,
    runs: usize,
    satisfied: usize,
    subformulas: Vec<usize>,
    violations: Vec<Vec<usize>>,
    fallbacks: usize,
    runs_with_fallback: usize,
    fallback_kinds: BTreeMap<String, usize>,
    first_counted: bool,
    solve_ms: Times,
    nodes: BTreeMap<usize, usize>,
    node_solves: usize,
    robustness: Vec<f64>,
}

impl Aggregator {
    /// An empty aggregation of runs of `kind` of `p`.
    pub fn new(p: &ClosedLoopProblem, kind: ControllerKind) -> Aggregator {
        Aggregator {
            kind,
            names: p.subformulas.iter().map(|d| d.name.clone()).collect(),
            checks: p
                .checks
                .iter()
                .map(|c| {
                    let steps = c.units.iter().map(|u| u.1).collect();
                    (c.name.clone(), c.delta, c.kind, steps)
                })
                .collect(),
            runs: 0,
            satisfied: 0,
            subformulas: vec![0; p.subformulas.len()],
            violations: p.checks.iter().map(|c| vec![0; c.units.len()]).collect(),
            fallbacks: 0,
            runs_with_fallback: 0,
            fallback_kinds: BTreeMap::new(),
            first_counted: false,
            solve_ms: Times::default(),
            nodes: BTreeMap::new(),
            node_solves: 0,
            robustness: Vec::new(),
        }
    }

    /// Runs folded in so far.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Fold in a run of `p` ([`RunStats::of`]).
    pub fn push_run(&mut self, p: &ClosedLoopProblem, r: &RunResult) {
        self.push(&RunStats::of(p, r));
    }

    /// Fold in one run's statistics. Flags beyond the problem's shape are ignored
    /// (checked by [`super::aggregate()`] and by the shard reader).
    pub fn push(&mut self, r: &RunStats) {
        self.runs += 1;
        self.satisfied += usize::from(r.satisfied);
        for (count, &ok) in self.subformulas.iter_mut().zip(&r.subformulas) {
            *count += usize::from(ok);
        }
        for (counts, flags) in self.violations.iter_mut().zip(&r.violations) {
            for (count, &v) in counts.iter_mut().zip(flags) {
                *count += usize::from(v);
            }
        }
        self.fallbacks += r.fallbacks;
        self.runs_with_fallback += usize::from(r.fallbacks > 0);
        for (kind, &n) in &r.fallback_kinds {
            *self.fallback_kinds.entry(kind.clone()).or_insert(0) += n;
        }
        let first = if self.first_counted {
            None
        } else {
            self.first_counted = true;
            r.first_solve
        };
        for s in first.iter().chain(&r.solves) {
            self.solve_ms.push(s.solve_ms);
            *self.nodes.entry(s.nodes).or_insert(0) += 1;
            self.node_solves += 1;
        }
        self.robustness.push(r.robustness);
    }

    /// The report of the runs folded in so far.
    pub fn report(&self) -> MonteCarloReport {
        let n = self.runs;
        let mut violation_rate = BTreeMap::new();
        for ((name, delta, kind, steps), counts) in self.checks.iter().zip(&self.violations) {
            let units = counts.len();
            let (worst, &k) = counts
                .iter()
                .enumerate()
                .max_by_key(|&(j, c)| (*c, std::cmp::Reverse(j)))
                .unwrap_or((0, &0));
            let rate = if n == 0 { 0.0 } else { k as f64 / n as f64 };
            let total: usize = counts.iter().sum();
            violation_rate.insert(
                name.clone(),
                ViolationStat {
                    delta: *delta,
                    kind: *kind,
                    rate,
                    ci: wilson(k, n),
                    step: steps.get(worst).copied().unwrap_or(0),
                    mean_rate: if n * units == 0 {
                        0.0
                    } else {
                        total as f64 / (n * units) as f64
                    },
                    checks: units,
                    within_delta: rate <= *delta,
                },
            );
        }
        // Integer node counts: the sum of the sorted values in f64 is exact (below 2^53),
        // so the weighted sum gives Summary::of's mean.
        let nodes = summary_of_counts(
            self.nodes.iter().map(|(&v, &c)| (v as f64, c)),
            self.node_solves,
        );
        MonteCarloReport {
            controller: self.kind,
            runs: n,
            satisfied: self.satisfied,
            satisfied_ci: wilson(self.satisfied, n),
            subformulas: self
                .names
                .iter()
                .cloned()
                .zip(self.subformulas.clone())
                .collect(),
            subformulas_ci: self
                .names
                .iter()
                .zip(&self.subformulas)
                .map(|(name, &k)| (name.clone(), wilson(k, n)))
                .collect(),
            violation_rate,
            fallbacks: self.fallbacks,
            runs_with_fallback: self.runs_with_fallback,
            fallback_kinds: self.fallback_kinds.clone(),
            solve_ms: self.solve_ms.summary(),
            nodes,
            robustness: Summary::of(&self.robustness),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic spread of positive times over several octaves.
    fn times(n: usize) -> Vec<f64> {
        let mut z: u64 = 12345;
        (0..n)
            .map(|_| {
                z = z
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (z >> 11) as f64 / (1u64 << 53) as f64;
                0.01 * (1.0 + 1000.0 * u * u)
            })
            .collect()
    }

    #[test]
    fn counts_give_the_summary_of_the_values() {
        let v = [3usize, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5];
        let mut counts = BTreeMap::new();
        v.iter().for_each(|&x| *counts.entry(x).or_insert(0) += 1);
        let got = summary_of_counts(counts.iter().map(|(&x, &c)| (x as f64, c)), v.len());
        let want = Summary::of(&v.iter().map(|&x| x as f64).collect::<Vec<_>>());
        assert_eq!(got, want);
        assert_eq!(summary_of_counts(std::iter::empty(), 0), Summary::default());
    }

    #[test]
    fn times_are_exact_up_to_the_cap_then_binned_closely() {
        let v = times(1000);
        let mut t = Times::default();
        v.iter().for_each(|&x| t.push(x));
        assert_eq!(t.summary(), Summary::of(&v));
        // beyond the cap: count and max exact, quantiles within the bin width
        let v = times(EXACT_SOLVE_TIMES + 1000);
        let mut t = Times::default();
        v.iter().for_each(|&x| t.push(x));
        assert!(t.exact.is_empty());
        let (got, want) = (t.summary(), Summary::of(&v));
        assert_eq!((got.count, got.max), (want.count, want.max));
        for (g, w) in [
            (got.median, want.median),
            (got.p95, want.p95),
            (got.mean, want.mean),
        ] {
            assert!((g - w).abs() <= w * 2f64.powi(-12), "{g} vs {w}");
        }
    }
}

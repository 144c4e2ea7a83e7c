//! Sharded Monte Carlo (issue 15): shard `K` of `M` runs the run indices
//! `⌊K·N/M⌋ .. ⌊(K+1)·N/M⌋` of both controller types ([`ShardSpec::range`]), and writes
//! what the aggregation needs of each run to a shard file; [`merge`] folds shard files
//! back into the reports one process would compute for runs `0..N`.
//!
//! Run `i` depends only on the problem, the seed and `i` ([`super::run_seed`]), and the
//! first control step is the same in every run: each shard solves it itself, and the
//! merge counts it once, from run 0 ([`super::Aggregator`]), as one process does. So the
//! merged reports equal the single-process ones, solve times aside.
//!
//! # The shard file (version 1)
//! JSON lines, UTF-8:
//! 1. a header ([`ShardHeader`]): `format` `"riskstl-shard"`, `version`, the `riskstl`
//!    version, the scenario (the whole file, as run), its hash ([`scenario_hash`]), seed,
//!    `runs` (N), `shard` `[K, M]`, `range` `[start, end)`, `figure_runs`, and the shape
//!    of a run (definition names, checked units per risk check);
//! 2. one line per run, all nominal runs in index order, then all tightened ones:
//!    `{"c":"nominal","i":run,"s":satisfied,"r":robustness,"d":"0110" (definitions),
//!    "v":["0010",…] (violated units per check),"f":fallbacks,"x":[[ms,nodes],…]
//!    (solves of steps ≥ 1)}`, plus `"x0":[ms,nodes]` (the step-0 solve) on the shard's
//!    first run of each type and `"w":[[state…]…]` (the states at every model step, for
//!    the figure) on runs below `figure_runs`; a non-finite robustness is the string
//!    `"inf"`, `"-inf"` or `"NaN"`;
//! 3. `{"end":count}`, the number of run lines (a truncated file is detected).
//!
//! Numbers are written in the shortest form that reads back to the same `f64`.
//!
//! Sweeps are sharded the same way ([`super::sweep_shard`]); [`AnyShard`] reads a shard
//! file of either kind. The header fields both kinds share are [`ShardCommon`].

use super::aggregate::{Aggregator, RunStats, Solve};
use super::closed_loop::{run_seed, RunResult};
use super::problem::ClosedLoopProblem;
use super::report::ExperimentResults;
use super::shard_file::{
    bits, check_format, check_next, check_set, fail, first_line, flags, pending, Body, JsonLines,
    Real,
};
pub use super::shard_file::{scenario_hash, AnyShard, ShardCommon, ShardError, ShardSpec};
use crate::mpc::ControllerKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::ops::Range;

/// The `format` of a shard file.
pub const SHARD_FORMAT: &str = "riskstl-shard";
/// The version of the shard file format written and read.
pub const SHARD_VERSION: u32 = 1;

/// The first line of a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardHeader {
    /// Format, scenario, seed, N and the shard.
    #[serde(flatten)]
    pub common: ShardCommon,
    /// Runs below this index carry their trajectory (for the figure).
    pub figure_runs: usize,
    /// Definition names reported per run, in problem order.
    pub subformulas: Vec<String>,
    /// Checked units per risk check, in problem order.
    pub checks: Vec<usize>,
}

impl ShardHeader {
    /// The header of shard `spec` of an experiment of `runs` runs per type of `p`, whose
    /// scenario file (as run) is `scenario`.
    pub fn new(
        p: &ClosedLoopProblem,
        scenario: serde_json::Value,
        runs: usize,
        spec: ShardSpec,
        figure_runs: usize,
    ) -> ShardHeader {
        ShardHeader {
            common: ShardCommon::new((SHARD_FORMAT, SHARD_VERSION), scenario, p.seed, runs, spec),
            figure_runs,
            subformulas: p.subformulas.iter().map(|d| d.name.clone()).collect(),
            checks: p.checks.iter().map(|c| c.units.len()).collect(),
        }
    }

    /// The run indices of the shard.
    pub fn runs_range(&self) -> Range<usize> {
        self.common.runs_range()
    }
}

/// One run line.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Line {
    c: ControllerKind,
    i: usize,
    s: bool,
    r: Real,
    d: String,
    v: Vec<String>,
    f: usize,
    /// Fallback steps per kind (left out when there are none).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    k: BTreeMap<String, usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    x0: Option<(f64, usize)>,
    x: Vec<(f64, usize)>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    w: Option<Vec<Vec<f64>>>,
}

/// Writes a shard file: the header, then the runs as they come, then the end line.
pub struct ShardWriter<W: Write> {
    out: JsonLines<W>,
    header: ShardHeader,
    /// The last (controller, run) written.
    last: Option<(ControllerKind, usize)>,
}

impl<W: Write> ShardWriter<W> {
    /// Write the header into `w`.
    ///
    /// # Errors
    /// The writer's.
    pub fn new(w: W, header: ShardHeader) -> std::io::Result<Self> {
        Ok(ShardWriter {
            out: JsonLines::new(w, &header)?,
            header,
            last: None,
        })
    }

    /// Append run `r` of `p` (nominal runs first, each type in index order, only the
    /// shard's runs).
    ///
    /// # Errors
    /// The writer's, and `InvalidInput` for a run out of order or outside the shard.
    pub fn push(&mut self, p: &ClosedLoopProblem, r: &RunResult) -> std::io::Result<()> {
        let range = self.header.runs_range();
        let expected = match self.last {
            None => (ControllerKind::Nominal, range.start),
            Some((kind, i)) if i + 1 < range.end => (kind, i + 1),
            Some((ControllerKind::Nominal, _)) => (ControllerKind::Tightened, range.start),
            Some((ControllerKind::Tightened, _)) => (ControllerKind::Tightened, range.end),
        };
        if (r.controller, r.run) != expected || expected.1 >= range.end {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "shard file: {} run {} out of order (expected {} run {})",
                    r.controller.as_str(),
                    r.run,
                    expected.0.as_str(),
                    expected.1
                ),
            ));
        }
        let stats = RunStats::of(p, r);
        let pair = |s: &Solve| (s.solve_ms, s.nodes);
        let line = Line {
            c: r.controller,
            i: r.run,
            s: stats.satisfied,
            r: Real::of(stats.robustness),
            d: bits(&stats.subformulas),
            v: stats.violations.iter().map(|v| bits(v)).collect(),
            f: stats.fallbacks,
            k: stats.fallback_kinds.clone(),
            x0: if r.run == range.start {
                stats.first_solve.as_ref().map(pair)
            } else {
                None
            },
            x: stats.solves.iter().map(pair).collect(),
            w: (r.run < self.header.figure_runs).then(|| r.fine_states.clone()),
        };
        self.out.line(&line)?;
        self.last = Some(expected);
        Ok(())
    }

    /// Write the end line and return the writer.
    ///
    /// # Errors
    /// The writer's.
    pub fn finish(self) -> std::io::Result<W> {
        self.out.finish()
    }
}

/// A shard file being read: its header and remaining lines.
pub struct ShardReader<R: BufRead> {
    header: ShardHeader,
    body: Body<R>,
}

impl<R: BufRead> ShardReader<R> {
    /// Read and check the header of the shard file `name`.
    ///
    /// # Errors
    /// [`ShardError`] naming the file: not a shard file, another format version or
    /// riskstl version, a header that does not hold together.
    pub fn open(name: &str, reader: R) -> Result<Self, ShardError> {
        let (value, lines) = first_line(name, reader)?;
        Self::from_header(name, value, lines)
    }

    pub(crate) fn from_header(
        name: &str,
        value: serde_json::Value,
        lines: std::io::Lines<R>,
    ) -> Result<Self, ShardError> {
        check_format(name, &value, SHARD_FORMAT, SHARD_VERSION)?;
        let header: ShardHeader = serde_json::from_value(value)
            .map_err(|e| ShardError(format!("{name}: bad shard header: {e}")))?;
        header.common.check(name)?;
        Ok(ShardReader {
            header,
            body: Body::new(name, lines),
        })
    }

    /// The header.
    pub fn header(&self) -> &ShardHeader {
        &self.header
    }

    /// The file's name as given.
    pub fn name(&self) -> &str {
        self.body.name()
    }

    /// Feed every run into the aggregator of its type, the figure's runs into `figure`;
    /// checks order, completeness and shape.
    fn fold(
        &mut self,
        aggs: &mut [Aggregator; 2],
        figure: &mut [Vec<RunResult>; 2],
    ) -> Result<(), ShardError> {
        let range = self.header.runs_range();
        let mut expected = Vec::new();
        for kind in [ControllerKind::Nominal, ControllerKind::Tightened] {
            expected.extend(range.clone().map(|i| (kind.as_str(), i)));
        }
        let mut expected = expected.into_iter().peekable();
        loop {
            let want = expected.peek().copied();
            let Some((text, at)) = self.body.next_run(pending(want, &range))? else {
                return Ok(());
            };
            let line: Line = serde_json::from_str(&text)
                .map_err(|e| ShardError(format!("{at}: bad run line: {e}")))?;
            check_next(&at, (line.c.as_str(), line.i), want, &range)?;
            expected.next();
            let (stats, fine) = self.stats(line, &at)?;
            let slot = usize::from(stats.0 == ControllerKind::Tightened);
            aggs[slot].push(&stats.1);
            if let Some(fine_states) = fine {
                figure[slot].push(self.figure_run(stats.0, &stats.1, fine_states));
            } else if stats.1.run < self.header.figure_runs {
                return fail(format!("{at}: run {} has no trajectory", stats.1.run));
            }
        }
    }

    #[allow(clippy::type_complexity)]
    fn stats(
        &self,
        line: Line,
        at: &str,
    ) -> Result<((ControllerKind, RunStats), Option<Vec<Vec<f64>>>), ShardError> {
        let h = &self.header;
        let subformulas = flags(&line.d)
            .filter(|d| d.len() == h.subformulas.len())
            .ok_or_else(|| {
                ShardError(format!(
                    "{at}: \"d\" must be {} flags 0/1, is {:?}",
                    h.subformulas.len(),
                    line.d
                ))
            })?;
        let violations: Option<Vec<Vec<bool>>> = line.v.iter().map(|v| flags(v)).collect();
        let violations = violations
            .filter(|v| v.iter().map(Vec::len).eq(h.checks.iter().copied()))
            .ok_or_else(|| {
                ShardError(format!(
                    "{at}: \"v\" must be flags 0/1 of lengths {:?}",
                    h.checks
                ))
            })?;
        let solve = |(solve_ms, nodes): (f64, usize)| Solve { solve_ms, nodes };
        let stats = RunStats {
            run: line.i,
            satisfied: line.s,
            robustness: line.r.value(),
            subformulas,
            violations,
            fallbacks: line.f,
            fallback_kinds: line.k,
            first_solve: line.x0.map(solve),
            solves: line.x.into_iter().map(solve).collect(),
        };
        Ok(((line.c, stats), line.w))
    }

    /// A run of the figure: the trajectory and the outcome (no step records).
    fn figure_run(
        &self,
        kind: ControllerKind,
        s: &RunStats,
        fine_states: Vec<Vec<f64>>,
    ) -> RunResult {
        RunResult {
            run: s.run,
            seed: run_seed(self.header.common.seed, s.run),
            controller: kind,
            satisfied: s.satisfied,
            robustness: s.robustness,
            subformulas: self
                .header
                .subformulas
                .iter()
                .cloned()
                .zip(s.subformulas.iter().copied())
                .collect(),
            violations: s.violations.clone(),
            fallbacks: s.fallbacks,
            steps: Vec::new(),
            states: Vec::new(),
            fine_states,
        }
    }
}

/// Check that `shards` (headers read) belong to one experiment and cover its runs:
/// the same scenario hash, seed, N, M and figure sample, every shard `0..M` exactly
/// once. Returns them sorted by shard index.
///
/// # Errors
/// [`ShardError`] naming the files that disagree, the shard given twice or missing.
pub fn check_shards<R: BufRead>(
    shards: Vec<ShardReader<R>>,
) -> Result<Vec<ShardReader<R>>, ShardError> {
    check_set("experiment", shards, |s| {
        let h = &s.header;
        let more = vec![
            ("figure_runs", h.figure_runs.to_string()),
            ("run shape", format!("{:?} {:?}", h.subformulas, h.checks)),
        ];
        h.common.set_key(s.name(), more)
    })
}

/// Merge checked shards ([`check_shards`]) of an experiment on `p` (prepared from the
/// shards' scenario): every run is read once, in index order, and folded into its type's
/// report; the runs below `figure_runs` are kept with their trajectories (no step
/// records), as the figure needs. Memory: the aggregation and the figure's runs.
///
/// # Errors
/// [`ShardError`] naming the file and line of a bad, missing, repeated or misplaced run,
/// or a problem whose shape differs from the shards'.
pub fn merge<R: BufRead>(
    p: &ClosedLoopProblem,
    shards: Vec<ShardReader<R>>,
) -> Result<ExperimentResults, ShardError> {
    let Some(first) = shards.first() else {
        return fail("no shard files given");
    };
    let shape = ShardHeader::new(
        p,
        serde_json::Value::Null,
        0,
        ShardSpec { index: 0, count: 1 },
        0,
    );
    let h = first.header();
    if p.seed != h.common.seed || shape.subformulas != h.subformulas || shape.checks != h.checks {
        return fail(format!(
            "{}: the runs do not have the shape of the scenario's problem",
            first.name()
        ));
    }
    let mut aggs = [
        Aggregator::new(p, ControllerKind::Nominal),
        Aggregator::new(p, ControllerKind::Tightened),
    ];
    let mut figure = [Vec::new(), Vec::new()];
    for mut s in shards {
        s.fold(&mut aggs, &mut figure)?;
    }
    let [nominal_runs, tightened_runs] = figure;
    Ok(ExperimentResults {
        nominal: aggs[0].report(),
        tightened: aggs[1].report(),
        nominal_runs,
        tightened_runs,
    })
}

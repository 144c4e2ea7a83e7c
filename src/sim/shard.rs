//! Sharded Monte Carlo (issue 15): shard `K` of `M` runs the run indices
//! `⌊K·N/M⌋ .. ⌊(K+1)·N/M⌋` of both controller types ([`ShardSpec::range`]), and writes
//! what the aggregation needs of each run to a shard file; [`merge`] folds shard files
//! back into the reports one process would compute for runs `0..N`.
//!
//! Run `i` depends only on the problem, the seed and `i` ([`super::run_seed`]), and the
//! first control step is the same in every run: each shard solves it itself, and the
//! merge counts it once, from run 0 ([`super::aggregate`]), as one process does. So the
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

use super::aggregate::{Aggregator, RunStats, Solve};
use super::closed_loop::{run_seed, RunResult};
use super::problem::ClosedLoopProblem;
use super::report::ExperimentResults;
use crate::mpc::ControllerKind;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::ops::Range;

/// The `format` of a shard file.
pub const SHARD_FORMAT: &str = "riskstl-shard";
/// The version of the shard file format written and read.
pub const SHARD_VERSION: u32 = 1;

/// Why shards cannot be written, read or merged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ShardError(pub String);

fn fail<T>(message: impl Into<String>) -> Result<T, ShardError> {
    Err(ShardError(message.into()))
}

/// Shard `index` of `count` (`0 <= index < count`), written `K/M`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardSpec {
    /// `K`, from 0.
    pub index: usize,
    /// `M`, at least 1.
    pub count: usize,
}

impl ShardSpec {
    /// The run indices of this shard among `0..runs`: `⌊K·N/M⌋ .. ⌊(K+1)·N/M⌋`.
    ///
    /// ```
    /// use riskstl::sim::shard::ShardSpec;
    /// let s: ShardSpec = "1/3".parse().unwrap();
    /// assert_eq!(s.range(10), 3..6);
    /// ```
    pub fn range(&self, runs: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * runs as u128 / self.count.max(1) as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

impl std::str::FromStr for ShardSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("'{s}' is not a shard K/M with 0 <= K < M (e.g. 0/4)");
        let (k, m) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse::<usize>().map_err(|_| bad())?,
            m.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index >= count {
            return Err(bad());
        }
        Ok(ShardSpec { index, count })
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A hash naming a scenario as run: FNV-1a (64 bit) of its compact JSON text, as
/// `fnv1a64:` and 16 hex digits. It tells shards of different scenarios apart; it is
/// not a cryptographic hash.
pub fn scenario_hash(scenario: &serde_json::Value) -> String {
    let text = scenario.to_string();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// The first line of a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardHeader {
    /// [`SHARD_FORMAT`].
    pub format: String,
    /// [`SHARD_VERSION`].
    pub version: u32,
    /// The riskstl version that wrote it.
    pub riskstl: String,
    /// The scenario as run (its `runs` and `seed` are those of the experiment).
    pub scenario: serde_json::Value,
    /// [`scenario_hash`] of `scenario`.
    pub scenario_hash: String,
    /// The experiment's seed.
    #[serde(with = "super::seed")]
    pub seed: u64,
    /// Runs per controller type of the whole experiment (N).
    pub runs: usize,
    /// `[K, M]`.
    pub shard: [usize; 2],
    /// The run indices `[start, end)` of this shard.
    pub range: [usize; 2],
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
        let range = spec.range(runs);
        ShardHeader {
            format: SHARD_FORMAT.to_string(),
            version: SHARD_VERSION,
            riskstl: env!("CARGO_PKG_VERSION").to_string(),
            scenario_hash: scenario_hash(&scenario),
            scenario,
            seed: p.seed,
            runs,
            shard: [spec.index, spec.count],
            range: [range.start, range.end],
            figure_runs,
            subformulas: p.subformulas.iter().map(|d| d.name.clone()).collect(),
            checks: p.checks.iter().map(|c| c.units.len()).collect(),
        }
    }

    /// The run indices of the shard.
    pub fn runs_range(&self) -> Range<usize> {
        self.range[0]..self.range[1]
    }
}

/// A robustness value: a number, or `"inf"`, `"-inf"`, `"NaN"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
enum Real {
    Finite(f64),
    Special(SpecialReal),
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum SpecialReal {
    #[serde(rename = "inf")]
    Inf,
    #[serde(rename = "-inf")]
    NegInf,
    #[serde(rename = "NaN")]
    NaN,
}

impl Real {
    fn of(v: f64) -> Real {
        match v {
            v if v.is_finite() => Real::Finite(v),
            v if v.is_nan() => Real::Special(SpecialReal::NaN),
            v if v > 0.0 => Real::Special(SpecialReal::Inf),
            _ => Real::Special(SpecialReal::NegInf),
        }
    }

    fn value(self) -> f64 {
        match self {
            Real::Finite(v) => v,
            Real::Special(SpecialReal::Inf) => f64::INFINITY,
            Real::Special(SpecialReal::NegInf) => f64::NEG_INFINITY,
            Real::Special(SpecialReal::NaN) => f64::NAN,
        }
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

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct End {
    end: usize,
}

fn bits(flags: &[bool]) -> String {
    flags.iter().map(|&b| if b { '1' } else { '0' }).collect()
}

fn flags(text: &str) -> Option<Vec<bool>> {
    text.chars()
        .map(|c| match c {
            '0' => Some(false),
            '1' => Some(true),
            _ => None,
        })
        .collect()
}

/// Writes a shard file: the header, then the runs as they come, then the end line.
pub struct ShardWriter<W: Write> {
    w: W,
    header: ShardHeader,
    lines: usize,
    /// The last (controller, run) written.
    last: Option<(ControllerKind, usize)>,
}

impl<W: Write> ShardWriter<W> {
    /// Write the header into `w`.
    ///
    /// # Errors
    /// The writer's.
    pub fn new(mut w: W, header: ShardHeader) -> std::io::Result<Self> {
        serde_json::to_writer(&mut w, &header)?;
        w.write_all(b"\n")?;
        Ok(ShardWriter {
            w,
            header,
            lines: 0,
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
        serde_json::to_writer(&mut self.w, &line)?;
        self.w.write_all(b"\n")?;
        self.lines += 1;
        self.last = Some(expected);
        Ok(())
    }

    /// Write the end line and return the writer.
    ///
    /// # Errors
    /// The writer's.
    pub fn finish(mut self) -> std::io::Result<W> {
        serde_json::to_writer(&mut self.w, &End { end: self.lines })?;
        self.w.write_all(b"\n")?;
        self.w.flush()?;
        Ok(self.w)
    }
}

/// A shard file being read: its name (for messages), header and remaining lines.
pub struct ShardReader<R: BufRead> {
    name: String,
    header: ShardHeader,
    lines: std::io::Lines<R>,
    line_no: usize,
}

impl<R: BufRead> ShardReader<R> {
    /// Read and check the header of the shard file `name`.
    ///
    /// # Errors
    /// [`ShardError`] naming the file: not a shard file, another format version or
    /// riskstl version, a header that does not hold together.
    pub fn open(name: &str, reader: R) -> Result<Self, ShardError> {
        let mut lines = reader.lines();
        let first = match lines.next() {
            Some(Ok(l)) => l,
            Some(Err(e)) => return fail(format!("{name}: cannot read: {e}")),
            None => return fail(format!("{name}: empty, not a shard file")),
        };
        let value: serde_json::Value = serde_json::from_str(&first)
            .map_err(|e| ShardError(format!("{name}: not a shard file ({e})")))?;
        if value.get("format").and_then(|f| f.as_str()) != Some(SHARD_FORMAT) {
            return fail(format!(
                "{name}: not a shard file (no \"format\": \"{SHARD_FORMAT}\")"
            ));
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(u64::from(SHARD_VERSION)) {
            return fail(format!(
                "{name}: shard format version {}, this riskstl reads version {SHARD_VERSION}",
                version.map_or("?".to_string(), |v| v.to_string())
            ));
        }
        let header: ShardHeader = serde_json::from_value(value)
            .map_err(|e| ShardError(format!("{name}: bad shard header: {e}")))?;
        let ours = env!("CARGO_PKG_VERSION");
        if header.riskstl != ours {
            return fail(format!(
                "{name}: written by riskstl {}, this is riskstl {ours}: run every shard and the merge with the same version",
                header.riskstl
            ));
        }
        let [k, m] = header.shard;
        let spec = ShardSpec { index: k, count: m };
        let range = spec.range(header.runs);
        if k >= m || header.range != [range.start, range.end] {
            return fail(format!(
                "{name}: header says shard {k}/{m} of {} runs but range {:?}",
                header.runs, header.range
            ));
        }
        if scenario_hash(&header.scenario) != header.scenario_hash {
            return fail(format!(
                "{name}: the scenario does not match its hash {}",
                header.scenario_hash
            ));
        }
        Ok(ShardReader {
            name: name.to_string(),
            header,
            lines,
            line_no: 1,
        })
    }

    /// The header.
    pub fn header(&self) -> &ShardHeader {
        &self.header
    }

    /// The file's name as given.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn next_line(&mut self) -> Result<Option<String>, ShardError> {
        self.line_no += 1;
        match self.lines.next() {
            None => Ok(None),
            Some(Ok(l)) => Ok(Some(l)),
            Some(Err(e)) => fail(format!("{}: line {}: {e}", self.name, self.line_no)),
        }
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
            expected.extend(range.clone().map(|i| (kind, i)));
        }
        let mut expected = expected.into_iter();
        let mut lines = 0;
        loop {
            let Some(text) = self.next_line()? else {
                return fail(format!(
                    "{}: truncated after {lines} runs (no end line): the shard did not finish",
                    self.name
                ));
            };
            let at = format!("{}: line {}", self.name, self.line_no);
            if text.starts_with("{\"end\"") {
                let end: End = serde_json::from_str(&text)
                    .map_err(|e| ShardError(format!("{at}: bad end line: {e}")))?;
                if let Some((kind, i)) = expected.next() {
                    return fail(format!(
                        "{at}: ends before {} run {i} (every run of {}..{} must be there)",
                        kind.as_str(),
                        range.start,
                        range.end
                    ));
                }
                if end.end != lines {
                    return fail(format!("{at}: says {} runs, has {lines}", end.end));
                }
                if self.next_line()?.is_some_and(|l| !l.trim().is_empty()) {
                    return fail(format!("{}: text after the end line", self.name));
                }
                return Ok(());
            }
            let line: Line = serde_json::from_str(&text)
                .map_err(|e| ShardError(format!("{at}: bad run line: {e}")))?;
            match expected.next() {
                Some(want) if want == (line.c, line.i) => {}
                Some((kind, i)) => {
                    return fail(format!(
                    "{at}: {} run {}, expected {} run {i} (runs must appear once each, in order)",
                    line.c.as_str(),
                    line.i,
                    kind.as_str()
                ))
                }
                None => {
                    return fail(format!(
                        "{at}: {} run {} beyond the shard's runs {}..{}",
                        line.c.as_str(),
                        line.i,
                        range.start,
                        range.end
                    ))
                }
            }
            lines += 1;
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
            seed: run_seed(self.header.seed, s.run),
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
    mut shards: Vec<ShardReader<R>>,
) -> Result<Vec<ShardReader<R>>, ShardError> {
    let Some(first) = shards.first() else {
        return fail("no shard files given");
    };
    let (f, h) = (first.name.clone(), first.header.clone());
    for s in &shards[1..] {
        let g = &s.header;
        let differ = |what: &str, a: String, b: String| {
            fail(format!(
                "{} and {} are not shards of one experiment: {what} {a} vs {b}",
                f, s.name
            ))
        };
        if g.seed != h.seed {
            return differ("seed", h.seed.to_string(), g.seed.to_string());
        }
        if g.runs != h.runs {
            return differ("runs", h.runs.to_string(), g.runs.to_string());
        }
        // (the scenario includes the seed and N: those are named first)
        if g.scenario_hash != h.scenario_hash {
            return differ("scenario", h.scenario_hash.clone(), g.scenario_hash.clone());
        }
        if g.shard[1] != h.shard[1] {
            return differ(
                "shard count",
                h.shard[1].to_string(),
                g.shard[1].to_string(),
            );
        }
        if g.figure_runs != h.figure_runs {
            return differ(
                "figure_runs",
                h.figure_runs.to_string(),
                g.figure_runs.to_string(),
            );
        }
    }
    shards.sort_by_key(|s| s.header.shard[0]);
    for pair in shards.windows(2) {
        if pair[0].header.shard[0] == pair[1].header.shard[0] {
            return fail(format!(
                "shard {}/{} given twice: {} and {}",
                pair[0].header.shard[0], h.shard[1], pair[0].name, pair[1].name
            ));
        }
    }
    let m = h.shard[1];
    if shards.len() != m {
        let have: Vec<usize> = shards.iter().map(|s| s.header.shard[0]).collect();
        let missing: Vec<String> = (0..m)
            .filter(|k| !have.contains(k))
            .map(|k| {
                let r = ShardSpec { index: k, count: m }.range(h.runs);
                format!("{k}/{m} (runs {}..{})", r.start, r.end)
            })
            .collect();
        return fail(format!("missing shards: {}", missing.join(", ")));
    }
    Ok(shards)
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
    if p.seed != h.seed || shape.subformulas != h.subformulas || shape.checks != h.checks {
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

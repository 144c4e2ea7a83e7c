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

pub(crate) fn fail<T>(message: impl Into<String>) -> Result<T, ShardError> {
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

/// What the header of every kind of shard file holds first: the format and who wrote
/// it, the scenario as run and its hash, the seed, N and the shard
/// ([`ShardHeader::common`], [`super::sweep_shard::SweepShardHeader::common`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardCommon {
    /// The kind of file: [`SHARD_FORMAT`] or
    /// [`super::sweep_shard::SWEEP_SHARD_FORMAT`].
    pub format: String,
    /// The version of that format.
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
    /// Runs per controller type (per sweep point) of the whole experiment (N).
    pub runs: usize,
    /// `[K, M]`.
    pub shard: [usize; 2],
    /// The run indices `[start, end)` of this shard.
    pub range: [usize; 2],
}

impl ShardCommon {
    /// The common header of shard `spec` of `runs` runs with `seed`, whose scenario file
    /// (as run) is `scenario`, in the file format `format` of version `version`.
    pub fn new(
        (format, version): (&str, u32),
        scenario: serde_json::Value,
        seed: u64,
        runs: usize,
        spec: ShardSpec,
    ) -> ShardCommon {
        let range = spec.range(runs);
        ShardCommon {
            format: format.to_string(),
            version,
            riskstl: env!("CARGO_PKG_VERSION").to_string(),
            scenario_hash: scenario_hash(&scenario),
            scenario,
            seed,
            runs,
            shard: [spec.index, spec.count],
            range: [range.start, range.end],
        }
    }

    /// The run indices of the shard.
    pub fn runs_range(&self) -> Range<usize> {
        self.range[0]..self.range[1]
    }

    /// What the header of `name` must get right on its own: written by this riskstl, a
    /// shard `[K, M]` with `K < M` whose `range` is the one of `runs`, and a scenario
    /// that matches its hash.
    pub(crate) fn check(&self, name: &str) -> Result<(), ShardError> {
        let ours = env!("CARGO_PKG_VERSION");
        if self.riskstl != ours {
            return fail(format!(
                "{name}: written by riskstl {}, this is riskstl {ours}: run every shard and the merge with the same version",
                self.riskstl
            ));
        }
        let ([k, m], runs, range) = (self.shard, self.runs, self.range);
        let want = ShardSpec { index: k, count: m }.range(runs);
        if k >= m || range != [want.start, want.end] {
            return fail(format!(
                "{name}: header says shard {k}/{m} of {runs} runs but range {range:?}"
            ));
        }
        if scenario_hash(&self.scenario) != self.scenario_hash {
            return fail(format!(
                "{name}: the scenario does not match its hash {}",
                self.scenario_hash
            ));
        }
        Ok(())
    }

    /// The fields that must agree between the shards of one run, first in the order they
    /// are compared ([`check_set`]): seed, N, the scenario (its hash), M.
    pub(crate) fn set_key(&self, name: &str, more: Vec<(&'static str, String)>) -> SetKey {
        let mut fields = vec![
            ("seed", self.seed.to_string()),
            ("runs", self.runs.to_string()),
        ];
        fields.extend(more);
        // (the scenario includes the seed and N: those are named first)
        fields.push(("scenario", self.scenario_hash.clone()));
        fields.push(("shard count", self.shard[1].to_string()));
        SetKey {
            name: name.to_string(),
            shard: self.shard,
            runs: self.runs,
            fields,
        }
    }
}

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

/// A robustness value: a number, or `"inf"`, `"-inf"`, `"NaN"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub(crate) enum Real {
    Finite(f64),
    Special(SpecialReal),
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) enum SpecialReal {
    #[serde(rename = "inf")]
    Inf,
    #[serde(rename = "-inf")]
    NegInf,
    #[serde(rename = "NaN")]
    NaN,
}

impl Real {
    pub(crate) fn of(v: f64) -> Real {
        match v {
            v if v.is_finite() => Real::Finite(v),
            v if v.is_nan() => Real::Special(SpecialReal::NaN),
            v if v > 0.0 => Real::Special(SpecialReal::Inf),
            _ => Real::Special(SpecialReal::NegInf),
        }
    }

    pub(crate) fn value(self) -> f64 {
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

pub(crate) fn bits(flags: &[bool]) -> String {
    flags.iter().map(|&b| if b { '1' } else { '0' }).collect()
}

pub(crate) fn flags(text: &str) -> Option<Vec<bool>> {
    text.chars()
        .map(|c| match c {
            '0' => Some(false),
            '1' => Some(true),
            _ => None,
        })
        .collect()
}

/// A JSON-lines file being written: a header line, run lines, then the end line that
/// counts them.
pub(crate) struct JsonLines<W: Write> {
    w: W,
    lines: usize,
}

impl<W: Write> JsonLines<W> {
    /// Write `header` as the first line of `w`.
    pub(crate) fn new(mut w: W, header: &impl Serialize) -> std::io::Result<Self> {
        serde_json::to_writer(&mut w, header)?;
        w.write_all(b"\n")?;
        Ok(JsonLines { w, lines: 0 })
    }

    /// Append one run line.
    pub(crate) fn line(&mut self, line: &impl Serialize) -> std::io::Result<()> {
        serde_json::to_writer(&mut self.w, line)?;
        self.w.write_all(b"\n")?;
        self.lines += 1;
        Ok(())
    }

    /// Write the end line, flush, and return the writer.
    pub(crate) fn finish(mut self) -> std::io::Result<W> {
        self.line(&End { end: self.lines })?;
        self.w.flush()?;
        Ok(self.w)
    }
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

/// The first line of the file `name` as JSON, and the lines after it.
pub(crate) fn first_line<R: BufRead>(
    name: &str,
    reader: R,
) -> Result<(serde_json::Value, std::io::Lines<R>), ShardError> {
    let mut lines = reader.lines();
    let first = match lines.next() {
        Some(Ok(l)) => l,
        Some(Err(e)) => return fail(format!("{name}: cannot read: {e}")),
        None => return fail(format!("{name}: empty, not a shard file")),
    };
    let value = serde_json::from_str(&first)
        .map_err(|e| ShardError(format!("{name}: not a shard file ({e})")))?;
    Ok((value, lines))
}

/// The header `value` of `name` has the format `format` of version `version`.
pub(crate) fn check_format(
    name: &str,
    value: &serde_json::Value,
    format: &str,
    version: u32,
) -> Result<(), ShardError> {
    if value.get("format").and_then(|f| f.as_str()) != Some(format) {
        return fail(format!(
            "{name}: not a shard file (no \"format\": \"{format}\")"
        ));
    }
    let found = value.get("version").and_then(|v| v.as_u64());
    if found != Some(u64::from(version)) {
        return fail(format!(
            "{name}: shard format version {}, this riskstl reads version {version}",
            found.map_or("?".to_string(), |v| v.to_string())
        ));
    }
    Ok(())
}

/// A shard file of either kind, told apart by its `format`.
pub enum AnyShard<R: BufRead> {
    /// `experiment --shard` ([`SHARD_FORMAT`]).
    Experiment(ShardReader<R>),
    /// `sweep --shard` ([`super::sweep_shard::SWEEP_SHARD_FORMAT`]).
    Sweep(super::sweep_shard::SweepShardReader<R>),
}

impl<R: BufRead> AnyShard<R> {
    /// Read and check the header of the shard file `name`, whichever its kind.
    ///
    /// # Errors
    /// As [`ShardReader::open`].
    pub fn open(name: &str, reader: R) -> Result<Self, ShardError> {
        use super::sweep_shard::{SweepShardReader, SWEEP_SHARD_FORMAT};
        let (value, lines) = first_line(name, reader)?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(SWEEP_SHARD_FORMAT) => {
                SweepShardReader::from_header(name, value, lines).map(AnyShard::Sweep)
            }
            _ => ShardReader::from_header(name, value, lines).map(AnyShard::Experiment),
        }
    }

    /// The file's name as given.
    pub fn name(&self) -> &str {
        match self {
            AnyShard::Experiment(s) => s.name(),
            AnyShard::Sweep(s) => s.name(),
        }
    }

    /// `"experiment"` or `"sweep"`.
    pub fn kind(&self) -> &'static str {
        match self {
            AnyShard::Experiment(_) => "experiment",
            AnyShard::Sweep(_) => "sweep",
        }
    }
}

/// What tells the shards of one experiment (or sweep) apart from others: the file's
/// name, `[K, M]`, N, and the fields that must agree, in the order they are compared.
pub(crate) struct SetKey {
    pub(crate) name: String,
    pub(crate) shard: [usize; 2],
    pub(crate) runs: usize,
    pub(crate) fields: Vec<(&'static str, String)>,
}

/// Check that `shards` belong to one `what` ("experiment", "sweep") and cover its runs:
/// every field of their [`SetKey`]s the same, every shard `0..M` exactly once. Returns
/// them sorted by shard index.
pub(crate) fn check_set<T>(
    what: &str,
    mut shards: Vec<T>,
    key: impl Fn(&T) -> SetKey,
) -> Result<Vec<T>, ShardError> {
    let Some(first) = shards.first() else {
        return fail("no shard files given");
    };
    let h = key(first);
    for s in &shards[1..] {
        let g = key(s);
        for ((field, a), (_, b)) in h.fields.iter().zip(&g.fields) {
            if a != b {
                return fail(format!(
                    "{} and {} are not shards of one {what}: {field} {a} vs {b}",
                    h.name, g.name
                ));
            }
        }
    }
    shards.sort_by_key(|s| key(s).shard[0]);
    for pair in shards.windows(2) {
        let (a, b) = (key(&pair[0]), key(&pair[1]));
        if a.shard[0] == b.shard[0] {
            return fail(format!(
                "shard {}/{} given twice: {} and {}",
                a.shard[0], h.shard[1], a.name, b.name
            ));
        }
    }
    let m = h.shard[1];
    if shards.len() != m {
        let have: Vec<usize> = shards.iter().map(|s| key(s).shard[0]).collect();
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

/// The lines of a shard file after its header: run lines, then the end line.
pub(crate) struct Body<R: BufRead> {
    name: String,
    lines: std::io::Lines<R>,
    line_no: usize,
    /// Run lines read.
    read: usize,
}

impl<R: BufRead> Body<R> {
    pub(crate) fn new(name: &str, lines: std::io::Lines<R>) -> Body<R> {
        Body {
            name: name.to_string(),
            lines,
            line_no: 1,
            read: 0,
        }
    }

    pub(crate) fn name(&self) -> &str {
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

    /// The next run line and its place (`FILE: line N`), or `None` after the end line,
    /// checked: it counts the run lines read, nothing follows it, and no run is still
    /// `pending` (the run expected next, described, if any).
    pub(crate) fn next_run(
        &mut self,
        pending: Option<String>,
    ) -> Result<Option<(String, String)>, ShardError> {
        let Some(text) = self.next_line()? else {
            return fail(format!(
                "{}: truncated after {} runs (no end line): the shard did not finish",
                self.name, self.read
            ));
        };
        let at = format!("{}: line {}", self.name, self.line_no);
        if !text.starts_with("{\"end\"") {
            self.read += 1;
            return Ok(Some((text, at)));
        }
        let end: End = serde_json::from_str(&text)
            .map_err(|e| ShardError(format!("{at}: bad end line: {e}")))?;
        if let Some(run) = pending {
            return fail(format!("{at}: ends before {run}"));
        }
        if end.end != self.read {
            return fail(format!("{at}: says {} runs, has {}", end.end, self.read));
        }
        if self.next_line()?.is_some_and(|l| !l.trim().is_empty()) {
            return fail(format!("{}: text after the end line", self.name));
        }
        Ok(None)
    }
}

/// The run `got` (a group, e.g. the controller, and a run index) read at `at` is the
/// one expected next, `want` (`None`: the shard's runs `range` are all read).
pub(crate) fn check_next(
    at: &str,
    got: (&str, usize),
    want: Option<(&str, usize)>,
    range: &Range<usize>,
) -> Result<(), ShardError> {
    match want {
        Some(want) if want == got => Ok(()),
        Some((group, i)) => fail(format!(
            "{at}: {} run {}, expected {group} run {i} (runs must appear once each, in order)",
            got.0, got.1
        )),
        None => fail(format!(
            "{at}: {} run {} beyond the shard's runs {}..{}",
            got.0, got.1, range.start, range.end
        )),
    }
}

/// What [`Body::next_run`] says of the run `want` still missing at the end.
pub(crate) fn pending(want: Option<(&str, usize)>, range: &Range<usize>) -> Option<String> {
    want.map(|(group, i)| {
        format!(
            "{group} run {i} (every run of {}..{} must be there)",
            range.start, range.end
        )
    })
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

    fn from_header(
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
        h.common
            .set_key(s.name(), vec![("figure_runs", h.figure_runs.to_string())])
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

//! Sharded δ sweeps (issue 15): shard `K` of `M` of a sweep runs the run indices
//! `⌊K·N/M⌋ .. ⌊(K+1)·N/M⌋` ([`ShardSpec::range`]) of every point of the sweep — the
//! nominal controller and the tightened one at each δ — and writes what a point needs of
//! each run ([`SweepRunStats`]) to a sweep shard file; [`merge_sweep`] folds the shard
//! files of one sweep back into the [`Sweep`] one process computes for runs `0..N`.
//!
//! Run `i` of a point depends only on the point's problem, the seed and `i`
//! ([`super::run_seed`]); each shard solves each point's shared first step itself. A
//! point's numbers are counts and a sum of costs, folded in run order by the same
//! [`SweepAccumulator`] in one process and in the merge, so the merged sweep equals the
//! single-process one bit for bit (a sweep reports no solve times).
//!
//! # The sweep shard file (version 1)
//! JSON lines, UTF-8:
//! 1. a header ([`SweepShardHeader`]): `format` `"riskstl-sweep-shard"`, `version`, the
//!    `riskstl` version, the scenario (the whole file, as run), its hash
//!    ([`super::shard::scenario_hash`]), seed, `runs` (N), `shard` `[K, M]`, `range` `[start, end)`, the
//!    swept `definition`, the `deltas` in the order given, and `units`, the checked units
//!    of the definition at each point (nominal first);
//! 2. one line per run, point by point (point 0 the nominal controller, point `1 + j` the
//!    tightened controller at δ number `j`), each point's runs in index order:
//!    `{"p":point,"i":run,"s":satisfied,"v":"0010" (violated units of the definition),
//!    "f":fallbacks,"c":cost}`; a non-finite cost is the string `"inf"`, `"-inf"` or
//!    `"NaN"`;
//! 3. `{"end":count}`, the number of run lines (a truncated file is detected).
//!
//! Numbers are written in the shortest form that reads back to the same `f64`.

use super::shard_file::{
    bits, check_format, check_next, check_set, fail, first_line, flags, pending, Body, JsonLines,
    Real, ShardCommon, ShardError, ShardSpec,
};
use super::sweep::{Sweep, SweepAccumulator, SweepRunStats};
use super::ClosedLoopProblem;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::ops::Range;

/// The `format` of a sweep shard file.
pub const SWEEP_SHARD_FORMAT: &str = "riskstl-sweep-shard";
/// The version of the sweep shard file format written and read.
pub const SWEEP_SHARD_VERSION: u32 = 1;

/// The first line of a sweep shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepShardHeader {
    /// Format, scenario, seed, N (runs per point) and the shard.
    #[serde(flatten)]
    pub common: ShardCommon,
    /// The swept definition.
    pub definition: String,
    /// The risk bounds, in the order given.
    pub deltas: Vec<f64>,
    /// Checked units of the definition per point (nominal, then each δ).
    pub units: Vec<usize>,
}

impl SweepShardHeader {
    /// The header of shard `spec` of a sweep of `runs` runs per point of `definition`
    /// over `deltas`, whose scenario file (as run) is `scenario` with seed `seed`;
    /// `points` are the accumulators of the points (nominal first), for their shape.
    pub fn new(
        scenario: serde_json::Value,
        seed: u64,
        runs: usize,
        spec: ShardSpec,
        definition: &str,
        deltas: &[f64],
        points: &[SweepAccumulator],
    ) -> SweepShardHeader {
        let format = (SWEEP_SHARD_FORMAT, SWEEP_SHARD_VERSION);
        SweepShardHeader {
            common: ShardCommon::new(format, scenario, seed, runs, spec),
            definition: definition.to_string(),
            deltas: deltas.to_vec(),
            units: points.iter().map(SweepAccumulator::units).collect(),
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
    p: usize,
    i: usize,
    s: bool,
    v: String,
    f: usize,
    c: Real,
}

/// The group of point `p` in messages: `nominal` or `δ=0.1`.
fn group(deltas: &[f64], p: usize) -> String {
    match p.checked_sub(1).and_then(|j| deltas.get(j)) {
        None if p == 0 => "nominal".to_string(),
        None => format!("point {p}"),
        Some(d) => format!("δ={d}"),
    }
}

/// Writes a sweep shard file: the header, then the runs as they come, then the end line.
pub struct SweepShardWriter<W: Write> {
    out: JsonLines<W>,
    header: SweepShardHeader,
    /// The last (point, run) written.
    last: Option<(usize, usize)>,
}

impl<W: Write> SweepShardWriter<W> {
    /// Write the header into `w`.
    ///
    /// # Errors
    /// The writer's.
    pub fn new(w: W, header: SweepShardHeader) -> std::io::Result<Self> {
        Ok(SweepShardWriter {
            out: JsonLines::new(w, &header)?,
            header,
            last: None,
        })
    }

    /// Append run `r` of point `point` (points in order, each point's runs in index
    /// order, only the shard's runs), as [`super::run_sweep_streaming`] hands them out.
    ///
    /// # Errors
    /// The writer's, and `InvalidInput` for a run out of order, outside the shard or of
    /// another shape than the header's.
    pub fn push(&mut self, point: usize, r: &SweepRunStats) -> std::io::Result<()> {
        let range = self.header.runs_range();
        let expected = match self.last {
            None => (0, range.start),
            Some((p, i)) if i + 1 < range.end => (p, i + 1),
            Some((p, _)) => (p + 1, range.start),
        };
        let units = self.header.units.get(expected.0).copied();
        if (point, r.run) != expected || units != Some(r.violations.len()) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "sweep shard file: point {point} run {} out of order or shape (expected point {} run {})",
                    r.run, expected.0, expected.1
                ),
            ));
        }
        let line = Line {
            p: point,
            i: r.run,
            s: r.satisfied,
            v: bits(&r.violations),
            f: r.fallbacks,
            c: Real::of(r.cost),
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

/// A sweep shard file being read: its header and remaining lines.
pub struct SweepShardReader<R: BufRead> {
    header: SweepShardHeader,
    body: Body<R>,
}

impl<R: BufRead> SweepShardReader<R> {
    /// Read and check the header of the sweep shard file `name`.
    ///
    /// # Errors
    /// [`ShardError`] naming the file: not a sweep shard file, another format version or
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
        check_format(name, &value, SWEEP_SHARD_FORMAT, SWEEP_SHARD_VERSION)?;
        let header: SweepShardHeader = serde_json::from_value(value)
            .map_err(|e| ShardError(format!("{name}: bad sweep shard header: {e}")))?;
        header.common.check(name)?;
        if header.units.len() != 1 + header.deltas.len() {
            return fail(format!(
                "{name}: header has {} \"units\" for {} points",
                header.units.len(),
                1 + header.deltas.len()
            ));
        }
        Ok(SweepShardReader {
            header,
            body: Body::new(name, lines),
        })
    }

    /// The header.
    pub fn header(&self) -> &SweepShardHeader {
        &self.header
    }

    /// The file's name as given.
    pub fn name(&self) -> &str {
        self.body.name()
    }

    /// Feed every run into the accumulator of its point; checks order, completeness
    /// and shape.
    fn fold(&mut self, points: &mut [SweepAccumulator]) -> Result<(), ShardError> {
        let h = &self.header;
        let range = h.runs_range();
        let groups: Vec<String> = (0..h.units.len()).map(|p| group(&h.deltas, p)).collect();
        let mut expected = (0..groups.len())
            .flat_map(|p| range.clone().map(move |i| (p, i)))
            .peekable();
        loop {
            let want = expected.peek().map(|&(p, i)| (groups[p].as_str(), i));
            let Some((text, at)) = self.body.next_run(pending(want, &range))? else {
                return Ok(());
            };
            let line: Line = serde_json::from_str(&text)
                .map_err(|e| ShardError(format!("{at}: bad run line: {e}")))?;
            let got = group(&h.deltas, line.p);
            check_next(&at, (&got, line.i), want, &range)?;
            expected.next();
            let units = h.units[line.p];
            let violations = flags(&line.v).filter(|v| v.len() == units).ok_or_else(|| {
                ShardError(format!(
                    "{at}: \"v\" must be {units} flags 0/1, is {:?}",
                    line.v
                ))
            })?;
            points[line.p].push(&SweepRunStats {
                run: line.i,
                satisfied: line.s,
                violations,
                fallbacks: line.f,
                cost: line.c.value(),
            });
        }
    }
}

/// Check that `shards` (headers read) belong to one sweep and cover its runs: the same
/// scenario hash, seed, N, M, definition and δ list, every shard `0..M` exactly once.
/// Returns them sorted by shard index.
///
/// # Errors
/// [`ShardError`] naming the files that disagree, the shard given twice or missing.
pub fn check_sweep_shards<R: BufRead>(
    shards: Vec<SweepShardReader<R>>,
) -> Result<Vec<SweepShardReader<R>>, ShardError> {
    check_set("sweep", shards, |s| {
        let h = &s.header;
        let deltas: Vec<String> = h.deltas.iter().map(f64::to_string).collect();
        let more = vec![
            ("definition", h.definition.clone()),
            ("deltas", format!("[{}]", deltas.join(","))),
            ("checked units", format!("{:?}", h.units)),
        ];
        h.common.set_key(s.name(), more)
    })
}

/// Merge checked sweep shards ([`check_sweep_shards`]) of a sweep whose nominal
/// problem is `base` and whose δ problems are `problems` (prepared from the shards'
/// scenario, one per δ of the header, in order): every run is read once, in index order,
/// and folded into its point. Memory: one counter per checked unit and point.
///
/// # Errors
/// [`ShardError`] naming the file and line of a bad, missing, repeated or misplaced run,
/// or problems whose shape differs from the shards'.
pub fn merge_sweep<R: BufRead>(
    base: &ClosedLoopProblem,
    problems: &[ClosedLoopProblem],
    shards: Vec<SweepShardReader<R>>,
) -> Result<Sweep, ShardError> {
    let Some(first) = shards.first() else {
        return fail("no shard files given");
    };
    let h = first.header().clone();
    let name = first.name().to_string();
    let mismatch = |what: String| {
        ShardError(format!(
            "{name}: the runs do not have the shape of the scenario's problem: {what}"
        ))
    };
    if base.seed != h.common.seed || problems.len() != h.deltas.len() {
        return Err(mismatch("seed or number of δ".into()));
    }
    let mut points = Vec::with_capacity(1 + problems.len());
    let deltas = std::iter::once(None).chain(h.deltas.iter().copied().map(Some));
    for (p, delta) in std::iter::once(base).chain(problems).zip(deltas) {
        let acc =
            SweepAccumulator::new(p, &h.definition, delta).map_err(|e| mismatch(e.to_string()))?;
        points.push(acc);
    }
    if points
        .iter()
        .map(SweepAccumulator::units)
        .ne(h.units.iter().copied())
    {
        return Err(mismatch(format!("checked units {:?}", h.units)));
    }
    for mut s in shards {
        s.fold(&mut points)?;
    }
    let mut points = points.iter().map(SweepAccumulator::point);
    let nominal = points
        .next()
        .ok_or_else(|| ShardError(format!("{name}: no points")))?;
    Ok(Sweep {
        definition: h.definition,
        runs: h.common.runs,
        seed: h.common.seed,
        nominal,
        points: points.collect(),
    })
}

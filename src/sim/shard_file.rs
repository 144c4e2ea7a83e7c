//! The shard file format both kinds of shard share (issue 15): the shard `K/M`
//! ([`ShardSpec`]), the scenario hash, the common header ([`ShardCommon`]), telling the
//! kinds apart ([`AnyShard`]), and the parts of writing and reading JSON lines that do not
//! depend on what a run line holds: the header line, the numbered run lines and the end
//! line that counts them, the order of the runs, and the checks that a set of shards
//! belongs together and is complete. Experiment shards: [`super::shard`]; sweep shards:
//! [`super::sweep_shard`].

use super::shard::ShardReader;
use super::sweep_shard::{SweepShardReader, SWEEP_SHARD_FORMAT};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::ops::Range;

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
/// ([`super::shard::ShardHeader::common`],
/// [`super::sweep_shard::SweepShardHeader::common`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardCommon {
    /// The kind of file: [`super::shard::SHARD_FORMAT`] or [`SWEEP_SHARD_FORMAT`].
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
    /// `experiment --shard` ([`super::shard::SHARD_FORMAT`]).
    Experiment(ShardReader<R>),
    /// `sweep --shard` ([`SWEEP_SHARD_FORMAT`]).
    Sweep(SweepShardReader<R>),
}

impl<R: BufRead> AnyShard<R> {
    /// Read and check the header of the shard file `name`, whichever its kind.
    ///
    /// # Errors
    /// As [`ShardReader::open`].
    pub fn open(name: &str, reader: R) -> Result<Self, ShardError> {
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

//! `riskstl merge SHARD_FILES... [--out DIR] [--table]`: the shard files of one
//! experiment (`experiment --shard K/M`, `riskstl::sim::shard`) or of one sweep
//! (`sweep --shard K/M`, `riskstl::sim::sweep_shard`) folded into its results; the kind
//! is read from each file's header, and the files must all be of one kind.
//!
//! The headers are read and checked first (same scenario hash, seed, N and M, for a
//! sweep the same definition and δ list; every shard once), `--out DIR` is checked, then
//! every file is streamed once, in shard order. An experiment: stdout gets the summary as
//! `experiment` prints it; `results.json` and `figure.svg` are written as one set, the
//! same as one process writes (solve times aside). `runs.json` is not: the step records
//! stay in the shards' processes. A sweep: stdout and `sweep.json` / `sweep.svg` as
//! `sweep` writes them.
use crate::args::MergeArgs;
use crate::cmd_experiment::{print_report, table};
use crate::cmd_scenario::scenario_error;
use crate::cmd_sweep::{sweep_problems, write_sweep, SWEEP_FILES};
use crate::output::{commit_with_figure, json_pretty, or_abandon, print_json, OutputSet};
use crate::CliError;
use riskstl::plot::experiment_svg;
use riskstl::scenario::Scenario;
use riskstl::sim::shard::{check_shards, merge, AnyShard, ShardError, ShardReader};
use riskstl::sim::sweep_shard::{check_sweep_shards, merge_sweep, SweepShardReader};
use std::fs::File;
use std::io::BufReader;
use std::time::Instant;

/// The files `merge --out` writes for an experiment.
pub const MERGE_FILES: [&str; 2] = ["results.json", "figure.svg"];

type Reader = BufReader<File>;

fn user(e: ShardError) -> CliError {
    CliError::user(e.to_string())
}

/// `merge ...`
pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let mut shards = Vec::with_capacity(args.shards.len());
    for path in &args.shards {
        let name = path.display().to_string();
        let file =
            File::open(path).map_err(|e| CliError::user(format!("cannot read {name}: {e}")))?;
        shards.push(AnyShard::open(&name, BufReader::new(file)).map_err(user)?);
    }
    if let [first, ..] = shards.as_slice() {
        if let Some(other) = shards.iter().find(|s| s.kind() != first.kind()) {
            return Err(CliError::user(format!(
                "{} is {} shard and {} {} shard: merge the shards of one experiment or of one sweep",
                first.name(),
                article(first.kind()),
                other.name(),
                article(other.kind())
            )));
        }
    }
    let (mut experiments, mut sweeps) = (Vec::new(), Vec::new());
    for s in shards {
        match s {
            AnyShard::Experiment(s) => experiments.push(s),
            AnyShard::Sweep(s) => sweeps.push(s),
        }
    }
    if sweeps.is_empty() {
        merge_experiment(args, experiments, started)
    } else {
        merge_sweep_shards(args, sweeps)
    }
}

fn article(kind: &str) -> String {
    match kind {
        "experiment" => "an experiment".to_string(),
        k => format!("a {k}"),
    }
}

/// The scenario in the header of the shard file `name`.
fn header_scenario(name: &str, value: &serde_json::Value) -> Result<Scenario, CliError> {
    serde_json::from_value(value.clone())
        .map_err(|e| CliError::user(format!("{name}: the scenario in the header: {e}")))
}

fn merge_experiment(
    args: &MergeArgs,
    shards: Vec<ShardReader<Reader>>,
    started: Instant,
) -> Result<(), CliError> {
    let shards = check_shards(shards).map_err(user)?;
    let header = shards[0].header().clone();
    let scenario = header_scenario(shards[0].name(), &header.common.scenario)?;
    let prepared = scenario.prepare().map_err(scenario_error)?;
    let mut out = match &args.out {
        Some(dir) => Some(OutputSet::prepare(dir, &MERGE_FILES)?),
        None => None,
    };
    let results = or_abandon(merge(&prepared.problem, shards), &mut out)?;
    let summary = results.summary();
    let written = commit_with_figure(
        out,
        || experiment_svg(&prepared, &results),
        vec![Some(json_pretty(&summary))],
        Vec::new(),
    )?;
    if args.table {
        eprint!("{}", table(&results));
    }
    let mut report = serde_json::to_value(&summary).map_err(|e| CliError::user(e.to_string()))?;
    report["shards"] = header.common.shard[1].into();
    report["scenario_hash"] = header.common.scenario_hash.into();
    print_report(report, &scenario, started.elapsed().as_secs_f64(), &written)
}

fn merge_sweep_shards(
    args: &MergeArgs,
    shards: Vec<SweepShardReader<Reader>>,
) -> Result<(), CliError> {
    if args.table {
        return Err(CliError::user(
            "--table: only for experiment shards (these are sweep shards)",
        ));
    }
    let shards = check_sweep_shards(shards).map_err(user)?;
    let header = shards[0].header().clone();
    let scenario = header_scenario(shards[0].name(), &header.common.scenario)?;
    let prepared = scenario.prepare().map_err(scenario_error)?;
    let base = &prepared.problem;
    let problems = sweep_problems(&scenario, base, &header.definition, &header.deltas)?;
    let mut out = match &args.out {
        Some(dir) => Some(OutputSet::prepare(dir, &SWEEP_FILES)?),
        None => None,
    };
    let sweep = or_abandon(merge_sweep(base, &problems, shards), &mut out)?;
    let mut report = write_sweep(out, &sweep, &scenario)?;
    report["shards"] = header.common.shard[1].into();
    report["scenario_hash"] = header.common.scenario_hash.into();
    print_json(&report)
}

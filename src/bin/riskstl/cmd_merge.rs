//! `riskstl merge SHARD_FILES... [--out DIR] [--table]`: the shard files of one
//! experiment (`experiment --shard K/M`) folded into its results (`riskstl::sim::shard`).
//!
//! The headers are read and checked first (same scenario hash, seed, N and M; every
//! shard once), `--out DIR` is checked, then every file is streamed once, in shard
//! order. stdout gets the summary as `experiment` prints it; `results.json` and
//! `figure.svg` are written as one set, the same as one process writes (solve times
//! aside). `runs.json` is not: the step records stay in the shards' processes.
use crate::args::MergeArgs;
use crate::cmd_experiment::{print_report, table};
use crate::cmd_scenario::scenario_error;
use crate::output::{commit_with_figure, json_pretty, or_abandon, OutputSet};
use crate::CliError;
use riskstl::plot::experiment_svg;
use riskstl::scenario::Scenario;
use riskstl::sim::shard::{check_shards, merge, ShardReader};
use std::fs::File;
use std::io::BufReader;
use std::time::Instant;

/// The files `merge --out` writes.
pub const MERGE_FILES: [&str; 2] = ["results.json", "figure.svg"];

/// `merge ...`
pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let user = |e: riskstl::sim::shard::ShardError| CliError::user(e.to_string());
    let mut shards = Vec::with_capacity(args.shards.len());
    for path in &args.shards {
        let name = path.display().to_string();
        let file =
            File::open(path).map_err(|e| CliError::user(format!("cannot read {name}: {e}")))?;
        shards.push(ShardReader::open(&name, BufReader::new(file)).map_err(user)?);
    }
    let shards = check_shards(shards).map_err(user)?;
    let header = shards[0].header().clone();
    let scenario: Scenario = serde_json::from_value(header.scenario.clone()).map_err(|e| {
        CliError::user(format!(
            "{}: the scenario in the header: {e}",
            shards[0].name()
        ))
    })?;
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
    report["shards"] = header.shard[1].into();
    report["scenario_hash"] = header.scenario_hash.into();
    print_report(report, &scenario, started.elapsed().as_secs_f64(), &written)
}

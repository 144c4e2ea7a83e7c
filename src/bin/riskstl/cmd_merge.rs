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
use crate::output::{json_pretty, text, OutputSet};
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
    let out = match &args.out {
        Some(dir) => Some(OutputSet::prepare(dir, &MERGE_FILES)?),
        None => None,
    };
    let results = match merge(&prepared.problem, shards) {
        Ok(r) => r,
        Err(e) => {
            if let Some(set) = out {
                set.abandon();
            }
            return Err(user(e));
        }
    };
    let summary = results.summary();
    let written = match out {
        None => Vec::new(),
        Some(set) => {
            let svg = match experiment_svg(&prepared, &results) {
                Ok(svg) => svg,
                Err(e) => {
                    set.abandon();
                    return Err(CliError::user(e.to_string()));
                }
            };
            set.commit(vec![json_pretty(&summary), text(&svg)])?
        }
    };
    if args.table {
        eprint!("{}", table(&results));
    }
    let mut report = serde_json::to_value(&summary).map_err(|e| CliError::user(e.to_string()))?;
    report["shards"] = header.shard[1].into();
    report["scenario_hash"] = header.scenario_hash.into();
    print_report(report, &scenario, started.elapsed().as_secs_f64(), &written)
}

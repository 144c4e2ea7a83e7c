//! `riskstl experiment SCENARIO [--runs N] [--seed S] [--shard K/M] [--out DIR] [--table]
//! [--quiet]`: closed-loop Monte Carlo of both controllers (with `--shard`, one shard of
//! it, see [`run_shard`]).
//!
//! stdout gets the summary as JSON (the content of `results.json` plus the scenario name,
//! seed, wall time and the files written). `--out DIR` is checked before the first run;
//! `results.json`, `runs.json` and `figure.svg` are then written as one set
//! ([`OutputSet`]). Without `--out` nothing is written: a command that was not asked to
//! write files does not leave any behind. Runs are aggregated as they come and
//! `runs.json` is streamed into its temporary file, so memory does not grow with the
//! number of runs (beyond 8 bytes per run, see `riskstl::sim::aggregate`); `figure.svg`
//! draws the first `FIGURE_RUNS` runs of each type.
use crate::args::ExperimentArgs;
use crate::cmd_scenario::{load_run, scenario_error};
use crate::output::{
    commit_with_figure, json_pretty, or_abandon, print_json, stream_one, OutputSet,
};
use crate::progress::Progress;
use crate::CliError;
use riskstl::plot::experiment_svg;
use riskstl::scenario::{Prepared, Scenario};
use riskstl::sim::shard::{ShardHeader, ShardSpec, ShardWriter};
use riskstl::sim::{
    ExperimentResults, MonteCarlo, MonteCarloReport, RunsJson, SimError, FIGURE_RUNS,
};
use std::path::PathBuf;
use std::time::Instant;

/// The files of an experiment's result set.
pub const RESULT_FILES: [&str; 3] = ["results.json", "runs.json", "figure.svg"];

/// `experiment ...`
pub fn run(args: &ExperimentArgs) -> Result<(), CliError> {
    let scenario = load_run(&args.scenario, &args.run)?;
    let prepared = scenario.prepare().map_err(scenario_error)?;
    if let Some(spec) = args.run.shard {
        return run_shard(args, &scenario, &prepared, spec);
    }
    let mut out = match &args.output.out {
        Some(dir) => Some(OutputSet::prepare(dir, &RESULT_FILES)?),
        None => None,
    };
    let total = 2 * scenario.runs;
    let bar = Progress::bar(total as u64, "runs", args.output.quiet);
    let started = Instant::now();
    // runs.json is streamed into its temporary file as the runs come; only the first
    // FIGURE_RUNS runs of each type are kept (for figure.svg).
    let mut runs_json = match &out {
        Some(set) => Some(RunsJson::new(set.stream("runs.json")?)),
        None => None,
    };
    let mc = MonteCarlo::new(prepared.problem.clone());
    let results = mc.experiment_streaming(
        0..scenario.runs,
        FIGURE_RUNS,
        &mut |r| match &mut runs_json {
            Some(w) => w.push(r).map_err(|e| SimError::Output(e.to_string())),
            None => Ok(()),
        },
        &mut |done| {
            bar.set(done as u64);
            true
        },
    );
    let wall = started.elapsed().as_secs_f64();
    bar.finish();
    let runs_path = || match &args.output.out {
        Some(dir) => dir.join("runs.json").display().to_string(),
        None => "runs.json".to_string(),
    };
    let unchanged = |e: &dyn std::fmt::Display| {
        format!(
            "cannot write {}: {e} (the old files are unchanged)",
            runs_path()
        )
    };
    let finished = match (results, runs_json.map(RunsJson::finish).transpose()) {
        (Ok(r), Ok(w)) => Ok((r, w)),
        (Err(SimError::Output(e)), _) => Err(unchanged(&e)),
        (Err(e), _) => Err(e.to_string()),
        (_, Err(e)) => Err(unchanged(&e)),
    };
    let (results, runs_writer) = or_abandon(finished, &mut out)?;
    let summary = results.summary();
    let written = commit_with_figure(
        out,
        || experiment_svg(&prepared, &results),
        vec![Some(json_pretty(&summary)), None],
        runs_writer.into_iter().collect(),
    )?;
    if args.output.table {
        eprint!("{}", table(&results));
    }
    let report = serde_json::to_value(&summary).map_err(|e| CliError::user(e.to_string()))?;
    print_report(report, &scenario, wall, &written)
}

/// The summary on stdout: `report` plus the scenario name, seed, runs, wall time and the
/// files written.
pub fn print_report(
    mut report: serde_json::Value,
    scenario: &Scenario,
    wall: f64,
    written: &[PathBuf],
) -> Result<(), CliError> {
    report["scenario"] = scenario.name.clone().into();
    report["seed"] = scenario.seed.into();
    report["runs_per_controller"] = scenario.runs.into();
    report["wall_time_s"] = wall.into();
    report["written"] = written
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .into();
    print_json(&report)
}

/// The file name of shard `spec`.
pub fn shard_file_name(spec: ShardSpec) -> String {
    format!("shard-{}-of-{}.jsonl", spec.index, spec.count)
}

/// `experiment ... --shard K/M --out DIR`: runs the shard's run indices of both
/// controllers (solving the shared first step itself) and streams them into
/// DIR/shard-K-of-M.jsonl (`riskstl::sim::shard`), written atomically.
fn run_shard(
    args: &ExperimentArgs,
    scenario: &Scenario,
    prepared: &Prepared,
    spec: ShardSpec,
) -> Result<(), CliError> {
    let Some(dir) = &args.output.out else {
        return Err(CliError::user(format!(
            "--shard {spec}: needs --out DIR for the shard file"
        )));
    };
    let value = serde_json::to_value(scenario).map_err(|e| CliError::user(e.to_string()))?;
    let p = &prepared.problem;
    let header = ShardHeader::new(p, value, scenario.runs, spec, FIGURE_RUNS);
    let range = header.runs_range();
    let mut wall = 0.0;
    let written = stream_one(dir, &shard_file_name(spec), |w, io| {
        let mut writer = ShardWriter::new(w, header).map_err(io)?;
        let bar = Progress::bar(2 * range.len() as u64, "runs", args.output.quiet);
        let started = Instant::now();
        let mc = MonteCarlo::new(p.clone());
        let ran = mc.experiment_streaming(
            range.clone(),
            0,
            &mut |r| {
                writer
                    .push(p, r)
                    .map_err(|e| SimError::Output(e.to_string()))
            },
            &mut |done| {
                bar.set(done as u64);
                true
            },
        );
        wall = started.elapsed().as_secs_f64();
        bar.finish();
        ran.map_err(|e| CliError::user(e.to_string()))?;
        writer.finish().map_err(io)
    })?;
    let report = serde_json::json!({
        "shard": spec.to_string(),
        "run_range": [range.start, range.end],
    });
    print_report(report, scenario, wall, &written)
}

fn count(k: usize, n: usize, ci: [f64; 2]) -> String {
    format!("{k}/{n} [{:.2}, {:.2}]", ci[0], ci[1])
}

fn column(r: &MonteCarloReport) -> Vec<String> {
    let mut col = vec![count(r.satisfied, r.runs, r.satisfied_ci)];
    for (name, k) in &r.subformulas {
        let ci = r.subformulas_ci.get(name).copied().unwrap_or([0.0, 1.0]);
        col.push(format!("{name}: {}", count(*k, r.runs, ci)));
    }
    for (name, v) in &r.violation_rate {
        col.push(format!(
            "viol {name} (delta {}): {:.3} [{:.2}, {:.2}] at step {}{}",
            v.delta,
            v.rate,
            v.ci[0],
            v.ci[1],
            v.step,
            if v.within_delta { "" } else { " > delta" }
        ));
    }
    let kinds: Vec<String> = r
        .fallback_kinds
        .iter()
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    col.push(format!(
        "fallbacks: {} (in {} runs){}",
        r.fallbacks,
        r.runs_with_fallback,
        if kinds.is_empty() {
            String::new()
        } else {
            format!(": {}", kinds.join(", "))
        }
    ));
    col.push(format!(
        "solve ms: median {:.1}, p95 {:.1}, max {:.1} ({} solves)",
        r.solve_ms.median, r.solve_ms.p95, r.solve_ms.max, r.solve_ms.count
    ));
    col
}

/// The two reports side by side.
pub fn table(r: &ExperimentResults) -> String {
    let (a, b) = (column(&r.nominal), column(&r.tightened));
    let width = a.iter().map(|s| s.len()).max().unwrap_or(0).max(8);
    let mut s = format!("{:<width$}  {}\n", "nominal", "tightened");
    for (x, y) in a.iter().zip(&b) {
        s.push_str(&format!("{x:<width$}  {y}\n"));
    }
    s
}

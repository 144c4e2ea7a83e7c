//! `riskstl sweep SCENARIO --definition NAME --deltas D1,D2,... [--runs N] [--seed S]
//! [--shard K/M] [--out DIR] [--quiet]`: the δ sweep of one risk-bounded definition
//! ([`riskstl::sim::run_sweep`]). stdout gets sweep.json; `--out DIR` (checked before the
//! first run) gets sweep.json and sweep.svg as one set. With `--shard K/M`, only the run
//! indices of shard K of M of every point, into `DIR/sweep-shard-K-of-M.jsonl`
//! (`riskstl::sim::sweep_shard`; merged by `riskstl merge`).
use crate::args::SweepArgs;
use crate::cmd_experiment::print_report;
use crate::cmd_scenario::{load_run, scenario_error};
use crate::output::{
    commit_with_figure, json_pretty, or_abandon, print_json, stream_one, OutputSet,
};
use crate::progress::Progress;
use crate::CliError;
use riskstl::plot::sweep_svg;
use riskstl::scenario::Scenario;
use riskstl::sim::shard::ShardSpec;
use riskstl::sim::sweep_shard::{SweepShardHeader, SweepShardWriter};
use riskstl::sim::{
    run_sweep, run_sweep_streaming, ClosedLoopProblem, SimError, Sweep, SweepAccumulator,
};
use std::time::Instant;

/// The files of a sweep's result set.
pub const SWEEP_FILES: [&str; 2] = ["sweep.json", "sweep.svg"];

/// `sweep ...`
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let scenario = load_run(&args.scenario, &args.run)?;
    let prepared = scenario.prepare().map_err(scenario_error)?;
    let base = &prepared.problem;
    let problems = sweep_problems(&scenario, base, &args.definition, &args.deltas)?;
    if let Some(spec) = args.run.shard {
        return run_shard(args, &scenario, base, problems, spec);
    }
    let mut out = match &args.out {
        Some(dir) => Some(OutputSet::prepare(dir, &SWEEP_FILES)?),
        None => None,
    };
    let total = scenario.runs * (1 + args.deltas.len());
    let bar = Progress::bar(total as u64, "runs", args.quiet);
    let result = run_sweep(
        base,
        &args.definition,
        &args.deltas,
        scenario.runs,
        &mut problem_of(problems),
        &mut |done, _| {
            bar.set(done as u64);
            true
        },
    );
    bar.finish();
    let sweep = or_abandon(result, &mut out)?;
    print_json(&write_sweep(out, &sweep, &scenario)?)
}

/// The problem of each δ (the scenario with `risk_bounds.definitions[definition] = δ`),
/// after checking that `definition` is a risk-bounded part of `base`: every δ must give
/// a valid scenario before the first run.
pub fn sweep_problems(
    scenario: &Scenario,
    base: &ClosedLoopProblem,
    definition: &str,
    deltas: &[f64],
) -> Result<Vec<ClosedLoopProblem>, CliError> {
    if !riskstl::sim::sweep::is_sweepable(base, definition) {
        let known: Vec<&str> = base.checks.iter().map(|c| c.name.as_str()).collect();
        return Err(CliError::user(format!(
            "--definition {definition}: not a risk-bounded part of the formula (those are: {})",
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        )));
    }
    let mut problems = Vec::with_capacity(deltas.len());
    for &d in deltas {
        let mut s = scenario.clone();
        s.risk_bounds.definitions.insert(definition.to_string(), d);
        let p = s
            .prepare()
            .map_err(|e| CliError::user(format!("--deltas {d}: {}", scenario_error(e).message)))?;
        problems.push(p.problem);
    }
    Ok(problems)
}

/// `problem_of` for [`run_sweep`]: the problems of [`sweep_problems`], in δ order.
fn problem_of(
    problems: Vec<ClosedLoopProblem>,
) -> impl FnMut(f64) -> Result<ClosedLoopProblem, SimError> {
    let mut next = problems.into_iter();
    move |_| {
        next.next().ok_or(SimError::InvalidRun {
            position: 0,
            reason: "no problem for this δ".into(),
        })
    }
}

/// sweep.json's content (the sweep and the scenario's name), written with sweep.svg
/// into `out` if given; returned with the files written (`written`) for stdout.
pub fn write_sweep(
    out: Option<OutputSet>,
    sweep: &Sweep,
    scenario: &Scenario,
) -> Result<serde_json::Value, CliError> {
    let mut report = serde_json::to_value(sweep).map_err(|e| CliError::user(e.to_string()))?;
    report["scenario"] = scenario.name.clone().into();
    let written = commit_with_figure(
        out,
        || sweep_svg(sweep, 1000),
        vec![Some(json_pretty(&report))],
        Vec::new(),
    )?;
    if !written.is_empty() {
        report["written"] = written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .into();
    }
    Ok(report)
}

/// The file name of sweep shard `spec`.
pub fn sweep_shard_file_name(spec: ShardSpec) -> String {
    format!("sweep-shard-{}-of-{}.jsonl", spec.index, spec.count)
}

/// `sweep ... --shard K/M --out DIR`: runs the shard's run indices of every point
/// (each point solving its shared first step itself) and streams them into
/// DIR/sweep-shard-K-of-M.jsonl, written atomically.
fn run_shard(
    args: &SweepArgs,
    scenario: &Scenario,
    base: &ClosedLoopProblem,
    problems: Vec<ClosedLoopProblem>,
    spec: ShardSpec,
) -> Result<(), CliError> {
    let Some(dir) = &args.out else {
        return Err(CliError::user(format!(
            "--shard {spec}: needs --out DIR for the shard file"
        )));
    };
    let value = serde_json::to_value(scenario).map_err(|e| CliError::user(e.to_string()))?;
    let user = |e: SimError| CliError::user(e.to_string());
    let mut points = vec![SweepAccumulator::new(base, &args.definition, None).map_err(user)?];
    for p in &problems {
        points.push(SweepAccumulator::new(p, &args.definition, None).map_err(user)?);
    }
    let (runs, seed) = (scenario.runs, scenario.seed);
    let header = SweepShardHeader::new(
        value,
        seed,
        runs,
        spec,
        &args.definition,
        &args.deltas,
        &points,
    );
    let range = header.runs_range();
    let mut wall = 0.0;
    let written = stream_one(dir, &sweep_shard_file_name(spec), |w, io| {
        let mut writer = SweepShardWriter::new(w, header).map_err(io)?;
        let total = range.len() * (1 + args.deltas.len());
        let bar = Progress::bar(total as u64, "runs", args.quiet);
        let started = Instant::now();
        let ran = run_sweep_streaming(
            base,
            &args.definition,
            &args.deltas,
            range.clone(),
            &mut problem_of(problems),
            &mut |point, r| {
                writer
                    .push(point, r)
                    .map_err(|e| SimError::Output(e.to_string()))
            },
            &mut |done, _| {
                bar.set(done as u64);
                true
            },
        );
        wall = started.elapsed().as_secs_f64();
        bar.finish();
        ran.map_err(user)?;
        writer.finish().map_err(io)
    })?;
    let report = serde_json::json!({
        "shard": spec.to_string(),
        "run_range": [range.start, range.end],
        "definition": args.definition,
        "deltas": args.deltas,
    });
    print_report(report, scenario, wall, &written)
}

//! `riskstl sweep SCENARIO --definition NAME --deltas D1,D2,... [--runs N] [--seed S]
//! [--out DIR] [--quiet]`: the δ sweep of one risk-bounded definition
//! ([`riskstl::sim::run_sweep`]). stdout gets sweep.json; `--out DIR` (checked before the
//! first run) gets sweep.json and sweep.svg as one set.
use crate::args::SweepArgs;
use crate::cmd_scenario::{load_run, scenario_error};
use crate::output::{commit_with_figure, json_pretty, or_abandon, print_json, OutputSet};
use crate::progress::Progress;
use crate::CliError;
use riskstl::plot::sweep_svg;
use riskstl::sim::{run_sweep, SimError};

/// The files of a sweep's result set.
pub const SWEEP_FILES: [&str; 2] = ["sweep.json", "sweep.svg"];

/// `sweep ...`
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let scenario = load_run(&args.scenario, &args.run)?;
    let prepared = scenario.prepare().map_err(scenario_error)?;
    if !riskstl::sim::sweep::is_sweepable(&prepared.problem, &args.definition) {
        let known: Vec<&str> = prepared
            .problem
            .checks
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        return Err(CliError::user(format!(
            "--definition {}: not a risk-bounded part of the formula (those are: {})",
            args.definition,
            if known.is_empty() {
                "none".to_string()
            } else {
                known.join(", ")
            }
        )));
    }
    // Every δ must give a valid scenario before the first run.
    let mut problems = Vec::with_capacity(args.deltas.len());
    for &d in &args.deltas {
        let mut s = scenario.clone();
        s.risk_bounds.definitions.insert(args.definition.clone(), d);
        let p = s
            .prepare()
            .map_err(|e| CliError::user(format!("--deltas {d}: {}", scenario_error(e).message)))?;
        problems.push(p.problem);
    }
    let mut out = match &args.out {
        Some(dir) => Some(OutputSet::prepare(dir, &SWEEP_FILES)?),
        None => None,
    };
    let total = scenario.runs * (1 + args.deltas.len());
    let bar = Progress::bar(total as u64, "runs", args.quiet);
    let mut next = problems.into_iter();
    let result = run_sweep(
        &prepared.problem,
        &args.definition,
        &args.deltas,
        scenario.runs,
        &mut |_| {
            next.next().ok_or(SimError::InvalidRun {
                position: 0,
                reason: "no problem for this δ".into(),
            })
        },
        &mut |done, _| {
            bar.set(done as u64);
            true
        },
    );
    bar.finish();
    let sweep = or_abandon(result, &mut out)?;
    let mut report = serde_json::to_value(&sweep).map_err(|e| CliError::user(e.to_string()))?;
    report["scenario"] = scenario.name.clone().into();
    let written = commit_with_figure(
        out,
        || sweep_svg(&sweep, 1000),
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
    print_json(&report)
}

//! `riskstl sweep SCENARIO --definition NAME --deltas D1,D2,... [--runs N] [--seed S]
//! [--out DIR] [--quiet]`: the δ sweep of one risk-bounded definition
//! ([`riskstl::sim::run_sweep`]). stdout gets sweep.json; `--out DIR` (checked before the
//! first run) gets sweep.json and sweep.svg as one set.
use crate::args::SweepArgs;
use crate::cmd_scenario::{load, scenario_error};
use crate::output::{json_pretty, print_json, text, OutputSet};
use crate::progress::Progress;
use crate::CliError;
use riskstl::plot::sweep_svg;
use riskstl::sim::{run_sweep, SimError};

/// The files of a sweep's result set.
pub const SWEEP_FILES: [&str; 2] = ["sweep.json", "sweep.svg"];

/// `sweep ...`
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let mut scenario = load(&args.scenario)?;
    if let Some(r) = args.run.runs {
        scenario.runs =
            usize::try_from(r).map_err(|_| CliError::user(format!("--runs {r}: too many")))?;
    }
    if let Some(s) = args.run.seed {
        scenario.seed = s;
    }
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
    let out = match &args.out {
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
    let sweep = match result {
        Ok(s) => s,
        Err(e) => {
            if let Some(set) = out {
                set.abandon();
            }
            return Err(CliError::user(e.to_string()));
        }
    };
    let mut report = serde_json::to_value(&sweep).map_err(|e| CliError::user(e.to_string()))?;
    report["scenario"] = scenario.name.clone().into();
    if let Some(set) = out {
        let svg = match sweep_svg(&sweep, 1000) {
            Ok(svg) => svg,
            Err(e) => {
                set.abandon();
                return Err(CliError::user(e.to_string()));
            }
        };
        let written = set.commit(vec![json_pretty(&report), text(&svg)])?;
        report["written"] = written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .into();
    }
    print_json(&report)
}

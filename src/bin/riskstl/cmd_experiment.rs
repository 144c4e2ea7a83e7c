//! `riskstl experiment SCENARIO [--runs N] [--seed S] [--out DIR] [--table] [--quiet]`:
//! closed-loop Monte Carlo of both controllers.
//!
//! stdout gets the summary as JSON (the content of `results.json` plus the scenario name,
//! seed, wall time and the files written). `--out DIR` is checked before the first run;
//! `results.json`, `runs.json` and `figure.svg` are then written as one set
//! ([`OutputSet`]). Without `--out` nothing is written: a command that was not asked to
//! write files does not leave any behind.
use crate::args::ExperimentArgs;
use crate::cmd_scenario::{load, scenario_error};
use crate::output::{json, json_pretty, print_json, text, OutputSet};
use crate::progress::Progress;
use crate::CliError;
use riskstl::plot::experiment_svg;
use riskstl::sim::{run_experiment, ExperimentResults, MonteCarloReport};
use std::time::Instant;

/// The files of an experiment's result set.
pub const RESULT_FILES: [&str; 3] = ["results.json", "runs.json", "figure.svg"];

/// `experiment ...`
pub fn run(args: &ExperimentArgs) -> Result<(), CliError> {
    let mut scenario = load(&args.scenario)?;
    if let Some(r) = args.run.runs {
        scenario.runs =
            usize::try_from(r).map_err(|_| CliError::user(format!("--runs {r}: too many")))?;
    }
    if let Some(s) = args.run.seed {
        scenario.seed = s;
    }
    let prepared = scenario.prepare().map_err(scenario_error)?;
    let out = match &args.output.out {
        Some(dir) => Some(OutputSet::prepare(dir, &RESULT_FILES)?),
        None => None,
    };
    let total = 2 * scenario.runs;
    let bar = Progress::bar(total as u64, "runs", args.output.quiet);
    let started = Instant::now();
    let results = run_experiment(&prepared.problem, scenario.runs, &mut |done| {
        bar.set(done as u64);
        true
    });
    let wall = started.elapsed().as_secs_f64();
    bar.finish();
    let results = match results {
        Ok(r) => r,
        Err(e) => {
            if let Some(set) = out {
                set.abandon();
            }
            return Err(CliError::user(e.to_string()));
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
            let runs = serde_json::json!({
                "nominal": results.nominal_runs,
                "tightened": results.tightened_runs,
            });
            set.commit(vec![json_pretty(&summary), json(&runs), text(&svg)])?
        }
    };
    if args.output.table {
        eprint!("{}", table(&results));
    }
    let mut report = serde_json::to_value(&summary).map_err(|e| CliError::user(e.to_string()))?;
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
fn table(r: &ExperimentResults) -> String {
    let (a, b) = (column(&r.nominal), column(&r.tightened));
    let width = a.iter().map(|s| s.len()).max().unwrap_or(0).max(8);
    let mut s = format!("{:<width$}  {}\n", "nominal", "tightened");
    for (x, y) in a.iter().zip(&b) {
        s.push_str(&format!("{x:<width$}  {y}\n"));
    }
    s
}

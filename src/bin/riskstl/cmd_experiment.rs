//! `riskstl experiment paper|FILE.json [--runs N] [--seed S] [--out DIR]`.
use crate::args::Args;
use crate::cmd_scenario::{load, scenario_error};
use crate::CliError;
use riskstl::plot::experiment_svg;
use riskstl::sim::{run_experiment, ExperimentResults, MonteCarloReport};
use std::io::Write;
use std::time::Instant;

/// `experiment ...`
pub fn run(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &["quiet"])?;
    args.only(&["runs", "seed", "out", "quiet"])?;
    let [name] = args.positional.as_slice() else {
        return Err(CliError::user(
            "usage: riskstl experiment paper|FILE.json [--runs N] [--seed S] [--out DIR]",
        ));
    };
    let mut scenario = load(name)?;
    if let Some(r) = args.get("runs") {
        scenario.runs = r
            .parse()
            .map_err(|_| CliError::user(format!("--runs: '{r}' is not a count")))?;
    }
    if let Some(s) = args.get("seed") {
        scenario.seed = s
            .parse()
            .map_err(|_| CliError::user(format!("--seed: '{s}' is not an unsigned integer")))?;
    }
    let out = std::path::PathBuf::from(args.get("out").unwrap_or("results"));
    let prepared = scenario.prepare().map_err(scenario_error)?;
    let total = 2 * scenario.runs;
    let quiet = args.flag("quiet");
    let started = Instant::now();
    let mut progress = |done: usize| {
        if !quiet {
            eprint!("\rruns {done}/{total}");
            let _ = std::io::stderr().flush();
        }
        true
    };
    let results = run_experiment(&prepared.problem, scenario.runs, &mut progress)
        .map_err(|e| CliError::user(e.to_string()))?;
    let wall = started.elapsed().as_secs_f64();
    if !quiet {
        eprintln!();
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| CliError::user(format!("cannot create {}: {e}", out.display())))?;
    let json = serde_json::to_string_pretty(&results.summary())
        .map_err(|e| CliError::user(e.to_string()))?;
    write(&out.join("results.json"), &json)?;
    let runs = serde_json::json!({
        "nominal": results.nominal_runs,
        "tightened": results.tightened_runs,
    });
    let runs = serde_json::to_string(&runs).map_err(|e| CliError::user(e.to_string()))?;
    write(&out.join("runs.json"), &runs)?;
    let svg = experiment_svg(&prepared, &results).map_err(|e| CliError::user(e.to_string()))?;
    write(&out.join("figure.svg"), &svg)?;
    print!("{}", table(&results));
    println!("wall time: {wall:.2} s ({total} runs)");
    println!(
        "wrote {}, {} (every run with its step records) and {}",
        out.join("results.json").display(),
        out.join("runs.json").display(),
        out.join("figure.svg").display()
    );
    Ok(())
}

fn write(path: &std::path::Path, text: &str) -> Result<(), CliError> {
    std::fs::write(path, text)
        .map_err(|e| CliError::user(format!("cannot write {}: {e}", path.display())))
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
    col.push(format!(
        "fallbacks: {} (in {} runs)",
        r.fallbacks, r.runs_with_fallback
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

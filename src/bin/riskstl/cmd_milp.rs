//! `riskstl milp solve FILE.mps [--time-limit S] [--gap G] [--lp-engine simplex|clarabel] [--settings JSON]`: solve an MPS file with our
//! branch and bound and print `{status, objective, best_bound, nodes, time_ms}`.
//!
//! `riskstl milp export SCENARIO [--kind nominal|tightened] [--step T] [--out FILE.mps]`:
//! write the MILP of control step `T` of run 0 (the problem the MPC solves) as free MPS,
//! so that any other solver can be compared on the identical problem.
use crate::args::{print_json, write_stdout, Args};
use crate::cmd_scenario::{load, scenario_error};
use crate::CliError;
use riskstl::milp::mps::{read_mps, write_mps};
use riskstl::milp::{BnbSettings, BranchAndBound, LpEngine, MilpSolver, SolveStatus};
use riskstl::mpc::ControllerKind;
use riskstl::sim::step_problem;
use serde::Serialize;

/// What `milp solve` prints.
#[derive(Serialize)]
struct SolveReport {
    status: SolveStatus,
    objective: Option<f64>,
    best_bound: Option<f64>,
    nodes: usize,
    time_ms: f64,
    lp_count: usize,
    simplex_iterations: usize,
    clarabel_fallbacks: usize,
}

/// `milp <subcommand> ...`
pub fn run(argv: &[String]) -> Result<(), CliError> {
    match argv.first().map(String::as_str) {
        Some("solve") => solve(&argv[1..]),
        Some("export") => export(&argv[1..]),
        _ => Err(CliError::user(
            "usage: riskstl milp solve FILE.mps [--time-limit S] [--gap G] [--lp-engine simplex|clarabel] [--settings JSON]\n       \
             riskstl milp export SCENARIO [--kind nominal|tightened] [--step T] [--out FILE.mps]",
        )),
    }
}

fn solve(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &[])?;
    args.only(&["time-limit", "gap", "lp-engine", "settings"])?;
    let [path] = args.positional.as_slice() else {
        return Err(CliError::user("milp solve needs exactly one FILE.mps"));
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {path}: {e}")))?;
    let problem = read_mps(&text).map_err(|e| CliError::user(format!("{path}: {e}")))?;
    let mut settings = match args.get("settings") {
        None => BnbSettings::default(),
        Some(text) => serde_json::from_str::<BnbSettings>(text)
            .map_err(|e| CliError::user(format!("--settings: {e}")))?,
    };
    if let Some(t) = args.get_f64("time-limit")? {
        settings.time_limit = t;
    }
    if let Some(g) = args.get_f64("gap")? {
        settings.rel_gap = g;
    }
    match args.get("lp-engine") {
        None => {}
        Some("simplex") => settings.lp_engine = LpEngine::Simplex,
        Some("clarabel") => settings.lp_engine = LpEngine::Clarabel,
        Some(other) => {
            return Err(CliError::user(format!(
                "--lp-engine must be simplex or clarabel, not '{other}'"
            )))
        }
    }
    let sol = BranchAndBound::new(settings)
        .solve(&problem, None)
        .map_err(|e| CliError::user(e.to_string()))?;
    print_json(&SolveReport {
        status: sol.status,
        objective: sol.objective,
        best_bound: sol.best_bound.is_finite().then_some(sol.best_bound),
        nodes: sol.nodes,
        time_ms: sol.time_ms,
        lp_count: sol.lp_count,
        simplex_iterations: sol.simplex_iterations,
        clarabel_fallbacks: sol.clarabel_fallbacks,
    })
}

/// What `milp export --out FILE` prints.
#[derive(Serialize)]
struct ExportReport {
    file: String,
    columns: usize,
    rows: usize,
    binaries: usize,
}

fn export(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &[])?;
    args.only(&["kind", "step", "out"])?;
    let [name] = args.positional.as_slice() else {
        return Err(CliError::user(
            "milp export needs exactly one SCENARIO (a preset name or a scenario file)",
        ));
    };
    let kind = match args.get("kind").unwrap_or("nominal") {
        "nominal" => ControllerKind::Nominal,
        "tightened" => ControllerKind::Tightened,
        other => {
            return Err(CliError::user(format!(
                "--kind: '{other}' is neither 'nominal' nor 'tightened'"
            )))
        }
    };
    let step = match args.get("step") {
        None => 0,
        Some(v) => v
            .parse::<usize>()
            .map_err(|_| CliError::user(format!("--step: '{v}' is not a step index")))?,
    };
    let prepared = load(name)?.prepare().map_err(scenario_error)?;
    let milp =
        step_problem(&prepared.problem, kind, step).map_err(|e| CliError::user(e.to_string()))?;
    let text = write_mps(&milp.problem);
    match args.get("out") {
        None => write_stdout(text.trim_end()),
        Some(path) => {
            std::fs::write(path, &text)
                .map_err(|e| CliError::user(format!("cannot write {path}: {e}")))?;
            print_json(&ExportReport {
                file: path.to_string(),
                columns: milp.problem.vars.len(),
                rows: milp.problem.rows.len(),
                binaries: milp.problem.n_integer(),
            })
        }
    }
}

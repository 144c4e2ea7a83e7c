//! `riskstl milp solve FILE.mps [--time-limit S] [--gap G]`: solve an MPS file with our
//! branch and bound and print `{status, objective, best_bound, nodes, time_ms}`.
use crate::args::{print_json, Args};
use crate::CliError;
use riskstl::milp::mps::read_mps;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpSolver, SolveStatus};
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
}

/// `milp <subcommand> ...`
pub fn run(argv: &[String]) -> Result<(), CliError> {
    match argv.first().map(String::as_str) {
        Some("solve") => solve(&argv[1..]),
        Some("export") => Err(CliError::user(
            "milp export needs the MPC layer (not available yet)",
        )),
        _ => Err(CliError::user(
            "usage: riskstl milp solve FILE.mps [--time-limit S] [--gap G]",
        )),
    }
}

fn solve(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &[])?;
    args.only(&["time-limit", "gap"])?;
    let [path] = args.positional.as_slice() else {
        return Err(CliError::user("milp solve needs exactly one FILE.mps"));
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {path}: {e}")))?;
    let problem = read_mps(&text).map_err(|e| CliError::user(format!("{path}: {e}")))?;
    let mut settings = BnbSettings::default();
    if let Some(t) = args.get_f64("time-limit")? {
        settings.time_limit = t;
    }
    if let Some(g) = args.get_f64("gap")? {
        settings.rel_gap = g;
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
    })
}

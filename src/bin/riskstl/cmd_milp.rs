//! `riskstl milp solve FILE.mps`: solve an MPS file with our branch and bound and print
//! `{status, objective, best_bound, nodes, time_ms, ...}`.
//!
//! `riskstl milp export SCENARIO [--kind nominal|tightened] [--step T] [--out FILE.mps]`:
//! write the MILP of control step `T` of run 0 (the problem the MPC solves) as free MPS,
//! so that any other solver can be compared on the identical problem.
use crate::args::{MilpCommand, MilpExportArgs, MilpSolveArgs};
use crate::cmd_scenario::{load, scenario_error};
use crate::output::{print_json, read_text, text, write_atomic, write_stdout};
use crate::progress::Progress;
use crate::CliError;
use riskstl::milp::mps::{read_mps, write_mps};
use riskstl::milp::{BnbSettings, BranchAndBound, MilpError, MilpSolver, SolveStatus};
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
pub fn run(command: &MilpCommand) -> Result<(), CliError> {
    match command {
        MilpCommand::Solve(args) => solve(args),
        MilpCommand::Export(args) => export(args),
    }
}

/// `--settings JSON`: a JSON object with any subset of `BnbSettings` (the rest default).
/// Anything else (an array, a number, a wrong type, an unknown field) is an error that
/// names the offending field.
fn settings_from_json(text: &str) -> Result<BnbSettings, CliError> {
    let fail = |m: String| CliError::user(format!("--settings: {m}"));
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| fail(format!("not JSON: {e}")))?;
    if !value.is_object() {
        return Err(fail(format!(
            "expected a JSON object such as '{{\"node_limit\": 1000}}', got {}",
            json_kind(&value)
        )));
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        let at = e.path().to_string();
        fail(if at == "." {
            e.inner().to_string()
        } else {
            format!("{at}: {}", e.inner())
        })
    })
}

fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

/// The settings of `milp solve`: `--settings`, then the flags over it, validated here so
/// that a bad value is reported as a flag error (not as an invalid model).
fn settings(args: &MilpSolveArgs) -> Result<BnbSettings, CliError> {
    let mut settings = match &args.settings {
        None => BnbSettings::default(),
        Some(text) => settings_from_json(text)?,
    };
    if let Some(t) = args.time_limit {
        settings.time_limit = t;
    }
    if let Some(g) = args.gap {
        settings.rel_gap = g;
    }
    if let Some(engine) = args.lp_engine {
        settings.lp_engine = engine;
    }
    settings.validate().map_err(|e| {
        let message = match e {
            MilpError::InvalidModel(m) => m,
            other => other.to_string(),
        };
        CliError::user(format!("--settings: {message}"))
    })?;
    Ok(settings)
}

fn solve(args: &MilpSolveArgs) -> Result<(), CliError> {
    let settings = settings(args)?;
    let path = &args.file;
    let problem = read_mps(&read_text(path)?)
        .map_err(|e| CliError::user(format!("{}: {e}", path.display())))?;
    let spinner = Progress::spinner("branch and bound", args.quiet);
    let sol = BranchAndBound::new(settings)
        .solve(&problem, None)
        .map_err(|e| CliError::user(format!("{}: {e}", path.display())))?;
    spinner.finish();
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

fn export(args: &MilpExportArgs) -> Result<(), CliError> {
    let prepared = load(&args.scenario)?.prepare().map_err(scenario_error)?;
    let milp = step_problem(&prepared.problem, args.kind, args.step)
        .map_err(|e| CliError::user(e.to_string()))?;
    let mps = write_mps(&milp.problem);
    match &args.out {
        None => write_stdout(mps.trim_end()),
        Some(path) => {
            write_atomic(path, text(&mps))?;
            print_json(&ExportReport {
                file: path.display().to_string(),
                columns: milp.problem.vars.len(),
                rows: milp.problem.rows.len(),
                binaries: milp.problem.n_integer(),
            })
        }
    }
}

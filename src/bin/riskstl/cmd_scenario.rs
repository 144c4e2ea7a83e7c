//! `riskstl scenario list | show [NAME] | check FILE|NAME`, and how every command reads a
//! scenario argument (a preset name or a file).
use crate::args::{RunArgs, ScenarioCommand};
use crate::output::print_json;
use crate::CliError;
use riskstl::scenario::{definition_deltas, preset, Scenario, ScenarioError, PRESETS};
use std::path::Path;

/// A scenario error as a user error naming the field.
pub fn scenario_error(e: ScenarioError) -> CliError {
    if e.field.is_empty() {
        CliError::user(format!("scenario: {}", e.message))
    } else {
        CliError::user(format!("scenario field {}: {}", e.field, e.message))
    }
}

/// A preset name or a path to a scenario JSON file (a preset name wins).
pub fn load(name_or_path: &Path) -> Result<Scenario, CliError> {
    if let Some(s) = name_or_path.to_str().and_then(preset) {
        return Ok(s);
    }
    let text = std::fs::read_to_string(name_or_path).map_err(|e| {
        CliError::user(format!(
            "'{}' is neither a preset ({}) nor a readable file: {e}",
            name_or_path.display(),
            PRESETS.join(", ")
        ))
    })?;
    Scenario::from_json(&text).map_err(|e| {
        let CliError { message, code } = scenario_error(e);
        CliError {
            message: format!("{}: {message}", name_or_path.display()),
            code,
        }
    })
}

/// [`load`] the scenario argument with the runs and seed given on the command line.
pub fn load_run(name_or_path: &Path, run: &RunArgs) -> Result<Scenario, CliError> {
    let mut scenario = load(name_or_path)?;
    if let Some(r) = run.runs {
        scenario.runs =
            usize::try_from(r).map_err(|_| CliError::user(format!("--runs {r}: too many")))?;
    }
    if let Some(s) = run.seed {
        scenario.seed = s;
    }
    Ok(scenario)
}

/// `scenario ...`
pub fn run(command: &ScenarioCommand) -> Result<(), CliError> {
    match command {
        ScenarioCommand::List | ScenarioCommand::Show { name: None } => print_json(PRESETS),
        ScenarioCommand::Show { name: Some(name) } => match preset(name) {
            Some(s) => print_json(&s),
            None => Err(CliError::user(format!(
                "unknown preset '{name}' (presets: {})",
                PRESETS.join(", ")
            ))),
        },
        ScenarioCommand::Check { scenario } => check(scenario),
    }
}

fn check(scenario: &Path) -> Result<(), CliError> {
    let p = load(scenario)?.prepare().map_err(scenario_error)?;
    let (sim, mpc) = (&p.problem, &p.problem.mpc);
    let checks: Vec<_> = sim
        .checks
        .iter()
        .map(|c| serde_json::json!({"name": c.name, "delta": c.delta, "kind": c.kind, "checks": c.units.len()}))
        .collect();
    print_json(&serde_json::json!({
        "ok": true,
        "name": p.scenario.name,
        "variables": sim.system.variables(),
        "inputs": sim.system.inputs(),
        "len": mpc.steps,
        "control_steps": mpc.steps,
        "model_steps_per_control_step": sim.ratio,
        "formula": mpc.formula.to_string(),
        "definitions": definition_deltas(&p.spec),
        "risk_checks": checks,
    }))
}

//! `riskstl scenario show NAME | scenario check FILE`.
use crate::args::{print_json, Args};
use crate::CliError;
use riskstl::scenario::{definition_deltas, preset, Scenario, ScenarioError, PRESETS};

/// A scenario error as a user error naming the field.
pub fn scenario_error(e: ScenarioError) -> CliError {
    if e.field.is_empty() {
        CliError::user(format!("scenario: {}", e.message))
    } else {
        CliError::user(format!("scenario field {}: {}", e.field, e.message))
    }
}

/// A preset name or a path to a scenario JSON file.
pub fn load(name_or_path: &str) -> Result<Scenario, CliError> {
    if let Some(s) = preset(name_or_path) {
        return Ok(s);
    }
    let text = std::fs::read_to_string(name_or_path).map_err(|e| {
        CliError::user(format!(
            "'{name_or_path}' is neither a preset ({}) nor a readable file: {e}",
            PRESETS.join(", ")
        ))
    })?;
    Scenario::from_json(&text).map_err(scenario_error)
}

/// `scenario ...`
pub fn run(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &[])?;
    args.only(&[])?;
    match args
        .positional
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()[..]
    {
        ["show"] | ["list"] => print_json(&PRESETS),
        ["show", name] => match preset(name) {
            Some(s) => print_json(&s),
            None => Err(CliError::user(format!(
                "unknown preset '{name}' (presets: {})",
                PRESETS.join(", ")
            ))),
        },
        ["check", path] => {
            let p = load(path)?.prepare().map_err(scenario_error)?;
            let (sim, mpc) = (&p.problem, &p.problem.mpc);
            let checks: Vec<_> = sim
                .checks
                .iter()
                .map(|c| serde_json::json!({"name": c.name, "delta": c.delta, "kind": c.kind, "checks": c.units.len()}))
                .collect();
            print_json(&serde_json::json!({
                "ok": true,
                "name": p.scenario.name,
                "variables": sim.system.variables,
                "inputs": sim.system.inputs,
                "len": mpc.steps,
                "control_steps": mpc.steps,
                "model_steps_per_control_step": sim.ratio,
                "formula": mpc.formula.to_string(),
                "definitions": definition_deltas(&p.spec),
                "risk_checks": checks,
            }))
        }
        _ => Err(CliError::user(
            "usage: riskstl scenario show [NAME] | riskstl scenario check FILE|NAME",
        )),
    }
}

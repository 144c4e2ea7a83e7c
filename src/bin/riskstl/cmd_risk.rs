//! `riskstl tighten` and `riskstl risk`: argument parsing, file reading and JSON output
//! around `riskstl::risk` (formats in docs/risk.md).
use crate::args::{RiskArgs, TightenArgs};
use crate::cmd_stl::finite_or_string;
use crate::output::{formula_text, print_json, read_text};
use crate::progress::Progress;
use crate::CliError;
use clap::ValueEnum;
use riskstl::risk::semantics::{risk_of_violation, Atom, Polarity};
use riskstl::risk::{tighten as tighten_formula, TighteningMethod, TighteningSettings};
use riskstl::stl::{Formula, ParseOptions, Trace};
use riskstl::system::{Disturbance, LinearSystem, SystemSpec};
use serde::Deserialize;
use serde_json::{json, Value};
use std::path::Path;

/// runs.json: state names and, per run, the state at each step.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunsFile {
    variables: Vec<String>,
    runs: Vec<Vec<Vec<f64>>>,
}

/// A JSON file; a serde error names the JSON path where reading stopped.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    let text = read_text(path)?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let at = riskstl::stl::print::clip(&e.path().to_string(), 200);
        let at = if at == "." {
            String::new()
        } else {
            format!(" at {at}")
        };
        let inner = riskstl::stl::print::clip(&e.inner().to_string(), 300);
        CliError::user(format!("{}{at}: {inner}", path.display()))
    })
}

/// system.json through the system layer's `SystemSpec` (docs/system-json.md); the
/// disturbance is required here.
fn load_system(path: &Path) -> Result<(LinearSystem, Disturbance), CliError> {
    let text = read_text(path)?;
    let spec = SystemSpec::from_json(&text).map_err(riskstl::Error::from)?;
    let (sys, w) = spec.build().map_err(riskstl::Error::from)?;
    let w = w.ok_or_else(|| CliError::user(format!("{}: no disturbance given", path.display())))?;
    Ok((sys, w))
}

/// FORMULA as STL text (parsed, then put in NNF), or a JSON-serialised `Formula`
/// (starting with `{` or `"`), which must already be in NNF.
fn read_formula(arg: &str, variables: &[String], dt: f64) -> Result<Formula, CliError> {
    let text = formula_text(arg)?;
    let t = text.trim_start();
    if t.starts_with('{') || t.starts_with('"') {
        return serde_json::from_str(t).map_err(|e| {
            let e = riskstl::stl::print::clip(&e.to_string(), 300);
            CliError::user(format!("formula JSON: {e}"))
        });
    }
    let opts = ParseOptions {
        dt,
        variables: Some(variables.to_vec()),
        ..ParseOptions::default()
    };
    let spec = riskstl::stl::parse(&text, &opts).map_err(|e| CliError::user(e.render(&text)))?;
    Ok(spec.formula.nnf())
}

fn risk_err(e: riskstl::risk::RiskError) -> CliError {
    CliError::from(riskstl::Error::from(e))
}

/// `tighten FORMULA --system S.json [--delta D] [--measure M] [--saturate-after S] [--dt D]
/// [--seed N] [--samples N] [--ast]`
pub fn tighten(args: &TightenArgs) -> Result<(), CliError> {
    let (sys, w) = load_system(&args.system)?;
    // Margins are per system step: a formula at another dt would be mis-scaled.
    if let Some(d) = args.dt {
        if (d - sys.dt()).abs() > 1e-9 * sys.dt().abs() {
            return Err(CliError::user(format!(
                "--dt {d} differs from the system's dt {} ({}): the margins are computed per \
                 system step; leave --dt out or discretise the system at dt {d}",
                sys.dt(),
                args.system.display()
            )));
        }
    }
    let dt = sys.dt();
    let formula = read_formula(&args.formula, sys.variables(), dt)?;
    let samples = usize::try_from(args.samples)
        .map_err(|_| CliError::user(format!("--samples {}: too many", args.samples)))?;
    let settings = TighteningSettings {
        method: args.measure.clone(),
        default_delta: args.delta,
        saturate_after_steps: args.saturate_after.map(|s| (s / sys.dt()).round() as usize),
        seed: args.seed,
        samples,
    };
    let spinner = (args.measure == TighteningMethod::Empirical)
        .then(|| Progress::spinner("sampling disturbances", false));
    let out = tighten_formula(&formula, &sys, &w, &settings, 0).map_err(risk_err)?;
    drop(spinner);
    let text = out.formula.display_with(sys.variables(), dt).to_string();
    // Serialised straight from the result (no JSON value tree: a million margins stay a
    // few tens of MB). The text cannot carry margin vectors; the AST (with them) can be
    // fed back.
    #[derive(serde::Serialize)]
    struct Out<'a> {
        formula: &'a str,
        margins: &'a [riskstl::risk::MarginEntry],
        #[serde(skip_serializing_if = "Option::is_none")]
        ast: Option<&'a Formula>,
    }
    print_json(&Out {
        formula: &text,
        margins: &out.margins,
        ast: args.ast.then_some(&out.formula),
    })
}

fn load_runs(path: &Path) -> Result<(Vec<String>, Vec<Trace>), CliError> {
    let f: RunsFile = read_json(path)?;
    let n = f.variables.len();
    let mut out = Vec::with_capacity(f.runs.len());
    for (r, run) in f.runs.into_iter().enumerate() {
        if let Some(t) = run.iter().position(|x| x.len() != n) {
            return Err(CliError::user(format!(
                "{}: run {r} step {t} has {} values, expected {n}",
                path.display(),
                run[t].len()
            )));
        }
        let trace = Trace::new(f.variables.clone(), run.into_iter().flatten().collect())
            .map_err(|e| CliError::user(format!("{}: run {r}: {e}", path.display())))?;
        out.push(trace);
    }
    Ok((f.variables, out))
}

fn atom_json(a: &Atom, names: &[String], dt: f64) -> Value {
    let written = match a.polarity {
        Polarity::Positive => Formula::Pred(a.predicate.clone()),
        Polarity::Negative => Formula::NotPred(a.predicate.clone()),
    };
    let text = written.display_with(names, dt).to_string();
    json!({ "predicate": text, "step": a.step, "polarity": a.polarity })
}

/// `risk FORMULA --runs R.json [--measure M] [--delta D] [--lambda L] [--dt D] [--t T]`
pub fn risk(args: &RiskArgs) -> Result<(), CliError> {
    let (variables, runs) = load_runs(&args.runs)?;
    let dt = args.formula.dt.unwrap_or(1.0);
    let formula = read_formula(&args.formula.formula, &variables, dt)?;
    let name = args
        .measure
        .to_possible_value()
        .map(|v| v.get_name().to_string());
    let m = args.measure.with(args.delta, args.lambda).map_err(|flag| {
        CliError::user(format!(
            "--measure {}: {flag} is required",
            name.unwrap_or_default()
        ))
    })?;
    let r = risk_of_violation(&formula, &runs, &m, args.t).map_err(risk_err)?;
    let atom = r.atom.as_ref().map(|a| atom_json(a, &variables, dt));
    print_json(&json!({ "value": finite_or_string(r.value), "atom": atom }))
}

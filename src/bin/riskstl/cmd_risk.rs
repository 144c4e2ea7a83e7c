//! `riskstl tighten` and `riskstl risk`: argument parsing, file reading and JSON output
//! around `riskstl::risk` (formats in docs/risk.md).
use crate::args::{formula_text, print_json, Args};
use crate::CliError;
use riskstl::risk::semantics::{risk_of_violation, Atom, Polarity};
use riskstl::risk::{
    tighten as tighten_formula, RiskMeasure, TighteningMethod, TighteningSettings,
};
use riskstl::stl::{Formula, ParseOptions, Trace};
use riskstl::system::{Disturbance, LinearSystem, SystemSpec};
use serde::Deserialize;
use serde_json::{json, Value};

/// runs.json: state names and, per run, the state at each step.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunsFile {
    variables: Vec<String>,
    runs: Vec<Vec<Vec<f64>>>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &str) -> Result<T, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {path}: {e}")))?;
    serde_json::from_str(&text).map_err(|e| CliError::user(format!("{path}: {e}")))
}

/// system.json through the system layer's `SystemSpec` (docs/system-json.md); the
/// disturbance is required here.
fn load_system(path: &str) -> Result<(LinearSystem, Disturbance), CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {path}: {e}")))?;
    let spec = SystemSpec::from_json(&text).map_err(riskstl::Error::from)?;
    let (sys, w) = spec.build().map_err(riskstl::Error::from)?;
    let w = w.ok_or_else(|| CliError::user(format!("{path}: no disturbance given")))?;
    Ok((sys, w))
}

/// FORMULA as STL text (parsed, then put in NNF), or a JSON-serialised `Formula`
/// (starting with `{` or `"`), which must already be in NNF.
fn read_formula(arg: &str, variables: &[String], dt: f64) -> Result<Formula, CliError> {
    let text = formula_text(arg)?;
    let t = text.trim_start();
    if t.starts_with('{') || t.starts_with('"') {
        return serde_json::from_str(t).map_err(|e| CliError::user(format!("formula JSON: {e}")));
    }
    let opts = ParseOptions {
        dt,
        variables: Some(variables.to_vec()),
        ..ParseOptions::default()
    };
    let spec = riskstl::stl::parse(&text, &opts).map_err(|e| CliError::user(e.render(&text)))?;
    Ok(spec.formula.nnf())
}

fn one_formula(args: &Args) -> Result<&str, CliError> {
    match args.positional.as_slice() {
        [f] => Ok(f),
        _ => Err(CliError::user("expected exactly one FORMULA argument")),
    }
}

fn risk_err(e: riskstl::risk::RiskError) -> CliError {
    CliError::from(riskstl::Error::from(e))
}

/// `tighten FORMULA --system S.json --delta D [--measure M] [--saturate-after S] [--dt D]
/// [--seed N] [--samples N] [--ast]`
pub fn tighten(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &["ast"])?;
    args.only(&[
        "system",
        "delta",
        "measure",
        "saturate-after",
        "dt",
        "seed",
        "samples",
        "ast",
    ])?;
    let path = args
        .get("system")
        .ok_or_else(|| CliError::user("--system S.json is required"))?;
    let (sys, w) = load_system(path)?;
    let dt = args.get_f64("dt")?.unwrap_or(sys.dt);
    let formula = read_formula(one_formula(&args)?, &sys.variables, dt)?;
    let method = match args.get("measure").unwrap_or("dr-var") {
        "dr-var" => TighteningMethod::DrVar,
        "gauss-var" => TighteningMethod::GaussVar,
        "gauss-cvar" => TighteningMethod::GaussCvar,
        "empirical" => TighteningMethod::Empirical,
        other => {
            return Err(CliError::user(format!(
                "--measure {other}: expected dr-var, gauss-var, gauss-cvar or empirical"
            )))
        }
    };
    let saturate_after_steps = match args.get_f64("saturate-after")? {
        None => None,
        Some(s) if s >= 0.0 => Some((s / sys.dt).round() as usize),
        Some(s) => return Err(CliError::user(format!("--saturate-after {s} must be >= 0"))),
    };
    let count = |name: &str, default: u64| -> Result<u64, CliError> {
        args.get(name).map_or(Ok(default), |v| {
            v.parse()
                .map_err(|_| CliError::user(format!("--{name}: '{v}' is not a count")))
        })
    };
    let settings = TighteningSettings {
        method,
        default_delta: args.get_f64("delta")?.unwrap_or(0.1),
        saturate_after_steps,
        seed: count("seed", 0)?,
        samples: count("samples", 10_000)? as usize,
    };
    let out = tighten_formula(&formula, &sys, &w, &settings, 0).map_err(risk_err)?;
    let text = out.formula.display_with(&sys.variables, dt).to_string();
    let mut v = json!({ "formula": text, "margins": out.margins });
    if args.flag("ast") {
        // The text cannot carry margin vectors; the AST (with them) can be fed back.
        v["ast"] = serde_json::to_value(&out.formula).map_err(|e| CliError::user(e.to_string()))?;
    }
    print_json(&v)
}

fn measure(args: &Args) -> Result<RiskMeasure, CliError> {
    let delta = || {
        args.get_f64("delta")?
            .ok_or_else(|| CliError::user("--delta is required for this measure"))
    };
    Ok(match args.get("measure").unwrap_or("cvar") {
        "expectation" => RiskMeasure::Expectation,
        "worst-case" => RiskMeasure::WorstCase,
        "mean-variance" => RiskMeasure::MeanVariance {
            lambda: args
                .get_f64("lambda")?
                .ok_or_else(|| CliError::user("--lambda is required"))?,
        },
        "var" => RiskMeasure::Var { delta: delta()? },
        "cvar" => RiskMeasure::Cvar { delta: delta()? },
        "evar" => RiskMeasure::Evar { delta: delta()? },
        "dr-var" => RiskMeasure::DrVar { delta: delta()? },
        "dr-cvar" => RiskMeasure::DrCvar { delta: delta()? },
        other => {
            return Err(CliError::user(format!(
                "--measure {other}: expected expectation, worst-case, mean-variance, var, cvar, \
                 evar, dr-var or dr-cvar"
            )))
        }
    })
}

fn load_runs(path: &str) -> Result<(Vec<String>, Vec<Trace>), CliError> {
    let f: RunsFile = read_json(path)?;
    let n = f.variables.len();
    let mut out = Vec::with_capacity(f.runs.len());
    for (r, run) in f.runs.into_iter().enumerate() {
        if let Some(t) = run.iter().position(|x| x.len() != n) {
            return Err(CliError::user(format!(
                "{path}: run {r} step {t} has {} values, expected {n}",
                run[t].len()
            )));
        }
        let data = run.into_iter().flatten().collect();
        out.push(Trace {
            variables: f.variables.clone(),
            data,
        });
    }
    Ok((f.variables, out))
}

/// A number, or the string "inf" / "-inf" (JSON has no infinities).
fn number(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else if v > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

fn atom_json(a: &Atom, names: &[String], dt: f64) -> Value {
    let written = match a.polarity {
        Polarity::Positive => Formula::Pred(a.predicate.clone()),
        Polarity::Negative => Formula::NotPred(a.predicate.clone()),
    };
    let text = written.display_with(names, dt).to_string();
    json!({ "predicate": text, "step": a.step, "polarity": a.polarity })
}

/// `risk FORMULA --runs R.json --measure M --delta D [--lambda L] [--dt D] [--t T]`
pub fn risk(argv: &[String]) -> Result<(), CliError> {
    let args = Args::parse(argv, &[])?;
    args.only(&["runs", "measure", "delta", "lambda", "dt", "t"])?;
    let path = args
        .get("runs")
        .ok_or_else(|| CliError::user("--runs R.json is required"))?;
    let (variables, runs) = load_runs(path)?;
    let dt = args.get_f64("dt")?.unwrap_or(1.0);
    let formula = read_formula(one_formula(&args)?, &variables, dt)?;
    let m = measure(&args)?;
    let t = match args.get("t") {
        None => 0,
        Some(v) => v
            .parse()
            .map_err(|_| CliError::user(format!("--t: '{v}' is not a step")))?,
    };
    let r = risk_of_violation(&formula, &runs, &m, t).map_err(risk_err)?;
    let atom = r.atom.as_ref().map(|a| atom_json(a, &variables, dt));
    print_json(&json!({ "value": number(r.value), "atom": atom }))
}

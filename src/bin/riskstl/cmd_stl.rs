//! `riskstl parse` and `riskstl eval`: the STL front end (argument parsing and I/O only).
use crate::args::{formula_text, print_json, Args};
use crate::CliError;
use riskstl::stl::{self, Formula, ParseOptions, Spec, Trace};
use serde_json::{json, Value};

/// Parse `FORMULA` (text or `@file`) with `--dt`, rendering errors with a caret.
fn load(args: &Args) -> Result<Spec, CliError> {
    let arg = match args.positional.as_slice() {
        [one] => one,
        [] => {
            return Err(CliError::user(
                "missing FORMULA (the text itself or @file.stl)",
            ))
        }
        more => {
            return Err(CliError::user(format!(
                "expected one FORMULA, got {} arguments (quote the formula)",
                more.len()
            )))
        }
    };
    let src = formula_text(arg)?;
    let dt = args.get_f64("dt")?.unwrap_or(1.0);
    if dt <= 0.0 {
        return Err(CliError::user(format!("--dt must be positive, got {dt}")));
    }
    let opts = ParseOptions {
        dt,
        ..ParseOptions::default()
    };
    stl::parse(&src, &opts).map_err(|e| CliError::user(e.render(&src)))
}

/// Split `argv`, rejecting options not in `known` before anything else (so that a
/// misspelt flag at the end is "unknown", not "needs a value").
fn split(argv: &[String], known: &[&str], flags: &[&str]) -> Result<Args, CliError> {
    for a in argv {
        if let Some(name) = a.strip_prefix("--") {
            if !known.contains(&name) {
                let list: Vec<String> = known.iter().map(|k| format!("--{k}")).collect();
                return Err(CliError::user(format!(
                    "unknown option --{name} (known: {}; write '--dt 0.1', not '--dt=0.1')",
                    list.join(", ")
                )));
            }
        }
    }
    let args = Args::parse(argv, flags)?;
    args.only(known)?;
    Ok(args)
}

/// The variables to read from the CSV: the formula's, or (for a formula without
/// variables, such as `G[0,2] true`) the first column, which only fixes the trace length.
fn csv_variables(spec: &Spec, csv: &str) -> Vec<String> {
    if !spec.variables.is_empty() {
        return spec.variables.clone();
    }
    let header = csv
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("");
    header
        .split(',')
        .next()
        .map(|h| vec![h.trim().to_string()])
        .unwrap_or_default()
}

/// The predicates of `f` as JSON objects.
fn predicates(f: &Formula, spec: &Spec) -> Vec<Value> {
    f.predicates()
        .into_iter()
        .map(|(p, negated)| {
            let pred = Formula::Pred(p.clone());
            let text = pred.display_with(&spec.variables, spec.dt).to_string();
            json!({
                "alpha": text,
                "negated": negated,
                "coeffs": p.dense(spec.variables.len()),
                "constant": p.constant,
                "delta": p.delta,
                "origin": p.origin,
            })
        })
        .collect()
}

/// `riskstl parse FORMULA [--dt D]`
pub fn parse(argv: &[String]) -> Result<(), CliError> {
    let args = split(argv, &["dt"], &[])?;
    let spec = load(&args)?;
    let nnf = spec.formula.nnf();
    print_json(&json!({
        "nnf": nnf.display_with(&spec.variables, spec.dt).to_string(),
        "len": nnf.horizon(),
        "predicates": predicates(&nnf, &spec),
        "variables": spec.variables,
    }))
}

/// `riskstl eval FORMULA --trace T.csv [--dt D] [--signal]`
pub fn eval(argv: &[String]) -> Result<(), CliError> {
    let args = split(argv, &["dt", "trace", "signal"], &["signal"])?;
    let spec = load(&args)?;
    let path = args
        .get("trace")
        .ok_or_else(|| CliError::user("eval needs --trace T.csv"))?;
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::user(format!("cannot read {path}: {e}")))?;
    let trace = Trace::from_csv(&text, &csv_variables(&spec, &text))
        .map_err(|e| CliError::user(format!("{path}: {e}")))?;
    let f = &spec.formula;
    let err = |e: stl::EvalError| CliError::user(e.to_string());
    let rob = stl::robustness(f, &trace, 0).map_err(err)?;
    let sat = stl::satisfied(f, &trace, 0).map_err(err)?;
    let mut out = json!({ "satisfied": sat, "robustness": finite_or_string(rob) });
    if args.flag("signal") {
        let sig = stl::robustness_signal(f, &trace).map_err(err)?;
        out["signal"] = sig.into_iter().map(finite_or_string).collect();
    }
    print_json(&out)
}

/// JSON has no infinities: write them as the strings "inf" / "-inf".
fn finite_or_string(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

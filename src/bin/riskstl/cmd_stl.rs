//! `riskstl parse` and `riskstl eval`: the STL front end (argument parsing and I/O only).
use crate::args::{EvalArgs, FormulaArgs, ParseArgs};
use crate::output::{formula_text, print_json, read_text};
use crate::CliError;
use riskstl::stl::{self, Formula, ParseOptions, Spec, Trace};
use serde_json::{json, Value};

/// Parse `FORMULA` (text or `@file`) with `--dt`, rendering errors with a caret.
fn load(args: &FormulaArgs) -> Result<Spec, CliError> {
    let src = formula_text(&args.formula)?;
    let opts = ParseOptions {
        dt: args.dt.unwrap_or(1.0),
        ..ParseOptions::default()
    };
    stl::parse(&src, &opts).map_err(|e| CliError::user(e.render(&src)))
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

/// The predicates of `f` as JSON objects; `coeffs` lists `[variable index, coefficient]`
/// pairs (sparse: the output grows with the formula, not with the number of variables).
fn predicates(f: &Formula, spec: &Spec) -> Vec<Value> {
    f.predicates()
        .into_iter()
        .map(|(p, negated)| {
            let pred = Formula::Pred(p.clone());
            let text = pred.display_with(&spec.variables, spec.dt).to_string();
            json!({
                "alpha": text,
                "negated": negated,
                "coeffs": p.coeffs,
                "constant": p.constant,
                "delta": p.delta,
                "origin": p.origin,
            })
        })
        .collect()
}

/// `riskstl parse FORMULA [--dt D]`
pub fn parse(args: &ParseArgs) -> Result<(), CliError> {
    let spec = load(&args.formula)?;
    let nnf = spec.formula.nnf();
    print_json(&json!({
        "nnf": nnf.display_with(&spec.variables, spec.dt).to_string(),
        "len": nnf.horizon(),
        "predicates": predicates(&nnf, &spec),
        "variables": spec.variables,
    }))
}

/// `riskstl eval FORMULA --trace T.csv [--dt D] [--signal]`
pub fn eval(args: &EvalArgs) -> Result<(), CliError> {
    let spec = load(&args.formula)?;
    let path = &args.trace;
    let text = read_text(path)?;
    let trace = Trace::from_csv(&text, &csv_variables(&spec, &text))
        .map_err(|e| CliError::user(format!("{}: {e}", path.display())))?;
    let f = &spec.formula;
    let err = |e: stl::EvalError| CliError::user(e.to_string());
    let rob = stl::robustness(f, &trace, 0).map_err(err)?;
    let sat = stl::satisfied(f, &trace, 0).map_err(err)?;
    let mut out = json!({ "satisfied": sat, "robustness": finite_or_string(rob) });
    if args.signal {
        let sig = stl::robustness_signal(f, &trace).map_err(err)?;
        out["signal"] = sig.into_iter().map(finite_or_string).collect();
    }
    print_json(&out)
}

/// JSON has no infinities: write them as the strings "inf" / "-inf".
pub fn finite_or_string(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

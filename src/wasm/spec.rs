//! Facade of the STL layer: parsing (errors with UTF-16 spans) and evaluation.

use super::convert::{
    from_js, from_js_or_default, optional_index_arg, span_of, string_arg, to_js, FacadeError,
};
use crate::stl::{self, Formula, ParseError, ParseOptions, Spec, Trace};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

/// One predicate occurrence as shown in the playground's table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredicateInfo {
    /// The predicate printed as STL text (`!` in front when negated in the NNF).
    pub text: String,
    /// True for a negated predicate (`NotPred` in the NNF).
    pub negated: bool,
    /// Risk bound from the innermost annotated definition, if any.
    pub delta: Option<f64>,
    /// Innermost definition name, if any.
    pub origin: Option<String>,
}

/// A named definition.
#[derive(Clone, Debug, Serialize)]
pub struct DefinitionInfo {
    /// Name.
    pub name: String,
    /// `[delta = ..]` annotation.
    pub delta: Option<f64>,
    /// Body (definitions inlined), printed.
    pub formula: String,
    /// Number of predicate occurrences in the body (nested definitions included).
    pub predicates: usize,
}

/// What [`parse`] returns.
#[derive(Clone, Debug, Serialize)]
pub struct ParsedSpec {
    /// State variable names (predicate indices refer to them).
    pub variables: Vec<String>,
    /// Sampling period.
    pub dt: f64,
    /// `len(φ)` in steps.
    pub horizon: usize,
    /// The main formula, printed.
    pub formula: String,
    /// Its negation normal form, printed.
    pub nnf: String,
    /// Named definitions in source order.
    pub definitions: Vec<DefinitionInfo>,
    /// Distinct predicate occurrences of the NNF (by text, sign and origin) in order.
    pub predicates: Vec<PredicateInfo>,
}

/// The predicates of `f` in left-to-right order without duplicates, printed with the
/// variable `names` (negated ones as the `NotPred` node prints).
pub fn predicates_of(f: &Formula, names: &[String], dt: f64) -> Vec<PredicateInfo> {
    let mut out: Vec<PredicateInfo> = Vec::new();
    for (p, negated) in f.predicates() {
        let node = if negated {
            Formula::NotPred(p.clone())
        } else {
            Formula::Pred(p.clone())
        };
        let info = PredicateInfo {
            text: node.display_with(names, dt).to_string(),
            negated,
            delta: p.delta,
            origin: p.origin.clone(),
        };
        if !out.contains(&info) {
            out.push(info);
        }
    }
    out
}

/// A [`ParseError`] as a facade error with a UTF-16 span and the caret rendering.
pub fn parse_error(src: &str, e: &ParseError) -> FacadeError {
    let mut err = FacadeError::new("parse", e.message.clone());
    let mut span = span_of(src, e.span.start.min(src.len()), e.span.end.min(src.len()));
    span.line = e.line;
    span.column = e.column;
    err.span = Some(span);
    err
}

#[wasm_bindgen]
extern "C" {
    /// `ParseOptions` on the JS side (typed in the .d.ts; checked when converted).
    #[wasm_bindgen(typescript_type = "ParseOptions")]
    pub type ParseOptionsJs;
}

fn parse_spec(src: &JsValue, options: Option<ParseOptionsJs>) -> Result<Spec, FacadeError> {
    let src = string_arg(src, "src")?;
    let opts: ParseOptions = match options {
        Some(v) => from_js_or_default(&v.into(), "parse options")?,
        None => ParseOptions::default(),
    };
    stl::parse(&src, &opts).map_err(|e| parse_error(&src, &e))
}

/// Parses an STL specification (`let` definitions, `[delta = ..]` annotations, then the
/// main formula). `options` is `ParseOptions` (`{ dt, variables, max_depth }`, all
/// optional).
///
/// # Errors
/// Throws `{ kind: "parse", message, span }` pointing at the mistake,
/// `{ kind: "json" }` for malformed options, `{ kind: "input" }` when `src` is not a
/// string.
#[wasm_bindgen(js_name = parse, unchecked_return_type = "ParsedSpec")]
pub fn parse(
    #[wasm_bindgen(unchecked_param_type = "string")] src: JsValue,
    options: Option<ParseOptionsJs>,
) -> Result<JsValue, JsValue> {
    let spec = parse_spec(&src, options)?;
    let nnf = spec.formula.nnf();
    let (names, dt) = (&spec.variables, spec.dt);
    let parsed = ParsedSpec {
        variables: spec.variables.clone(),
        dt: spec.dt,
        horizon: spec.formula.horizon(),
        formula: spec.formula.display_with(names, dt).to_string(),
        nnf: nnf.display_with(names, dt).to_string(),
        definitions: spec
            .definitions
            .iter()
            .map(|d| DefinitionInfo {
                name: d.name.clone(),
                delta: d.delta,
                formula: d.formula.display_with(names, dt).to_string(),
                predicates: d.formula.predicates().len(),
            })
            .collect(),
        predicates: predicates_of(&nnf, names, dt),
    };
    to_js(&parsed)
}

/// A trace given by the page: column names and row-major samples.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TraceInput {
    variables: Vec<String>,
    data: Vec<f64>,
}

/// What [`robustness`] returns.
#[derive(Clone, Debug, Serialize)]
pub struct RobustnessResult {
    /// Boolean satisfaction at `t`.
    pub satisfied: bool,
    /// Robustness at `t`.
    pub robustness: f64,
    /// Robustness at every step where it is defined.
    pub signal: Vec<f64>,
}

/// The trace with its columns reordered: the spec's variables first (by name, in the
/// spec's order, so predicate indices refer to them), then the trace's other columns
/// (they keep the number of steps when the formula has no variable).
fn trace_for(spec: &Spec, input: TraceInput) -> Result<Trace, FacadeError> {
    let bad =
        |field: &str, message: String| Err(FacadeError::new("input", message).with_field(field));
    let n_in = input.variables.len();
    if n_in == 0 {
        return bad(
            "trace.variables",
            "a trace needs at least one variable".into(),
        );
    }
    if !input.data.len().is_multiple_of(n_in) {
        let n = input.data.len();
        return bad(
            "trace.data",
            format!("trace.data has {n} numbers, not a multiple of the {n_in} variables"),
        );
    }
    let mut position = std::collections::HashMap::with_capacity(n_in);
    for (c, name) in input.variables.iter().enumerate() {
        if position.insert(name.as_str(), c).is_some() {
            return bad(
                "trace.variables",
                format!("the trace names column `{name}` twice"),
            );
        }
    }
    let mut columns = Vec::with_capacity(n_in);
    let mut used = vec![false; n_in];
    for name in &spec.variables {
        match position.get(name.as_str()) {
            Some(&c) => {
                columns.push(c);
                used[c] = true;
            }
            None => {
                return bad(
                    "trace.variables",
                    format!("the trace has no column `{name}`"),
                )
            }
        }
    }
    columns.extend((0..n_in).filter(|&c| !used[c]));
    let variables: Vec<String> = columns
        .iter()
        .map(|&c| input.variables[c].clone())
        .collect();
    let data = input
        .data
        .chunks_exact(n_in)
        .flat_map(|row| columns.iter().map(move |&c| row[c]))
        .collect();
    Trace::new(variables, data)
        .map_err(|e| FacadeError::new("input", format!("trace: {e}")).with_field("trace.data"))
}

/// Evaluates the specification `src` on `trace` (`{ variables, data }`, row-major) at
/// step `t` (0 when omitted): satisfaction, robustness (`±Infinity` for a formula decided
/// by `true`/`false` alone) and the robustness signal.
///
/// # Errors
/// Parse errors as in [`parse`]; `{ kind: "input" }` for a malformed trace (a repeated
/// column name included) or a `t` that is not a whole number `>= 0`; `{ kind: "eval" }`
/// when the trace is too short for the formula at `t`.
#[wasm_bindgen(js_name = robustness, unchecked_return_type = "RobustnessResult")]
pub fn robustness(
    #[wasm_bindgen(unchecked_param_type = "string")] src: JsValue,
    #[wasm_bindgen(unchecked_param_type = "TraceInput")] trace: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "number")] t: Option<JsValue>,
    #[wasm_bindgen(unchecked_optional_param_type = "ParseOptions | null")] options: Option<
        ParseOptionsJs,
    >,
) -> Result<JsValue, JsValue> {
    let spec = parse_spec(&src, options)?;
    let t = optional_index_arg(&t, "t", usize::MAX)?.unwrap_or(0);
    let input: TraceInput = from_js(&trace, "trace")?;
    let trace = trace_for(&spec, input)?;
    let eval = |e: stl::EvalError| FacadeError::new("eval", e.to_string());
    let result = RobustnessResult {
        satisfied: stl::satisfied(&spec.formula, &trace, t).map_err(eval)?,
        robustness: stl::robustness(&spec.formula, &trace, t).map_err(eval)?,
        signal: stl::robustness_signal(&spec.formula, &trace).map_err(eval)?,
    };
    to_js(&result)
}

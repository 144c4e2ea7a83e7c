//! Facade of the scenario / simulation / plot layers: the [`Experiment`] class (a
//! validated scenario) and the preset functions.

use super::convert::{from_js, from_js_value, has_dom, index_arg, string_arg, to_js, FacadeError};
use super::spec::{parse_error, predicates_of, DefinitionInfo, PredicateInfo};
use crate::plot::{experiment_svg, trajectories_svg};
use crate::scenario::{definition_deltas, preset as core_preset, Prepared, Scenario, PRESETS};
use crate::sim::{
    aggregate, ControllerKind, ExperimentResults, MonteCarlo, RunResult, SimError, MAX_RUNS,
};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// What the playground shows about a valid scenario.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioSummary {
    /// State variable names of the stacked system (the formula's variables).
    pub variables: Vec<String>,
    /// The control period (the formula's sampling period), seconds.
    pub dt: f64,
    /// `len(φ)` in control steps.
    pub horizon: usize,
    /// Number of Monte Carlo runs per controller.
    pub runs: usize,
    /// Seed of the Monte Carlo runs (a decimal string beyond 2^53 − 1).
    #[serde(with = "crate::sim::seed")]
    pub seed: u64,
    /// Named definitions with the risk bound in force after `risk_bounds` (null when
    /// their predicates carry different or no bounds).
    pub definitions: Vec<DefinitionInfo>,
    /// Predicates of the NNF with their effective δ and origin.
    pub predicates: Vec<PredicateInfo>,
    /// The risk-bounded parts checked in the results (`violation_rate` keys).
    pub checks: Vec<CheckInfo>,
}

/// A risk-bounded part of the formula whose violations are counted.
#[derive(Clone, Debug, Serialize)]
pub struct CheckInfo {
    /// Definition name (or predicate text).
    pub name: String,
    /// Its δ.
    pub delta: f64,
}

fn summary_of(p: &Prepared) -> ScenarioSummary {
    let deltas = definition_deltas(&p.spec);
    let (names, dt) = (&p.spec.variables, p.spec.dt);
    ScenarioSummary {
        variables: p.spec.variables.clone(),
        dt: p.spec.dt,
        horizon: p.problem.mpc.steps,
        runs: p.scenario.runs,
        seed: p.scenario.seed,
        definitions: p
            .spec
            .definitions
            .iter()
            .map(|d| DefinitionInfo {
                name: d.name.clone(),
                delta: deltas.get(&d.name).copied().flatten(),
                formula: d.formula.display_with(names, dt).to_string(),
                predicates: d.formula.predicates().len(),
            })
            .collect(),
        predicates: predicates_of(&p.problem.mpc.formula, names, dt),
        checks: p
            .problem
            .checks
            .iter()
            .map(|c| CheckInfo {
                name: c.name.clone(),
                delta: c.delta,
            })
            .collect(),
    }
}

/// Validates a scenario (object or JSON text) into a [`Prepared`] problem. A formula
/// error is re-reported by the parser with its span inside the formula text.
fn prepare(scenario: &JsValue) -> Result<Prepared, FacadeError> {
    let s: Scenario = from_js(scenario, "scenario")?;
    s.prepare().map_err(|e| {
        let mut err = FacadeError::new("scenario", e.message.clone()).with_field(e.field.clone());
        if e.field == "formula" {
            if let Some(span) = formula_span(&s) {
                err.span = Some(span);
            }
        }
        err
    })
}

/// The span of the formula's parse error under the scenario's parse options (the
/// variables of the stacked system and the control period), if it fails to parse.
fn formula_span(s: &Scenario) -> Option<super::convert::ErrorSpan> {
    let (system, _, _) = crate::scenario::build::stacked_system(&s.agents, s.model_step).ok()?;
    let opts = crate::stl::ParseOptions {
        dt: s.control_period,
        variables: Some(system.variables().to_vec()),
        ..crate::stl::ParseOptions::default()
    };
    crate::stl::parse(&s.formula, &opts)
        .err()
        .and_then(|e| parse_error(&s.formula, &e).span)
}

/// The controller kind argument, `"nominal"` or `"tightened"`.
fn kind_of(kind: &JsValue) -> Result<ControllerKind, FacadeError> {
    match string_arg(kind, "kind")?.as_str() {
        "nominal" => Ok(ControllerKind::Nominal),
        "tightened" => Ok(ControllerKind::Tightened),
        other => Err(FacadeError::new(
            "input",
            format!("controller kind `{other}` is neither \"nominal\" nor \"tightened\""),
        )
        .with_field("kind")),
    }
}

/// The names of the built-in presets.
#[wasm_bindgen(js_name = presetNames)]
pub fn preset_names() -> Vec<String> {
    PRESETS.iter().map(|s| s.to_string()).collect()
}

/// The built-in scenario `name` (see [`preset_names`]).
///
/// # Errors
/// Throws `{ kind: "input" }` for an unknown name or one that is not a string.
#[wasm_bindgen(js_name = preset, unchecked_return_type = "Scenario")]
pub fn preset(
    #[wasm_bindgen(unchecked_param_type = "string")] name: JsValue,
) -> Result<JsValue, JsValue> {
    let name = string_arg(&name, "name")?;
    let s = core_preset(&name).ok_or_else(|| {
        FacadeError::new(
            "input",
            format!("unknown preset `{name}` (known: {})", PRESETS.join(", ")),
        )
        .with_field("name")
    })?;
    to_js(&s)
}

/// Validates a scenario (object or JSON text) and summarises it.
///
/// # Errors
/// Throws `{ kind: "json", span }` for malformed JSON or unknown fields (span into the
/// text when JSON text was passed), `{ kind: "scenario", field, message }` for an invalid
/// value (with `span` into the formula text for a formula error).
#[wasm_bindgen(js_name = validateScenario, unchecked_return_type = "ScenarioSummary")]
pub fn validate_scenario(
    #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
) -> Result<JsValue, JsValue> {
    to_js(&summary_of(&prepare(&scenario)?))
}

/// A validated scenario: runs, aggregation and figures.
#[wasm_bindgen]
pub struct Experiment {
    prepared: Prepared,
    /// Runs share the first control step across calls (the playground's workers ask for
    /// one run at a time).
    runner: MonteCarlo,
}

fn sim_error(e: SimError) -> FacadeError {
    match e {
        SimError::Cancelled { .. } => FacadeError::new("cancelled", e.to_string()),
        other => FacadeError::new("sim", other.to_string()),
    }
}

fn runs_from(value: &JsValue, what: &str) -> Result<Vec<RunResult>, FacadeError> {
    if value.is_undefined() || value.is_null() {
        return Ok(Vec::new());
    }
    from_js_value(value, what)
}

#[wasm_bindgen]
impl Experiment {
    /// Validates `scenario` (object or JSON text).
    ///
    /// # Errors
    /// As [`validate_scenario`].
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Scenario | string")] scenario: JsValue,
    ) -> Result<Experiment, JsValue> {
        let prepared = prepare(&scenario)?;
        Ok(Experiment {
            runner: MonteCarlo::new(prepared.problem.clone()),
            prepared,
        })
    }

    /// The summary of the scenario (as [`validate_scenario`]).
    #[wasm_bindgen(unchecked_return_type = "ScenarioSummary")]
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        to_js(&summary_of(&self.prepared))
    }

    /// The scenario after validation (defaults filled in).
    #[wasm_bindgen(unchecked_return_type = "Scenario")]
    pub fn scenario(&self) -> Result<JsValue, JsValue> {
        to_js(&self.prepared.scenario)
    }

    /// The risk-tightened formula and its margins (Lemma 1) for the control model
    /// started at control step `t0` (`0..len φ`), as the Type 2 controller uses them.
    ///
    /// # Errors
    /// Throws `{ kind: "input" }` for a `t0` that is not a control step of the run,
    /// `{ kind: "risk" }` when the scenario has no disturbance or tightening fails.
    #[wasm_bindgen(unchecked_return_type = "Tightened")]
    pub fn tighten(
        &self,
        #[wasm_bindgen(unchecked_param_type = "number")] t0: JsValue,
    ) -> Result<JsValue, JsValue> {
        let steps = self.prepared.problem.mpc.steps;
        let t0 = index_arg(&t0, "t0", steps.saturating_sub(1))?;
        let t = self
            .prepared
            .problem
            .mpc
            .tightened(t0)
            .map_err(|e| FacadeError::new("risk", e.to_string()))?
            .ok_or_else(|| {
                FacadeError::new(
                    "risk",
                    "the scenario has no disturbance: nothing to tighten",
                )
                .with_field("disturbance")
            })?;
        to_js(&t)
    }

    /// One closed-loop run (index `run`; its disturbance seed depends only on the
    /// scenario's seed and `run`).
    ///
    /// # Errors
    /// Throws `{ kind: "input" }` for an unknown controller kind or a run index that is
    /// not a whole number `>= 0`, `{ kind: "sim" }` when the run cannot be simulated.
    #[wasm_bindgen(js_name = runClosedLoop, unchecked_return_type = "RunResult")]
    pub fn run_closed_loop(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerKind")] kind: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] run: JsValue,
    ) -> Result<JsValue, JsValue> {
        let kind = kind_of(&kind)?;
        let run = index_arg(&run, "run", usize::MAX)?;
        let run = self.runner.run(kind, run).map_err(sim_error)?;
        to_js(&run)
    }

    /// Runs `start..end` (ordered by index). After every run `progress(done)` is called
    /// with the number of runs done so far; returning `false` cancels before the next run.
    ///
    /// # Errors
    /// Throws `{ kind: "cancelled" }` when cancelled, `{ kind: "input" }` for a bad kind
    /// or range (at most `MAX_RUNS` = 1 000 000 runs), `{ kind: "sim" }` when a run cannot
    /// be simulated, and re-throws what `progress` throws.
    #[wasm_bindgen(js_name = runMonteCarlo, unchecked_return_type = "RunResult[]")]
    pub fn run_monte_carlo(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerKind")] kind: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] start: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] end: JsValue,
        #[wasm_bindgen(unchecked_param_type = "((done: number) => boolean | void) | undefined")]
        progress: Option<js_sys::Function>,
    ) -> Result<JsValue, JsValue> {
        let kind = kind_of(&kind)?;
        let start = index_arg(&start, "start", usize::MAX)?;
        let end = index_arg(&end, "end", usize::MAX)?;
        if start > end || end - start > MAX_RUNS {
            return Err(FacadeError::new(
                "input",
                format!("runs {start}..{end}: need start <= end and at most {MAX_RUNS} runs"),
            )
            .with_field("end")
            .into());
        }
        let mut thrown: Option<JsValue> = None;
        let mut callback = |done: usize| match &progress {
            None => true,
            Some(f) => match f.call1(&JsValue::NULL, &JsValue::from(done as f64)) {
                // `undefined` (no return value) continues; only an explicit false stops.
                Ok(v) => v.as_bool() != Some(false),
                Err(e) => {
                    thrown = Some(e);
                    false
                }
            },
        };
        let result = self.runner.runs(kind, start..end, &mut callback);
        if let Some(e) = thrown {
            return Err(e);
        }
        to_js(&result.map_err(sim_error)?)
    }

    /// Aggregates runs of one controller into its report (`MonteCarloReport`).
    ///
    /// # Errors
    /// Throws `{ kind: "json" }` for malformed runs, `{ kind: "sim" }` for runs of the
    /// other controller, repeated runs, or runs of another scenario's shape.
    #[wasm_bindgen(unchecked_return_type = "MonteCarloReport")]
    pub fn aggregate(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerKind")] kind: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] runs: JsValue,
    ) -> Result<JsValue, JsValue> {
        let kind = kind_of(&kind)?;
        let runs = runs_from(&runs, "runs")?;
        let report = aggregate(&self.prepared.problem, kind, &runs).map_err(sim_error)?;
        to_js(&report)
    }

    /// The results JSON of the CLI's `results.json` (`{ nominal, tightened }` reports)
    /// from the runs of both controllers (either list may be empty).
    ///
    /// # Errors
    /// As [`Experiment::aggregate`].
    #[wasm_bindgen(unchecked_return_type = "ResultsSummary")]
    pub fn results(
        &self,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] nominal: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] tightened: JsValue,
    ) -> Result<JsValue, JsValue> {
        to_js(&self.experiment(&nominal, &tightened)?.summary())
    }

    /// The trajectory figure (the paper's Fig. 1: nominal left, tightened right; one
    /// panel when only one list is non-empty) as SVG text. Main thread only: plotters
    /// measures text through the DOM.
    ///
    /// # Errors
    /// Throws `{ kind: "plot" }` without a DOM (Node, a Worker, or before
    /// `document.body` exists) or when drawing fails, as [`Experiment::aggregate`] for bad
    /// runs.
    pub fn svg(
        &self,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] nominal: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] tightened: JsValue,
    ) -> Result<String, JsValue> {
        if !has_dom() {
            return Err(FacadeError::new(
                "plot",
                "svg() needs a page's DOM (document.body) to measure text: call it on the \
                 main thread of a page, not in Node or a Worker",
            )
            .into());
        }
        let r = self.experiment(&nominal, &tightened)?;
        let plot = |e: crate::plot::PlotError| FacadeError::new("plot", e.to_string());
        let svg = match (r.nominal_runs.is_empty(), r.tightened_runs.is_empty()) {
            (false, true) => trajectories_svg(
                &self.prepared,
                &[("Type 1 (nominal)", r.nominal_runs.as_slice())],
            ),
            (true, false) => trajectories_svg(
                &self.prepared,
                &[("Type 2 (risk-tightened)", r.tightened_runs.as_slice())],
            ),
            _ => experiment_svg(&self.prepared, &r),
        };
        Ok(svg.map_err(plot)?)
    }
}

impl Experiment {
    /// The validated scenario (for the figure functions of [`super::figures`]).
    pub(super) fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    pub(super) fn experiment(
        &self,
        nominal: &JsValue,
        tightened: &JsValue,
    ) -> Result<ExperimentResults, FacadeError> {
        let nominal_runs = runs_from(nominal, "nominal runs")?;
        let tightened_runs = runs_from(tightened, "tightened runs")?;
        let p = &self.prepared.problem;
        Ok(ExperimentResults {
            nominal: aggregate(p, ControllerKind::Nominal, &nominal_runs).map_err(sim_error)?,
            tightened: aggregate(p, ControllerKind::Tightened, &tightened_runs)
                .map_err(sim_error)?,
            nominal_runs,
            tightened_runs,
        })
    }
}

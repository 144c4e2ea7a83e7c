//! Facade of the playground's figures, run inspection and δ sweep (issue 13): the
//! trajectory panels one SVG each at the page's pixel width, the time plot, the records
//! of one run with the robustness of every named definition, and the points of a δ
//! sweep ([`crate::sim::sweep`]) with their figure. Figures need the page's DOM (plotters
//! measures text through it): they throw `{ kind: "plot" }` in Node or a Worker.

use super::convert::{from_js, from_js_value, has_dom, string_arg, to_js, FacadeError};
use super::experiment::Experiment;
use crate::plot::{experiment_titles, panel_svg, robustness_over_time, sweep_svg, time_plot_svg};
use crate::plot::{workspace, Panel, PanelInfo};
use crate::sim::{sweep_point, ControllerKind, RunResult, Sweep};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_FIGURES: &str = r#"
/** Options of figurePanels(). */
export interface FigureOptions {
  /** Pixel width of each panel (default 560). */
  width?: number;
  /** The run index drawn highlighted (in every panel: run i sees the same noise). */
  highlight?: number | null;
}
/** One trajectory panel of figurePanels(). */
export interface FigurePanel {
  kind: ControllerKind;
  title: string;
  svg: string;
  /** Plot frame [left, top, right, bottom] in SVG pixels, the ranges shown, clipped runs. */
  info: { frame: [number, number, number, number]; x: [number, number]; y: [number, number]; clipped: number; runs: number };
  /** State indices [x, y] of each agent's position. */
  positions: [number, number][];
}
/** One control step of runDetails(). */
export interface StepDetail {
  t: number;
  time_s: number;
  status: string | null;
  fallback: unknown;
  nodes: number;
  solve_ms: number;
  reused: boolean;
  input: number[];
  /** Robustness of each named definition at this step (null where undefined). */
  robustness: Record<string, number | null>;
}
/** One point of a δ sweep. */
export interface SweepPoint {
  delta: number | null;
  runs: number;
  violations: number;
  violation_rate: number;
  violation_ci: [number, number];
  satisfied: number;
  satisfied_rate: number;
  satisfied_ci: [number, number];
  mean_cost: number;
  fallbacks: number;
  runs_with_fallback: number;
}
/** A δ sweep (the CLI's sweep.json without `scenario`). */
export interface Sweep {
  definition: string;
  runs: number;
  seed: Seed;
  nominal: SweepPoint;
  points: SweepPoint[];
}
"#;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct FigureOptions {
    #[serde(default)]
    width: Option<u32>,
    #[serde(default)]
    highlight: Option<usize>,
}

#[derive(Serialize)]
struct FigurePanel {
    kind: ControllerKind,
    title: String,
    svg: String,
    info: PanelInfo,
    positions: Vec<[usize; 2]>,
}

#[derive(Serialize)]
struct StepDetail {
    t: usize,
    time_s: f64,
    status: Option<crate::milp::SolveStatus>,
    fallback: Option<crate::mpc::Fallback>,
    nodes: usize,
    solve_ms: f64,
    reused: bool,
    input: Vec<f64>,
    robustness: std::collections::BTreeMap<String, Option<f64>>,
}

fn need_dom() -> Result<(), FacadeError> {
    if has_dom() {
        Ok(())
    } else {
        Err(FacadeError::new(
            "plot",
            "figures need a page's DOM (document.body) to measure text: call them on the \
             main thread of a page, not in Node or a Worker",
        ))
    }
}

fn plot(e: crate::plot::PlotError) -> FacadeError {
    FacadeError::new("plot", e.to_string())
}

fn width_arg(v: &JsValue) -> Result<u32, FacadeError> {
    match v.as_f64() {
        None if v.is_undefined() || v.is_null() => Ok(560),
        Some(w) if w.is_finite() && (1.0..=10_000.0).contains(&w) => Ok(w.round() as u32),
        _ => Err(
            FacadeError::new("input", "width must be a number of pixels in 1..10000")
                .with_field("width"),
        ),
    }
}

fn kind_arg(kind: &JsValue) -> Result<ControllerKind, FacadeError> {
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

#[wasm_bindgen]
impl Experiment {
    /// The trajectory panels (nominal, then tightened; a kind without runs has no panel),
    /// one SVG each, `options.width` pixels wide, on the shared workspace window.
    ///
    /// # Errors
    /// Throws `{ kind: "plot" }` without a DOM, as `results()` for bad runs.
    #[wasm_bindgen(js_name = figurePanels, unchecked_return_type = "FigurePanel[]")]
    pub fn figure_panels(
        &self,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] nominal: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] tightened: JsValue,
        #[wasm_bindgen(unchecked_param_type = "FigureOptions | undefined")] options: JsValue,
    ) -> Result<JsValue, JsValue> {
        need_dom()?;
        let opts: FigureOptions = if options.is_undefined() || options.is_null() {
            FigureOptions::default()
        } else {
            from_js(&options, "options")?
        };
        let r = self.experiment(&nominal, &tightened)?;
        let titles = experiment_titles(&r);
        let p = self.prepared();
        let all: Vec<&RunResult> = r.nominal_runs.iter().chain(&r.tightened_runs).collect();
        let w = workspace(p, &all);
        let mut out = Vec::new();
        for (kind, title, runs) in [
            (ControllerKind::Nominal, &titles[0], &r.nominal_runs),
            (ControllerKind::Tightened, &titles[1], &r.tightened_runs),
        ] {
            if runs.is_empty() {
                continue;
            }
            let panel = Panel {
                title: title.clone(),
                runs,
                highlight: opts.highlight,
            };
            let (svg, info) = panel_svg(p, &panel, w, opts.width.unwrap_or(560)).map_err(plot)?;
            out.push(FigurePanel {
                kind,
                title: title.clone(),
                svg,
                info,
                positions: p.positions.clone(),
            });
        }
        to_js(&out)
    }

    /// The time plot of `runs` (one controller's; with the Lemma 1 margins when they are
    /// tightened runs), `width` pixels wide, titled `title`.
    ///
    /// # Errors
    /// Throws `{ kind: "plot" }` without a DOM, `{ kind: "json" }` for malformed runs.
    #[wasm_bindgen(js_name = timePlot)]
    pub fn time_plot(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerKind")] kind: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] runs: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] width: JsValue,
        #[wasm_bindgen(unchecked_param_type = "string")] title: JsValue,
    ) -> Result<String, JsValue> {
        need_dom()?;
        let kind = kind_arg(&kind)?;
        let width = width_arg(&width)?;
        let title = string_arg(&title, "title")?;
        let runs: Vec<RunResult> = from_js_value(&runs, "runs")?;
        Ok(time_plot_svg(
            self.prepared(),
            &runs,
            kind == ControllerKind::Tightened,
            width,
            &title,
        )
        .map_err(plot)?)
    }

    /// The control steps of one run with the robustness of every named definition.
    ///
    /// # Errors
    /// Throws `{ kind: "json" }` for a malformed run.
    #[wasm_bindgen(js_name = runDetails, unchecked_return_type = "StepDetail[]")]
    pub fn run_details(
        &self,
        #[wasm_bindgen(unchecked_param_type = "RunResult")] run: JsValue,
    ) -> Result<JsValue, JsValue> {
        let run: RunResult = from_js_value(&run, "run")?;
        let p = self.prepared();
        let defs: Vec<(String, Vec<Option<f64>>)> = p
            .spec
            .definitions
            .iter()
            .map(|d| {
                (
                    d.name.clone(),
                    robustness_over_time(p, &run, &d.formula.nnf()),
                )
            })
            .collect();
        let dt = p.scenario.control_period;
        let rows: Vec<StepDetail> = run
            .steps
            .iter()
            .map(|s| StepDetail {
                t: s.t,
                time_s: s.t as f64 * dt,
                status: s.status,
                fallback: s.fallback,
                nodes: s.nodes,
                solve_ms: s.solve_ms,
                reused: s.reused,
                input: s.input.clone(),
                robustness: defs
                    .iter()
                    .map(|(n, v)| (n.clone(), v.get(s.t).copied().flatten()))
                    .collect(),
            })
            .collect();
        to_js(&rows)
    }

    /// One point of a δ sweep from runs of this scenario (the scenario of that δ):
    /// exactly what `riskstl sweep` computes for it.
    ///
    /// # Errors
    /// Throws `{ kind: "sim" }` when `definition` is not risk-bounded or the runs do not
    /// belong to this scenario, `{ kind: "input" }` for bad arguments.
    #[wasm_bindgen(js_name = sweepPoint, unchecked_return_type = "SweepPoint")]
    pub fn sweep_point(
        &self,
        #[wasm_bindgen(unchecked_param_type = "ControllerKind")] kind: JsValue,
        #[wasm_bindgen(unchecked_param_type = "string")] definition: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number | null")] delta: JsValue,
        #[wasm_bindgen(unchecked_param_type = "RunResult[]")] runs: JsValue,
    ) -> Result<JsValue, JsValue> {
        let kind = kind_arg(&kind)?;
        let definition = string_arg(&definition, "definition")?;
        let delta = match delta.as_f64() {
            Some(d) if d.is_finite() => Some(d),
            None if delta.is_null() || delta.is_undefined() => None,
            _ => {
                return Err(FacadeError::new("input", "delta must be a number or null")
                    .with_field("delta")
                    .into())
            }
        };
        let runs: Vec<RunResult> = from_js_value(&runs, "runs")?;
        let point = sweep_point(&self.prepared().problem, kind, &definition, delta, &runs)
            .map_err(|e| FacadeError::new("sim", e.to_string()))?;
        to_js(&point)
    }
}

/// The δ sweep figure (as the CLI's sweep.svg), `width` pixels wide.
///
/// # Errors
/// Throws `{ kind: "plot" }` without a DOM, `{ kind: "json" }` for a malformed sweep.
#[wasm_bindgen(js_name = sweepSvg)]
pub fn sweep_figure(
    #[wasm_bindgen(unchecked_param_type = "Sweep")] sweep: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] width: JsValue,
) -> Result<String, JsValue> {
    need_dom()?;
    let width = width_arg(&width)?;
    let sweep: Sweep = from_js(&sweep, "sweep")?;
    Ok(sweep_svg(&sweep, width).map_err(plot)?)
}

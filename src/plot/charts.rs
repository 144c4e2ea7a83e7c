//! Further figures: the histogram of the formula's robustness over runs, the robustness
//! of a named state formula over time, and the risk margins of Lemma 1 over the
//! prediction horizon.

use super::PlotError;
use crate::risk::MarginEntry;
use crate::scenario::Prepared;
use crate::sim::{ExperimentResults, RunResult};
use crate::stl::{robustness, Trace};
use plotters::prelude::*;

const BLUE_: RGBColor = RGBColor(31, 119, 180);
const ORANGE_: RGBColor = RGBColor(255, 127, 14);

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

fn finite_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

/// Counts of `values` in `bins` equal bins over `range`.
pub fn histogram(values: &[f64], range: (f64, f64), bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins.max(1)];
    let width = (range.1 - range.0) / counts.len() as f64;
    for &v in values.iter().filter(|v| v.is_finite()) {
        let k = ((v - range.0) / width).floor();
        if k >= 0.0 && (k as usize) < counts.len() {
            counts[k as usize] += 1;
        }
    }
    counts
}

/// Histogram of the formula's robustness over runs: nominal blue, tightened orange.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn robustness_histogram_svg(results: &ExperimentResults) -> Result<String, PlotError> {
    let sets = [
        ("nominal", &results.nominal_runs, BLUE_),
        ("tightened", &results.tightened_runs, ORANGE_),
    ];
    let values: Vec<Vec<f64>> = sets
        .iter()
        .map(|(_, runs, _)| runs.iter().map(|r| r.robustness).collect())
        .collect();
    let range = finite_range(values.iter().flatten().copied());
    let bins = 20;
    let counts: Vec<Vec<usize>> = values.iter().map(|v| histogram(v, range, bins)).collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64;
    let width = (range.1 - range.0) / bins as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Robustness over runs", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(range.0..range.1, 0.0..top * 1.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("robustness")
            .y_desc("runs")
            .draw()
            .map_err(err)?;
        for ((name, _, color), c) in sets.iter().zip(&counts) {
            let bars = c.iter().enumerate().filter(|(_, &k)| k > 0).map(|(i, &k)| {
                let x0 = range.0 + i as f64 * width;
                Rectangle::new(
                    [(x0, 0.0), (x0 + width, k as f64)],
                    color.mix(0.45).filled(),
                )
            });
            chart
                .draw_series(bars)
                .map_err(err)?
                .label(*name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled())
                });
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Robustness of the named definition at every control step of each run (the definition
/// should be a state formula, e.g. `avoid1`; a temporal one is drawn where defined).
///
/// # Errors
/// [`PlotError`] for an unknown name or if drawing fails.
pub fn definition_robustness_svg(
    p: &Prepared,
    runs: &[RunResult],
    name: &str,
) -> Result<String, PlotError> {
    let def = p
        .spec
        .definitions
        .iter()
        .find(|d| d.name == name)
        .ok_or_else(|| PlotError(format!("no definition named '{name}'")))?;
    let f = def.formula.nnf();
    let series: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| {
            // states that are not a trace (not finite) have no robustness to draw
            let Ok(trace) = Trace::from_rows(p.problem.system.variables().to_vec(), &r.states)
            else {
                return Vec::new();
            };
            (0..r.states.len())
                .filter_map(|t| {
                    let v = robustness(&f, &trace, t).ok()?;
                    v.is_finite()
                        .then_some((t as f64 * p.scenario.control_period, v))
                })
                .collect()
        })
        .collect();
    let xr = (0.0, p.problem.mpc.steps as f64 * p.scenario.control_period);
    let yr = finite_range(series.iter().flatten().map(|v| v.1).chain([0.0]));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("Robustness of {name}"), ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("t [s]")
            .y_desc("robustness")
            .draw()
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(xr.0, 0.0), (xr.1, 0.0)],
                BLACK,
            )))
            .map_err(err)?;
        for s in series {
            chart
                .draw_series(LineSeries::new(s, BLUE_.mix(0.5)))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Risk margins over absolute time, one line per predicate text (e.g. the margins that
/// `risk::tighten` returns for control step `t0`).
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn margins_svg(p: &Prepared, margins: &[MarginEntry]) -> Result<String, PlotError> {
    let mut names: Vec<&str> = Vec::new();
    for m in margins {
        if !names.contains(&m.predicate.as_str()) {
            names.push(&m.predicate);
        }
    }
    let dt = p.scenario.control_period;
    let xr = (0.0, (p.problem.mpc.steps as f64 * dt).max(dt));
    let yr = finite_range(margins.iter().map(|m| m.margin).chain([0.0]));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("Risk margins (Lemma 1)", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("t [s]")
            .y_desc("margin")
            .draw()
            .map_err(err)?;
        for (k, name) in names.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = margins
                .iter()
                .filter(|m| m.predicate == *name)
                .map(|m| (m.step as f64 * dt, m.margin))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let color = Palette99::pick(k).to_rgba();
            chart
                .draw_series(LineSeries::new(pts, color))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Linear-interpolated quantile `q` of `values` (sorted here; NaN dropped).
pub fn quantile_of(values: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return None;
    }
    let h = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    if v[lo] == v[hi] {
        return Some(v[lo]);
    }
    Some(v[lo] + (h - lo as f64) * (v[hi] - v[lo]))
}

/// The robustness over time of one risk-bounded definition across runs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TimeSeries {
    /// The definition.
    pub name: String,
    /// Its δ.
    pub delta: f64,
    /// Time of each control step, seconds.
    pub t: Vec<f64>,
    /// Median robustness over runs at each step (null where undefined).
    pub median: Vec<Option<f64>>,
    /// δ-quantile at each step.
    pub lower: Vec<Option<f64>>,
    /// (1 − δ)-quantile at each step.
    pub upper: Vec<Option<f64>>,
    /// The Lemma 1 margin of the definition's predicates (the largest) at each prediction
    /// step of the plan made at step 0 (empty for the nominal controller).
    pub margin: Vec<f64>,
}

/// Robustness of `formula` at every control step of `run` (None where undefined).
pub fn robustness_over_time(
    p: &Prepared,
    run: &RunResult,
    formula: &crate::stl::Formula,
) -> Vec<Option<f64>> {
    let Ok(trace) = Trace::from_rows(p.problem.system.variables().to_vec(), &run.states) else {
        // not finite: undefined at every step
        return vec![None; run.states.len()];
    };
    (0..run.states.len())
        .map(|t| robustness(formula, &trace, t).ok().filter(|v| !v.is_nan()))
        .collect()
}

/// The time series of every risk-bounded definition (the checks of the results) over
/// `runs`; with `margins` the Lemma 1 margins of the tightened controller's first plan.
pub fn time_series(p: &Prepared, runs: &[RunResult], margins: bool) -> Vec<TimeSeries> {
    let dt = p.scenario.control_period;
    let tightened = if margins {
        p.problem.mpc.tightened(0).ok().flatten()
    } else {
        None
    };
    let mut out = Vec::new();
    for check in &p.problem.checks {
        let Some(def) = p.spec.definitions.iter().find(|d| d.name == check.name) else {
            continue;
        };
        let f = def.formula.nnf();
        let per_run: Vec<Vec<Option<f64>>> = runs
            .iter()
            .map(|r| robustness_over_time(p, r, &f))
            .collect();
        let steps = per_run.iter().map(Vec::len).max().unwrap_or(0);
        let at = |t: usize| -> Vec<f64> {
            per_run
                .iter()
                .filter_map(|v| v.get(t).copied().flatten())
                .collect()
        };
        let q = |t: usize, q: f64| quantile_of(&at(t), q);
        let margin = tightened
            .as_ref()
            .map(|tf| {
                let preds: Vec<_> = tf
                    .formula
                    .predicates()
                    .into_iter()
                    .filter(|(pr, _)| pr.origin.as_deref() == Some(check.name.as_str()))
                    .map(|(pr, _)| pr.clone())
                    .collect();
                (0..steps)
                    .map(|t| {
                        preds
                            .iter()
                            .map(|pr| pr.margin_at(t))
                            .fold(f64::NEG_INFINITY, f64::max)
                    })
                    .filter(|m| m.is_finite())
                    .collect()
            })
            .unwrap_or_default();
        out.push(TimeSeries {
            name: check.name.clone(),
            delta: check.delta,
            t: (0..steps).map(|t| t as f64 * dt).collect(),
            median: (0..steps).map(|t| q(t, 0.5)).collect(),
            lower: (0..steps).map(|t| q(t, check.delta)).collect(),
            upper: (0..steps).map(|t| q(t, 1.0 - check.delta)).collect(),
            margin,
        });
    }
    out
}

/// Height of one time-plot panel.
const TIME_PANEL_H: u32 = 270;

/// The time plot: one panel per risk-bounded definition, stacked, `width` pixels wide:
/// the median robustness over `runs`, the band between the δ- and (1 − δ)-quantiles, the
/// zero line and (with `margins`, for the tightened controller) the Lemma 1 margin of the
/// definition's predicates at each prediction step. With one run its robustness is drawn
/// instead of the band.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn time_plot_svg(
    p: &Prepared,
    runs: &[RunResult],
    margins: bool,
    width: u32,
    title: &str,
) -> Result<String, PlotError> {
    let series = time_series(p, runs, margins);
    let width = width.clamp(240, 2000);
    let n = series.len().max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, TIME_PANEL_H * n as u32 + 30))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (head, body) = root.split_vertically(30);
        head.draw_text(
            title,
            &TextStyle::from(("sans-serif", 20).into_font()).color(&BLACK),
            (10, 6),
        )
        .map_err(err)?;
        if series.is_empty() {
            body.draw_text(
                "no risk-bounded definition to plot",
                &TextStyle::from(("sans-serif", 16).into_font()).color(&BLACK),
                (10, 10),
            )
            .map_err(err)?;
        }
        let areas = body.split_evenly((n, 1));
        for (area, s) in areas.iter().zip(&series) {
            let xr = (0.0, s.t.last().copied().unwrap_or(1.0).max(1e-9));
            let ys = s
                .lower
                .iter()
                .chain(&s.upper)
                .chain(&s.median)
                .filter_map(|v| *v)
                .chain(s.margin.iter().copied())
                .chain([0.0]);
            let yr = finite_range(ys);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{} (δ = {}): robustness over time", s.name, s.delta),
                    ("sans-serif", 17),
                )
                .margin(8)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(6)
                .y_labels(5)
                .label_style(("sans-serif", super::experiment::TICK_FONT))
                .axis_desc_style(("sans-serif", 16))
                .x_desc("t [s]")
                .y_desc("robustness")
                .draw()
                .map_err(err)?;
            let pts = |v: &[Option<f64>]| -> Vec<(f64, f64)> {
                s.t.iter()
                    .zip(v)
                    .filter_map(|(t, y)| y.map(|y| (*t, y)))
                    .collect()
            };
            if runs.len() > 1 {
                let mut band = pts(&s.lower);
                let mut up = pts(&s.upper);
                up.reverse();
                band.extend(up);
                chart
                    .draw_series(std::iter::once(Polygon::new(band, BLUE_.mix(0.2).filled())))
                    .map_err(err)?
                    .label(format!("{}–{} quantile band", s.delta, 1.0 - s.delta))
                    .legend(|(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 16, y + 5)], BLUE_.mix(0.2).filled())
                    });
            }
            chart
                .draw_series(LineSeries::new(pts(&s.median), BLUE_.stroke_width(2)))
                .map_err(err)?
                .label(if runs.len() > 1 { "median" } else { "this run" })
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], BLUE_.stroke_width(2))
                });
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(xr.0, 0.0), (xr.1, 0.0)],
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?
                .label("zero")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
            if !s.margin.is_empty() {
                let m: Vec<(f64, f64)> =
                    s.t.iter().copied().zip(s.margin.iter().copied()).collect();
                chart
                    .draw_series(DashedLineSeries::new(m, 5, 4, ORANGE_.stroke_width(2)))
                    .map_err(err)?
                    .label("Lemma 1 margin (plan of step 0)")
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], ORANGE_.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 16))
                .border_style(BLACK.mix(0.3))
                .background_style(WHITE.mix(0.85))
                .draw()
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

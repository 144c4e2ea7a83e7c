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
            let trace = Trace {
                variables: p.problem.system.variables.clone(),
                data: r.states.iter().flatten().copied().collect(),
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

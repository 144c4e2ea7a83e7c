//! The paper's Fig. 1: closed-loop trajectories of both controller types side by side.

use super::regions::{regions, Region, RegionKind};
use super::PlotError;
use crate::scenario::Prepared;
use crate::sim::{ExperimentResults, RunResult};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Agent colours: blue, orange, then further distinct colours.
const PALETTE: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];
const OBSTACLE: RGBColor = RGBColor(214, 39, 40);
const GOAL: RGBColor = RGBColor(44, 160, 44);

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// The plotted window: all positions and finite region sides, padded by 10%.
fn window(p: &Prepared, runs: &[&RunResult], boxes: &[Region]) -> ((f64, f64), (f64, f64)) {
    let (mut x, mut y) = (
        (f64::INFINITY, f64::NEG_INFINITY),
        (f64::INFINITY, f64::NEG_INFINITY),
    );
    let add = |r: &mut (f64, f64), v: f64| {
        if v.is_finite() {
            r.0 = r.0.min(v);
            r.1 = r.1.max(v);
        }
    };
    for run in runs {
        for s in &run.fine_states {
            for pos in &p.positions {
                add(&mut x, s.get(pos[0]).copied().unwrap_or(f64::NAN));
                add(&mut y, s.get(pos[1]).copied().unwrap_or(f64::NAN));
            }
        }
    }
    for pos in &p.positions {
        add(
            &mut x,
            p.problem.x0.get(pos[0]).copied().unwrap_or(f64::NAN),
        );
        add(
            &mut y,
            p.problem.x0.get(pos[1]).copied().unwrap_or(f64::NAN),
        );
    }
    for b in boxes {
        [b.x.0, b.x.1].into_iter().for_each(|v| add(&mut x, v));
        [b.y.0, b.y.1].into_iter().for_each(|v| add(&mut y, v));
    }
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            return (-1.0, 1.0);
        }
        let d = ((r.1 - r.0) * 0.1).max(0.25);
        (r.0 - d, r.1 + d)
    };
    (pad(x), pad(y))
}

fn draw_regions(
    chart: &mut Chart<'_, '_>,
    boxes: &[Region],
    w: &((f64, f64), (f64, f64)),
) -> Result<(), PlotError> {
    for b in boxes {
        let clip = |v: (f64, f64), r: (f64, f64)| (v.0.max(r.0), v.1.min(r.1));
        let (x, y) = (clip(b.x, w.0), clip(b.y, w.1));
        let color = match b.kind {
            RegionKind::Obstacle => OBSTACLE,
            RegionKind::Goal => GOAL,
        };
        let corners = [(x.0, y.0), (x.1, y.1)];
        chart
            .draw_series(std::iter::once(Rectangle::new(
                corners,
                color.mix(0.15).filled(),
            )))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                corners,
                color.stroke_width(2),
            )))
            .map_err(err)?;
        if b.kind == RegionKind::Obstacle {
            let diagonals = [vec![(x.0, y.0), (x.1, y.1)], vec![(x.0, y.1), (x.1, y.0)]];
            chart
                .draw_series(
                    diagonals
                        .into_iter()
                        .map(|d| PathElement::new(d, color.stroke_width(2))),
                )
                .map_err(err)?;
        }
    }
    Ok(())
}

fn draw_runs(
    chart: &mut Chart<'_, '_>,
    p: &Prepared,
    runs: &[&RunResult],
) -> Result<(), PlotError> {
    for run in runs {
        for (a, pos) in p.positions.iter().enumerate() {
            let pts: Vec<(f64, f64)> = run
                .fine_states
                .iter()
                .filter_map(|s| Some((*s.get(pos[0])?, *s.get(pos[1])?)))
                .collect();
            let color = PALETTE[a % PALETTE.len()];
            if a == 1 {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts,
                        5,
                        4,
                        color.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, color.mix(0.6).stroke_width(1)))
                    .map_err(err)?;
            }
        }
    }
    // start positions
    for (a, pos) in p.positions.iter().enumerate() {
        if let (Some(&x), Some(&y)) = (p.problem.x0.get(pos[0]), p.problem.x0.get(pos[1])) {
            let color = PALETTE[a % PALETTE.len()];
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, y),
                    7,
                    color.stroke_width(2),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// One panel per `(title, runs)` side by side, sharing the same window.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn trajectories_svg(
    p: &Prepared,
    panels: &[(&str, &[RunResult])],
) -> Result<String, PlotError> {
    let boxes = regions(p);
    let all: Vec<&RunResult> = panels.iter().flat_map(|(_, r)| r.iter()).collect();
    // Plot area of one panel in pixels: 560 x 520 less margins, labels and the caption.
    let w = equal_aspect(
        window(p, &all, &boxes),
        560.0 - 24.0 - 50.0,
        520.0 - 24.0 - 40.0 - 30.0,
    );
    let mut svg = String::new();
    {
        let width = 560 * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (width, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (area, (title, runs)) in areas.iter().zip(panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(*title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(w.0 .0..w.0 .1, w.1 .0..w.1 .1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x [m]")
                .y_desc("y [m]")
                .draw()
                .map_err(err)?;
            draw_regions(&mut chart, &boxes, &w)?;
            let runs: Vec<&RunResult> = runs.iter().collect();
            draw_runs(&mut chart, p, &runs)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The paper's Fig. 1: nominal (Type 1) runs left, risk-tightened (Type 2) runs right;
/// agent 1 solid blue, agent 2 dashed orange, start positions circled, obstacles red
/// with a cross, goals green.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn experiment_svg(p: &Prepared, results: &ExperimentResults) -> Result<String, PlotError> {
    let left = format!(
        "Type 1 (nominal): {}/{} satisfied",
        results.nominal.satisfied, results.nominal.runs
    );
    let right = format!(
        "Type 2 (risk-tightened): {}/{} satisfied",
        results.tightened.satisfied, results.tightened.runs
    );
    trajectories_svg(
        p,
        &[
            (left.as_str(), results.nominal_runs.as_slice()),
            (right.as_str(), results.tightened_runs.as_slice()),
        ],
    )
}

/// Widen the shorter side of the window `((x0, x1), (y0, y1))` about its centre so that one
/// metre is as long on both axes of a `px_w` × `px_h` plot area (squares stay square).
fn equal_aspect(w: ((f64, f64), (f64, f64)), px_w: f64, px_h: f64) -> ((f64, f64), (f64, f64)) {
    let ((x0, x1), (y0, y1)) = w;
    let (dx, dy) = (x1 - x0, y1 - y0);
    if !(dx > 0.0 && dy > 0.0 && px_w > 0.0 && px_h > 0.0) {
        return w;
    }
    let scale = (dx / px_w).max(dy / px_h); // metres per pixel
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hx, hy) = (scale * px_w / 2.0, scale * px_h / 2.0);
    ((cx - hx, cx + hx), (cy - hy, cy + hy))
}

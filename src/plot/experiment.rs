//! The paper's Fig. 1: closed-loop trajectories of both controller types side by side.
//!
//! One drawing routine ([`draw_panel`]) makes every trajectory panel: the CLI's
//! `figure.svg` puts the panels side by side in one SVG ([`trajectories_svg`]), the
//! playground asks for each panel at the pixel width it shows it at ([`panel_svg`]) and
//! stacks them on narrow screens. Each panel has
//! - axes on the **workspace**: the box of the regions, the start positions and the bulk
//!   (1%–99% quantiles) of the trajectory points, plus a 10% margin ([`workspace`]);
//!   runs that leave it are clipped at the frame and counted in a note under the panel;
//! - satisfying runs in blue, runs violating φ in a warm red drawn on top, a triangle at
//!   the end of each run that used a fallback, a start circle per agent and an end dot per
//!   run and agent; agent 1 solid, agent 2 dashed, agent 3 dotted;
//! - a legend under the plot naming the agents, the markers and each region by the `let`
//!   definitions it comes from.

use super::regions::{regions, Region, RegionKind};
use super::PlotError;
use crate::scenario::Prepared;
use crate::sim::{ExperimentResults, RunResult};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde::Serialize;

/// Runs that satisfy φ.
pub const SATISFYING: RGBColor = RGBColor(31, 119, 180);
/// Runs that violate φ (drawn on top).
pub const VIOLATING: RGBColor = RGBColor(230, 85, 13);
/// The run picked in the inspector.
pub const HIGHLIGHT: RGBColor = RGBColor(0, 0, 0);
/// Obstacle regions.
pub const OBSTACLE: RGBColor = RGBColor(214, 39, 40);
/// Goal regions.
pub const GOAL: RGBColor = RGBColor(44, 160, 44);
/// Fallback markers.
pub const FALLBACK: RGBColor = RGBColor(117, 62, 168);
/// Font sizes as plotters takes them: it writes `size / 1.24` pixels into the SVG, so 16
/// gives 12.9 px text (the page shows panels at their own pixel size, unscaled).
pub const TICK_FONT: u32 = 16;
const AXIS_FONT: u32 = 17;
const CAPTION_FONT: u32 = 20;
const LEGEND_FONT: u32 = 16;
const MARGIN: u32 = 10;
const X_LABELS: u32 = 44;
const Y_LABELS: u32 = 56;
const CAPTION_H: u32 = CAPTION_FONT + 8;
const LEGEND_ROW: u32 = 22;

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
type Window = ((f64, f64), (f64, f64));

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

/// One trajectory panel to draw.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    /// Its caption.
    pub title: String,
    /// Its runs.
    pub runs: &'a [RunResult],
    /// The run index (`RunResult::run`) to draw highlighted, if any.
    pub highlight: Option<usize>,
}

/// What the page needs to know about a drawn panel: the plot frame in SVG pixels and the
/// workspace it shows (to map a click to a position), and the runs clipped at the frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PanelInfo {
    /// Left, top, right, bottom of the plotting area in SVG pixels.
    pub frame: [i32; 4],
    /// Horizontal range shown, metres.
    pub x: (f64, f64),
    /// Vertical range shown, metres.
    pub y: (f64, f64),
    /// Runs with a position outside the frame (drawn clipped).
    pub clipped: usize,
    /// Runs in the panel.
    pub runs: usize,
}

/// The positions `(x, y)` of agent `a` in the fine states of a run.
fn path(run: &RunResult, pos: [usize; 2]) -> Vec<(f64, f64)> {
    run.fine_states
        .iter()
        .filter_map(|s| Some((*s.get(pos[0])?, *s.get(pos[1])?)))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// Linear-interpolated quantile `q` of sorted values.
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = q.clamp(0.0, 1.0) * (n - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The workspace window `((x0, x1), (y0, y1))`: the box of the finite region sides, the
/// start positions and the 1%–99% quantiles of all trajectory points, widened by 10% of
/// its size (at least 0.25 m) on every side.
pub fn workspace(p: &Prepared, runs: &[&RunResult]) -> ((f64, f64), (f64, f64)) {
    let boxes = regions(p);
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for run in runs {
        for pos in &p.positions {
            for (x, y) in path(run, *pos) {
                xs.push(x);
                ys.push(y);
            }
        }
    }
    xs.sort_by(f64::total_cmp);
    ys.sort_by(f64::total_cmp);
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = x;
    let add = |r: &mut (f64, f64), v: f64| {
        if v.is_finite() {
            r.0 = r.0.min(v);
            r.1 = r.1.max(v);
        }
    };
    for q in [0.01, 0.99] {
        quantile(&xs, q).into_iter().for_each(|v| add(&mut x, v));
        quantile(&ys, q).into_iter().for_each(|v| add(&mut y, v));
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
    for b in &boxes {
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

fn inside(w: &Window, (x, y): (f64, f64)) -> bool {
    x >= w.0 .0 && x <= w.0 .1 && y >= w.1 .0 && y <= w.1 .1
}

/// The segment `a`–`b` clipped to the window (Liang–Barsky), if any of it is inside.
fn clip_segment(w: &Window, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - w.0 .0),
        (dx, w.0 .1 - a.0),
        (-dy, a.1 - w.1 .0),
        (dy, w.1 .1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// A polyline cut into the pieces inside the window.
pub fn clip_polyline(w: &((f64, f64), (f64, f64)), pts: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    if pts.len() == 1 && inside(w, pts[0]) {
        return vec![pts.to_vec()];
    }
    for s in pts.windows(2) {
        match clip_segment(w, s[0], s[1]) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

fn draw_regions<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    boxes: &[Region],
    w: &Window,
) -> Result<(), PlotError> {
    for b in boxes {
        let clip = |v: (f64, f64), r: (f64, f64)| (v.0.max(r.0), v.1.min(r.1));
        let (x, y) = (clip(b.x, w.0), clip(b.y, w.1));
        if x.0 >= x.1 || y.0 >= y.1 {
            continue;
        }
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

/// Line style of agent `a`: solid, dashed, dotted (then repeating).
fn agent_line<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    a: usize,
    pts: Vec<(f64, f64)>,
    style: ShapeStyle,
) -> Result<(), PlotError> {
    match a % 3 {
        0 => chart
            .draw_series(LineSeries::new(pts, style))
            .map(|_| ())
            .map_err(err),
        1 => chart
            .draw_series(DashedLineSeries::new(pts, 6, 4, style))
            .map(|_| ())
            .map_err(err),
        _ => chart
            .draw_series(DashedLineSeries::new(pts, 2, 3, style))
            .map(|_| ())
            .map_err(err),
    }
}

fn draw_run<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    p: &Prepared,
    w: &Window,
    run: &RunResult,
    color: RGBColor,
    alpha: f64,
    width: u32,
) -> Result<(), PlotError> {
    let style = color.mix(alpha).stroke_width(width);
    for (a, pos) in p.positions.iter().enumerate() {
        let pts = path(run, *pos);
        for piece in clip_polyline(w, &pts) {
            agent_line(chart, a, piece, style)?;
        }
        if let Some(&end) = pts.last().filter(|e| inside(w, **e)) {
            chart
                .draw_series(std::iter::once(Circle::new(
                    end,
                    2 + width as i32,
                    color.mix(alpha.max(0.7)).filled(),
                )))
                .map_err(err)?;
        }
    }
    // a run with fallbacks: a triangle at each agent's end (from the run's count, which
    // merged shards keep; their step records are not kept)
    if run.fallbacks > 0 {
        for pos in &p.positions {
            if let Some(&end) = path(run, *pos).last().filter(|e| inside(w, **e)) {
                chart
                    .draw_series(std::iter::once(TriangleMarker::new(
                        end,
                        6,
                        FALLBACK.filled(),
                    )))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

fn leaves(p: &Prepared, w: &Window, run: &RunResult) -> bool {
    p.positions
        .iter()
        .any(|pos| path(run, *pos).iter().any(|q| !inside(w, *q)))
}

/// A legend entry: its sample and its text.
enum Sample {
    Line(usize, RGBColor),
    Dot(RGBColor),
    Ring,
    Triangle,
    Region(RegionKind),
}

fn legend_entries(
    p: &Prepared,
    runs: &[RunResult],
    highlight: Option<usize>,
) -> Vec<(Sample, String)> {
    let mut out = Vec::new();
    for (a, _) in p.positions.iter().enumerate() {
        let name = p
            .scenario
            .agents
            .get(a)
            .map(|g| g.name.clone())
            .unwrap_or_else(|| (a + 1).to_string());
        out.push((
            Sample::Line(a, RGBColor(60, 60, 60)),
            format!("agent {name}"),
        ));
    }
    out.push((Sample::Line(0, SATISFYING), "satisfies φ".into()));
    out.push((Sample::Line(0, VIOLATING), "violates φ".into()));
    out.push((Sample::Ring, "start".into()));
    out.push((Sample::Dot(RGBColor(60, 60, 60)), "end".into()));
    if runs.iter().any(|r| r.fallbacks > 0) {
        out.push((Sample::Triangle, "run with fallbacks".into()));
    }
    for b in regions(p) {
        out.push((Sample::Region(b.kind), b.name.clone()));
    }
    if let Some(k) = highlight {
        out.push((Sample::Line(0, HIGHLIGHT), format!("run {k}")));
    }
    out
}

/// Estimated text width in pixels (plotters' own estimate natively).
fn text_width(s: &str, font: u32) -> i32 {
    (s.chars().count() as f64 * font as f64 * 0.5).ceil() as i32
}

/// Lays out legend entries in rows of `width` pixels: (row, x) per entry.
fn legend_layout(entries: &[(Sample, String)], width: i32) -> Vec<(i32, i32)> {
    let (mut row, mut x) = (0, MARGIN as i32);
    entries
        .iter()
        .map(|(_, text)| {
            let w = 30 + text_width(text, LEGEND_FONT) + 16;
            if x + w > width - MARGIN as i32 && x > MARGIN as i32 {
                row += 1;
                x = MARGIN as i32;
            }
            let at = (row, x);
            x += w;
            at
        })
        .collect()
}

fn legend_rows(entries: &[(Sample, String)], width: i32) -> u32 {
    legend_layout(entries, width)
        .last()
        .map_or(0, |(r, _)| *r as u32 + 1)
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(Sample, String)],
    note: Option<&str>,
) -> Result<(), PlotError> {
    let width = area.dim_in_pixel().0 as i32;
    let font = TextStyle::from(("sans-serif", LEGEND_FONT).into_font()).color(&BLACK);
    for ((sample, text), (row, x)) in entries.iter().zip(legend_layout(entries, width)) {
        let y = row * LEGEND_ROW as i32 + LEGEND_ROW as i32 / 2 + 2;
        match sample {
            Sample::Line(a, c) => {
                let pts = vec![(x, y), (x + 24, y)];
                match a % 3 {
                    0 => area.draw(&PathElement::new(pts, c.stroke_width(2))),
                    1 => area
                        .draw(&PathElement::new(
                            vec![(x, y), (x + 9, y)],
                            c.stroke_width(2),
                        ))
                        .and_then(|_| {
                            area.draw(&PathElement::new(
                                vec![(x + 14, y), (x + 24, y)],
                                c.stroke_width(2),
                            ))
                        }),
                    _ => (0..5).try_for_each(|k| {
                        area.draw(&PathElement::new(
                            vec![(x + 5 * k, y), (x + 5 * k + 2, y)],
                            c.stroke_width(2),
                        ))
                    }),
                }
                .map_err(err)?;
            }
            Sample::Dot(c) => area
                .draw(&Circle::new((x + 12, y), 4, c.filled()))
                .map_err(err)?,
            Sample::Ring => area
                .draw(&Circle::new(
                    (x + 12, y),
                    7,
                    RGBColor(60, 60, 60).stroke_width(2),
                ))
                .map_err(err)?,
            Sample::Triangle => area
                .draw(&TriangleMarker::new((x + 12, y), 5, FALLBACK.filled()))
                .map_err(err)?,
            Sample::Region(kind) => {
                let c = if *kind == RegionKind::Obstacle {
                    OBSTACLE
                } else {
                    GOAL
                };
                let r = [(x + 4, y - 7), (x + 20, y + 7)];
                area.draw(&Rectangle::new(r, c.mix(0.15).filled()))
                    .map_err(err)?;
                area.draw(&Rectangle::new(r, c.stroke_width(2)))
                    .map_err(err)?;
                if *kind == RegionKind::Obstacle {
                    area.draw(&PathElement::new(vec![r[0], r[1]], c.stroke_width(1)))
                        .map_err(err)?;
                }
            }
        }
        area.draw_text(text, &font, (x + 30, y - LEGEND_FONT as i32 / 2 - 1))
            .map_err(err)?;
    }
    if let Some(note) = note {
        let rows = legend_rows(entries, width) as i32;
        let y = rows * LEGEND_ROW as i32 + 4;
        area.draw_text(note, &font.color(&RGBColor(90, 90, 90)), (MARGIN as i32, y))
            .map_err(err)?;
    }
    Ok(())
}

/// Height in pixels of a panel `width` pixels wide: a plot area about as high as wide,
/// the legend rows and the note line.
pub fn panel_height(p: &Prepared, panel: &Panel<'_>, width: u32) -> u32 {
    let entries = legend_entries(p, panel.runs, panel.highlight);
    let plot = width.saturating_sub(2 * MARGIN + Y_LABELS).clamp(120, 900);
    CAPTION_H
        + plot
        + X_LABELS
        + 2 * MARGIN
        + legend_rows(&entries, width as i32) * LEGEND_ROW
        + LEGEND_ROW
        + 6
}

/// Draws one trajectory panel into `area` with the workspace window `w` (see
/// [`workspace`]); returns where its plotting area is and how many runs were clipped.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared,
    panel: &Panel<'_>,
    w: ((f64, f64), (f64, f64)),
) -> Result<PanelInfo, PlotError> {
    let (width, height) = area.dim_in_pixel();
    let entries = legend_entries(p, panel.runs, panel.highlight);
    let legend_h = legend_rows(&entries, width as i32) * LEGEND_ROW + LEGEND_ROW + 6;
    let (top, bottom) = area.split_vertically(height.saturating_sub(legend_h).max(60));
    let chart_h = height.saturating_sub(legend_h);
    let w = equal_aspect(
        w,
        width.saturating_sub(2 * MARGIN + Y_LABELS) as f64,
        chart_h.saturating_sub(2 * MARGIN + X_LABELS + CAPTION_H) as f64,
    );
    let mut chart = ChartBuilder::on(&top)
        .caption(&panel.title, ("sans-serif", CAPTION_FONT))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(w.0 .0..w.0 .1, w.1 .0..w.1 .1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(6)
        .y_labels(6)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", AXIS_FONT))
        .x_desc("x [m]")
        .y_desc("y [m]")
        .draw()
        .map_err(err)?;
    draw_regions(&mut chart, &regions(p), &w)?;
    let (good, bad): (Vec<&RunResult>, Vec<&RunResult>) =
        panel.runs.iter().partition(|r| r.satisfied);
    for run in &good {
        draw_run(&mut chart, p, &w, run, SATISFYING, 0.45, 1)?;
    }
    for run in &bad {
        draw_run(&mut chart, p, &w, run, VIOLATING, 0.85, 1)?;
    }
    if let Some(run) = panel
        .highlight
        .and_then(|k| panel.runs.iter().find(|r| r.run == k))
    {
        draw_run(&mut chart, p, &w, run, HIGHLIGHT, 1.0, 3)?;
    }
    for (a, pos) in p.positions.iter().enumerate() {
        if let (Some(&x), Some(&y)) = (p.problem.x0.get(pos[0]), p.problem.x0.get(pos[1])) {
            let _ = a;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, y),
                    7,
                    RGBColor(60, 60, 60).stroke_width(2),
                )))
                .map_err(err)?;
        }
    }
    let (px, py) = chart.plotting_area().get_pixel_range();
    let clipped = panel.runs.iter().filter(|r| leaves(p, &w, r)).count();
    let note = (clipped > 0).then(|| {
        format!(
            "{clipped} of {} runs leave the frame (clipped at the border)",
            panel.runs.len()
        )
    });
    draw_legend(&bottom, &entries, note.as_deref())?;
    Ok(PanelInfo {
        frame: [px.start, py.start, px.end, py.end],
        x: w.0,
        y: w.1,
        clipped,
        runs: panel.runs.len(),
    })
}

/// One panel as its own SVG, `width` pixels wide (the page: one SVG per panel, laid out
/// side by side or stacked), in the window `w` shared by the panels of a figure.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn panel_svg(
    p: &Prepared,
    panel: &Panel<'_>,
    w: ((f64, f64), (f64, f64)),
    width: u32,
) -> Result<(String, PanelInfo), PlotError> {
    let width = width.clamp(240, 2000);
    let height = panel_height(p, panel, width);
    let mut svg = String::new();
    let info = {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let info = draw_panel(&root, p, panel, w)?;
        root.present().map_err(err)?;
        info
    };
    Ok((svg, info))
}

/// One panel per `(title, runs)` side by side (560 pixels each), sharing the same window.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn trajectories_svg(
    p: &Prepared,
    panels: &[(&str, &[RunResult])],
) -> Result<String, PlotError> {
    let all: Vec<&RunResult> = panels.iter().flat_map(|(_, r)| r.iter()).collect();
    let w = workspace(p, &all);
    let panels: Vec<Panel<'_>> = panels
        .iter()
        .map(|(title, runs)| Panel {
            title: title.to_string(),
            runs,
            highlight: None,
        })
        .collect();
    let pw = 560;
    let height = panels
        .iter()
        .map(|q| panel_height(p, q, pw))
        .max()
        .unwrap_or(520);
    let mut svg = String::new();
    {
        let n = panels.len().max(1);
        let root = SVGBackend::with_string(&mut svg, (pw * n as u32, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((1, n));
        for (area, panel) in areas.iter().zip(&panels) {
            draw_panel(area, p, panel, w)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The panel titles of an experiment: "Type 1 (nominal): k/N satisfied" and the same for
/// Type 2.
pub fn experiment_titles(results: &ExperimentResults) -> [String; 2] {
    [
        format!(
            "Type 1 (nominal): {}/{} satisfied",
            results.nominal.satisfied, results.nominal.runs
        ),
        format!(
            "Type 2 (risk-tightened): {}/{} satisfied",
            results.tightened.satisfied, results.tightened.runs
        ),
    ]
}

/// The paper's Fig. 1: nominal (Type 1) runs left, risk-tightened (Type 2) runs right.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn experiment_svg(p: &Prepared, results: &ExperimentResults) -> Result<String, PlotError> {
    let [left, right] = experiment_titles(results);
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
fn equal_aspect(w: Window, px_w: f64, px_h: f64) -> Window {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_by_hand() {
        let w = ((0.0, 1.0), (0.0, 1.0));
        // crosses the right side at x = 1, y = 0.5
        let pieces = clip_polyline(&w, &[(0.5, 0.5), (1.5, 0.5), (1.5, 0.8), (0.5, 0.8)]);
        assert_eq!(
            pieces,
            vec![vec![(0.5, 0.5), (1.0, 0.5)], vec![(1.0, 0.8), (0.5, 0.8)]]
        );
        assert!(clip_polyline(&w, &[(2.0, 2.0), (3.0, 3.0)]).is_empty());
    }

    #[test]
    fn quantiles_by_hand() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.0));
        assert_eq!(quantile(&v, 0.1), Some(0.4));
        assert_eq!(quantile(&[], 0.5), None);
    }
}

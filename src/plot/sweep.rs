//! The δ sweep figure: four panels against δ — the definition's empirical violation rate
//! with 95% Wilson intervals and the line rate = δ, the satisfaction rate of φ (with its
//! intervals), the mean closed-loop cost and the fallback steps. The nominal controller's
//! value is a dashed horizontal line in each panel. Two columns, or one below 640 pixels.

use super::PlotError;
use crate::sim::{Sweep, SweepPoint};
use plotters::prelude::*;

const TIGHT: RGBColor = RGBColor(230, 85, 13);
const NOMINAL: RGBColor = RGBColor(31, 119, 180);
const PANEL_H: u32 = 300;

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

type Metric = (
    String,
    fn(&SweepPoint) -> f64,
    Option<fn(&SweepPoint) -> [f64; 2]>,
);

/// The sweep figure, `width` pixels wide.
///
/// # Errors
/// [`PlotError`] if drawing fails.
pub fn sweep_svg(sweep: &Sweep, width: u32) -> Result<String, PlotError> {
    let width = width.clamp(300, 2400);
    let cols = if width < 640 { 1 } else { 2 };
    let rows = 4 / cols;
    let metrics: [Metric; 4] = [
        (
            format!("violation rate of {}", sweep.definition),
            |p| p.violation_rate,
            Some(|p| p.violation_ci),
        ),
        (
            "φ satisfied (rate)".into(),
            |p| p.satisfied_rate,
            Some(|p| p.satisfied_ci),
        ),
        ("mean closed-loop cost".into(), |p| p.mean_cost, None),
        ("fallback steps".into(), |p| p.fallbacks as f64, None),
    ];
    let dmax = sweep
        .points
        .iter()
        .filter_map(|p| p.delta)
        .fold(0.0_f64, f64::max)
        .max(1e-3)
        * 1.08;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, PANEL_H * rows as u32 + 34))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (head, body) = root.split_vertically(34);
        head.draw_text(
            &format!(
                "δ sweep of {} ({} runs per point, seed {}; nominal dashed)",
                sweep.definition, sweep.runs, sweep.seed
            ),
            &TextStyle::from(("sans-serif", 19).into_font()).color(&BLACK),
            (10, 8),
        )
        .map_err(err)?;
        let areas = body.split_evenly((rows, cols));
        for (k, (area, (label, value, ci))) in areas.iter().zip(metrics.iter()).enumerate() {
            let mut lo: f64 = 0.0;
            let mut hi: f64 = value(&sweep.nominal);
            for p in &sweep.points {
                hi = hi.max(value(p));
                lo = lo.min(value(p));
                if let Some(ci) = ci {
                    hi = hi.max(ci(p)[1]);
                }
            }
            if k == 0 {
                hi = hi.max(dmax);
            }
            if k <= 1 {
                hi = hi.clamp(0.05, 1.0);
            }
            let hi = if hi > lo {
                hi + (hi - lo) * 0.08
            } else {
                lo + 1.0
            };
            let mut chart = ChartBuilder::on(area)
                .caption(label.as_str(), ("sans-serif", 17))
                .margin(10)
                .x_label_area_size(42)
                .y_label_area_size(58)
                .build_cartesian_2d(0.0..dmax, lo..hi)
                .map_err(err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(6)
                .y_labels(5)
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", 16))
                .x_desc("δ")
                .draw()
                .map_err(err)?;
            let nominal = value(&sweep.nominal);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, nominal), (dmax, nominal)],
                    6,
                    4,
                    NOMINAL.stroke_width(2),
                ))
                .map_err(err)?;
            if k == 0 {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(0.0, 0.0), (dmax, dmax)],
                        BLACK.mix(0.6).stroke_width(1),
                    )))
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        "rate = δ",
                        (dmax * 0.7, dmax * 0.7),
                        ("sans-serif", 16).into_font(),
                    )))
                    .map_err(err)?;
            }
            let pts: Vec<(f64, f64)> = sweep
                .points
                .iter()
                .filter_map(|p| Some((p.delta?, value(p))))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), TIGHT.stroke_width(2)))
                .map_err(err)?;
            chart
                .draw_series(pts.iter().map(|&q| Circle::new(q, 4, TIGHT.filled())))
                .map_err(err)?;
            if let Some(ci) = ci {
                let cap = dmax * 0.012;
                let bars = sweep.points.iter().filter_map(|p| {
                    let d = p.delta?;
                    let c = ci(p);
                    Some([
                        vec![(d, c[0]), (d, c[1])],
                        vec![(d - cap, c[0]), (d + cap, c[0])],
                        vec![(d - cap, c[1]), (d + cap, c[1])],
                    ])
                });
                chart
                    .draw_series(
                        bars.flatten()
                            .map(|l| PathElement::new(l, TIGHT.stroke_width(1))),
                    )
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

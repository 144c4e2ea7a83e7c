//! SVG figures with plotters' SVG backend: the closed-loop trajectories of the paper's
//! Fig. 1 (Section VI) with the boxes that the affine predicates describe, the
//! robustness histogram over runs, robustness over time and the Lemma 1 margins.
//!
//! Text is measured by plotters' built-in estimate natively; in a browser it must run
//! on the main thread (plotters measures text through the DOM there).

pub mod charts;
pub mod experiment;
pub mod regions;
pub mod sweep;

pub use charts::{
    definition_robustness_svg, histogram, margins_svg, quantile_of, robustness_histogram_svg,
    robustness_over_time, time_plot_svg, time_series, TimeSeries,
};
pub use experiment::{
    draw_panel, experiment_svg, experiment_titles, panel_svg, trajectories_svg, workspace, Panel,
    PanelInfo,
};
pub use regions::{regions, Region, RegionKind};
pub use sweep::sweep_svg;

/// Drawing failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

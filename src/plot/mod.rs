//! SVG figures with plotters' SVG backend: the closed-loop trajectories of the paper's
//! Fig. 1 (Section VI) with the boxes that the affine predicates describe, the
//! robustness histogram over runs, robustness over time and the Lemma 1 margins.
//!
//! Text is measured by plotters' built-in estimate natively; in a browser it must run
//! on the main thread (plotters measures text through the DOM there).

pub mod charts;
pub mod experiment;
pub mod regions;

pub use charts::{definition_robustness_svg, histogram, margins_svg, robustness_histogram_svg};
pub use experiment::{experiment_svg, trajectories_svg};
pub use regions::{regions, Region, RegionKind};

/// Drawing failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

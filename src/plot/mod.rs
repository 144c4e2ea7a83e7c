//! SVG figures with plotters' SVG backend: the closed-loop trajectories of the paper's
//! Fig. 1 (Section VI) with the boxes that the affine predicates describe.
//!
//! Text is measured by plotters' built-in estimate natively; in a browser it must run
//! on the main thread (plotters measures text through the DOM there).

pub mod experiment;
pub mod regions;

pub use experiment::{experiment_svg, trajectories_svg};
pub use regions::{regions, Region, RegionKind};

/// Drawing failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

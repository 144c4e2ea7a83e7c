//! One error type wrapping each stage's error.
use thiserror::Error;

/// Any riskstl error.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Formula text.
    #[error(transparent)]
    Parse(#[from] crate::stl::ParseError),
    /// Trace evaluation.
    #[error(transparent)]
    Eval(#[from] crate::stl::EvalError),
    /// Reading a trace (CSV or rows).
    #[error(transparent)]
    Trace(#[from] crate::stl::TraceError),
    /// Risk layer.
    #[error(transparent)]
    Risk(#[from] crate::risk::RiskError),
    /// Systems.
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    /// MILP layer.
    #[error(transparent)]
    Milp(#[from] crate::milp::MilpError),
    /// Scenario validation (names the offending field).
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// Receding-horizon control.
    #[error(transparent)]
    Mpc(#[from] crate::mpc::MpcError),
    /// Simulation and Monte Carlo.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// Figures.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Input/output (CLI files, CSV, JSON).
    #[error("{0}")]
    Io(String),
}

/// Result alias.
pub type Result<T, E = Error> = std::result::Result<T, E>;

//! Closed-loop simulation, Monte Carlo and statistics (Section VI of the paper).
//!
//! The true system `X_{t+1} = A X_t + B u_t + W_t` (eq. dts_lin_sys) is simulated at its
//! model step with the controller's input held over each control period and `W_t` drawn
//! at every model step from a seeded sampler. Run `i` uses the seed
//! [`run_seed`]`(scenario.seed, i)` for both controller types: the nominal and the
//! tightened run `i` see the same disturbance sequence (common random numbers), so their
//! difference is the controller's. The realised trajectory at the control steps is
//! evaluated with the boolean and robustness semantics for the formula, each named
//! definition and each risk-bounded part (see [`violations`]). Aggregates: counts with
//! 95% Wilson intervals ([`wilson`]), violation frequencies against δ, and solve-time
//! median / p95 / max ([`Summary`]).
//!
//! The input is a [`ClosedLoopProblem`]: the controller's [`crate::mpc::MpcProblem`]
//! plus the true plant, the initial state, the seed and what is evaluated. The first
//! control step is identical in every run; the runner ([`MonteCarlo`], or one call of
//! [`run_monte_carlo`] / [`run_experiment`]) solves it once per controller type
//! ([`first_step`]).

pub mod aggregate;
pub mod closed_loop;
pub mod first_step;
pub mod monte_carlo;
pub mod problem;
pub mod report;
pub mod seed;
pub mod shard;
pub(crate) mod shard_file;
pub mod stats;
pub mod sweep;
pub mod sweep_shard;
pub mod violations;

pub use crate::mpc::ControllerKind;
pub use aggregate::{Aggregator, RunStats, Solve, EXACT_SOLVE_TIMES};
pub use closed_loop::{run_closed_loop, run_seed, Plant, RunResult};
pub use first_step::FIRST_STEP_NODE_FACTOR;
pub use monte_carlo::{run_monte_carlo, MonteCarlo, RunsJson, FIGURE_RUNS, MAX_RUNS};
pub use problem::{step_problem, ClosedLoopProblem};
pub use report::{
    aggregate, run_experiment, ExperimentResults, MonteCarloReport, ResultsSummary, ViolationStat,
};
pub use stats::{wilson, Summary, Z95};
pub use sweep::{
    closed_loop_cost, run_sweep, run_sweep_streaming, sweep_point, Sweep, SweepAccumulator,
    SweepPoint, SweepRunStats,
};
pub use violations::{CheckKind, RiskCheck};

/// Why a simulation, a Monte Carlo batch or an aggregation did not complete.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The progress callback asked to stop.
    #[error("cancelled after {completed} runs")]
    Cancelled {
        /// Runs finished before stopping.
        completed: usize,
    },
    /// A batch larger than [`MAX_RUNS`].
    #[error("{runs} runs exceed the limit of {limit} per batch")]
    TooManyRuns {
        /// Runs asked for.
        runs: usize,
        /// [`MAX_RUNS`].
        limit: usize,
    },
    /// The disturbance cannot be sampled.
    #[error("disturbance: {0}")]
    Disturbance(#[from] crate::system::SystemError),
    /// A vector of the wrong length.
    #[error("{what} has {found} entries, expected {expected}")]
    Dimension {
        /// Which vector.
        what: String,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// The run's states are not a trace (a state became NaN or infinite: the closed loop
    /// diverged).
    #[error("the run's states: {0}")]
    Trace(#[from] crate::stl::TraceError),
    /// A step problem could not be built.
    #[error(transparent)]
    Mpc(#[from] crate::mpc::MpcError),
    /// Writing the runs out (a sink of [`MonteCarlo::experiment_streaming`]) failed.
    #[error("cannot write the runs: {0}")]
    Output(String),
    /// A run given for aggregation does not belong to the problem or the controller.
    #[error("runs[{position}] {reason}")]
    InvalidRun {
        /// Its position in the list.
        position: usize,
        /// What is wrong.
        reason: String,
    },
}

impl SimError {
    fn dimension(what: &str, expected: usize, found: usize) -> SimError {
        SimError::Dimension {
            what: what.to_string(),
            expected,
            found,
        }
    }
}

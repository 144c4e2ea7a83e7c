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

pub mod closed_loop;
pub mod monte_carlo;
pub mod report;
pub mod stats;
pub mod violations;

pub use crate::mpc::ControllerKind;
pub use closed_loop::{run_closed_loop, run_seed, Plant, RunResult};
pub use monte_carlo::{run_monte_carlo, SimError};
pub use report::{
    aggregate, run_experiment, ExperimentResults, MonteCarloReport, ResultsSummary, ViolationStat,
};
pub use stats::{wilson, Summary, Z95};
pub use violations::{CheckKind, RiskCheck};

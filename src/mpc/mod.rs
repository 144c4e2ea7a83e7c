//! The receding-horizon controller of eq. mpc_prob (Section IV).
//!
//! At control step `t` the observed states `x_0..x_t` are fixed (the past), the whole
//! formula is encoded over its full length `0..=N`, `N = max(len φ, t + horizon)`
//! (BluSTL's closed-loop set-up), the plan `u_t..u_{N−1}` minimising
//! `Σ‖u‖₁ + goal distance` is found by branch and bound, and only `u_t` is applied.
//!
//! * **Nominal** (Type 1): the formula as written on the nominal control model.
//! * **Tightened** (Type 2): every predicate at absolute step τ > t carries the Lemma 1
//!   margin `Δ‖Σ^{1/2} Lᵀ a‖` of the (τ − t)-step prediction error of the control model
//!   (`risk::tighten` with `t0 = t`, saturated after the configured prediction time), so
//!   the deterministic plan satisfies the risk constraint of Theorem 1 / Corollary 1.
//!
//! Every predicate at a future step is backed off by [`BACK_OFF`] (1e-4) so that solver
//! tolerances never leave a planned state on the wrong side of a boundary.
//!
//! The controller's whole input is an [`MpcProblem`] (control model, formula, cost,
//! encoder, tightening and solver settings, steps); it knows nothing of scenarios or of
//! the simulated plant. Each solve is warm-started from the previous plan shifted by one
//! step (its inputs re-simulated from the observed state); a plan made elsewhere can be
//! adopted with [`MpcController::resume`] (the Monte Carlo runner in `sim` solves the
//! first step, identical in every run, once and shares it). A step without a usable plan
//! (infeasible, stopped at a limit without an incumbent, numerical trouble, or a problem
//! that cannot be built) falls back, in this order, to
//! 1. `relaxed-past`: the problem with the observed past violations of the required
//!    safety parts forgiven ([`relax_past`]: once the noise has pushed a fixed past state
//!    into the obstacle, the rest of the specification is still pursued);
//! 2. `recovery`: the step problem made always feasible ([`build_recovery_problem`]):
//!    the past forgiven as in 1, the specification replaced by maximising its robustness
//!    (negative allowed), the state box soft with its slack charged in the objective
//!    (after a velocity jump out of the box the plan brakes back into it);
//! 3. `previous-plan`: the remainder of the last feasible plan (its input for step `t`);
//! 4. `zero-input` when no plan covers `t`.
//!
//! Every fallback is counted by kind in the run's record; none aborts the run.

pub mod controller;
pub mod problem;
pub mod relax;

pub use controller::{Fallback, MpcController, Plan, StepRecord};
pub use problem::{
    build_recovery_problem, build_relaxed_problem, build_step_problem, MpcProblem, BACK_OFF,
    RECOVERY_ROBUSTNESS_WEIGHT, RECOVERY_SLACK_WEIGHT,
};
pub use relax::relax_past;

use serde::{Deserialize, Serialize};

/// Which controller: Type 1 or Type 2 of the paper's experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Deterministic MPC on the nominal model (Type 1).
    Nominal,
    /// Risk-tightened MPC (Type 2).
    Tightened,
}

impl ControllerKind {
    /// `"nominal"` or `"tightened"`.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Nominal => "nominal",
            ControllerKind::Tightened => "tightened",
        }
    }
}

/// Why a control step could not be planned, or a step problem not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MpcError {
    /// Tightening failed.
    #[error(transparent)]
    Risk(#[from] crate::risk::RiskError),
    /// Encoding or solving failed.
    #[error(transparent)]
    Milp(#[from] crate::milp::MilpError),
    /// A step outside the run.
    #[error("control step {step} is outside the run (0..{steps})")]
    StepOutOfRange {
        /// Requested step.
        step: usize,
        /// Control steps per run.
        steps: usize,
    },
}

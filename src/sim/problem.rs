//! [`ClosedLoopProblem`]: the controller's problem together with the true plant and what
//! a run is evaluated against.

use super::closed_loop::simulate;
use super::first_step::FirstStepCache;
use super::violations::RiskCheck;
use super::SimError;
use crate::milp::encode::StlMilp;
use crate::mpc::{build_step_problem, ControllerKind, MpcError, MpcProblem};
use crate::stl::Definition;
use crate::system::{Disturbance, LinearSystem};

/// A closed-loop experiment: the MPC problem, the true system it controls (at the model
/// step, `ratio` model steps per control step, the input held), the true disturbance,
/// the initial state, the seed of the runs and the parts of the formula each run
/// reports. `scenario::Scenario::prepare` builds one from a scenario file.
#[derive(Clone, Debug)]
pub struct ClosedLoopProblem {
    /// What the controller plans with (control model, formula, cost, settings).
    pub mpc: MpcProblem,
    /// The true system at the model step.
    pub system: LinearSystem,
    /// The true disturbance per model step (`None`: deterministic).
    pub disturbance: Option<Disturbance>,
    /// Model steps per control period.
    pub ratio: usize,
    /// The initial state, known to the controller.
    pub x0: Vec<f64>,
    /// Run `i` draws its disturbance from [`super::run_seed`]`(seed, i)`.
    pub seed: u64,
    /// The named temporal definitions (NNF, risk bounds applied) whose satisfaction at
    /// step 0 each run reports ([`super::RunResult::subformulas`]).
    pub subformulas: Vec<Definition>,
    /// The risk-bounded parts of the formula whose violations are counted.
    pub checks: Vec<RiskCheck>,
}

/// The MILP of control step `t` of run 0 (the closed loop of run 0 is simulated up to
/// step `t` to obtain the observed past), e.g. for `riskstl milp export`.
///
/// # Errors
/// [`MpcError::StepOutOfRange`] for `t >= len φ`, [`SimError::Disturbance`] when the
/// disturbance cannot be sampled, else what [`build_step_problem`] reports.
pub fn step_problem(
    p: &ClosedLoopProblem,
    kind: ControllerKind,
    t: usize,
) -> Result<StlMilp, SimError> {
    if t >= p.mpc.steps {
        return Err(MpcError::StepOutOfRange {
            step: t,
            steps: p.mpc.steps,
        }
        .into());
    }
    let run = simulate(p, &FirstStepCache::default(), kind, 0, t)?;
    Ok(build_step_problem(&p.mpc, kind, t, &run.states)?)
}

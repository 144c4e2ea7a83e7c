//! [`MpcController`]: one solve per control step, warm start, fallback.
//!
//! Each solve starts from the previous plan shifted by one step (the warm start) and
//! from what the previous solve learned (its [`BranchingMemory`]: the pseudo-costs,
//! which rank the branching candidates, and the root basis, which starts the root
//! relaxation; `src/milp/bnb.rs`, "Branching memory").

use super::problem::{
    build_recovery_problem, build_relaxed_problem, build_step_problem, MpcProblem,
};
use super::ControllerKind;
use crate::milp::encode::StlMilp;
use crate::milp::{BnbSettings, BranchAndBound, BranchingMemory, SolveStatus};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Rows of states or inputs, one per step.
type States = Vec<Vec<f64>>;

/// A plan made at step `t0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The step it was made at.
    pub t0: usize,
    /// Planned states of absolute steps `0..=end` (the past as observed).
    pub states: Vec<Vec<f64>>,
    /// Planned inputs of steps `t0..end`.
    pub inputs: Vec<Vec<f64>>,
}

/// What a step used when the step's problem had no usable solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fallback {
    /// A plan of the problem with the observed past violations forgiven.
    RelaxedPast,
    /// A plan of the recovery problem: robustness maximised (negative allowed), the
    /// state box soft (see [`build_recovery_problem`]).
    Recovery,
    /// The input of the last feasible plan for this step.
    PreviousPlan,
    /// Zero input (no plan covers this step).
    ZeroInput,
}

impl Fallback {
    /// The name used in JSON and tables (`"relaxed-past"`, `"recovery"`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Fallback::RelaxedPast => "relaxed-past",
            Fallback::Recovery => "recovery",
            Fallback::PreviousPlan => "previous-plan",
            Fallback::ZeroInput => "zero-input",
        }
    }
}

/// The record of one control step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Control step.
    pub t: usize,
    /// How the (first) solve ended (`None`: the problem could not be built or solved).
    pub status: Option<SolveStatus>,
    /// The error, when the problem could not be built or solved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The fallback used, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<Fallback>,
    /// Solver wall time in milliseconds (0 when no solve ran).
    pub solve_ms: f64,
    /// Branch-and-bound nodes.
    pub nodes: usize,
    /// Whether a warm start was offered to the solver.
    pub warm_start: bool,
    /// The outcome was reused from the identical first step of another run (no solve;
    /// not counted in the solve statistics).
    #[serde(default)]
    pub reused: bool,
    /// The applied input.
    pub input: Vec<f64>,
}

/// A solve that gave no plan.
struct Failure {
    status: Option<SolveStatus>,
    error: Option<String>,
    solve_ms: f64,
    nodes: usize,
    warm_start: bool,
}

impl Failure {
    /// Both attempts' effort, the first attempt's status.
    fn merge(self, second: Failure) -> Failure {
        Failure {
            status: self.status,
            error: self.error.or(second.error),
            solve_ms: self.solve_ms + second.solve_ms,
            nodes: self.nodes + second.nodes,
            warm_start: self.warm_start,
        }
    }
}

enum Attempt {
    Planned(StepRecord),
    Failed(Failure),
}

impl Attempt {
    fn failed(status: Option<SolveStatus>, error: Option<String>) -> Attempt {
        Attempt::Failed(Failure {
            status,
            error,
            solve_ms: 0.0,
            nodes: 0,
            warm_start: false,
        })
    }
}

/// The receding-horizon controller of one run.
pub struct MpcController<'a> {
    problem: &'a MpcProblem,
    kind: ControllerKind,
    solver: BranchAndBound,
    plan: Option<Plan>,
    /// Pseudo-costs of the last solve, for the next one
    /// ([`BranchAndBound::solve_remembering`]).
    memory: BranchingMemory,
}

impl<'a> MpcController<'a> {
    /// A controller of the given kind with the problem's solver settings.
    pub fn new(problem: &'a MpcProblem, kind: ControllerKind) -> Self {
        Self::with_solver(problem, kind, problem.solver.clone())
    }

    /// A controller of the given kind with other solver settings (e.g. a larger node
    /// limit for a solve whose outcome many runs share).
    pub fn with_solver(problem: &'a MpcProblem, kind: ControllerKind, solver: BnbSettings) -> Self {
        MpcController {
            problem,
            kind,
            solver: BranchAndBound::new(solver),
            plan: None,
            memory: BranchingMemory::new(),
        }
    }

    /// The last feasible plan.
    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_ref()
    }

    /// Continue from a plan made elsewhere: the next step is warm-started from it and
    /// falls back to it as if this controller had made it (used when the outcome of a
    /// step is shared between runs).
    pub fn resume(&mut self, plan: Option<Plan>) {
        self.plan = plan;
    }

    /// The pseudo-costs and root basis the last solve learned, which rank the branching
    /// of the next and start its root relaxation
    /// ([`BranchAndBound::solve_remembering`]).
    pub fn branching_memory(&self) -> &BranchingMemory {
        &self.memory
    }

    /// Continue from pseudo-costs and a root basis learned elsewhere (with
    /// [`MpcController::resume`], when the outcome of a step is shared between runs).
    pub fn set_branching_memory(&mut self, memory: BranchingMemory) {
        self.memory = memory;
    }

    /// Plan at step `t` from the observed states `past` (`past.len() == t + 1`) and
    /// return the record with the input to apply. Never fails: see the module docs.
    pub fn step(&mut self, t: usize, past: &[Vec<f64>]) -> StepRecord {
        let first = match build_step_problem(self.problem, self.kind, t, past) {
            Ok(milp) => self.solve(&milp, t, past),
            Err(e) => Attempt::failed(None, Some(e.to_string())),
        };
        let first = match first {
            Attempt::Planned(record) => return record,
            Attempt::Failed(f) => f,
        };
        let relaxed = match build_relaxed_problem(self.problem, self.kind, t, past) {
            Ok(Some(milp)) => Some(self.solve(&milp, t, past)),
            _ => None,
        };
        let failed = match relaxed {
            Some(Attempt::Planned(record)) => {
                return with_fallback(record, Fallback::RelaxedPast, &first)
            }
            Some(Attempt::Failed(second)) => first.merge(second),
            None => first,
        };
        let recovery = match build_recovery_problem(self.problem, self.kind, t, past) {
            Ok(milp) => self.solve(&milp, t, past),
            Err(e) => Attempt::failed(None, Some(e.to_string())),
        };
        match recovery {
            Attempt::Planned(record) => with_fallback(record, Fallback::Recovery, &failed),
            Attempt::Failed(third) => self.fallback(t, failed.merge(third)),
        }
    }

    /// One solve; on success the plan is stored.
    fn solve(&mut self, milp: &StlMilp, t: usize, past: &[Vec<f64>]) -> Attempt {
        let start = self.warm_start(milp, t, past);
        let warm = start.is_some();
        let sol =
            match self
                .solver
                .solve_remembering(&milp.problem, start.as_deref(), &mut self.memory)
            {
                Ok(s) => s,
                Err(e) => return Attempt::failed(None, Some(e.to_string())),
            };
        let usable = matches!(sol.status, SolveStatus::Optimal | SolveStatus::LimitReached);
        match (usable, sol.x.as_deref().and_then(|x| extract(milp, x, t))) {
            (true, Some(plan)) => {
                let input = self.clamp(plan.inputs.first().cloned().unwrap_or_default());
                self.plan = Some(plan);
                Attempt::Planned(StepRecord {
                    t,
                    status: Some(sol.status),
                    error: None,
                    fallback: None,
                    solve_ms: sol.time_ms,
                    nodes: sol.nodes,
                    warm_start: warm,
                    reused: false,
                    input,
                })
            }
            _ => Attempt::Failed(Failure {
                status: Some(sol.status),
                error: None,
                solve_ms: sol.time_ms,
                nodes: sol.nodes,
                warm_start: warm,
            }),
        }
    }

    fn fallback(&self, t: usize, failure: Failure) -> StepRecord {
        let m = self.problem.system.n_inputs();
        let from_plan = self
            .plan
            .as_ref()
            .and_then(|p| t.checked_sub(p.t0).and_then(|k| p.inputs.get(k)))
            .filter(|u| u.len() == m);
        let (input, fallback) = match from_plan {
            Some(u) => (self.clamp(u.clone()), Fallback::PreviousPlan),
            None => (vec![0.0; m], Fallback::ZeroInput),
        };
        StepRecord {
            t,
            status: failure.status,
            error: failure.error,
            fallback: Some(fallback),
            solve_ms: failure.solve_ms,
            nodes: failure.nodes,
            warm_start: failure.warm_start,
            reused: false,
            input,
        }
    }

    /// Clip an input to the input box (solutions may exceed it by the solver tolerance).
    fn clamp(&self, mut u: Vec<f64>) -> Vec<f64> {
        for (v, &(lo, hi)) in u.iter_mut().zip(self.problem.system.input_bounds()) {
            *v = v.clamp(lo, hi);
        }
        u
    }

    /// The previous plan shifted by one step: its remaining inputs (zero beyond its end)
    /// re-simulated on the control model from the observed state.
    fn shifted_plan(&self, t: usize, past: &[Vec<f64>]) -> Option<(States, States)> {
        let plan = self.plan.as_ref()?;
        let p = self.problem;
        let end = p.plan_end(t);
        let m = p.system.n_inputs();
        let k0 = t.checked_sub(plan.t0)?;
        let inputs: Vec<Vec<f64>> = (0..end.saturating_sub(t))
            .map(|k| {
                plan.inputs
                    .get(k0 + k)
                    .cloned()
                    .unwrap_or_else(|| vec![0.0; m])
            })
            .collect();
        let mut states = past.to_vec();
        let mut x = DVector::from_vec(past.last()?.clone());
        let zero = DVector::zeros(x.len());
        for (k, u) in inputs.iter().enumerate() {
            x = p
                .system
                .step(t + k, &x, &DVector::from_vec(u.clone()), &zero);
            states.push(x.iter().copied().collect());
        }
        Some((states, inputs))
    }

    fn warm_start(&self, milp: &StlMilp, t: usize, past: &[Vec<f64>]) -> Option<Vec<f64>> {
        let (states, inputs) = self.shifted_plan(t, past)?;
        milp.warm_start(&states, &inputs)
    }
}

/// A fallback's record: the fallback kind, the first attempt's status, all effort.
fn with_fallback(mut record: StepRecord, kind: Fallback, failed: &Failure) -> StepRecord {
    record.fallback = Some(kind);
    record.status = failed.status;
    record.error = failed.error.clone();
    record.solve_ms += failed.solve_ms;
    record.nodes += failed.nodes;
    record
}

/// The plan in a solution vector (`None` if the vector is too short).
fn extract(milp: &StlMilp, x: &[f64], t0: usize) -> Option<Plan> {
    let get = |rows: &[Vec<usize>]| -> Option<Vec<Vec<f64>>> {
        rows.iter()
            .map(|r| r.iter().map(|&j| x.get(j).copied()).collect())
            .collect()
    };
    Some(Plan {
        t0,
        states: get(&milp.state_vars)?,
        inputs: get(&milp.input_vars)?,
    })
}

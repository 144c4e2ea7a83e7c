//! The first control step, shared by all runs of a Monte Carlo batch.
//!
//! Every run starts from the same known initial state, so the first step's problem, and
//! with a deterministic (node-limited) search its outcome, is the same in every run. The
//! runner solves it once per controller type, with [`FIRST_STEP_NODE_FACTOR`] times the
//! node limit (there is no previous plan to warm-start from, and the cost is paid once),
//! and hands the record, the plan and the branching memory to every run. Runs that did
//! not compute it mark their step 0 [`StepRecord::reused`]; the statistics count it once
//! ([`super::aggregate()`]).

use crate::milp::BranchingMemory;
use crate::mpc::{ControllerKind, MpcController, MpcProblem, Plan, StepRecord};
use std::sync::OnceLock;

/// The first control step, solved once per controller type and shared by all runs, may
/// explore this many times `node_limit` nodes.
pub const FIRST_STEP_NODE_FACTOR: usize = 10;

/// The outcome of the first step per controller type. One cache serves one problem: it
/// lives inside the runner that owns or borrows that problem, never in the problem.
#[derive(Debug, Default)]
pub(crate) struct FirstStepCache {
    nominal: OnceLock<Shared>,
    tightened: OnceLock<Shared>,
}

/// The shared step: its record, its plan and the branching memory it left.
type Shared = (StepRecord, Option<Plan>, BranchingMemory);

impl FirstStepCache {
    fn slot(&self, kind: ControllerKind) -> &OnceLock<Shared> {
        match kind {
            ControllerKind::Nominal => &self.nominal,
            ControllerKind::Tightened => &self.tightened,
        }
    }

    /// Step 0 of `ctrl` (a controller of `kind` for `problem`) from the initial state
    /// `x0`: solved on first use, shared afterwards; `ctrl` continues from the shared plan.
    pub(crate) fn first_step(
        &self,
        problem: &MpcProblem,
        kind: ControllerKind,
        x0: &[f64],
        ctrl: &mut MpcController<'_>,
    ) -> StepRecord {
        let mut computed = false;
        let (mut record, plan, memory) = self
            .slot(kind)
            .get_or_init(|| {
                computed = true;
                let mut solver = problem.solver.clone();
                solver.node_limit = solver.node_limit.saturating_mul(FIRST_STEP_NODE_FACTOR);
                let mut first = MpcController::with_solver(problem, kind, solver);
                let record = first.step(0, &[x0.to_vec()]);
                (
                    record,
                    first.plan().cloned(),
                    first.branching_memory().clone(),
                )
            })
            .clone();
        ctrl.resume(plan);
        ctrl.set_branching_memory(memory);
        record.reused = !computed;
        record
    }
}

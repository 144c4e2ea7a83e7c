//! Branch and bound over Clarabel relaxations (SKELETON).
use super::model::{MilpError, MilpProblem};
use serde::{Deserialize, Serialize};

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolveStatus {
    /// Proven optimal within the gap tolerances.
    Optimal,
    /// No feasible point exists.
    Infeasible,
    /// The objective is unbounded below.
    Unbounded,
    /// A node/time limit stopped the search; see the incumbent and the best bound.
    LimitReached,
    /// The relaxation solver failed numerically.
    NumericalTrouble,
}

/// Branch-and-bound limits and tolerances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BnbSettings {
    /// Maximum number of nodes.
    pub node_limit: usize,
    /// Wall-time limit in seconds.
    pub time_limit: f64,
    /// Absolute gap.
    pub abs_gap: f64,
    /// Relative gap.
    pub rel_gap: f64,
    /// Integrality tolerance.
    pub int_tol: f64,
}

impl Default for BnbSettings {
    fn default() -> Self {
        BnbSettings {
            node_limit: 100_000,
            time_limit: 60.0,
            abs_gap: 1e-6,
            rel_gap: 1e-4,
            int_tol: 1e-6,
        }
    }
}

/// The result of a MILP solve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MilpSolution {
    /// How it ended.
    pub status: SolveStatus,
    /// Best point found, if any.
    pub x: Option<Vec<f64>>,
    /// Its objective.
    pub objective: Option<f64>,
    /// Proven lower bound.
    pub best_bound: f64,
    /// Nodes explored.
    pub nodes: usize,
    /// Wall time in milliseconds.
    pub time_ms: f64,
}

/// A MILP solver backend.
pub trait MilpSolver {
    /// Solve `problem`, optionally starting from a candidate incumbent.
    ///
    /// # Errors
    /// [`MilpError::InvalidModel`] for malformed models; solve outcomes are statuses.
    fn solve(
        &self,
        problem: &MilpProblem,
        start: Option<&[f64]>,
    ) -> Result<MilpSolution, MilpError>;
}

/// Our branch and bound.
#[derive(Clone, Debug, Default)]
pub struct BranchAndBound {
    /// Settings.
    pub settings: BnbSettings,
}

impl BranchAndBound {
    /// With the given settings.
    pub fn new(settings: BnbSettings) -> Self {
        BranchAndBound { settings }
    }
}

impl MilpSolver for BranchAndBound {
    fn solve(
        &self,
        _problem: &MilpProblem,
        _start: Option<&[f64]>,
    ) -> Result<MilpSolution, MilpError> {
        todo!("branch and bound")
    }
}

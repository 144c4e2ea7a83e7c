//! Branch and bound over LP relaxations: our dual simplex, warm-started, with Clarabel
//! for quadratic objectives and as the fallback.
//!
//! Solves `min c^T x + 1/2 x^T P x` over the rows and bounds of a [`MilpProblem`] with
//! `x_j` integral for binary/integer variables. Each node is a box of integer bounds; its
//! relaxation (integrality dropped) gives a lower bound, which prunes the node when it is
//! no better than the incumbent (within `abs_gap`/`rel_gap`).
//!
//! Pipeline of one solve:
//! 1. normalise (merge duplicate coefficients) and presolve at the root
//!    (`src/milp/presolve.rs`: implied bounds, big-M coefficient tightening); with an
//!    objective, probing the binaries and keeping the hull of each binary's two sides,
//!    then the presolve again (the same file, item 5); without one, after the root's
//!    heuristics, if they left the search open without an incumbent, probing the
//!    binaries for infeasibility (item 4);
//! 2. best-bound search with depth-first plunging: after a node is branched, one child
//!    is processed at once, the other goes to a priority queue ordered by bound;
//! 3. at each node: row-activity propagation (`src/milp/propagate.rs`) from the parent's
//!    propagated box (a worklist over the rows of the changed bounds), then the
//!    relaxation over the propagated box. With [`LpEngine::Simplex`] (the default for
//!    linear objectives) it is re-optimised by the bounded dual simplex
//!    (`src/milp/simplex.rs`, internal) from the parent's optimal basis, stopping early once its bound
//!    reaches the cutoff; a relaxation the simplex cannot conclude goes to Clarabel
//!    (`src/milp/conic.rs`, internal, which also tightens big-M coefficients over the node box), as
//!    do all relaxations of quadratic objectives and of [`LpEngine::Clarabel`];
//! 4. branching by pseudo-costs (gain per unit of rounding, product score), with strong
//!    branching on candidates whose pseudo-costs are not yet reliable (their child
//!    relaxations are kept, and a child that is infeasible is dropped at once); on a
//!    problem without objective, by inferences (`strong.rs`);
//! 5. primal heuristics: simple and lock-based rounding at every node, fix-and-solve and a batch-fixing
//!    dive at the root and every `heuristic_frequency` nodes, and a caller-supplied start,
//!    which is the first incumbent when it is feasible (scaled violation <= `feas_tol`);
//!    an infeasible start keeps its integer values and its continuous part is re-solved
//!    (an MPC plan shifted by one step after a disturbance).
//!
//! An unbounded root relaxation is resolved by a feasibility search (zero objective):
//! feasible means [`SolveStatus::Unbounded`], otherwise [`SolveStatus::Infeasible`]. A
//! relaxation that fails twice (second try with Clarabel's fallback tuning) is
//! branched on without LP information; a fully fixed node that fails is "lost" and ends the
//! solve as [`SolveStatus::NumericalTrouble`] unless the incumbent beats its bound.
//!
//! *Branching memory.* A receding-horizon loop solves a sequence of problems that differ
//! by one step: the same disjunctions at the same absolute steps, a step of the past
//! fixed. [`BranchAndBound::solve_remembering`] hands the per-unit gains learned by one
//! solve to the next, keyed by variable name and rank among the integer variables of
//! that name (the STL encoder names a disjunct by its operator, absolute step and
//! index). A variable not yet observed in the new solve is ranked by its remembered
//! gain instead of the average of the others. It is still strong-branched until it has
//! `reliability` observations of its own, but only the best ranked such candidate per
//! node (`strong.rs`); taking the remembered gains as observations doubled the nodes of
//! the paper's experiment. On `experiment paper --runs 100 --seed 1` the memory cut the
//! mean nodes per solve from 35.2 to 22.1 (nominal) and from 47.8 to 34.7 (tightened),
//! and the tightened solves stopped at the node limit 26 times instead of 34;
//! docs/milp.md has the times. The memory also keeps the root relaxation's optimal
//! basis, by column and row name (`memory.rs`): the next root LP starts from it instead
//! of the all-logical basis, which cut the root pivots of that experiment from 128 to
//! 23 per solve.
//!
//! The MILP encodings of the paper's STL constraints (eq. (X_reform) after tightening)
//! are the main customers; the search is deterministic (no hashing, no time-dependent
//! decisions besides the time limit), so a problem gives the same nodes everywhere.

mod heuristics;
mod memory;
mod pseudocost;
mod search;
mod strong;

use super::model::{MilpError, MilpProblem};
pub use memory::BranchingMemory;
use serde::{Deserialize, Serialize};

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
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

/// Which method solves the node relaxations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum LpEngine {
    /// As `simplex`, except that a linear program (no integer variable) of 500 rows or
    /// more under a time limit of 50 s or more goes to Clarabel's interior-point method
    /// first (`IPM_MIN_ROWS`, `IPM_MIN_TIME`; the limit as set, so the choice does not
    /// depend on the machine's speed). Its point is the answer when it is optimal and
    /// satisfies the original rows and bounds within `feas_tol`; otherwise (infeasible,
    /// unbounded, failed or inaccurate) the dual simplex solves the problem from the
    /// start with the time left.
    #[default]
    Auto,
    /// Our dual simplex (`src/milp/simplex.rs`, internal), warm-started from the parent's basis, with
    /// Clarabel as the fallback when it cannot conclude; Clarabel alone for quadratic
    /// objectives.
    Simplex,
    /// Clarabel's interior-point method for every relaxation (no warm start).
    Clarabel,
}

/// Rows from which [`LpEngine::Auto`] gives a linear program to the interior-point
/// method first. Measured (docs/milp.md, "Large LPs"): the 100-, 300- and 1000-step
/// scenario LPs (962 to 9,962 rows) take Clarabel 4, 28 and 65 ms against the dual
/// simplex's 8, 53 and 355 ms, and a random 1000 × 3000 LP at 5% density 3.1 s against
/// over 60 s; the small LPs of the tests and of MPC keep the simplex's exact vertices.
pub const IPM_MIN_ROWS: usize = 500;

/// The least time limit (seconds) under which [`LpEngine::Auto`] starts a linear program
/// with the interior-point method: Clarabel looks at its time limit once per
/// iteration, and its set-up and first iteration on a random 2000 × 5000 LP at 1%
/// density took 4 s (a 0.3 s limit returned after 4.06 s, a 3 s limit after 5.83 s).
/// With a limit of 50 s or more the 10% allowance of the time-limit promise covers one
/// such iteration; under it the dual simplex, which checks the deadline at every pivot,
/// solves the LP. The default limit (60 s) qualifies.
pub const IPM_MIN_TIME: f64 = 50.0;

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
    /// Feasibility tolerance of an incumbent (row/bound violation scaled by `1 + |side|`).
    pub feas_tol: f64,
    /// Sweeps of root presolve propagation (implied bounds, then big-M coefficient
    /// tightening; 0 disables the presolve).
    pub presolve_passes: usize,
    /// Sweeps of bound propagation per node (0 disables it).
    pub propagation_passes: usize,
    /// Run fix-and-solve and diving every this many nodes (0: only at the root).
    pub heuristic_frequency: usize,
    /// Maximum LPs of one dive (0 disables diving).
    pub dive_lps: usize,
    /// Maximum rounds (LPs) of the root feasibility pump, run when the root heuristics
    /// found no point (0 disables it).
    pub pump_rounds: usize,
    /// Strong-branching evaluations per node (0: pure pseudo-cost branching). On a
    /// problem with an objective, the unreliable candidates past them are not branched
    /// on (`src/milp/bnb/strong.rs`).
    pub strong_candidates: usize,
    /// Pseudo-cost observations per direction after which a variable is no longer
    /// strong-branched.
    pub reliability: u32,
    /// Interior-point iteration limit of one relaxation.
    pub lp_max_iter: u32,
    /// Gap and feasibility tolerance of the relaxations.
    pub lp_tol: f64,
    /// Relaxation solver.
    pub lp_engine: LpEngine,
}

impl Default for BnbSettings {
    fn default() -> Self {
        BnbSettings {
            node_limit: 100_000,
            time_limit: 60.0,
            abs_gap: 1e-6,
            rel_gap: 1e-4,
            int_tol: 1e-6,
            feas_tol: 1e-6,
            presolve_passes: 50,
            propagation_passes: 5,
            heuristic_frequency: 0,
            dive_lps: 20,
            pump_rounds: 30,
            strong_candidates: 4,
            reliability: 1,
            lp_max_iter: 100,
            lp_tol: 1e-7,
            lp_engine: LpEngine::Auto,
        }
    }
}

impl BnbSettings {
    /// Check that every limit and tolerance is meaningful.
    ///
    /// # Errors
    /// [`MilpError::InvalidModel`] naming the offending field.
    pub fn validate(&self) -> Result<(), MilpError> {
        let bad = |name: &str, v: f64| {
            Err(MilpError::InvalidModel(format!(
                "setting {name} = {v} is out of range"
            )))
        };
        if self.time_limit.is_nan() || self.time_limit <= 0.0 {
            return bad("time_limit", self.time_limit);
        }
        for (name, v) in [("abs_gap", self.abs_gap), ("rel_gap", self.rel_gap)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v);
            }
        }
        if !(self.int_tol > 0.0 && self.int_tol < 0.5) {
            return bad("int_tol", self.int_tol);
        }
        if !(self.feas_tol > 0.0 && self.feas_tol < 1.0) {
            return bad("feas_tol", self.feas_tol);
        }
        if !(self.lp_tol > 0.0 && self.lp_tol < 1e-2) {
            return bad("lp_tol", self.lp_tol);
        }
        if self.lp_max_iter == 0 {
            return bad("lp_max_iter", 0.0);
        }
        Ok(())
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
    /// Relaxations (LP/QP solves) made, heuristics included.
    #[serde(default)]
    pub lp_count: usize,
    /// Dual simplex pivots over all relaxations (0 with [`LpEngine::Clarabel`]).
    #[serde(default)]
    pub simplex_iterations: usize,
    /// Relaxations the dual simplex could not conclude, solved by Clarabel instead.
    #[serde(default)]
    pub clarabel_fallbacks: usize,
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
///
/// ```
/// use riskstl::milp::{BranchAndBound, MilpProblem, MilpSolver, SolveStatus};
/// // max x + y s.t. 2x + 2y <= 3, x, y binary  ->  optimum -1 (one of them is 1)
/// let mut p = MilpProblem::new("tiny");
/// let x = p.add_binary("x");
/// let y = p.add_binary("y");
/// p.add_le("cap", vec![(x, 2.0), (y, 2.0)], 3.0);
/// p.objective = vec![(x, -1.0), (y, -1.0)];
/// let sol = BranchAndBound::default().solve(&p, None).unwrap();
/// assert_eq!(sol.status, SolveStatus::Optimal);
/// assert!((sol.objective.unwrap() + 1.0).abs() < 1e-6);
/// ```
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

    /// [`MilpSolver::solve`] for one of a sequence of similar problems, such as the
    /// steps of a receding-horizon loop: pseudo-costs learned by the previous solve
    /// (`memory`) rank the variables this solve has not observed yet, its root basis
    /// starts this solve's root relaxation, and `memory` is replaced by what this solve
    /// learned (module docs, "Branching memory").
    ///
    /// # Errors
    /// As [`MilpSolver::solve`].
    pub fn solve_remembering(
        &self,
        problem: &MilpProblem,
        start: Option<&[f64]>,
        memory: &mut BranchingMemory,
    ) -> Result<MilpSolution, MilpError> {
        problem.validate()?;
        self.settings.validate()?;
        Ok(search::solve(problem, &self.settings, start, Some(memory)))
    }
}

impl MilpSolver for BranchAndBound {
    fn solve(
        &self,
        problem: &MilpProblem,
        start: Option<&[f64]>,
    ) -> Result<MilpSolution, MilpError> {
        problem.validate()?;
        self.settings.validate()?;
        Ok(search::solve(problem, &self.settings, start, None))
    }
}

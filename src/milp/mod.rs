//! Mixed-integer linear programs: a solver-neutral model, the STL encoding, our branch
//! and bound (own dual simplex, Clarabel for QPs and as fallback), and MPS import/export.
//!
//! The public API is the model ([`MilpProblem`]), the encoder ([`encode`]), the solver
//! ([`BranchAndBound`] behind [`MilpSolver`]) and MPS I/O ([`mps`]). The solver's
//! internals — presolve, bound propagation, the dual simplex, the Clarabel relaxation
//! (`conic`) and the wall clock — are crate-private (no public API).

pub mod bnb;
pub(crate) mod clock;
pub(crate) mod conic;
pub mod encode;
pub mod model;
pub mod mps;
pub(crate) mod presolve;
pub(crate) mod propagate;
pub(crate) mod simplex;

pub use bnb::{
    BnbSettings, BranchAndBound, BranchingMemory, LpEngine, MilpSolution, MilpSolver, SolveStatus,
    IPM_MIN_ROWS, IPM_MIN_TIME,
};
pub use model::{
    is_inf, MilpError, MilpProblem, ObjectiveSense, Row, VarKind, Variable, FEAS_TOL,
    INFINITE_BOUND,
};

/// Total order of `f64` that treats `-0.0` and `+0.0` as equal. `f64::max`/`min` leave
/// the sign of a zero result unspecified (x86 and wasm32 differ), so orderings that
/// steer the search must not see it: the same problem must give the same tree on every
/// platform.
pub(crate) fn cmp_f64(a: f64, b: f64) -> std::cmp::Ordering {
    (a + 0.0).total_cmp(&(b + 0.0))
}

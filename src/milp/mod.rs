//! Mixed-integer linear programs: a solver-neutral model, the STL encoding, our branch
//! and bound (own dual simplex, Clarabel for QPs and as fallback), and MPS import/export.

pub mod bnb;
pub mod clock;
pub mod encode;
pub mod model;
pub mod mps;
pub mod presolve;
pub mod propagate;
pub mod relax;
pub mod simplex;
pub mod synthetic;

pub use bnb::{BnbSettings, BranchAndBound, LpEngine, MilpSolution, MilpSolver, SolveStatus};
pub use model::{MilpError, MilpProblem, Row, VarKind, Variable};

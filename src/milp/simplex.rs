//! A bounded dual simplex method for the LP relaxations of the branch and bound.
//!
//! The relaxation of a [`MilpProblem`] with a linear objective is written with one logical
//! variable per row, `A x − s = 0`, `lo ≤ x ≤ hi`, `L ≤ s ≤ U`, so a branch-and-bound node
//! only changes column bounds. A basis that is optimal for the parent stays *dual*
//! feasible for the child (reduced costs do not depend on bounds; boxed nonbasic columns
//! sit at whichever bound their reduced-cost sign asks for), so the child is re-optimised
//! by the dual simplex method from the parent's basis, typically in a handful of pivots
//! instead of a full interior-point solve. This is the standard design of MILP solvers
//! (Bixby 2002; Koberstein 2005, "The dual simplex method, techniques for a fast and
//! stable implementation"):
//!
//! * pricing by dual steepest edge (Forrest & Goldfarb 1992, weights reset to 1 on a new
//!   basis), Harris' two-pass ratio test with the largest pivot among near-ties;
//! * a sparse left-looking LU of the basis with eta-file updates ([`lu`]), refactorised
//!   every [`REFACTOR`] pivots, after which primal and dual values are recomputed from
//!   scratch; the row and column forms of the pivot element are compared at every pivot;
//! * columns without the finite bound their reduced cost needs get an artificial bound
//!   `±ARTIFICIAL`; if one is still active at the end the result is
//!   [`SimplexOutcome::Failed`] and the caller solves the node with Clarabel instead;
//! * the dual objective grows monotonically, so a node whose objective passes the
//!   caller's cutoff stops early with [`SimplexOutcome::Cutoff`].
//!
//! Quadratic objectives are not handled here (the branch and bound uses Clarabel for
//! them).

mod dual;
mod lu;

use super::model::MilpProblem;
use super::relax::is_inf;
use lu::BasisLu;

/// Pivots between two factorisations.
pub const REFACTOR: usize = 64;
/// Magnitude of an artificial bound.
pub const ARTIFICIAL: f64 = 1e7;

/// How a column sits in a basis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColStatus {
    /// Basic.
    Basic,
    /// Nonbasic at its lower bound.
    Lower,
    /// Nonbasic at its upper bound.
    Upper,
    /// Nonbasic free column at zero.
    Zero,
}

/// A simplex basis: the basic column of each row position and every column's status
/// (structural columns first, then one logical per row).
#[derive(Clone, Debug, PartialEq)]
pub struct Basis {
    /// Basic column of each position.
    pub head: Vec<usize>,
    /// Status of every column.
    pub status: Vec<ColStatus>,
}

/// A basis with its dual steepest-edge weights, to restart a later solve from (e.g. a
/// branch-and-bound child from its parent's optimal basis).
#[derive(Clone, Debug, PartialEq)]
pub struct WarmStart {
    basis: Basis,
    weights: Vec<f64>,
}

/// Tolerances and limits of a dual simplex solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplexSettings {
    /// Primal feasibility tolerance (scaled by `1 + |bound|`).
    pub primal_tol: f64,
    /// Dual feasibility tolerance.
    pub dual_tol: f64,
    /// Smallest pivot magnitude accepted in the ratio test.
    pub pivot_tol: f64,
    /// Iteration limit of one solve.
    pub max_iter: usize,
}

impl Default for SimplexSettings {
    fn default() -> Self {
        SimplexSettings {
            primal_tol: 1e-9,
            dual_tol: 1e-9,
            pivot_tol: 1e-9,
            max_iter: 20_000,
        }
    }
}

/// How a solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum SimplexOutcome {
    /// Optimal: structural values (within the bounds) and the objective with offset.
    Optimal {
        /// One entry per structural column.
        x: Vec<f64>,
        /// `cᵀx + c0`.
        objective: f64,
    },
    /// The dual objective reached the cutoff: the node's bound is at least `bound`.
    Cutoff {
        /// A valid lower bound (with offset).
        bound: f64,
    },
    /// The bounds and rows admit no point (dual unbounded ray found).
    Infeasible,
    /// Could not conclude (iteration limit, numerical trouble, active artificial bound).
    Failed,
}

/// The dual simplex solver of one problem; keeps its basis between solves.
#[derive(Clone, Debug)]
pub struct DualSimplex {
    n: usize,
    m: usize,
    col_start: Vec<usize>,
    col_idx: Vec<(usize, f64)>,
    row_start: Vec<usize>,
    row_idx: Vec<(usize, f64)>,
    cost: Vec<f64>,
    offset: f64,
    lo: Vec<f64>,
    hi: Vec<f64>,
    head: Vec<usize>,
    pos: Vec<usize>,
    status: Vec<ColStatus>,
    x: Vec<f64>,
    d: Vec<f64>,
    weights: Vec<f64>,
    artificial: Vec<bool>,
    lu: BasisLu,
    factored: bool,
    settings: SimplexSettings,
    /// Pivots of the last solve.
    pub iterations: usize,
}

/// "Not in the basis" marker of `pos`.
const NONE: usize = usize::MAX;

impl DualSimplex {
    /// The solver for the relaxation of `p`; `None` if `p` has a quadratic objective.
    /// Starts from the all-logical basis.
    pub fn new(p: &MilpProblem, settings: SimplexSettings) -> Option<Self> {
        if !p.quadratic.is_empty() {
            return None;
        }
        let (n, m) = (p.vars.len(), p.rows.len());
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
        for (r, row) in p.rows.iter().enumerate() {
            for &(j, a) in &row.coeffs {
                if a != 0.0 && j < n {
                    cols[j].push((r, a));
                    rows[r].push((j, a));
                }
            }
        }
        let flat = |v: Vec<Vec<(usize, f64)>>| {
            let mut start = vec![0];
            let mut idx = Vec::new();
            for c in v {
                idx.extend(c);
                start.push(idx.len());
            }
            (start, idx)
        };
        let (col_start, col_idx) = flat(cols);
        let (row_start, row_idx) = flat(rows);
        let mut cost = vec![0.0; n + m];
        for &(j, c) in &p.objective {
            if j < n {
                cost[j] += c;
            }
        }
        let mut lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
        let mut hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
        lo.extend(p.rows.iter().map(|r| r.lower));
        hi.extend(p.rows.iter().map(|r| r.upper));
        for v in lo.iter_mut().chain(hi.iter_mut()) {
            if is_inf(*v) {
                *v = v.signum() * f64::INFINITY;
            }
        }
        let mut s = DualSimplex {
            n,
            m,
            col_start,
            col_idx,
            row_start,
            row_idx,
            cost,
            offset: p.objective_offset,
            lo,
            hi,
            head: Vec::new(),
            pos: Vec::new(),
            status: Vec::new(),
            x: vec![0.0; n + m],
            d: vec![0.0; n + m],
            weights: vec![1.0; m],
            artificial: vec![false; n + m],
            lu: BasisLu::default(),
            factored: false,
            settings,
            iterations: 0,
        };
        s.set_basis(&s.slack_basis());
        Some(s)
    }

    /// The all-logical basis.
    pub fn slack_basis(&self) -> Basis {
        let mut status = vec![ColStatus::Lower; self.n];
        status.extend(std::iter::repeat_n(ColStatus::Basic, self.m));
        Basis {
            head: (self.n..self.n + self.m).collect(),
            status,
        }
    }

    /// The current basis.
    pub fn basis(&self) -> Basis {
        Basis {
            head: self.head.clone(),
            status: self.status.clone(),
        }
    }

    /// The current basis and pricing weights.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            basis: self.basis(),
            weights: self.weights.clone(),
        }
    }

    /// Start the next solve from `w` (no-op when it is the current basis).
    pub fn restore(&mut self, w: &WarmStart) {
        if w.basis.head == self.head && w.basis.status == self.status {
            return;
        }
        self.set_basis(&w.basis);
        if !self.factored && w.weights.len() == self.m {
            self.weights.copy_from_slice(&w.weights);
        }
    }

    /// Start the next solve from `b` (ignored unless it has the right shape and is
    /// consistent). Dual steepest-edge weights are reset unless `b` is the current basis.
    pub fn set_basis(&mut self, b: &Basis) {
        let nm = self.n + self.m;
        if b.head == self.head && b.status == self.status {
            return;
        }
        if b.head.len() != self.m || b.status.len() != nm {
            return;
        }
        let mut pos = vec![NONE; nm];
        for (i, &j) in b.head.iter().enumerate() {
            if j >= nm || pos[j] != NONE || b.status[j] != ColStatus::Basic {
                return;
            }
            pos[j] = i;
        }
        if b.status.iter().filter(|s| **s == ColStatus::Basic).count() != self.m {
            return;
        }
        self.head = b.head.clone();
        self.status = b.status.clone();
        self.pos = pos;
        self.weights.iter_mut().for_each(|w| *w = 1.0);
        self.factored = false;
    }

    /// Sparse column `j` (structural or logical).
    fn column(&self, j: usize) -> Vec<(usize, f64)> {
        if j < self.n {
            self.col_idx[self.col_start[j]..self.col_start[j + 1]].to_vec()
        } else {
            vec![(j - self.n, -1.0)]
        }
    }

    /// Objective `cᵀx + c0` at the current point.
    fn objective(&self) -> f64 {
        self.objective_at(&self.x)
    }

    /// Objective `cᵀx + c0` at structural values `x`.
    fn objective_at(&self, x: &[f64]) -> f64 {
        self.offset
            + (0..self.n)
                .filter(|&j| self.cost[j] != 0.0)
                .map(|j| self.cost[j] * x[j])
                .sum::<f64>()
    }

    /// Solve the relaxation over the structural bounds `lo`, `hi` (one entry per column
    /// of the problem), starting from the current basis; stop early once the objective
    /// provably reaches `cutoff`.
    pub fn solve(&mut self, lo: &[f64], hi: &[f64], cutoff: f64) -> SimplexOutcome {
        self.iterations = 0;
        if lo.len() != self.n || hi.len() != self.n {
            return SimplexOutcome::Failed;
        }
        for j in 0..self.n {
            let (l, h) = (lo[j], hi[j]);
            if l.is_nan() || h.is_nan() || l > h {
                return SimplexOutcome::Infeasible;
            }
            self.lo[j] = if is_inf(l) { f64::NEG_INFINITY } else { l };
            self.hi[j] = if is_inf(h) { f64::INFINITY } else { h };
        }
        if (self.n..self.n + self.m).any(|j| self.lo[j] > self.hi[j]) {
            return SimplexOutcome::Infeasible;
        }
        match self.run(cutoff) {
            SimplexOutcome::Optimal { .. } => {
                let x: Vec<f64> = (0..self.n)
                    .map(|j| self.x[j].clamp(self.lo[j], self.hi[j]))
                    .collect();
                let objective = self.objective_at(&x);
                SimplexOutcome::Optimal { x, objective }
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests;

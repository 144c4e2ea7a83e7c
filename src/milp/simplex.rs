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
//!   basis), a bound-flipping ("long-step") ratio test with Harris' tolerance picking the
//!   largest pivot among near-ties;
//! * a sparse Markowitz LU of the basis with eta-file updates ([`lu`]), refactorised
//!   every [`REFACTOR`] pivots, after which primal and dual values are recomputed from
//!   scratch; the row and column forms of the pivot element are compared at every pivot;
//! * hypersparse iterations: `ρ = e_rᵀB⁻¹`, the entering column, the steepest-edge `τ`
//!   and the bound flips are solved with the LU's sparse solves (Gilbert–Peierls reach,
//!   from 400 rows, `lu::HYPER_MIN_ROWS`) and carried as nonzero lists, so the pivot
//!   row, the weight, primal and eta updates cost their nonzeros; pricing scans a
//!   maintained set of the primal-infeasible rows instead of all `m`. Below 400 rows the
//!   solves are the dense ones and every result is bitwise what a pass over all rows
//!   gives;
//! * columns without the finite bound their reduced cost needs get an artificial bound
//!   `±ARTIFICIAL` (the "artificial bounding" start of Koberstein 2005, §4.2). When the
//!   solve ends with an artificial bound that still carries a reduced cost, the problem
//!   is classified exactly by two auxiliary LPs whose columns are all boxed, so they need
//!   no artificial bounds: the *feasibility LP* (zero objective, same bounds) decides
//!   feasibility, and the *ray LP* `min cᵀd` over the recession cone of the feasible set
//!   cut to `‖d‖∞ ≤ 1` (a column or row side that is finite pins that direction's sign)
//!   decides boundedness. Feasible with an improving ray is [`SimplexOutcome::Unbounded`];
//!   feasible without one (the optimum lies beyond the artificial box) is
//!   [`SimplexOutcome::Failed`] and the caller solves the node with Clarabel instead;
//! * against dual degeneracy (LPs whose costs are mostly zero, as the Σ‖u‖₁ STL planning
//!   problems', stalled for 20,000 zero-length dual steps): after 1000 degenerate pivots
//!   in a row (50 once a run of the same solver has perturbed, on a problem with costs:
//!   [`dual::PERTURB_AGAIN`]) the nonbasic costs are perturbed by
//!   `[1, 2) · 5e-7 (1 + |c_j|)` towards dual feasibility (Koberstein 2005, §6.2.2.3;
//!   HiGHS does the same from the start), and a reduced cost that drifts to the wrong
//!   side of a column's only finite bound by at most `1e-6 (1 + |c_j|)` is zeroed by
//!   shifting the cost instead of sending the column to an artificial bound. Once the
//!   perturbed problem is optimal the real costs come back and the run continues from
//!   that basis without either, so every answer is the real LP's;
//! * the dual objective grows monotonically, so a node whose objective passes the
//!   caller's cutoff stops early with [`SimplexOutcome::Cutoff`] (not while costs are
//!   perturbed or shifted: that objective bounds the perturbed problem only);
//! * a [`Deadline`] is checked at every pivot ([`SimplexOutcome::TimeLimit`]), and so
//!   is a caller's pivot cap ([`SimplexOutcome::Capped`]).
//!
//! Quadratic objectives are not handled here (the branch and bound uses Clarabel for
//! them).

mod dual;
mod lu;

use super::clock::Deadline;
use super::model::{is_inf, MilpProblem};
use lu::BasisLu;

/// Pivots between two factorisations.
pub const REFACTOR: usize = 64;
/// A warm start whose basis differs from the current one in at most this many columns
/// is reached by eta updates instead of a factorisation (see
/// [`DualSimplex::restore`]).
const PIVOT_INTO_MAX: usize = 12;
/// The smallest pivot of such an update, relative to the largest entry of its column.
const PIVOT_INTO_TOL: f64 = 0.01;
/// Magnitude of an artificial bound at the first try.
pub const ARTIFICIAL: f64 = 1e7;
/// Larger artificial bounds tried, in order, when the problem is feasible and bounded
/// but its optimum lies beyond the artificial box.
const ARTIFICIAL_LADDER: [f64; 3] = [1e11, 1e15, 1e19];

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
    /// The LU's [`mark`](lu::BasisLu::mark) when the basis was factorised (with its
    /// updates): restoring it while that factorisation is current drops the later
    /// updates instead of factorising again.
    lu_mark: Option<lu::Mark>,
    /// The updates from an earlier snapshot's mark to `lu_mark`
    /// ([`warm_start_since`](DualSimplex::warm_start_since)).
    suffix: Option<lu::EtaSuffix>,
}

/// Tolerances and limits of a dual simplex solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimplexSettings {
    /// Primal feasibility tolerance (absolute, plus `1e-15 |bound|` for the rounding of
    /// the bound).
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
    /// Feasible, and the objective decreases without bound along a ray.
    Unbounded,
    /// The deadline passed before the solve concluded.
    TimeLimit,
    /// The caller's pivot cap ([`DualSimplex::set_pivot_cap`]) stopped the solve
    /// before it concluded: nothing is known about the relaxation.
    Capped,
    /// Could not conclude (iteration limit, numerical trouble, optimum beyond the
    /// artificial bounds).
    Failed,
}

/// How one run of the dual simplex loop ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum RunEnd {
    /// Optimal for the real bounds.
    Optimal,
    /// The objective passed the cutoff (a valid bound, with offset).
    Cutoff(f64),
    /// A dual ray without artificial bounds: infeasible.
    Infeasible,
    /// Ended on artificial bounds (binding at the optimum, or part of the dual ray).
    Artificial,
    /// The deadline passed.
    TimeLimit,
    /// The caller's pivot cap was reached.
    Capped,
    /// Iteration limit or numerical trouble.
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
    /// Entry `i` is `(i, −1)`: the column of logical `i` (so a basis column is a slice).
    logical: Vec<(usize, f64)>,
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
    /// Number of `true` entries of `artificial`.
    n_artificial: usize,
    lu: BasisLu,
    factored: bool,
    /// The dual loop's work vectors, kept between runs.
    scratch: dual::Scratch,
    settings: SimplexSettings,
    deadline: Option<Deadline>,
    /// Pivot cap of the next solves ([`DualSimplex::set_pivot_cap`]).
    pivot_cap: Option<usize>,
    artificial_bound: f64,
    /// Columns whose cost a degenerate run perturbed, with their real costs (empty
    /// outside a run: every exit of the loop restores them).
    perturbed: Vec<(usize, f64)>,
    /// Consecutive degenerate pivots after which a run perturbs the costs.
    perturb_after: usize,
    /// The same once a run of this solver has perturbed them ([`dual::PERTURB_AGAIN`]).
    perturb_again: usize,
    /// Pivots of the last solve.
    pub iterations: usize,
    /// Cost perturbations over this solver's life (a statistic).
    pub perturbations: usize,
    /// Warm starts reached by eta updates instead of a factorisation
    /// ([`restore`](Self::restore); a statistic).
    pub restores_by_updates: usize,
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
        let has_cost = cost.iter().any(|&c| c != 0.0);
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
            logical: (0..m).map(|i| (i, -1.0)).collect(),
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
            n_artificial: 0,
            lu: BasisLu::default(),
            factored: false,
            scratch: dual::Scratch::default(),
            settings,
            deadline: None,
            pivot_cap: None,
            artificial_bound: ARTIFICIAL,
            perturbed: Vec::new(),
            perturb_after: dual::PERTURB_AFTER,
            perturb_again: if has_cost {
                dual::PERTURB_AGAIN
            } else {
                dual::PERTURB_AFTER
            },
            iterations: 0,
            perturbations: 0,
            restores_by_updates: 0,
        };
        s.set_basis(&s.slack_basis());
        Some(s)
    }

    /// Stop every later solve with [`SimplexOutcome::TimeLimit`] once `deadline` passes.
    pub fn set_deadline(&mut self, deadline: Option<Deadline>) {
        self.deadline = deadline;
    }

    /// Stop every later solve with [`SimplexOutcome::Capped`] once it has made `cap`
    /// pivots (`None`: only [`SimplexSettings::max_iter`], a failure, limits them).
    pub fn set_pivot_cap(&mut self, cap: Option<usize>) {
        self.pivot_cap = cap;
    }

    /// Replace the structural costs by `c` (one entry per column; missing entries are 0)
    /// and drop the objective offset. The basis is kept: the next solve starts from it,
    /// re-deriving the reduced costs (a primal heuristic re-optimises a new objective
    /// over the same rows this way).
    pub fn set_objective(&mut self, c: &[f64]) {
        for j in 0..self.n {
            self.cost[j] = c.get(j).copied().unwrap_or(0.0);
        }
        self.offset = 0.0;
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
            lu_mark: self.factored.then(|| self.lu.mark()),
            suffix: None,
        }
    }

    /// [`warm_start`](Self::warm_start) that also keeps the eta updates made since
    /// `base` was taken (a few pivots: a strong-branching child from its parent), so
    /// that restoring it costs no factorisation even after other pivots from `base`
    /// replaced those updates.
    pub fn warm_start_since(&self, base: &WarmStart) -> WarmStart {
        let mut w = self.warm_start();
        if let (Some(b), Some(_)) = (base.lu_mark, w.lu_mark) {
            w.suffix = self.lu.updates_since(b);
        }
        w
    }

    /// Start the next solve from `w` (no-op when it is the current basis). When the
    /// factorisation `w` was taken under is still current (a strong-branching child
    /// back to its parent, a plunge back up), the updates made since are dropped
    /// instead of factorising again; a basis with the current basic columns keeps the
    /// factorisation as it is.
    pub fn restore(&mut self, w: &WarmStart) {
        if w.basis.head == self.head && w.basis.status == self.status {
            return;
        }
        let updatable =
            self.factored && w.weights.len() == self.m && w.basis.status.len() == self.n + self.m;
        let keep = updatable
            && (w.basis.head == self.head
                || w.lu_mark.is_some_and(|k| self.lu.truncate(k))
                || w.suffix.as_ref().is_some_and(|s| self.lu.replay(s)));
        if keep {
            for &j in &self.head {
                self.pos[j] = NONE;
            }
            self.head.clone_from(&w.basis.head);
            for (i, &j) in self.head.iter().enumerate() {
                self.pos[j] = i;
            }
            self.status.clone_from(&w.basis.status);
            self.weights.copy_from_slice(&w.weights);
            return;
        }
        if updatable && self.pivot_into(w) {
            self.restores_by_updates += 1;
            return;
        }
        self.set_basis(&w.basis);
        if !self.factored && w.weights.len() == self.m {
            self.weights.copy_from_slice(&w.weights);
        }
    }

    /// Reach the basis of `w` from the current one by eta updates, one per column that
    /// is basic in `w` only, when there are at most [`PIVOT_INTO_MAX`] of them (a node
    /// of the same tree usually differs in a few): each replaces, among the positions
    /// whose column is not basic in `w`, the one with the largest entry of its FTRAN.
    /// `false` when the bases differ more, the eta file would pass [`REFACTOR`], or a
    /// pivot is below [`PIVOT_INTO_TOL`] of its column or 1e-9, or an update fails its
    /// determinant check (the head is then partly moved, and
    /// [`set_basis`](Self::set_basis) factorises afresh).
    fn pivot_into(&mut self, w: &WarmStart) -> bool {
        let entering: Vec<usize> = w
            .basis
            .head
            .iter()
            .copied()
            .filter(|&j| j < self.n + self.m && self.pos[j] == NONE)
            .collect();
        let mut leaving: Vec<usize> = (0..self.m)
            .filter(|&i| w.basis.status[self.head[i]] != ColStatus::Basic)
            .collect();
        if entering.is_empty()
            || entering.len() != leaving.len()
            || entering.len() > PIVOT_INTO_MAX
            || self.lu.updates() + entering.len() >= REFACTOR
        {
            return false;
        }
        let mut alpha = vec![0.0; self.m];
        let mut nz = Vec::new();
        for &q in &entering {
            alpha.iter_mut().for_each(|a| *a = 0.0);
            let a = column_of(&self.col_idx, &self.col_start, &self.logical, self.n, q);
            for &(i, v) in a {
                alpha[i] += v;
            }
            self.lu.keep_spike(a);
            self.lu.ftran(&mut alpha);
            let big = alpha.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let Some((k, r)) = leaving
                .iter()
                .copied()
                .enumerate()
                .max_by(|a, b| crate::milp::cmp_f64(alpha[a.1].abs(), alpha[b.1].abs()))
            else {
                return false;
            };
            // NaN fails both tests; a zero column (singular target) fails the first.
            let piv = alpha[r].abs();
            let stable = piv > 1e-9 && piv >= PIVOT_INTO_TOL * big;
            if !stable {
                return false;
            }
            lu::nonzeros_into(&alpha[..self.m], &mut nz);
            self.lu.update(r, &alpha, &nz, a);
            if self.lu.due() {
                // A Forrest–Tomlin update failed its check: factorise afresh.
                return false;
            }
            leaving.swap_remove(k);
            let out = self.head[r];
            self.pos[out] = NONE;
            self.head[r] = q;
            self.pos[q] = r;
        }
        self.status.clone_from(&w.basis.status);
        for (i, &j) in w.basis.head.iter().enumerate() {
            self.weights[self.pos[j]] = w.weights[i];
        }
        true
    }

    /// Start the next solve from `b`. Dual steepest-edge weights are reset unless `b` is
    /// the current basis. Every basis passed here is one of this LP's own
    /// ([`basis`](Self::basis), [`slack_basis`](Self::slack_basis), a parent node's warm
    /// start; the module is crate-private), so a basis of the wrong shape or with
    /// inconsistent statuses is a bug: `debug_assert!`, and the current basis is kept.
    pub fn set_basis(&mut self, b: &Basis) {
        let nm = self.n + self.m;
        if b.head == self.head && b.status == self.status {
            return;
        }
        if b.head.len() != self.m || b.status.len() != nm {
            debug_assert!(false, "set_basis: basis of the wrong shape");
            return;
        }
        let mut pos = vec![NONE; nm];
        for (i, &j) in b.head.iter().enumerate() {
            if j >= nm || pos[j] != NONE || b.status[j] != ColStatus::Basic {
                debug_assert!(false, "set_basis: head entry {i} inconsistent");
                return;
            }
            pos[j] = i;
        }
        if b.status.iter().filter(|s| **s == ColStatus::Basic).count() != self.m {
            debug_assert!(false, "set_basis: basic count differs from the row count");
            return;
        }
        self.head = b.head.clone();
        self.status = b.status.clone();
        self.pos = pos;
        self.weights.iter_mut().for_each(|w| *w = 1.0);
        self.factored = false;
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
            RunEnd::Optimal => {
                self.refine_primal();
                self.optimal_point()
            }
            RunEnd::Cutoff(bound) => SimplexOutcome::Cutoff { bound },
            RunEnd::Infeasible => SimplexOutcome::Infeasible,
            RunEnd::TimeLimit => SimplexOutcome::TimeLimit,
            RunEnd::Failed => SimplexOutcome::Failed,
            RunEnd::Capped => SimplexOutcome::Capped,
            RunEnd::Artificial => self.classify(),
        }
    }

    /// The structural part of the current (optimal) point and its objective.
    fn optimal_point(&self) -> SimplexOutcome {
        let x: Vec<f64> = (0..self.n)
            .map(|j| self.x[j].clamp(self.lo[j], self.hi[j]))
            .collect();
        let objective = self.objective_at(&x);
        SimplexOutcome::Optimal { x, objective }
    }

    /// Decide a solve that ended on artificial bounds with the feasibility LP and the ray
    /// LP (module docs). Neither needs artificial bounds: the feasibility LP has zero
    /// reduced costs, and every column of the ray LP is boxed.
    fn classify(&self) -> SimplexOutcome {
        let mut feas = self.clone();
        feas.cost.iter_mut().for_each(|c| *c = 0.0);
        match feas.run(f64::INFINITY) {
            RunEnd::Optimal => {}
            RunEnd::Infeasible => return SimplexOutcome::Infeasible,
            RunEnd::TimeLimit => return SimplexOutcome::TimeLimit,
            RunEnd::Capped => return SimplexOutcome::Capped,
            _ => return SimplexOutcome::Failed,
        }
        let mut ray = self.clone();
        for j in 0..self.n + self.m {
            let (l, h) = (self.lo[j], self.hi[j]);
            // A free row (both sides infinite) still gets a box that cannot bind:
            // |a_i d| <= sum |a_ij| when |d| <= 1.
            let reach = if j < self.n {
                1.0
            } else {
                let i = j - self.n;
                1.0 + self.row_idx[self.row_start[i]..self.row_start[i + 1]]
                    .iter()
                    .map(|&(_, a)| a.abs())
                    .sum::<f64>()
            };
            ray.lo[j] = if l.is_finite() { 0.0 } else { -reach };
            ray.hi[j] = if h.is_finite() { 0.0 } else { reach };
        }
        ray.offset = 0.0;
        match ray.run(f64::INFINITY) {
            RunEnd::Optimal => {
                let scale = self.cost.iter().fold(1.0f64, |a, c| a.max(c.abs()));
                if ray.objective() < -1e-7 * scale {
                    return SimplexOutcome::Unbounded;
                }
            }
            RunEnd::TimeLimit => return SimplexOutcome::TimeLimit,
            RunEnd::Capped => return SimplexOutcome::Capped,
            _ => return SimplexOutcome::Failed,
        }
        // Feasible and bounded: the optimum is a vertex beyond the artificial box.
        for big in ARTIFICIAL_LADDER {
            let mut wide = self.clone();
            wide.artificial_bound = big;
            match wide.run(f64::INFINITY) {
                RunEnd::Optimal => {
                    wide.refine_primal();
                    return wide.optimal_point();
                }
                RunEnd::Artificial => continue,
                RunEnd::TimeLimit => return SimplexOutcome::TimeLimit,
                RunEnd::Capped => return SimplexOutcome::Capped,
                _ => return SimplexOutcome::Failed,
            }
        }
        SimplexOutcome::Failed
    }
}

#[cfg(test)]
impl DualSimplex {
    /// Perturb the costs after the first pivot, degenerate or not, instead of after
    /// [`dual::PERTURB_AFTER`] degenerate ones.
    fn perturb_after_first_pivot(&mut self) {
        self.perturb_after = 0;
        self.perturb_again = 0;
    }

    /// Take the LU's hypersparse solve paths whatever the basis size.
    fn force_sparse_solves(&mut self) {
        self.lu.force_sparse = true;
    }
}

/// Column `j` of `[A  −I]` from the parts of a [`DualSimplex`]: structural from the
/// CSC arrays, logical from `logical` (a free function, for borrows beside its LU).
fn column_of<'a>(
    col_idx: &'a [(usize, f64)],
    col_start: &[usize],
    logical: &'a [(usize, f64)],
    n: usize,
    j: usize,
) -> &'a [(usize, f64)] {
    if j < n {
        &col_idx[col_start[j]..col_start[j + 1]]
    } else {
        &logical[j - n..=j - n]
    }
}

#[cfg(test)]
mod tests;

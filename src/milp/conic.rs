//! The continuous relaxation of a [`MilpProblem`] under node bounds, solved by Clarabel.
//!
//! At a branch-and-bound node every variable has bounds `lo_j <= x_j <= hi_j` (integrality
//! dropped). Variables with `lo_j = hi_j` (fixed binaries, fixed initial states) are
//! substituted out, so the LP/QP only has the free columns. Each row
//! `l_r <= a_r^T x <= u_r` becomes, after substitution, `l'_r <= a'_r^T x' <= u'_r`; a side
//! that holds for every `x'` in the box (activity bounds) is dropped, and a row whose
//! activity range misses `[l'_r, u'_r]` proves the node infeasible without an LP. What is
//! left is put in Clarabel's standard form
//!
//! minimise `1/2 x'^T P x' + q^T x'` s.t. `A x' + s = b`, `s in {0}^{m_eq} x R_+^{m_in}`
//!
//! (equalities in the zero cone, `<=` sides and finite variable bounds in the nonnegative
//! cone). Clarabel's status is mapped to [`LpOutcome`]: only `Solved`/`AlmostSolved` give a
//! point and a bound; (almost) primal infeasible is `Infeasible`, (almost) dual infeasible
//! is `Unbounded`, anything else is `Failed` — never a bogus optimum.

use super::model::{is_inf, MilpProblem, VarKind};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Absolute tolerance of the relaxation's presolve checks (scaled by `1 + |side|`).
const PRESOLVE_TOL: f64 = 1e-9;

/// Tuning of one Clarabel solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LpTuning {
    /// Interior-point iteration limit.
    pub max_iter: u32,
    /// Relative and absolute duality-gap tolerance.
    pub tol_gap: f64,
    /// Primal/dual feasibility tolerance.
    pub tol_feas: f64,
    /// Ruiz equilibration on/off.
    pub equilibrate: bool,
    /// Wall-time limit of the solve in seconds (Clarabel's `time_limit`).
    pub time_limit: f64,
}

impl Default for LpTuning {
    fn default() -> Self {
        LpTuning {
            max_iter: 100,
            tol_gap: 1e-8,
            tol_feas: 1e-8,
            equilibrate: true,
            time_limit: f64::INFINITY,
        }
    }
}

impl LpTuning {
    /// A more conservative setting used to retry a failed solve.
    pub fn fallback(&self) -> Self {
        LpTuning {
            max_iter: self.max_iter.max(400),
            tol_gap: self.tol_gap.max(1e-7),
            tol_feas: self.tol_feas.max(1e-7),
            equilibrate: !self.equilibrate,
            time_limit: self.time_limit,
        }
    }
}

/// How a relaxation solve ended.
#[derive(Clone, Debug, PartialEq)]
pub enum LpOutcome {
    /// Solved: the point (all variables, clipped to the node box), its objective and a
    /// lower bound (the smaller of the primal and dual objectives).
    Optimal {
        /// Relaxation solution, one entry per variable of the problem.
        x: Vec<f64>,
        /// Objective value at `x` (with the offset).
        objective: f64,
        /// Lower bound on the relaxation's optimum.
        bound: f64,
    },
    /// The relaxation (hence the node) has no feasible point.
    Infeasible,
    /// The relaxation is unbounded below.
    Unbounded,
    /// Clarabel failed (iteration limit, numerical error).
    Failed,
    /// The time limit stopped the solve: nothing is known about the relaxation.
    Stopped,
}

/// The free columns of the node and the constant contributions of the fixed ones.
struct Columns {
    /// For each variable, its column in the reduced LP (`None` if fixed).
    col: Vec<Option<usize>>,
    /// Variable index of each reduced column.
    var: Vec<usize>,
}

fn columns(lo: &[f64], hi: &[f64]) -> Columns {
    let mut col = Vec::with_capacity(lo.len());
    let mut var = Vec::new();
    for (j, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if h - l <= 1e-12 * (1.0 + l.abs()) {
            col.push(None);
        } else {
            col.push(Some(var.len()));
            var.push(j);
        }
    }
    Columns { col, var }
}

/// Reduced objective: (P triplets, q, constant).
#[allow(clippy::type_complexity)]
fn objective(
    p: &MilpProblem,
    cols: &Columns,
    lo: &[f64],
) -> (Vec<(usize, usize, f64)>, Vec<f64>, f64) {
    let mut q = vec![0.0; cols.var.len()];
    let mut constant = p.objective_offset;
    for &(j, c) in &p.objective {
        match cols.col[j] {
            Some(k) => q[k] += c,
            None => constant += c * lo[j],
        }
    }
    let mut pt = Vec::new();
    for &(i, j, v) in &p.quadratic {
        match (cols.col[i], cols.col[j]) {
            (Some(a), Some(b)) => pt.push((a.min(b), a.max(b), v)),
            (Some(a), None) => q[a] += v * lo[j],
            (None, Some(b)) => q[b] += v * lo[i],
            (None, None) if i == j => constant += 0.5 * v * lo[i] * lo[i],
            (None, None) => constant += v * lo[i] * lo[j],
        }
    }
    (pt, q, constant)
}

/// Constraint rows of the reduced problem, in triplet form.
#[derive(Default)]
struct Rows {
    eq: Vec<(Vec<(usize, f64)>, f64)>,
    le: Vec<(Vec<(usize, f64)>, f64)>,
}

/// Reduce the rows; `None` when a row is infeasible over the box.
fn rows(p: &MilpProblem, cols: &Columns, lo: &[f64], hi: &[f64]) -> Option<Rows> {
    let mut out = Rows::default();
    for r in &p.rows {
        let mut free = Vec::with_capacity(r.coeffs.len());
        let (mut fixed, mut amin, mut amax) = (0.0, 0.0, 0.0);
        for &(j, a) in &r.coeffs {
            if a == 0.0 {
                continue;
            }
            match cols.col[j] {
                None => fixed += a * lo[j],
                Some(k) => {
                    free.push((k, a));
                    let (l, h) = (lo[j], hi[j]);
                    let (mn, mx) = if a > 0.0 {
                        (a * l, a * h)
                    } else {
                        (a * h, a * l)
                    };
                    amin += if is_inf(mn) { f64::NEG_INFINITY } else { mn };
                    amax += if is_inf(mx) { f64::INFINITY } else { mx };
                }
            }
        }
        let lower = if is_inf(r.lower) {
            f64::NEG_INFINITY
        } else {
            r.lower - fixed
        };
        let upper = if is_inf(r.upper) {
            f64::INFINITY
        } else {
            r.upper - fixed
        };
        if amin > upper + PRESOLVE_TOL * (1.0 + upper.abs())
            || amax < lower - PRESOLVE_TOL * (1.0 + lower.abs())
        {
            return None;
        }
        let need_upper = upper.is_finite() && amax > upper;
        let need_lower = lower.is_finite() && amin < lower;
        if free.is_empty() {
            continue;
        }
        if lower == upper && (need_upper || need_lower) {
            out.eq.push((free, upper));
            continue;
        }
        if need_upper {
            let mut c = free.clone();
            let b = tighten_binaries(p, cols, (lo, hi), &mut c, upper);
            out.le.push((c, b));
        }
        if need_lower {
            let mut c: Vec<(usize, f64)> = free.iter().map(|&(k, a)| (k, -a)).collect();
            let b = tighten_binaries(p, cols, (lo, hi), &mut c, -lower);
            out.le.push((c, b));
        }
    }
    Some(out)
}

/// Big-M coefficient tightening of a `<=` row over the node box (see
/// [`super::presolve`]): shrink each binary's coefficient until the row is tight for the
/// binary's non-binding value. Returns the new right-hand side.
fn tighten_binaries(
    p: &MilpProblem,
    cols: &Columns,
    (lo, hi): (&[f64], &[f64]),
    coeffs: &mut [(usize, f64)],
    mut b: f64,
) -> f64 {
    let (mut u, mut big) = (0.0, 0.0f64);
    for &(k, a) in coeffs.iter() {
        let j = cols.var[k];
        let t = if a > 0.0 { a * hi[j] } else { a * lo[j] };
        u += t;
        big = big.max(t.abs());
    }
    // A huge term would leave no digits of the others in `u`.
    if big >= 1e10 || big.is_nan() || is_inf(u) {
        return b;
    }
    for c in coeffs.iter_mut() {
        let j = cols.var[c.0];
        if p.vars[j].kind == VarKind::Continuous || lo[j] != 0.0 || hi[j] != 1.0 {
            continue;
        }
        let a = c.1;
        let margin = 1e-9 * (1.0 + b.abs());
        if a > 0.0 {
            let rest = u - a;
            let d = b - rest - margin;
            if d > 0.0 && a - d >= 0.0 {
                c.1 = a - d;
                b -= d;
                u -= d;
            }
        } else if a < 0.0 {
            let d = b - a - u - margin;
            if d > 0.0 && a + d <= 0.0 {
                c.1 = a + d;
            }
        }
    }
    b
}

/// Column-compressed matrix from (row, col, value) triplets (duplicates summed).
fn csc(m: usize, n: usize, t: Vec<(usize, usize, f64)>) -> CscMatrix<f64> {
    let mut i = Vec::with_capacity(t.len());
    let mut j = Vec::with_capacity(t.len());
    let mut v = Vec::with_capacity(t.len());
    for (r, c, x) in t {
        i.push(r);
        j.push(c);
        v.push(x);
    }
    CscMatrix::new_from_triplets(m, n, i, j, v)
}

/// Solve the relaxation of `problem` over the box `[lo, hi]`.
///
/// `lo`/`hi` must have one entry per variable with `lo <= hi` (the caller's node bounds).
pub fn solve_relaxation(
    problem: &MilpProblem,
    lo: &[f64],
    hi: &[f64],
    tuning: &LpTuning,
) -> LpOutcome {
    let cols = columns(lo, hi);
    let Some(rows) = rows(problem, &cols, lo, hi) else {
        return LpOutcome::Infeasible;
    };
    let (pt, q, constant) = objective(problem, &cols, lo);
    let n = cols.var.len();
    let fill = |x: &[f64]| -> Vec<f64> {
        let mut full = lo.to_vec();
        for (k, &j) in cols.var.iter().enumerate() {
            full[j] = x[k].clamp(lo[j], hi[j]);
        }
        full
    };
    if n == 0 {
        let x = fill(&[]);
        let objective = problem.objective_value(&x);
        return LpOutcome::Optimal {
            x,
            objective,
            bound: objective,
        };
    }
    let mut a = Vec::new();
    let mut b = Vec::new();
    for (coeffs, rhs) in rows.eq.iter().chain(rows.le.iter()) {
        let r = b.len();
        a.extend(coeffs.iter().map(|&(k, v)| (r, k, v)));
        b.push(*rhs);
    }
    for (k, &j) in cols.var.iter().enumerate() {
        if !is_inf(hi[j]) {
            a.push((b.len(), k, 1.0));
            b.push(hi[j]);
        }
        if !is_inf(lo[j]) {
            a.push((b.len(), k, -1.0));
            b.push(-lo[j]);
        }
    }
    if b.is_empty() {
        // Clarabel needs at least one constraint: add the trivial 0 <= 1.
        b.push(1.0);
    }
    let m = b.len();
    let mut cones = Vec::with_capacity(2);
    if !rows.eq.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(rows.eq.len()));
    }
    cones.push(SupportedConeT::NonnegativeConeT(m - rows.eq.len()));
    let pm = csc(n, n, pt);
    let am = csc(m, n, a);
    let settings = clarabel_settings(tuning);
    let Ok(mut solver) = DefaultSolver::new(&pm, &q, &am, &b, &cones, settings) else {
        return LpOutcome::Failed;
    };
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = fill(&sol.x);
            if x.iter().any(|v| !v.is_finite()) {
                return LpOutcome::Failed;
            }
            let objective = problem.objective_value(&x);
            let mut bound = sol.obj_val.min(sol.obj_val_dual) + constant;
            if !bound.is_finite() {
                return LpOutcome::Failed;
            }
            if bound > objective {
                bound = objective;
            }
            LpOutcome::Optimal {
                x,
                objective,
                bound,
            }
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            LpOutcome::Infeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => LpOutcome::Unbounded,
        SolverStatus::MaxTime => LpOutcome::Stopped,
        _ => LpOutcome::Failed,
    }
}

fn clarabel_settings(t: &LpTuning) -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        max_iter: t.max_iter,
        tol_gap_abs: t.tol_gap,
        tol_gap_rel: t.tol_gap,
        tol_feas: t.tol_feas,
        equilibrate_enable: t.equilibrate,
        presolve_enable: false,
        max_threads: 1,
        time_limit: t.time_limit,
        // Node LPs need ~1e-8 accuracy, not Clarabel's 1e-13 refinement default:
        // fewer refinement solves per IPM iteration (paper step 1: ~10% less time).
        iterative_refinement_max_iter: 3,
        iterative_refinement_reltol: 1e-10,
        iterative_refinement_abstol: 1e-10,
        ..DefaultSettings::default()
    }
}

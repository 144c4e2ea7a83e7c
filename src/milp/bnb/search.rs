//! The tree search: node queue, processing of one node, limits and the final status.

use super::super::clock::{Clock, Deadline};
use super::super::conic::{solve_relaxation, LpOutcome, LpTuning};
use super::super::model::{MilpProblem, ObjectiveSense, VarKind};
use super::super::presolve::{
    fixes_enough, narrowed, presolve, probe, probe_presolve, Presolved, Probing,
};
use super::super::propagate::{propagate, propagate_from, ColumnRows};
use super::super::simplex::{Basis, DualSimplex, SimplexOutcome, SimplexSettings, WarmStart};
use super::memory::{basis_keys, memory_keys, BranchingMemory};
use super::pseudocost::{Inferences, PseudoCosts};
use super::strong::ChildEval;
use super::{BnbSettings, LpEngine, MilpSolution, SolveStatus, IPM_MIN_ROWS, IPM_MIN_TIME};
use crate::milp::cmp_f64;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::sync::Arc;

/// How the node was reached from its parent (for pseudo-cost updates).
#[derive(Clone, Copy, Debug)]
struct Branch {
    pos: usize,
    up: bool,
    dist: f64,
    parent_bound: f64,
}

/// An open node: bounds of the integer variables (by position) and the parent's bound.
#[derive(Clone, Debug)]
pub(super) struct Node {
    id: usize,
    pub(super) depth: usize,
    pub(super) bound: f64,
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
    branch: Option<Branch>,
    /// Relaxation already solved by strong branching: (x, bound).
    pub(super) cached: Option<(Vec<f64>, f64)>,
    /// Simplex basis to start the node's relaxation from (its parent's), or for a cached
    /// node the basis of its solved relaxation.
    pub(super) warm: Option<Arc<WarmStart>>,
    /// Propagated (unpadded) box of all variables to start the node's propagation from
    /// (its parent's), or for a cached node its own.
    pub(super) pbox: Option<NodeBox>,
}

/// A shared box `(lower, upper)` over all variables.
pub(super) type NodeBox = Arc<(Vec<f64>, Vec<f64>)>;

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// Max-heap order: the smallest bound is the greatest; then deeper, then older.
    fn cmp(&self, other: &Self) -> Ordering {
        cmp_f64(other.bound, self.bound)
            .then(self.depth.cmp(&other.depth))
            .then(other.id.cmp(&self.id))
    }
}

/// Solve a validated problem with validated settings: the search runs on the
/// minimisation form ([`MilpProblem::normalized`]); the final point is evaluated on the
/// original rows and bounds, and objective and bound are reported in the problem's sense.
pub(super) fn solve(
    problem: &MilpProblem,
    s: &BnbSettings,
    start: Option<&[f64]>,
    memory: Option<&mut BranchingMemory>,
) -> MilpSolution {
    let clock = Clock::start();
    let p = problem.normalized();
    let mut sol = solve_min(&p, s, start, memory, clock, true);
    if let Some(x) = sol.x.as_mut() {
        for (xj, v) in x.iter_mut().zip(&p.vars) {
            if v.kind != VarKind::Continuous {
                *xj = xj.round();
            }
            *xj = xj.clamp(v.lower, v.upper);
        }
        if sol.objective.is_some() {
            let z = p.objective_value(x);
            sol.objective = Some(z);
            if sol.status == SolveStatus::Optimal {
                sol.best_bound = sol.best_bound.min(z);
            }
        }
    }
    if problem.sense == ObjectiveSense::Maximize {
        sol.objective = sol.objective.map(|z| -z);
        sol.best_bound = -sol.best_bound;
    }
    sol.time_ms = clock.millis();
    sol
}

/// `p` has no objective: every feasible point is optimal.
fn is_feasibility(p: &MilpProblem) -> bool {
    p.objective.iter().all(|&(_, c)| c == 0.0) && p.quadratic.is_empty()
}

/// [`solve`] on the minimisation form `p`; `may_restart`: a problem without objective
/// may start over once on probing's hull (see [`Search::probing_stops_open_root`]).
fn solve_min(
    p: &MilpProblem,
    s: &BnbSettings,
    start: Option<&[f64]>,
    memory: Option<&mut BranchingMemory>,
    clock: Clock,
    may_restart: bool,
) -> MilpSolution {
    // Probing's hull at the presolve pays on problems with an objective, whose bound it
    // raises; on a problem without one the search probes only where it would otherwise
    // branch (`probing_stops_open_root`).
    let hull = s.presolve_passes > 0 && !is_feasibility(p);
    let p = if s.presolve_passes > 0 {
        let presolved = match presolve(p, s.presolve_passes) {
            Presolved::Problem(q) if hull => {
                probe_presolve(&q, s.presolve_passes, &Deadline::new(clock, s.time_limit))
            }
            other => other,
        };
        match presolved {
            Presolved::Problem(q) => q,
            Presolved::Infeasible => {
                return MilpSolution {
                    status: SolveStatus::Infeasible,
                    x: None,
                    objective: None,
                    best_bound: f64::INFINITY,
                    nodes: 0,
                    time_ms: clock.millis(),
                    lp_count: 0,
                    simplex_iterations: 0,
                    clarabel_fallbacks: 0,
                }
            }
        }
    } else {
        p.clone()
    };
    if let Some(sol) = ipm_first(&p, s, clock) {
        return sol;
    }
    let mut search = Search::new(&p, s);
    search.clock = clock;
    search.probed = hull;
    search.may_restart = may_restart;
    let keys = memory.as_ref().map(|m| {
        let keys = memory_keys(&p, &search.ints);
        search.pc.recall(m, &keys);
        keys
    });
    if let Some(x) = start {
        search.offer_start(x);
    }
    // The root LP starts from the root basis the previous solve left.
    let columns = memory.as_ref().map(|m| {
        let columns = basis_keys(&p);
        if let (Some(sx), Some(b)) = (search.simplex.as_mut(), m.recall_basis(&p, &columns)) {
            sx.set_basis(&b);
        }
        columns
    });
    let mut sol = search.run();
    if let Some((lo, hi)) = search.restart.take() {
        // The root's heuristics found nothing and probing fixed enough binaries: start
        // over on the narrowed problem, presolved again, counting the work done so far.
        let s = BnbSettings {
            node_limit: s.node_limit.saturating_sub(sol.nodes),
            ..s.clone()
        };
        let mut again = solve_min(&narrowed(&p, &lo, &hi), &s, start, memory, clock, false);
        again.nodes += sol.nodes;
        again.lp_count += sol.lp_count;
        again.simplex_iterations += sol.simplex_iterations;
        again.clarabel_fallbacks += sol.clarabel_fallbacks;
        return again;
    }
    if let (Some(m), Some(keys), Some(columns)) = (memory, keys, columns) {
        search.pc.remember(m, &keys);
        if let Some(b) = search.root_basis.take() {
            m.remember_basis(&b, &columns);
        }
    }
    if sol.status == SolveStatus::Unbounded {
        // The relaxation is unbounded: the MILP is unbounded if it is feasible at all.
        let mut feas = p.clone();
        feas.objective.clear();
        feas.quadratic.clear();
        feas.objective_offset = 0.0;
        let mut s2 = s.clone();
        s2.abs_gap = 1.0;
        let mut search2 = Search::new(&feas, &s2);
        search2.clock = search.clock;
        search2.lp_count = search.lp_count;
        search2.nodes = search.nodes;
        search2.simplex_iterations = search.simplex_iterations;
        search2.simplex_failures = search.simplex_failures;
        let f = search2.run();
        sol = MilpSolution {
            status: match f.status {
                SolveStatus::Optimal => SolveStatus::Unbounded,
                other => other,
            },
            x: f.x,
            objective: None,
            best_bound: f64::NEG_INFINITY,
            nodes: f.nodes,
            time_ms: search.clock.millis(),
            lp_count: f.lp_count,
            simplex_iterations: f.simplex_iterations,
            clarabel_fallbacks: f.clarabel_fallbacks,
        };
        if sol.status == SolveStatus::Infeasible {
            sol.best_bound = f64::INFINITY;
        }
    }
    sol
}

/// [`LpEngine::Auto`] on a linear program of [`IPM_MIN_ROWS`] rows or more under a time
/// limit of [`IPM_MIN_TIME`] or more (`None` on any other problem): Clarabel over the
/// root box. Its point is the answer when it is optimal and feasible within `feas_tol`
/// on the rows and bounds (`None` otherwise: the search then starts over with the
/// simplex), or the time limit stopped it (then a `LimitReached` without a point).
fn ipm_first(p: &MilpProblem, s: &BnbSettings, clock: Clock) -> Option<MilpSolution> {
    // On the limit as set, not on the time left: the choice must not depend on speed.
    if s.lp_engine != LpEngine::Auto
        || p.rows.len() < IPM_MIN_ROWS
        || s.time_limit < IPM_MIN_TIME
        || p.vars.iter().any(|v| v.kind != VarKind::Continuous)
    {
        return None;
    }
    let lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
    let hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
    let deadline = Deadline::new(clock, s.time_limit);
    let tuning = LpTuning {
        max_iter: s.lp_max_iter,
        tol_gap: s.lp_tol,
        tol_feas: s.lp_tol,
        equilibrate: true,
        time_limit: deadline.remaining(),
    };
    let solution = |status, x: Option<Vec<f64>>, z: Option<f64>, bound| MilpSolution {
        status,
        x,
        objective: z,
        best_bound: bound,
        nodes: 1,
        time_ms: clock.millis(),
        lp_count: 1,
        simplex_iterations: 0,
        clarabel_fallbacks: 0,
    };
    match solve_relaxation(p, &lo, &hi, &tuning) {
        LpOutcome::Optimal { x, .. } if p.is_feasible_within(&x, s.feas_tol) => {
            let z = p.objective_value(&x);
            z.is_finite()
                .then(|| solution(SolveStatus::Optimal, Some(x), Some(z), z))
        }
        LpOutcome::Stopped => Some(solution(
            SolveStatus::LimitReached,
            None,
            None,
            f64::NEG_INFINITY,
        )),
        _ => None,
    }
}

/// After this many node roundings in a row found no point (an MPC step that is
/// infeasible, or whose shifted plan no longer fits), the rounding and its LP run only
/// at every this-many-th node until one succeeds. Callgrind on the paper experiment
/// (6 runs): 9.3% fewer instructions at 8 (4: 8.9%, 16: 6.7%), the same closed-loop
/// outcomes (satisfied runs, fallbacks, mean robustness); the quick STL suite's node
/// counts within ±3.
const ROUNDING_BACKOFF: usize = 8;

/// State of one branch-and-bound run.
pub(super) struct Search<'a> {
    pub(super) p: &'a MilpProblem,
    pub(super) s: &'a BnbSettings,
    /// Variable index of each integer position.
    pub(super) ints: Vec<usize>,
    pub(super) root_lo: Vec<f64>,
    pub(super) root_hi: Vec<f64>,
    pub(super) clock: Clock,
    pub(super) incumbent: Option<(Vec<f64>, f64)>,
    heap: BinaryHeap<Node>,
    pub(super) pc: PseudoCosts,
    /// Inference history (used for branching on problems without objective).
    pub(super) inferences: Inferences,
    /// The objective is zero: every feasible point is optimal, every gain zero.
    pub(super) feasibility: bool,
    /// Integer bounds the last [`Search::propagate_node`] tightened.
    pub(super) last_inferences: usize,
    pub(super) nodes: usize,
    pub(super) lp_count: usize,
    next_id: usize,
    /// Smallest bound of a node given up for numerical reasons (+inf if none).
    lost_bound: f64,
    pub(super) tuning: LpTuning,
    /// The root relaxation was unbounded.
    unbounded: bool,
    /// The warm-started dual simplex (linear objectives, [`LpEngine::Simplex`]).
    pub(super) simplex: Option<DualSimplex>,
    /// Relaxations the simplex handed to Clarabel.
    pub(super) simplex_failures: usize,
    /// Simplex pivots so far.
    pub(super) simplex_iterations: usize,
    /// The basis of the root relaxation's optimum (for the branching memory).
    root_basis: Option<Basis>,
    /// Probing has run (once, at the root).
    probed: bool,
    /// Probing at an open root may ask for a restart (`restart`).
    may_restart: bool,
    /// The root box narrowed by probing's hull, to start over from (see
    /// [`Search::probing_stops_open_root`]).
    restart: Option<(Vec<f64>, Vec<f64>)>,
    /// A relaxation was stopped by the time limit.
    pub(super) timed_out: bool,
    /// Basis of the relaxation of the node being processed (for its children).
    pub(super) current_warm: Option<Arc<WarmStart>>,
    /// Node roundings in a row that found no point (see [`ROUNDING_BACKOFF`]).
    rounding_misses: usize,
    /// Propagated box of the node being processed (for its children).
    pub(super) current_box: Option<NodeBox>,
    /// Box of the last [`Search::propagate_node`] call.
    pub(super) last_box: Option<NodeBox>,
    pub(super) colrows: ColumnRows,
    /// Per integer position: (down-locks, up-locks), the rows that moving the variable
    /// down (up) can violate.
    pub(super) locks: Vec<(u32, u32)>,
}

impl<'a> Search<'a> {
    pub(super) fn new(p: &'a MilpProblem, s: &'a BnbSettings) -> Self {
        let ints: Vec<usize> = (0..p.vars.len())
            .filter(|&j| p.vars[j].kind != VarKind::Continuous)
            .collect();
        Search {
            p,
            s,
            root_lo: p.vars.iter().map(|v| v.lower).collect(),
            root_hi: p.vars.iter().map(|v| v.upper).collect(),
            pc: PseudoCosts::new(ints.len()),
            inferences: Inferences::new(ints.len()),
            feasibility: is_feasibility(p),
            last_inferences: 0,
            clock: Clock::start(),
            incumbent: None,
            heap: BinaryHeap::new(),
            nodes: 0,
            lp_count: 0,
            next_id: 0,
            lost_bound: f64::INFINITY,
            tuning: LpTuning {
                max_iter: s.lp_max_iter,
                tol_gap: s.lp_tol,
                tol_feas: s.lp_tol,
                equilibrate: true,
                time_limit: s.time_limit,
            },
            unbounded: false,
            simplex: match s.lp_engine {
                LpEngine::Simplex | LpEngine::Auto => DualSimplex::new(
                    p,
                    SimplexSettings {
                        primal_tol: s.lp_tol,
                        ..SimplexSettings::default()
                    },
                ),
                LpEngine::Clarabel => None,
            },
            simplex_failures: 0,
            simplex_iterations: 0,
            timed_out: false,
            locks: locks(p, &ints),
            current_warm: None,
            rounding_misses: 0,
            current_box: None,
            last_box: None,
            colrows: ColumnRows::new(p),
            root_basis: None,
            probed: false,
            may_restart: false,
            restart: None,
            ints,
        }
    }

    /// Prune threshold: nodes with a bound at or above it cannot improve enough.
    pub(super) fn cutoff(&self) -> f64 {
        match &self.incumbent {
            None => f64::INFINITY,
            Some((_, z)) => z - self.s.abs_gap.max(self.s.rel_gap * z.abs()),
        }
    }

    /// Round the integers of `x`; if the point is feasible, take it as incumbent when
    /// better. Returns whether it was feasible.
    pub(super) fn offer(&mut self, x: &[f64]) -> bool {
        let mut x = x.to_vec();
        for &j in &self.ints {
            if let Some(v) = x.get_mut(j) {
                *v = v.round();
            }
        }
        if !self.p.is_feasible_within(&x, self.s.feas_tol) {
            return false;
        }
        let z = self.p.objective_value(&x);
        if !z.is_finite() {
            return false;
        }
        if self.incumbent.as_ref().is_none_or(|(_, best)| z < *best) {
            self.incumbent = Some((x, z));
        }
        true
    }

    fn offer_start(&mut self, x: &[f64]) {
        if x.len() == self.p.vars.len() {
            let ok_int = self
                .ints
                .iter()
                .all(|&j| (x[j] - x[j].round()).abs() <= self.s.int_tol.max(1e-6));
            if ok_int && !self.offer(x) {
                // Infeasible as given (e.g. a shifted MPC plan after a disturbance): keep
                // its integer assignment and re-solve the continuous part.
                let (lo, hi) = (self.root_lo.clone(), self.root_hi.clone());
                self.fix_and_solve(x, &lo, &hi);
            }
        }
    }

    /// Relaxation over full bounds: the dual simplex from its current basis when
    /// available (a node whose bound reaches the cutoff comes back `Infeasible`, i.e.
    /// pruned), else or on its failure Clarabel, with one retry.
    pub(super) fn lp(&mut self, lo: &[f64], hi: &[f64]) -> LpOutcome {
        let deadline = Deadline::new(self.clock, self.s.time_limit);
        if self.timed_out || deadline.expired() {
            self.timed_out = true;
            return LpOutcome::Stopped;
        }
        self.lp_count += 1;
        let cutoff = self.cutoff();
        if let Some(sx) = self.simplex.as_mut() {
            sx.set_deadline(Some(deadline));
            let o = sx.solve(lo, hi, cutoff);
            self.simplex_iterations += sx.iterations;
            match o {
                SimplexOutcome::Optimal { x, objective } => {
                    return LpOutcome::Optimal {
                        x,
                        objective,
                        bound: objective,
                    }
                }
                SimplexOutcome::Cutoff { .. } | SimplexOutcome::Infeasible => {
                    return LpOutcome::Infeasible
                }
                SimplexOutcome::Unbounded => return LpOutcome::Unbounded,
                SimplexOutcome::TimeLimit => {
                    self.timed_out = true;
                    return LpOutcome::Stopped;
                }
                // Stopped by the caller's pivot cap (strong branching): nothing known,
                // and no failure of the simplex.
                SimplexOutcome::Capped => return LpOutcome::Failed,
                SimplexOutcome::Failed => {
                    self.simplex_failures += 1;
                    let slack = sx.slack_basis();
                    sx.set_basis(&slack);
                }
            }
        }
        let mut tuning = self.tuning;
        tuning.time_limit = deadline.remaining();
        let mut out = solve_relaxation(self.p, lo, hi, &tuning);
        if out == LpOutcome::Failed {
            self.lp_count += 1;
            let mut retry = tuning.fallback();
            retry.time_limit = deadline.remaining();
            out = solve_relaxation(self.p, lo, hi, &retry);
        }
        if out == LpOutcome::Stopped || (out == LpOutcome::Failed && deadline.expired()) {
            self.timed_out = true;
            return LpOutcome::Stopped;
        }
        out
    }

    /// The simplex's current basis, shared.
    pub(super) fn snapshot(&self) -> Option<Arc<WarmStart>> {
        self.simplex.as_ref().map(|sx| Arc::new(sx.warm_start()))
    }

    /// The simplex's current basis with the eta updates made since `base` (see
    /// [`WarmStart`]), shared.
    pub(super) fn snapshot_since(&self, base: &Option<Arc<WarmStart>>) -> Option<Arc<WarmStart>> {
        let sx = self.simplex.as_ref()?;
        Some(Arc::new(match base {
            Some(b) => sx.warm_start_since(b),
            None => sx.warm_start(),
        }))
    }

    /// Restart the simplex from `w` (if any).
    pub(super) fn restore(&mut self, w: &Option<Arc<WarmStart>>) {
        if let (Some(sx), Some(w)) = (self.simplex.as_mut(), w) {
            sx.restore(w);
        }
    }

    /// Full variable bounds of a node (continuous from the root).
    pub(super) fn full_bounds(&self, node: &Node) -> (Vec<f64>, Vec<f64>) {
        let mut lo = self.root_lo.clone();
        let mut hi = self.root_hi.clone();
        for (k, &j) in self.ints.iter().enumerate() {
            lo[j] = node.lo[k];
            hi[j] = node.hi[k];
        }
        (lo, hi)
    }

    fn root(&mut self) -> Option<Node> {
        let lo: Vec<f64> = self.ints.iter().map(|&j| self.root_lo[j]).collect();
        let hi: Vec<f64> = self.ints.iter().map(|&j| self.root_hi[j]).collect();
        if lo.iter().zip(&hi).any(|(l, h)| l > h) {
            return None;
        }
        Some(self.make_node(0, f64::NEG_INFINITY, lo, hi, None))
    }

    fn make_node(
        &mut self,
        depth: usize,
        bound: f64,
        lo: Vec<f64>,
        hi: Vec<f64>,
        branch: Option<Branch>,
    ) -> Node {
        self.next_id += 1;
        Node {
            id: self.next_id,
            depth,
            bound,
            lo,
            hi,
            branch,
            cached: None,
            warm: None,
            pbox: None,
        }
    }

    /// Lowest bound over the open nodes (and `extra`), lost nodes included.
    fn open_bound(&self, extra: Option<&Node>) -> f64 {
        let mut b = self.lost_bound;
        if let Some(n) = self.heap.peek() {
            b = b.min(n.bound);
        }
        if let Some(n) = extra {
            b = b.min(n.bound);
        }
        b
    }

    fn limit_hit(&self) -> bool {
        self.timed_out
            || self.nodes >= self.s.node_limit
            || self.clock.seconds() >= self.s.time_limit
    }

    /// The main loop.
    fn run(&mut self) -> MilpSolution {
        let mut next = self.root();
        let mut stopped = false;
        while let Some(node) = next.take().or_else(|| self.heap.pop()) {
            if node.bound >= self.cutoff() {
                continue;
            }
            if self.limit_hit() {
                self.heap.push(node);
                stopped = true;
                break;
            }
            self.nodes += 1;
            let children = self.process(node);
            if self.unbounded {
                return self.finish(SolveStatus::Unbounded);
            }
            if self.restart.is_some()
                || (self.nodes == 1 && !children.is_empty() && self.probing_stops_open_root())
            {
                self.heap.clear();
                return self.finish(if self.restart.is_some() {
                    // `solve_min` starts over; this status is not reported.
                    SolveStatus::LimitReached
                } else {
                    SolveStatus::Infeasible
                });
            }
            if self.timed_out {
                // The node whose relaxation was stopped went back to the queue; its
                // children (if strong branching had made them) keep their bounds.
                for (c, _) in children {
                    self.heap.push(c);
                }
                stopped = true;
                break;
            }
            next = self.enqueue(children);
            if let Some(n) = next.take() {
                next = self.keep_plunging(n);
            }
        }
        let status = if stopped {
            SolveStatus::LimitReached
        } else if self.lost_bound < self.cutoff() {
            SolveStatus::NumericalTrouble
        } else if self.incumbent.is_some() {
            SolveStatus::Optimal
        } else {
            SolveStatus::Infeasible
        };
        self.finish(status)
    }

    /// At the root, when its heuristics left no incumbent: probing the binaries
    /// (src/milp/presolve.rs, items 4 and 5). Returns whether the root is done: probing
    /// proved the problem infeasible, or (with `may_restart`) its hull fixed at least
    /// [`HULL_MIN_FIXED`](super::super::presolve::HULL_MIN_FIXED) of the free integer
    /// columns, and the narrowed box is left in `restart` for `solve_min` to start over
    /// from. Runs at most once: on a problem without objective from the root's pump once
    /// its roundings failed a few times (`PUMP_PROBE_AFTER`, heuristics.rs); else from
    /// `process` before the root's strong branching, or, when the root's relaxation
    /// failed and it was branched blindly, from `run` after it. Only with the presolve
    /// on (`presolve_passes > 0`).
    ///
    /// The restart is for problems without objective, whose presolve does not probe:
    /// there the search usually ends at the root's heuristics, before probing pays, and
    /// where it does not, the fixings decide the search (door-puzzle1-t14-feas: 96
    /// nodes before, 2 after, both roots counted; docs/milp.md).
    pub(super) fn probing_stops_open_root(&mut self) -> bool {
        if std::mem::replace(&mut self.probed, true)
            || self.incumbent.is_some()
            || self.timed_out
            || self.s.presolve_passes == 0
        {
            return false;
        }
        let deadline = Deadline::new(self.clock, self.s.time_limit);
        let mode = if self.may_restart {
            Probing::Hull
        } else {
            Probing::Verdict
        };
        let from = (&self.root_lo[..], &self.root_hi[..]);
        match probe(self.p, from.0, from.1, &deadline, mode) {
            None => true,
            Some((lo, hi)) if self.may_restart && fixes_enough(self.p, from, (&lo, &hi)) => {
                self.restart = Some((lo, hi));
                true
            }
            Some(_) => false,
        }
    }

    /// Continue the plunge with `n` unless its bound is in the worse half of the gap
    /// between the best open bound and the incumbent (then it is queued instead).
    fn keep_plunging(&mut self, n: Node) -> Option<Node> {
        let cutoff = self.cutoff();
        match self.heap.peek() {
            Some(best)
                if cutoff.is_finite() && n.bound - best.bound > 0.5 * (cutoff - best.bound) =>
            {
                self.heap.push(n);
                None
            }
            _ => Some(n),
        }
    }

    /// Push all children but the plunge child, which is returned.
    fn enqueue(&mut self, mut children: Vec<(Node, bool)>) -> Option<Node> {
        let mut plunge = None;
        while let Some((child, preferred)) = children.pop() {
            if preferred && plunge.is_none() {
                plunge = Some(child);
            } else {
                self.heap.push(child);
            }
        }
        plunge
    }

    fn finish(&mut self, status: SolveStatus) -> MilpSolution {
        let (x, objective) = match self.incumbent.take() {
            Some((x, z)) => (Some(x), Some(z)),
            None => (None, None),
        };
        let open = self.open_bound(None);
        let best_bound = match (status, objective) {
            (SolveStatus::Unbounded, _) => f64::NEG_INFINITY,
            (SolveStatus::Infeasible, _) => f64::INFINITY,
            (SolveStatus::Optimal, Some(z)) => open.min(z),
            (_, Some(z)) => open.min(z),
            (_, None) => open,
        };
        MilpSolution {
            status,
            x,
            objective,
            best_bound,
            nodes: self.nodes,
            time_ms: self.clock.millis(),
            lp_count: self.lp_count,
            simplex_iterations: self.simplex_iterations,
            clarabel_fallbacks: self.simplex_failures,
        }
    }

    /// Propagate, solve the relaxation, update the incumbent, return children
    /// `(node, is_plunge_candidate)`.
    fn process(&mut self, mut node: Node) -> Vec<(Node, bool)> {
        if let Some((x, bound)) = node.cached.take() {
            let (lo, hi) = self.full_bounds(&node);
            self.current_warm = node.warm.take();
            self.current_box = node.pbox.take();
            return self.after_lp(node, x, bound, &lo, &hi);
        }
        let propagated = self.propagate_node(&mut node);
        if let (Some(b), Some(_)) = (node.branch, &propagated) {
            self.inferences.record(b.pos, b.up, self.last_inferences);
        }
        let Some((lo, hi)) = propagated else {
            return Vec::new();
        };
        self.current_box = self.last_box.take();
        let warm = node.warm.take();
        self.restore(&warm);
        let out = self.lp(&lo, &hi);
        if node.depth == 0 && matches!(out, LpOutcome::Optimal { .. }) {
            self.root_basis = self.simplex.as_ref().map(|sx| sx.basis());
        }
        self.current_warm = self.snapshot();
        let (x, bound) = match out {
            LpOutcome::Stopped => {
                node.warm = warm;
                self.heap.push(node);
                return Vec::new();
            }
            LpOutcome::Infeasible => return Vec::new(),
            LpOutcome::Optimal { x, bound, .. } => (x, bound.max(node.bound)),
            LpOutcome::Unbounded if node.depth == 0 => {
                self.unbounded = true;
                return Vec::new();
            }
            LpOutcome::Unbounded | LpOutcome::Failed => return self.blind_branch(node),
        };
        if let Some(b) = node.branch {
            self.pc.record(b.pos, b.up, b.dist, bound - b.parent_bound);
        }
        self.after_lp(node, x, bound, &lo, &hi)
    }

    /// Propagate the node's bounds (integer bounds stored in the node); returns the full
    /// box for the relaxation, `None` if infeasible. Propagated bounds are not padded:
    /// the relaxation's optimum must be a point of the real rows (propagation only
    /// tightens within the feasibility tolerance, see `propagate`).
    pub(super) fn propagate_node(&mut self, node: &mut Node) -> Option<(Vec<f64>, Vec<f64>)> {
        self.last_box = None;
        self.last_inferences = 0;
        if self.s.propagation_passes == 0 {
            return Some(self.full_bounds(node));
        }
        let (mut lo, mut hi);
        if let Some(b) = node.pbox.take() {
            (lo, hi) = (b.0.clone(), b.1.clone());
            let mut changed = Vec::new();
            for (k, &j) in self.ints.iter().enumerate() {
                if node.lo[k] > lo[j] || node.hi[k] < hi[j] {
                    lo[j] = lo[j].max(node.lo[k]);
                    hi[j] = hi[j].min(node.hi[k]);
                    changed.push(j);
                }
            }
            if lo.iter().zip(&hi).any(|(l, h)| l > h) {
                return None;
            }
            let visits = self.s.propagation_passes * self.p.rows.len();
            if !propagate_from(self.p, &self.colrows, (&mut lo, &mut hi), &changed, visits) {
                return None;
            }
        } else {
            (lo, hi) = self.full_bounds(node);
            if !propagate(self.p, &mut lo, &mut hi, self.s.propagation_passes) {
                return None;
            }
        }
        self.last_box = Some(Arc::new((lo.clone(), hi.clone())));
        let mut tightened = 0;
        for (k, &j) in self.ints.iter().enumerate() {
            tightened += usize::from(node.lo[k] != lo[j] || node.hi[k] != hi[j]);
            node.lo[k] = lo[j];
            node.hi[k] = hi[j];
        }
        self.last_inferences = tightened;
        Some((lo, hi))
    }

    /// Incumbent update, heuristics and branching after the node's relaxation.
    fn after_lp(
        &mut self,
        mut node: Node,
        x: Vec<f64>,
        bound: f64,
        lo: &[f64],
        hi: &[f64],
    ) -> Vec<(Node, bool)> {
        if bound >= self.cutoff() {
            return Vec::new();
        }
        let frac = self.fractional(&x);
        if frac.is_empty() {
            if !self.offer(&x) && !self.fix_and_solve(&x, lo, hi) {
                let mut n = node;
                n.bound = bound;
                return self.blind_branch(n);
            }
            return Vec::new();
        }
        if !self.offer(&x) && !self.lock_round(&x) && self.incumbent.is_none() && node.depth > 0 {
            // No point yet: round with propagation and complete the continuous part
            // (one LP when the rounding met no conflict).
            if self.rounding_misses < ROUNDING_BACKOFF
                || self.nodes.is_multiple_of(ROUNDING_BACKOFF)
            {
                let (r, clean) = self.propagation_round(&x, lo, hi, 0);
                if clean && self.fix_and_solve(&r, lo, hi) {
                    self.rounding_misses = 0;
                } else {
                    self.rounding_misses += 1;
                }
            }
        }
        let freq = self.s.heuristic_frequency;
        if (node.depth == 0 || (freq > 0 && self.nodes.is_multiple_of(freq)))
            && (self.heuristics(&x, lo, hi, node.depth == 0) || bound >= self.cutoff())
        {
            return Vec::new();
        }
        // Probing before the root's strong branching, which it can spare an infeasible
        // problem. Unless it asks for a restart it only reads, so a feasible problem's
        // search is unchanged.
        if node.depth == 0 && self.probing_stops_open_root() {
            return Vec::new();
        }
        node.bound = bound;
        if self.timed_out {
            // Out of time after the relaxation: keep the node open with its bound.
            self.heap.push(node);
            return Vec::new();
        }
        self.branch(node, &frac, &x)
    }

    /// Fractional integer positions `(position, fractional part)`.
    fn fractional(&self, x: &[f64]) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for (k, &j) in self.ints.iter().enumerate() {
            let f = x[j] - x[j].floor();
            if f > self.s.int_tol && f < 1.0 - self.s.int_tol {
                out.push((k, f));
            }
        }
        out
    }

    /// Two children on the chosen variable (see `strong.rs`); the plunge goes to the
    /// cheaper side (on a problem without objective, to the side with more inferences).
    fn branch(&mut self, node: Node, frac: &[(usize, f64)], x: &[f64]) -> Vec<(Node, bool)> {
        let Some(choice) = self.choose(&node, frac, x) else {
            return Vec::new();
        };
        let (k, f) = (choice.pos, choice.frac);
        let v = x[self.ints[k]];
        let mut out = Vec::with_capacity(2);
        for (up, eval) in [(false, choice.down), (true, choice.up)] {
            let mut lo = node.lo.clone();
            let mut hi = node.hi.clone();
            if up {
                lo[k] = v.floor() + 1.0;
            } else {
                hi[k] = v.floor();
            }
            let child = match eval {
                ChildEval::Pruned => continue,
                ChildEval::Solved {
                    lo,
                    hi,
                    x,
                    bound,
                    warm,
                    pbox,
                    ..
                } => {
                    let mut c = self.make_node(node.depth + 1, bound, lo, hi, None);
                    c.cached = Some((x, bound));
                    c.warm = warm;
                    c.pbox = pbox;
                    c
                }
                ChildEval::Unknown => {
                    let b = Branch {
                        pos: k,
                        up,
                        dist: if up { 1.0 - f } else { f },
                        parent_bound: node.bound,
                    };
                    let mut c = self.make_node(node.depth + 1, node.bound, lo, hi, Some(b));
                    c.warm = self.current_warm.clone();
                    c.pbox = self.current_box.clone();
                    c
                }
            };
            out.push(child);
        }
        let prefer_up = if let [d, u] = out.as_slice() {
            if self.feasibility {
                // No objective: plunge into the side whose branchings tightened more
                // bounds (it settles, or fails, sooner).
                let (id, iu) = self.inferences.estimate(k);
                if id == iu {
                    f >= 0.5
                } else {
                    iu > id
                }
            } else if d.cached.is_some() && u.cached.is_some() {
                u.bound < d.bound
            } else {
                let (gd, gu) = self.pc.estimate(k, f);
                gu < gd || (gu == gd && f >= 0.5)
            }
        } else {
            true
        };
        let n = out.len();
        out.into_iter()
            .enumerate()
            .map(|(i, c)| {
                let is_up = c.lo[k] > node.lo[k];
                (c, n == 1 || (i < 2 && is_up == prefer_up))
            })
            .collect()
    }

    /// Branch without LP information on the first unfixed integer variable (after a
    /// relaxation failure); if all are fixed, the node is lost.
    fn blind_branch(&mut self, node: Node) -> Vec<(Node, bool)> {
        let Some(k) = (0..self.ints.len()).find(|&k| node.hi[k] > node.lo[k]) else {
            self.lost_bound = self.lost_bound.min(node.bound);
            return Vec::new();
        };
        let (l, h) = (node.lo[k], node.hi[k]);
        let split = if l.is_finite() {
            l
        } else if h.is_finite() {
            h - 1.0
        } else {
            0.0
        };
        let mut down_hi = node.hi.clone();
        down_hi[k] = split;
        let mut up_lo = node.lo.clone();
        up_lo[k] = split + 1.0;
        let down = self.make_node(node.depth + 1, node.bound, node.lo.clone(), down_hi, None);
        let up = self.make_node(node.depth + 1, node.bound, up_lo, node.hi, None);
        vec![(down, true), (up, false)]
    }
}

/// Per integer position: (down-locks, up-locks), the rows that moving the variable down
/// (up) can violate.
fn locks(p: &MilpProblem, ints: &[usize]) -> Vec<(u32, u32)> {
    let mut pos = vec![usize::MAX; p.vars.len()];
    for (k, &j) in ints.iter().enumerate() {
        pos[j] = k;
    }
    let mut locks = vec![(0u32, 0u32); ints.len()];
    for r in &p.rows {
        let (lf, uf) = (r.lower.is_finite(), r.upper.is_finite());
        for &(j, a) in &r.coeffs {
            let Some(l) = pos.get(j).and_then(|&k| locks.get_mut(k)) else {
                continue;
            };
            if (a > 0.0 && uf) || (a < 0.0 && lf) {
                l.1 += 1;
            }
            if (a > 0.0 && lf) || (a < 0.0 && uf) {
                l.0 += 1;
            }
        }
    }
    locks
}

#[cfg(test)]
mod tests {
    use super::super::super::{BnbSettings, MilpProblem};
    use super::Search;

    /// Reliability branching takes an unreliable candidate only after strong-branching
    /// it. `min y` with three free binaries `z0, z1, z2` and an odd cycle of binaries
    /// `u_a + u_b ≥ 1` (each pair of three) with `y ≥ u1 + u2 + u3 − 1.5`: by hand the
    /// relaxation is 0 only at `u = ½` (every integer point costs at least ½), so each
    /// child of a `z` has bound 0 and a fractional optimum, and a strong-branched `z`
    /// scores ε² = 10⁻¹². Position 0 (`z0`) has one observation per direction of 0.1
    /// per unit (reliable at reliability 1); `z1`, `z2` have none and take that
    /// average: at `z = (0.1, 0.5, 0.5)` their estimates are (0.5 · 0.1)² = 2.5·10⁻³ and
    /// `z0`'s 0.1 · 0.1 · 0.9 · 0.1 = 9·10⁻⁴. With one strong-branching candidate `z1`
    /// is evaluated (score 10⁻¹²); `z2`, past the budget, is left out instead of
    /// winning on its guess, and the reliable `z0` is taken.
    #[test]
    fn unreliable_candidates_past_the_budget_are_left_out() {
        let mut p = MilpProblem::new("guess-against-evidence");
        let y = p.add_continuous("y", 0.0, 10.0);
        for i in 0..3 {
            p.add_binary(format!("z{i}"));
        }
        let u: Vec<usize> = (1..=3).map(|i| p.add_binary(format!("u{i}"))).collect();
        p.objective.push((y, 1.0));
        for (a, b) in [(0, 1), (1, 2), (0, 2)] {
            let row = vec![(u[a], 1.0), (u[b], 1.0)];
            p.add_row(format!("cycle{a}{b}"), row, 1.0, f64::INFINITY);
        }
        let mut row: Vec<(usize, f64)> = u.iter().map(|&j| (j, -1.0)).collect();
        row.push((y, 1.0));
        p.add_row("cost", row, -1.5, f64::INFINITY);
        let s = BnbSettings {
            strong_candidates: 1,
            reliability: 1,
            ..BnbSettings::default()
        };
        let mut search = Search::new(&p, &s);
        search.pc.record(0, false, 0.1, 0.01);
        search.pc.record(0, true, 0.9, 0.09);
        let mut node = search.root().expect("bounds are consistent");
        node.bound = 0.0;
        let x = [0.0, 0.1, 0.5, 0.5, 0.5, 0.5, 0.5];
        let frac = [(0, 0.1), (1, 0.5), (2, 0.5)];
        let c = search
            .choose(&node, &frac, &x)
            .expect("the node is feasible");
        assert_eq!(c.pos, 0);
        // Position 1 was strong-branched (its observations now count), 2 was not.
        assert_eq!(search.pc.reliability(1), 1);
        assert_eq!(search.pc.reliability(2), 0);
        // Without a strong-branching budget the estimates alone decide: position 1
        // (ranked first of the two equal estimates).
        let s0 = BnbSettings {
            strong_candidates: 0,
            ..s
        };
        let mut search = Search::new(&p, &s0);
        search.pc.record(0, false, 0.1, 0.01);
        search.pc.record(0, true, 0.9, 0.09);
        let c = search
            .choose(&node, &frac, &x)
            .expect("the node is feasible");
        assert_eq!(c.pos, 1);
    }
}

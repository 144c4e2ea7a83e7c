//! Branching-variable choice: pseudo-costs, with strong branching on unreliable
//! candidates (reliability branching, Achterberg, Koch & Martin 2005).
//!
//! Candidates are ranked by their pseudo-cost score. Up to `strong_candidates` of them
//! whose pseudo-costs have fewer than `reliability` observations per direction are
//! evaluated exactly: both children are propagated and their relaxations solved. The
//! gains update the pseudo-costs, a child that is infeasible or reaches the cutoff is
//! pruned (a candidate with one pruned child is taken at once: the node then has a single
//! child), and the solved children keep their relaxation so it is not solved again.
//!
//! A candidate not yet observed in this solve whose pseudo-costs a previous solve left
//! ([`crate::milp::BranchingMemory`]) is ranked by them; only [`REMEMBERED_STRONG`] of
//! those are strong-branched per node.
//!
//! On a problem with an objective, an unreliable candidate (neither observed enough nor
//! remembered) past the strong-branching budget is left out: it competes only by being
//! strong-branched, as in SCIP's `relpscost`, where such candidates go to the
//! strong-branching list or nowhere. Before, its estimate (the average pseudo-costs,
//! a guess) was compared with the strong-branched candidates' measured gains and won
//! whenever those were near zero, as they are on the degenerate relaxations of
//! big-M encodings (the agent kept still at no cost): on narrow-passage-t20-l1 most
//! branchings at depth ≤ 12 took an unobserved candidate over four measured ones.
//! Left out, the STL suite's Σ|u| instances took 0.81× the time (geometric mean over
//! 44, docs/milp.md). On problems without objective, ranked by inferences, the rule
//! cost 1.07× (door-puzzle2-t25-feas 46 → 16,952 nodes), so it does not apply there.
//!
//! On a problem without objective every gain is zero and every pseudo-cost says nothing.
//! There the candidates are ranked by their inference history instead (the integer
//! bounds propagation tightened after branching on them, `pseudocost.rs`), and a
//! strong-branched child scores by its own inferences: the variables whose fixing
//! decides most of the others go first (inference branching, Achterberg 2007); the
//! plunge then takes the side with more inferences (`search.rs`). On the full STL
//! suite's 44 feasibility instances this solved door-puzzle2-t20/t30-feas, which
//! stopped at a 10 s limit (Gurobi 0.15 s), and moved the geometric mean from 2.10× to
//! 1.90–2.06× Gurobi's time, and the plunge rule from 2.65× to 2.27× in a slower hour
//! (docs/milp.md). There a strong-branching LP also stops after a number of pivots
//! proportional to the rows ([`STRONG_PIVOTS_PER_ROWS`]).

use super::super::conic::LpOutcome;
use super::super::simplex::WarmStart;
use super::search::{Node, NodeBox, Search};
use crate::milp::cmp_f64;
use std::sync::Arc;

/// What is known about a child before it is processed.
#[derive(Clone, Debug)]
pub(super) enum ChildEval {
    /// Not evaluated.
    Unknown,
    /// Infeasible or no better than the incumbent.
    Pruned,
    /// Relaxation solved: the child's propagated integer bounds, point and bound.
    Solved {
        lo: Vec<f64>,
        hi: Vec<f64>,
        x: Vec<f64>,
        bound: f64,
        warm: Option<Arc<WarmStart>>,
        pbox: Option<NodeBox>,
        /// Integer bounds its propagation tightened.
        inferences: usize,
    },
}

/// The chosen variable (integer position), its fractional part and what is known of the
/// two children.
pub(super) struct Choice {
    pub(super) pos: usize,
    pub(super) frac: f64,
    pub(super) down: ChildEval,
    pub(super) up: ChildEval,
}

const EPS: f64 = 1e-6;
/// Strong-branching evaluations per node of candidates whose only pseudo-costs are
/// remembered from a previous solve ([`crate::milp::BranchingMemory`]): the best
/// ranked of them is checked, the others are taken at their remembered gains. On
/// `experiment paper --runs 10` (callgrind, one thread, against no memory): unlimited
/// 0.94× the instructions, 2: 0.89×, 1: 0.86×, 0: 0.79×; over the 100 runs the
/// tightened controller's solves stopped at the node limit 10, 13, 26 and 104 times
/// (34 without memory).
const REMEMBERED_STRONG: usize = 1;
/// On a problem without objective a strong-branching LP stops after
/// `rows / STRONG_PIVOTS_PER_ROWS` pivots, at least [`STRONG_PIVOTS_MIN`]; the child
/// then counts as not evaluated (it keeps its inference score, which does not need the
/// LP: what the LP adds there is only the pruning of an infeasible child and the
/// relaxation kept for it). The full STL suite's 44 feasibility instances (variants
/// alternating per instance, 2026-12-22, each time over Gurobi's times of one earlier
/// run, so that only the ratios between variants count): geometric mean 1.19 without
/// the cap, 1.13 at rows/4, 1.11 at rows/6, 1.12 at rows/8 (a second run, without and
/// with rows/6: 1.07 and 1.00, 0.93×); door-puzzle1-t30 38 → 18 (the same 16 nodes, a
/// third of the pivots), door-puzzle2-t30 4936 → 82 nodes, door-puzzle2-t25 667 → 43.
/// In `scripts/bench-stl-suite` afterwards: 1.67× Gurobi (docs/milp.md). Fixed caps
/// were erratic on the door puzzles (100 pivots: door-puzzle2-t25 at the 10 s limit
/// with 37,706 nodes). On problems with an objective the gain bounds the score, and a
/// capped LP's bound is weaker: there a cap cost instructions (docs/milp.md, "Paper
/// experiment, 2026-12-22").
const STRONG_PIVOTS_PER_ROWS: usize = 6;
/// See [`STRONG_PIVOTS_PER_ROWS`].
const STRONG_PIVOTS_MIN: usize = 50;
/// Gain used for a pruned child in the product score.
const PRUNED_GAIN: f64 = 1e12;

impl Search<'_> {
    /// Choose the branching variable; `None` proves the node infeasible.
    pub(super) fn choose(
        &mut self,
        node: &Node,
        frac: &[(usize, f64)],
        x: &[f64],
    ) -> Option<Choice> {
        let estimates = self.estimates(frac);
        let mut ranked: Vec<(usize, f64, f64)> = frac
            .iter()
            .zip(&estimates)
            .map(|(&(k, f), &(d, u))| (k, f, d.max(EPS) * u.max(EPS)))
            .collect();
        ranked.sort_by(|a, b| cmp_f64(b.2, a.2).then(a.0.cmp(&b.0)));
        let mut best: Option<(Choice, f64)> = None;
        let mut strong_left = self.s.strong_candidates;
        let mut remembered_left = REMEMBERED_STRONG;
        // The best ranked of the unreliable candidates left out (module docs), taken only
        // when no other candidate is.
        let mut left_out: Option<(usize, f64)> = None;
        for &(k, f, est) in &ranked {
            // Unobserved here, but ranked by the gains a previous solve left.
            let remembered =
                !self.feasibility && self.pc.reliability(k) == 0 && self.pc.remembered(k);
            let reliable = self.pc.reliability(k) >= self.s.reliability;
            if strong_left == 0 || reliable || (remembered && remembered_left == 0) {
                if !reliable && !remembered && !self.feasibility && self.s.strong_candidates > 0 {
                    left_out.get_or_insert((k, f));
                    continue;
                }
                if best.as_ref().is_none_or(|b| est > b.1) {
                    let c = Choice {
                        pos: k,
                        frac: f,
                        down: ChildEval::Unknown,
                        up: ChildEval::Unknown,
                    };
                    best = Some((c, est));
                }
                continue;
            }
            strong_left -= 1;
            if remembered {
                remembered_left -= 1;
            }
            let v = x[self.ints[k]];
            let down = self.eval_child(node, k, false, v);
            let up = self.eval_child(node, k, true, v);
            let feasibility = self.feasibility;
            let gain = |e: &ChildEval, dist: f64, est: f64| match e {
                ChildEval::Pruned => PRUNED_GAIN,
                ChildEval::Solved { inferences, .. } if feasibility => *inferences as f64,
                ChildEval::Solved { bound, .. } => (bound - node.bound).max(0.0),
                ChildEval::Unknown => est * dist,
            };
            let (ed, eu) = self.estimate(k, f);
            let (gd, gu) = (gain(&down, 1.0, ed), gain(&up, 1.0, eu));
            let one_pruned = matches!(down, ChildEval::Pruned) || matches!(up, ChildEval::Pruned);
            if matches!(down, ChildEval::Pruned) && matches!(up, ChildEval::Pruned) {
                return None;
            }
            let score = gd.max(EPS) * gu.max(EPS);
            let c = Choice {
                pos: k,
                frac: f,
                down,
                up,
            };
            if one_pruned {
                return Some(c);
            }
            if best.as_ref().is_none_or(|b| score > b.1) {
                best = Some((c, score));
            }
        }
        best.map(|b| b.0).or_else(|| {
            left_out.map(|(pos, frac)| Choice {
                pos,
                frac,
                down: ChildEval::Unknown,
                up: ChildEval::Unknown,
            })
        })
    }

    /// [`Search::estimate`] of every `(position, fractional part)`, with the pseudo-cost
    /// averages computed once.
    fn estimates(&self, frac: &[(usize, f64)]) -> Vec<(f64, f64)> {
        if self.feasibility {
            frac.iter()
                .map(|&(k, _)| self.inferences.estimate(k))
                .collect()
        } else {
            self.pc.estimates(frac)
        }
    }

    /// Estimated (down, up) gains of position `k` at fractional part `f`: pseudo-costs, or
    /// on a problem without objective the inference history.
    fn estimate(&self, k: usize, f: f64) -> (f64, f64) {
        if self.feasibility {
            self.inferences.estimate(k)
        } else {
            self.pc.estimate(k, f)
        }
    }

    /// Propagate and solve one child of `node`: position `k` (LP value `v`) down or up.
    fn eval_child(&mut self, node: &Node, k: usize, up: bool, v: f64) -> ChildEval {
        let f = v - v.floor();
        let mut child = node.clone();
        child.cached = None;
        child.pbox = self.current_box.clone();
        if up {
            child.lo[k] = v.floor() + 1.0;
        } else {
            child.hi[k] = v.floor();
        }
        if child.lo[k] > child.hi[k] {
            return ChildEval::Pruned;
        }
        let Some((lo, hi)) = self.propagate_node(&mut child) else {
            return ChildEval::Pruned;
        };
        let pbox = self.last_box.take();
        let inferences = self.last_inferences;
        self.inferences.record(k, up, inferences);
        let dist = if up { 1.0 - f } else { f };
        let parent = self.current_warm.clone();
        self.restore(&parent);
        let cap = self
            .feasibility
            .then(|| (self.p.rows.len() / STRONG_PIVOTS_PER_ROWS).max(STRONG_PIVOTS_MIN));
        if let Some(sx) = self.simplex.as_mut() {
            sx.set_pivot_cap(cap);
        }
        let out = self.lp(&lo, &hi);
        if let Some(sx) = self.simplex.as_mut() {
            sx.set_pivot_cap(None);
        }
        let warm = self.snapshot_since(&parent);
        match out {
            LpOutcome::Infeasible => ChildEval::Pruned,
            LpOutcome::Optimal { x, bound, .. } => {
                let bound = bound.max(node.bound);
                self.pc.record(k, up, dist, bound - node.bound);
                if bound >= self.cutoff() {
                    return ChildEval::Pruned;
                }
                self.offer(&x);
                ChildEval::Solved {
                    lo: child.lo,
                    hi: child.hi,
                    x,
                    bound,
                    warm,
                    pbox,
                    inferences,
                }
            }
            _ => ChildEval::Unknown,
        }
    }
}

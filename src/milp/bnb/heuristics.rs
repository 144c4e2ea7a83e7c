//! Primal heuristics: lock-based rounding, fix-and-solve and a batch-fixing dive.
//!
//! *Lock-based rounding* (the "simple rounding" of SCIP, Achterberg 2007) rounds each
//! fractional integer in a direction no row locks (moving it that way cannot violate any
//! row); it gives up when a variable is locked both ways.
//! *Fix-and-solve* rounds every integer variable of a relaxation solution, fixes it, and
//! solves the LP over the continuous variables. The *dive* repeatedly fixes the integer
//! variables that are already integral plus the least fractional quarter of the others
//! (rounded), propagates, and re-solves, until the point is integral, the LP is
//! infeasible, or its bound reaches the incumbent.
//!
//! The *feasibility pump* (Fischetti, Glover & Lodi, "The feasibility pump", Math.
//! Program. 104, 2005) runs at the root when nothing else found a point. It
//! alternates between rounding the binaries of an LP point, `x̃ = round(x*)`, and the LP
//! point nearest to that rounding in the L1 distance `Δ(x, x̃) = Σ_{x̃_j = l_j} (x_j −
//! l_j) + Σ_{x̃_j = u_j} (u_j − x_j)`, a linear objective over the same rows. It stops
//! when the LP point is integral on the binaries. A rounding that repeats is broken by
//! flipping the binaries farthest from their LP values (the paper's `T` flips), a longer
//! cycle by the paper's random perturbation. The rounding is *propagation rounding*
//! ([`Search::propagation_round`]), which backtracks a bounded number of times where
//! both sides of a binary are refuted, and a rounding without conflict is completed by
//! fix-and-solve at once. On a problem without objective the root's probing runs after
//! the pump's third failed rounding: where it proves the problem infeasible or
//! restarts on probing's hull, the pump stops there, long before it would give up;
//! else the pump goes on. The distance objective carries the objective feasibility
//! pump's `α·c` term (Achterberg & Berthold, "Improving the feasibility pump", Discrete
//! Optim. 4, 2007; `α` decays by 0.9 per round). It gives up after 8 rounds without a
//! closer LP point (3 on problems with an objective). The pump's LPs are warm-started
//! from the root basis on a copy of the simplex; its random choices come from a fixed
//! seed, so a solve is reproducible.
//!
//! Nodes without an incumbent also try propagation rounding followed by fix-and-solve.

use super::super::clock::Deadline;
use super::super::conic::LpOutcome;
use super::super::propagate::{propagate, propagate_from};
use super::search::Search;
use crate::milp::cmp_f64;
use crate::milp::simplex::SimplexOutcome;

/// Pump rounds without a closer LP point after which the pump gives up.
const PUMP_STALL: usize = 8;
/// The same on problems with an objective, where the branch and bound finds points too:
/// a failing pump costs about four LPs there, not ten (measured on the STL suite's Σ|u|
/// instances, where it found no point, and on the paper's MPC steps, where it does).
const PUMP_STALL_OBJECTIVE: usize = 3;
/// Backtracks of the propagation rounding of the root point, the pump's first rounding
/// ([`Search::propagation_round`]); [`PUMP_BACKTRACKS`] for its later ones, whose
/// points are the pump's own. The full STL suite's 44 feasibility instances
/// (2026-12-25, best of 2, variants alternating per instance), geometric mean of the
/// time against none: 64 for every pump rounding 0.70×, 256 0.76×, 512 for the pump's
/// and the nodes' roundings 0.84× (door-puzzle2-t30-feas 0.34 → 5.4 s); 64 then 8
/// against 64 throughout 1.00×, 128 then 8 0.97×. Node roundings do not backtrack (8
/// there: 0.73× instead of 0.70×). door-puzzle1-t30-feas: 168 nodes and 0.33 s → 1
/// node and 13 ms (10 backtracks); multi-target-t15-feas 41 → 2.7 ms. On the 44 Σ|u|
/// instances (one run each): 0.95×, narrow-passage-t20-l1 1.67 → 0.42 s.
const PUMP_FIRST_BACKTRACKS: usize = 128;
/// See [`PUMP_FIRST_BACKTRACKS`].
const PUMP_BACKTRACKS: usize = 8;
/// On a problem without objective, the pump stops for probing after this many
/// roundings found no point ([`Search::probing_stops_open_root`]); when probing does not
/// close the root, the pump goes on. An infeasible problem is proved sooner: on the
/// STL suite's four infeasible feasibility instances 5.0–23 → 2.8–7.4 ms (probing
/// after the first: 1.6–7.0 ms, after the fifth: 3.3–10 ms). A feasible one whose pump
/// finds its point in its second rounding is spared: probing after the first rounding
/// took stepping-stones-t25-feas from 24 to 46 ms (a restart on probing's hull) and
/// door-puzzle1-t20/t25-feas up by 3 ms. Over the 44: 0.93× the time (after the
/// first: 0.94×, after the fifth: 0.94×).
const PUMP_PROBE_AFTER: usize = 3;

/// How the feasibility pump ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Pump {
    /// It found a feasible point.
    Found,
    /// It gave up (or ran out of time) without one.
    Failed,
    /// Its probing proved the root infeasible or asked for a restart
    /// ([`PUMP_PROBE_AFTER`]).
    RootDone,
}

impl Search<'_> {
    /// Run the heuristics from relaxation point `x` of the node box `[lo, hi]`. Returns
    /// whether the root is done (the pump's probing proved it infeasible, or asked for a
    /// restart), and the node is not to be branched on.
    pub(super) fn heuristics(&mut self, x: &[f64], lo: &[f64], hi: &[f64], root: bool) -> bool {
        self.fix_and_solve(x, lo, hi);
        if self.s.dive_lps > 0 {
            self.dive(x, lo, hi);
        }
        root && self.incumbent.is_none() && self.pump(x, lo, hi) == Pump::RootDone
    }

    /// The feasibility pump (module docs) from the root point `x0` over the box
    /// `[lo, hi]`.
    pub(super) fn pump(&mut self, x0: &[f64], lo: &[f64], hi: &[f64]) -> Pump {
        let rounds = self.s.pump_rounds;
        let bins: Vec<usize> = self
            .ints
            .iter()
            .copied()
            .filter(|&j| hi[j] - lo[j] == 1.0)
            .collect();
        if rounds == 0 || bins.is_empty() {
            return Pump::Failed;
        }
        let Some(mut sx) = self.simplex.clone() else {
            return Pump::Failed;
        };
        let n = self.p.vars.len();
        let mut c = vec![0.0; n];
        for &(j, v) in &self.p.objective {
            if j < n {
                c[j] += v;
            }
        }
        let norm = c.iter().map(|v| v * v).sum::<f64>().sqrt();
        // Scale c to the distance's size (√|bins|), as Achterberg & Berthold do.
        let scale = if norm > 0.0 {
            (bins.len() as f64).sqrt() / norm
        } else {
            0.0
        };
        let mut alpha = if norm > 0.0 { 1.0 } else { 0.0 };
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            rng = rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = rng;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        // x̃ as "at the upper bound" per binary, rounded with propagation; a rounding
        // without conflict is tried at once by fix-and-solve.
        let mut roundings = 0;
        let mut round = |me: &mut Self, x: &[f64]| -> Result<Vec<bool>, Pump> {
            let backtracks = if roundings == 0 {
                PUMP_FIRST_BACKTRACKS
            } else {
                PUMP_BACKTRACKS
            };
            roundings += 1;
            let (r, clean) = me.propagation_round(x, lo, hi, backtracks);
            if clean && me.fix_and_solve(&r, lo, hi) {
                return Err(Pump::Found);
            }
            if roundings == PUMP_PROBE_AFTER && me.feasibility && me.probing_stops_open_root() {
                return Err(Pump::RootDone);
            }
            Ok(bins.iter().map(|&j| r[j] - lo[j] > 0.5).collect())
        };
        let mut x = x0.to_vec();
        let mut up = match round(self, &x) {
            Ok(up) => up,
            Err(done) => return done,
        };
        let mut history: Vec<Vec<bool>> = vec![up.clone()];
        let mut cost = vec![0.0; n];
        let (mut best_dist, mut stall) = (f64::INFINITY, 0);
        let stall_limit = if norm > 0.0 {
            PUMP_STALL_OBJECTIVE
        } else {
            PUMP_STALL
        };
        for _ in 0..rounds {
            if self.timed_out {
                return Pump::Failed;
            }
            alpha *= 0.9;
            cost.iter_mut()
                .zip(&c)
                .for_each(|(v, cj)| *v = alpha * scale * cj);
            for (k, &j) in bins.iter().enumerate() {
                cost[j] += (1.0 - alpha) * if up[k] { -1.0 } else { 1.0 };
            }
            sx.set_objective(&cost);
            let deadline = Deadline::new(self.clock, self.s.time_limit);
            if deadline.expired() {
                self.timed_out = true;
                return Pump::Failed;
            }
            sx.set_deadline(Some(deadline));
            let out = sx.solve(lo, hi, f64::INFINITY);
            self.lp_count += 1;
            self.simplex_iterations += sx.iterations;
            x = match out {
                SimplexOutcome::Optimal { x, .. } => x,
                SimplexOutcome::TimeLimit => {
                    self.timed_out = true;
                    return Pump::Failed;
                }
                _ => return Pump::Failed,
            };
            // Stall: no round in the last `stall_limit` brought the LP point closer.
            let dist: f64 = bins
                .iter()
                .enumerate()
                .map(|(k, &j)| (x[j] - if up[k] { hi[j] } else { lo[j] }).abs())
                .sum();
            if dist < best_dist - 1e-6 {
                (best_dist, stall) = (dist, 0);
            } else {
                stall += 1;
                if stall >= stall_limit {
                    return Pump::Failed;
                }
            }
            let integral = self.ints.iter().all(|&j| {
                let f = x[j] - x[j].floor();
                f <= self.s.int_tol || f >= 1.0 - self.s.int_tol
            });
            if integral && (self.fix_and_solve(&x, lo, hi) || self.offer(&x)) {
                return Pump::Found;
            }
            let next = match round(self, &x) {
                Ok(next) => next,
                Err(done) => return done,
            };
            if next == up {
                // A repeated rounding: flip the T binaries farthest from their LP value
                // (T uniform in [10, 30], the paper's choice).
                let t = 10 + (uniform() * 21.0) as usize;
                let mut far: Vec<(usize, f64)> = bins
                    .iter()
                    .enumerate()
                    .map(|(k, &j)| (k, (x[j] - if up[k] { hi[j] } else { lo[j] }).abs()))
                    .filter(|&(_, d)| d > self.s.int_tol)
                    .collect();
                far.sort_by(|a, b| cmp_f64(b.1, a.1).then(a.0.cmp(&b.0)));
                if far.is_empty() {
                    // x* is at x̃ on every binary but a general integer is fractional.
                    return Pump::Failed;
                }
                for &(k, _) in far.iter().take(t) {
                    up[k] = !up[k];
                }
            } else if history.contains(&next) {
                // A longer cycle: the paper's perturbation, ρ uniform in [−0.3, 0.7].
                up = next;
                for (k, &j) in bins.iter().enumerate() {
                    let d = (x[j] - if up[k] { hi[j] } else { lo[j] }).abs();
                    if d + (uniform() - 0.3).max(0.0) > 0.5 {
                        up[k] = !up[k];
                    }
                }
            } else {
                up = next;
            }
            if history.len() >= 8 {
                history.remove(0);
            }
            history.push(up.clone());
        }
        Pump::Failed
    }

    /// Round the integers of `x` one at a time, most nearly integral first, propagating
    /// the box `[lo, hi]` after each fixing, so that later roundings respect the
    /// implications of earlier ones (the propagation rounding of Fischetti & Salvagnin,
    /// "Feasibility pump 2.0", Math. Program. Comput. 1, 2009). A value that propagation
    /// refutes is replaced by the other side. When both are refuted, the search goes back
    /// to the latest fixing whose other side is untried and takes that side instead
    /// (chronological backtracking, a depth-first search), at most `backtracks` times;
    /// then the plain rounding is kept without propagation. Returns `x` with rounded
    /// integers and whether it was found without a conflict left over.
    ///
    /// Each fixing keeps the bounds its propagation changed (the undo list), so the
    /// memory is that of the changes, not of copies of the box.
    pub(super) fn propagation_round(
        &self,
        x: &[f64],
        lo: &[f64],
        hi: &[f64],
        backtracks: usize,
    ) -> (Vec<f64>, bool) {
        /// A fixing that can be undone: its position in `order`, the side not yet tried,
        /// and the bounds (index, lower, upper) it changed, as they were before.
        struct Fixing {
            at: usize,
            other: Option<f64>,
            undo: Vec<(usize, f64, f64)>,
        }
        let mut order: Vec<(usize, f64)> = self
            .ints
            .iter()
            .map(|&j| (j, (x[j] - x[j].round()).abs()))
            .collect();
        order.sort_by(|a, b| cmp_f64(a.1, b.1).then(a.0.cmp(&b.0)));
        let (mut l, mut h) = (lo.to_vec(), hi.to_vec());
        let mut clean = true;
        let visits = self.s.propagation_passes.max(1) * self.p.rows.len();
        // Fix `j` at `w` in the box (l, h) when propagation allows it; returns the undo
        // list of the bounds that changed.
        let fix = |l: &mut Vec<f64>, h: &mut Vec<f64>, j: usize, w: f64| {
            let (mut l2, mut h2) = (l.clone(), h.clone());
            l2[j] = w;
            h2[j] = w;
            if self.s.propagation_passes > 0
                && !propagate_from(self.p, &self.colrows, (&mut l2, &mut h2), &[j], visits)
            {
                return None;
            }
            // Without backtracks nothing is undone, and nothing is kept.
            let undo: Vec<(usize, f64, f64)> = if backtracks == 0 {
                Vec::new()
            } else {
                (0..l.len())
                    .filter(|&i| l2[i] != l[i] || h2[i] != h[i])
                    .map(|i| (i, l[i], h[i]))
                    .collect()
            };
            (*l, *h) = (l2, h2);
            Some(undo)
        };
        let mut trail: Vec<Fixing> = Vec::new();
        let mut left = backtracks;
        let deadline = Deadline::new(self.clock, self.s.time_limit);
        let mut k = 0;
        while k < order.len() {
            let j = order[k].0;
            if l[j] == h[j] {
                k += 1;
                continue;
            }
            if deadline.expired() {
                // Out of time: the integers not yet fixed keep their plain rounding.
                clean = false;
                break;
            }
            let v = x[j].round().clamp(l[j], h[j]);
            let other = if x[j] >= v { v + 1.0 } else { v - 1.0 };
            let other = (other >= l[j] && other <= h[j]).then_some(other);
            if let Some(undo) = fix(&mut l, &mut h, j, v) {
                trail.push(Fixing { at: k, other, undo });
                k += 1;
                continue;
            }
            if let Some(undo) = other.and_then(|w| fix(&mut l, &mut h, j, w)) {
                trail.push(Fixing {
                    at: k,
                    other: None,
                    undo,
                });
                k += 1;
                continue;
            }
            // Both sides refuted: back to the latest fixing with an untried side. Should
            // none be left, the search goes on from this box, as without backtracks.
            let at_conflict = (left > 0).then(|| (l.clone(), h.clone()));
            let mut resumed = false;
            while left > 0 {
                let Some(f) = trail.pop() else { break };
                for &(i, li, hi) in f.undo.iter().rev() {
                    (l[i], h[i]) = (li, hi);
                }
                let Some(w) = f.other else { continue };
                left -= 1;
                if let Some(undo) = fix(&mut l, &mut h, order[f.at].0, w) {
                    trail.push(Fixing {
                        at: f.at,
                        other: None,
                        undo,
                    });
                    k = f.at + 1;
                    resumed = true;
                    break;
                }
            }
            if !resumed {
                if let Some(b) = at_conflict {
                    (l, h) = b;
                    trail.clear();
                }
                clean = false;
                l[j] = v;
                h[j] = v;
                k += 1;
            }
        }
        let mut r = x.to_vec();
        for &j in &self.ints {
            r[j] = if l[j] == h[j] {
                l[j]
            } else {
                x[j].round().clamp(l[j], h[j])
            };
        }
        (r, clean)
    }

    /// Round every fractional integer of `x` in an unlocked direction and offer the point.
    pub(super) fn lock_round(&mut self, x: &[f64]) -> bool {
        let mut y = x.to_vec();
        for (k, &j) in self.ints.iter().enumerate() {
            let f = x[j] - x[j].floor();
            if f <= self.s.int_tol || f >= 1.0 - self.s.int_tol {
                continue;
            }
            y[j] = match self.locks[k] {
                (0, _) => x[j].floor(),
                (_, 0) => x[j].ceil(),
                _ => return false,
            };
        }
        self.offer(&y)
    }

    /// Fix all integers at their rounded values and solve the rest. Returns whether a
    /// feasible point was found.
    pub(super) fn fix_and_solve(&mut self, x: &[f64], lo: &[f64], hi: &[f64]) -> bool {
        let (mut lo, mut hi) = (lo.to_vec(), hi.to_vec());
        for &j in &self.ints {
            let v = x[j].round().clamp(lo[j], hi[j]);
            lo[j] = v;
            hi[j] = v;
        }
        if !self.propagate_cont(&mut lo, &mut hi) {
            return false;
        }
        match self.lp(&lo, &hi) {
            LpOutcome::Optimal { x, .. } => self.offer(&x),
            _ => false,
        }
    }

    /// Propagation on a copy that keeps continuous bounds as they were (the LP uses
    /// the original continuous bounds). Returns `false` when infeasible.
    fn propagate_cont(&self, lo: &mut [f64], hi: &mut [f64]) -> bool {
        if self.s.propagation_passes == 0 {
            return true;
        }
        let (mut l2, mut h2) = (lo.to_vec(), hi.to_vec());
        if !propagate(self.p, &mut l2, &mut h2, self.s.propagation_passes) {
            return false;
        }
        for &j in &self.ints {
            lo[j] = l2[j];
            hi[j] = h2[j];
        }
        true
    }

    fn dive(&mut self, x0: &[f64], lo0: &[f64], hi0: &[f64]) {
        let (mut lo, mut hi) = (lo0.to_vec(), hi0.to_vec());
        let mut x = x0.to_vec();
        for _ in 0..self.s.dive_lps {
            let mut frac: Vec<(usize, f64)> = Vec::new();
            for &j in &self.ints {
                let f = x[j] - x[j].floor();
                let d = f.min(1.0 - f);
                if d > self.s.int_tol {
                    frac.push((j, d));
                } else {
                    let v = x[j].round().clamp(lo[j], hi[j]);
                    lo[j] = v;
                    hi[j] = v;
                }
            }
            if frac.is_empty() {
                self.offer(&x);
                return;
            }
            frac.sort_by(|a, b| cmp_f64(a.1, b.1).then(a.0.cmp(&b.0)));
            let take = frac.len().div_ceil(4);
            for &(j, _) in frac.iter().take(take) {
                let v = x[j].round().clamp(lo[j], hi[j]);
                lo[j] = v;
                hi[j] = v;
            }
            if !self.propagate_cont(&mut lo, &mut hi) {
                return;
            }
            match self.lp(&lo, &hi) {
                LpOutcome::Optimal { x: nx, bound, .. } => {
                    if bound >= self.cutoff() {
                        return;
                    }
                    self.offer(&nx);
                    x = nx;
                }
                _ => return,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::{BnbSettings, MilpProblem};
    use super::Search;

    /// Binary `a` gates a triangle of "exactly one of two" rows on `z1, z2, z3`:
    /// `a ≤ z_i + z_k ≤ 2 − a` for each pair. By hand: with `a = 1` the triangle is an
    /// odd cycle and has no integer point, but no row alone shows it until a `z` is
    /// fixed; with `a = 0` every row is slack. The guide `x = (0.9, 0.6, 0.5, 0.5)`
    /// fixes `a = 1` first, then both sides of `z1` are refuted (`z1 = 1` forces
    /// `z2 = z3 = 0` against `z2 + z3 ≥ 1`, `z1 = 0` forces `z2 = z3 = 1` against
    /// `z2 + z3 ≤ 1`). Without backtracks the rounding keeps the conflict; with one it
    /// goes back to `a`, takes `a = 0`, and every row holds.
    #[test]
    fn backtracking_goes_back_to_the_gate() {
        let mut p = MilpProblem::new("gated-triangle");
        let a = p.add_binary("a");
        let z: Vec<usize> = (1..=3).map(|i| p.add_binary(format!("z{i}"))).collect();
        for (i, k) in [(0, 1), (1, 2), (0, 2)] {
            // z_i + z_k − a ≥ 0 and z_i + z_k + a ≤ 2.
            let (zi, zk) = (z[i], z[k]);
            p.add_row(
                format!("lo{i}{k}"),
                vec![(zi, 1.0), (zk, 1.0), (a, -1.0)],
                0.0,
                f64::INFINITY,
            );
            p.add_row(
                format!("hi{i}{k}"),
                vec![(zi, 1.0), (zk, 1.0), (a, 1.0)],
                f64::NEG_INFINITY,
                2.0,
            );
        }
        let s = BnbSettings::default();
        let search = Search::new(&p, &s);
        let x = [0.9, 0.6, 0.5, 0.5];
        let (lo, hi) = (vec![0.0; 4], vec![1.0; 4]);
        let (r, clean) = search.propagation_round(&x, &lo, &hi, 0);
        assert!(!clean, "{r:?}");
        assert_eq!(r[a], 1.0);
        let (r, clean) = search.propagation_round(&x, &lo, &hi, 1);
        assert!(clean, "{r:?}");
        assert_eq!(r[a], 0.0);
        assert!(p.is_feasible_within(&r, 0.0), "{r:?}");
        // Out of time before the first fixing: the plain rounding (halves round up),
        // and no claim.
        let s = BnbSettings {
            time_limit: 0.0,
            ..BnbSettings::default()
        };
        let search = Search::new(&p, &s);
        let (r, clean) = search.propagation_round(&x, &lo, &hi, 1);
        assert!(!clean);
        assert_eq!(r, vec![1.0, 1.0, 1.0, 1.0]);
    }
}

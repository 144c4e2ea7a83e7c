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
//! Program. 104, 2005) runs at the root when nothing else found a point: it alternates
//! between rounding the binaries of an LP point, `x̃ = round(x*)`, and the LP point
//! nearest to that rounding in the L1 distance `Δ(x, x̃) = Σ_{x̃_j = l_j} (x_j − l_j) +
//! Σ_{x̃_j = u_j} (u_j − x_j)`, a linear objective over the same rows. It stops when the
//! LP point is integral on the binaries. A rounding that repeats is broken by flipping
//! the binaries farthest from their LP values (the paper's `T` flips), a longer cycle by
//! the paper's random perturbation. The original objective enters as `α·c` with `α`
//! decaying by 0.9 per round (the objective feasibility pump of Achterberg & Berthold,
//! "Improving the feasibility pump", Discrete Optim. 4, 2007), so points of Σ|u| problems
//! are not arbitrary. The pump's LPs are warm-started from the root basis on a copy of
//! the simplex; its random choices come from a fixed seed, so a solve is reproducible.
//! A found point's continuous part is re-optimised by fix-and-solve.

use super::super::conic::LpOutcome;
use super::super::propagate::{propagate, propagate_from};
use super::search::Search;
use crate::milp::cmp_f64;
use crate::milp::simplex::SimplexOutcome;

/// Pump rounds without a closer LP point after which the pump gives up.
const PUMP_STALL: usize = 8;

impl Search<'_> {
    /// Run the heuristics from relaxation point `x` of the node box `[lo, hi]`.
    pub(super) fn heuristics(&mut self, x: &[f64], lo: &[f64], hi: &[f64], root: bool) {
        self.fix_and_solve(x, lo, hi);
        if self.s.dive_lps > 0 {
            self.dive(x, lo, hi);
        }
        if root && self.incumbent.is_none() {
            self.pump(x, lo, hi);
        }
    }

    /// The feasibility pump (module docs) from the root point `x0` over the box
    /// `[lo, hi]`. Returns whether it found a feasible point.
    pub(super) fn pump(&mut self, x0: &[f64], lo: &[f64], hi: &[f64]) -> bool {
        let rounds = self.s.pump_rounds;
        let bins: Vec<usize> = self
            .ints
            .iter()
            .copied()
            .filter(|&j| hi[j] - lo[j] == 1.0)
            .collect();
        if rounds == 0 || bins.is_empty() {
            return false;
        }
        let Some(mut sx) = self.simplex.clone() else {
            return false;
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
        let round = |me: &mut Self, x: &[f64]| -> Option<Vec<bool>> {
            let (r, clean) = me.propagation_round(x, lo, hi);
            if clean && me.fix_and_solve(&r, lo, hi) {
                return None;
            }
            Some(bins.iter().map(|&j| r[j] - lo[j] > 0.5).collect())
        };
        let mut x = x0.to_vec();
        let Some(mut up) = round(self, &x) else {
            return true;
        };
        let mut history: Vec<Vec<bool>> = vec![up.clone()];
        let mut cost = vec![0.0; n];
        let (mut best_dist, mut stall) = (f64::INFINITY, 0);
        for _ in 0..rounds {
            if self.timed_out {
                return false;
            }
            alpha *= 0.9;
            cost.iter_mut()
                .zip(&c)
                .for_each(|(v, cj)| *v = alpha * scale * cj);
            for (k, &j) in bins.iter().enumerate() {
                cost[j] += (1.0 - alpha) * if up[k] { -1.0 } else { 1.0 };
            }
            sx.set_objective(&cost);
            let deadline = super::super::clock::Deadline::new(self.clock, self.s.time_limit);
            if deadline.expired() {
                self.timed_out = true;
                return false;
            }
            sx.set_deadline(Some(deadline));
            let out = sx.solve(lo, hi, f64::INFINITY);
            self.lp_count += 1;
            self.simplex_iterations += sx.iterations;
            x = match out {
                SimplexOutcome::Optimal { x, .. } => x,
                SimplexOutcome::TimeLimit => {
                    self.timed_out = true;
                    return false;
                }
                _ => return false,
            };
            // Stall: no round in the last `PUMP_STALL` brought the LP point closer.
            let dist: f64 = bins
                .iter()
                .enumerate()
                .map(|(k, &j)| (x[j] - if up[k] { hi[j] } else { lo[j] }).abs())
                .sum();
            if dist < best_dist - 1e-6 {
                (best_dist, stall) = (dist, 0);
            } else {
                stall += 1;
                if stall >= PUMP_STALL {
                    return false;
                }
            }
            let integral = self.ints.iter().all(|&j| {
                let f = x[j] - x[j].floor();
                f <= self.s.int_tol || f >= 1.0 - self.s.int_tol
            });
            if integral && (self.fix_and_solve(&x, lo, hi) || self.offer(&x)) {
                return true;
            }
            let Some(next) = round(self, &x) else {
                return true;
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
                    return false;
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
        false
    }

    /// Round the integers of `x` one at a time, most nearly integral first, propagating
    /// the box `[lo, hi]` after each fixing, so that later roundings respect the
    /// implications of earlier ones (the propagation rounding of Fischetti & Salvagnin,
    /// "Feasibility pump 2.0", Math. Program. Comput. 1, 2009). A value that propagation
    /// refutes is replaced by the other side; when both are refuted the plain rounding is
    /// kept without propagation. Returns `x` with rounded integers and whether no
    /// conflict occurred.
    pub(super) fn propagation_round(&self, x: &[f64], lo: &[f64], hi: &[f64]) -> (Vec<f64>, bool) {
        let mut order: Vec<(usize, f64)> = self
            .ints
            .iter()
            .map(|&j| (j, (x[j] - x[j].round()).abs()))
            .collect();
        order.sort_by(|a, b| cmp_f64(a.1, b.1).then(a.0.cmp(&b.0)));
        let (mut l, mut h) = (lo.to_vec(), hi.to_vec());
        let mut clean = true;
        let visits = self.s.propagation_passes.max(1) * self.p.rows.len();
        for &(j, _) in &order {
            if l[j] == h[j] {
                continue;
            }
            let v = x[j].round().clamp(l[j], h[j]);
            let other = if x[j] >= v { v + 1.0 } else { v - 1.0 };
            let mut done = false;
            for w in [v, other] {
                if w < l[j] || w > h[j] {
                    continue;
                }
                let (mut l2, mut h2) = (l.clone(), h.clone());
                l2[j] = w;
                h2[j] = w;
                if self.s.propagation_passes == 0
                    || propagate_from(self.p, &self.colrows, (&mut l2, &mut h2), &[j], visits)
                {
                    (l, h) = (l2, h2);
                    done = true;
                    break;
                }
            }
            if !done {
                clean = false;
                l[j] = v;
                h[j] = v;
            }
        }
        let mut r = x.to_vec();
        for &j in &self.ints {
            r[j] = l[j];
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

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

use super::super::conic::LpOutcome;
use super::super::propagate::propagate;
use super::search::Search;
use crate::milp::cmp_f64;

impl Search<'_> {
    /// Run the heuristics from relaxation point `x` of the node box `[lo, hi]`.
    pub(super) fn heuristics(&mut self, x: &[f64], lo: &[f64], hi: &[f64]) {
        self.fix_and_solve(x, lo, hi);
        if self.s.dive_lps > 0 {
            self.dive(x, lo, hi);
        }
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

//! The iterations of the dual simplex method (see the parent module).
//!
//! With leaving row `r` (basic column `p` outside its bounds), `ρ = e_rᵀ B^{-1}` and the
//! pivot row `α_j = ρ a_j`, the dual moves by `θ ρ` so that `d_j ← d_j + θ α_j` and
//! `d_p = θ`: `θ ≥ 0` when `p` leaves at its lower bound, `θ ≤ 0` at its upper bound.
//! Writing `θ = s t` (`s = ±1`, `t ≥ 0`), a column at its lower bound limits `t` when
//! `s α_j < 0`, one at its upper bound when `s α_j > 0`, a free one whenever `α_j ≠ 0`.

// Dense index loops over several parallel arrays are the clearest form here.
#![allow(clippy::needless_range_loop)]

use super::lu::BasisLu;
use super::{ColStatus, DualSimplex, RunEnd, NONE};
use crate::milp::cmp_f64;

impl DualSimplex {
    /// Factorise the current basis, repairing a singular one with logicals.
    fn refactor(&mut self) -> bool {
        for _ in 0..3 {
            // Borrowed columns (structural from the CSC arrays, logical from `logical`):
            // no per-column copies.
            let (start, idx, logical, n) = (&self.col_start, &self.col_idx, &self.logical, self.n);
            let cols: Vec<&[(usize, f64)]> = self
                .head
                .iter()
                .map(|&j| {
                    if j < n {
                        &idx[start[j]..start[j + 1]]
                    } else {
                        &logical[j - n..=j - n]
                    }
                })
                .collect();
            match self.lu.factor(&cols) {
                Ok(()) => {
                    self.factored = true;
                    return true;
                }
                Err(s) => {
                    for (&i, &row) in s.positions.iter().zip(&s.rows) {
                        let out = self.head[i];
                        let logical = self.n + row;
                        if self.pos[logical] != NONE {
                            return false;
                        }
                        self.pos[out] = NONE;
                        self.status[out] = if self.lo[out].is_finite() {
                            ColStatus::Lower
                        } else if self.hi[out].is_finite() {
                            ColStatus::Upper
                        } else {
                            ColStatus::Zero
                        };
                        self.head[i] = logical;
                        self.pos[logical] = i;
                        self.status[logical] = ColStatus::Basic;
                    }
                    self.weights.iter_mut().for_each(|w| *w = 1.0);
                }
            }
        }
        false
    }

    /// Reduced costs of all columns from `Bᵀ y = c_B`.
    fn compute_duals(&mut self) {
        let mut y: Vec<f64> = self.head.iter().map(|&j| self.cost[j]).collect();
        self.lu.btran(&mut y);
        for j in 0..self.n {
            if self.pos[j] != NONE {
                self.d[j] = 0.0;
                continue;
            }
            let mut s = self.cost[j];
            for &(i, a) in &self.col_idx[self.col_start[j]..self.col_start[j + 1]] {
                s -= y[i] * a;
            }
            self.d[j] = s;
        }
        for i in 0..self.m {
            let j = self.n + i;
            // Logical `i` is the column `−e_i`; its cost is zero unless perturbed.
            self.d[j] = if self.pos[j] != NONE {
                0.0
            } else {
                self.cost[j] + y[i]
            };
        }
    }

    /// Put every nonbasic column at the bound its reduced cost asks for (artificial if
    /// missing) and set its value. With `shift`, a reduced cost that is wrong for the
    /// column's only finite bound by at most [`SHIFT_MAX`] (rounding, or Harris'
    /// tolerance at work) is zeroed by shifting the column's cost (Koberstein 2005,
    /// §6.2.2.3; restored with the perturbation) instead of sending the column to an
    /// artificial bound, whose `±1e7` would undo the progress of the run.
    fn place_nonbasic(&mut self, shift: bool) {
        let tol = self.settings.dual_tol;
        self.n_artificial = 0;
        for j in 0..self.n + self.m {
            if self.pos[j] != NONE {
                self.artificial[j] = false;
                continue;
            }
            let (l, h) = (self.lo[j], self.hi[j]);
            let (lf, hf) = (l.is_finite(), h.is_finite());
            if shift {
                let d = self.d[j];
                let wrong = (d < -tol && !hf && self.status[j] == ColStatus::Lower && lf)
                    || (d > tol && !lf && self.status[j] == ColStatus::Upper && hf);
                if wrong && d.abs() <= SHIFT_MAX * (1.0 + self.cost[j].abs()) {
                    self.perturbed.push((j, self.cost[j]));
                    self.cost[j] -= d;
                    self.d[j] = 0.0;
                }
            }
            let d = self.d[j];
            let want = if (lf && hf && l == h) || d > tol {
                ColStatus::Lower
            } else if d < -tol {
                ColStatus::Upper
            } else {
                match self.status[j] {
                    ColStatus::Lower if lf => ColStatus::Lower,
                    ColStatus::Upper if hf => ColStatus::Upper,
                    _ if lf => ColStatus::Lower,
                    _ if hf => ColStatus::Upper,
                    _ => ColStatus::Zero,
                }
            };
            self.status[j] = want;
            let (v, art) = match want {
                ColStatus::Lower if lf => (l, false),
                ColStatus::Lower => (-self.artificial_bound, true),
                ColStatus::Upper if hf => (h, false),
                ColStatus::Upper => (self.artificial_bound, true),
                _ => (0.0, false),
            };
            self.x[j] = v;
            self.artificial[j] = art;
            self.n_artificial += usize::from(art);
        }
    }

    /// Basic values from `B x_B = −N x_N`.
    fn compute_primal(&mut self) {
        let mut rhs = vec![0.0; self.m];
        for j in 0..self.n {
            if self.pos[j] == NONE && self.x[j] != 0.0 {
                let v = self.x[j];
                for &(i, a) in &self.col_idx[self.col_start[j]..self.col_start[j + 1]] {
                    rhs[i] -= a * v;
                }
            }
        }
        for i in 0..self.m {
            let j = self.n + i;
            if self.pos[j] == NONE {
                rhs[i] += self.x[j];
            }
        }
        self.lu.ftran(&mut rhs);
        for (i, &j) in self.head.iter().enumerate() {
            self.x[j] = rhs[i];
        }
    }

    /// One step of iterative refinement of the basic values: with the residual
    /// `res = s − A x` of the rows, solve `B δ = res` and add `δ` to the basic columns.
    /// Long update sequences leave `x_B` off by far more than the rounding of a fresh
    /// solve; one step brings the rows back to that level.
    pub(super) fn refine_primal(&mut self) {
        if self.m == 0 {
            return;
        }
        let mut res = vec![0.0; self.m];
        for i in 0..self.m {
            let mut ax = -self.x[self.n + i];
            for &(j, a) in &self.row_idx[self.row_start[i]..self.row_start[i + 1]] {
                ax += a * self.x[j];
            }
            res[i] = -ax;
        }
        self.lu.ftran(&mut res);
        for (i, &j) in self.head.iter().enumerate() {
            self.x[j] += res[i];
        }
    }

    /// Factorise and recompute duals, nonbasic placement (`shift`: see
    /// [`place_nonbasic`](Self::place_nonbasic)) and primal values.
    fn reinvert(&mut self, shift: bool) -> bool {
        if !self.refactor() {
            return false;
        }
        self.compute_duals();
        self.place_nonbasic(shift);
        self.compute_primal();
        true
    }

    /// Leaving row by dual steepest edge: `(row, infeasibility, leaves at lower)`.
    /// Over the rows of `set` (every primal-infeasible row is in it); ties go to the
    /// lowest row, as in a pass over all rows.
    fn price(&self, set: &InfeasibleRows) -> Option<(usize, bool)> {
        let mut best: Option<(usize, bool)> = None;
        let mut best_score = -1.0;
        for &i in &set.list {
            let Some((inf, low)) = self.infeasibility(i) else {
                continue;
            };
            let w = self.weights[i];
            let score = if w.is_finite() {
                inf * inf / w.max(1e-12)
            } else {
                0.0
            };
            if score > best_score || (score == best_score && best.is_some_and(|b| i < b.0)) {
                best_score = score;
                best = Some((i, low));
            }
        }
        best
    }

    /// Primal infeasibility of the basic column at position `i`: `(amount, below its
    /// lower bound)`, `None` within the tolerance — absolute, plus the rounding of the
    /// bound itself (a tolerance relative to a bound of 1e9 would accept values off by
    /// 100).
    #[inline(always)]
    fn infeasibility(&self, i: usize) -> Option<(f64, bool)> {
        let tol = self.settings.primal_tol;
        let j = self.head[i];
        let (x, l, h) = (self.x[j], self.lo[j], self.hi[j]);
        if x < l - (tol + 1e-15 * l.abs()) {
            Some((l - x, true))
        } else if x > h + (tol + 1e-15 * h.abs()) {
            Some((x - h, false))
        } else {
            None
        }
    }

    /// Re-derive the membership of positions `rows` in `set` after their values changed.
    fn track(&self, set: &mut InfeasibleRows, rows: &[usize]) {
        for &i in rows {
            set.mark(i, self.infeasibility(i).is_some());
        }
    }

    /// `set` afresh from all rows (after a reinversion).
    fn track_all(&self, set: &mut InfeasibleRows) {
        set.clear(self.m);
        for i in 0..self.m {
            if self.infeasibility(i).is_some() {
                set.mark(i, true);
            }
        }
    }

    /// The pivot row `α_j = ρ a_j` from the rows `rho_nz` where `ρ` may be nonzero;
    /// `nz` lists the columns it touches (basic ones included). Entries of
    /// the previous row (listed in `nz` on entry) are cleared first.
    fn pivot_row(
        &self,
        (rho, rho_nz): (&[f64], &[usize]),
        alpha: &mut [f64],
        nz: &mut Vec<usize>,
        mark: &mut [bool],
    ) {
        for &j in nz.iter() {
            alpha[j] = 0.0;
            mark[j] = false;
        }
        nz.clear();
        for &i in rho_nz {
            let r = rho[i];
            if r == 0.0 {
                continue;
            }
            for &(j, a) in &self.row_idx[self.row_start[i]..self.row_start[i + 1]] {
                if !mark[j] {
                    mark[j] = true;
                    nz.push(j);
                }
                alpha[j] += r * a;
            }
            let j = self.n + i;
            mark[j] = true;
            nz.push(j);
            alpha[j] = -r;
        }
    }

    /// The bound-flipping ("long-step") ratio test (Fourer 1994; Koberstein 2005, §3.1.3):
    /// breakpoints are passed in increasing order while the slope of the dual objective,
    /// initially the primal infeasibility `slope` of the leaving row, stays positive; each
    /// boxed column passed flips to its other bound (slope − |α_j|(u_j − l_j)). Among the
    /// columns left, Harris' tolerance picks the largest pivot. Returns the entering
    /// column, the step and the columns to flip.
    fn long_step_ratio_test(
        &self,
        (alpha, nz): (&[f64], &[usize]),
        s: f64,
        mut slope: f64,
        (cand, flips): (&mut Vec<Breakpoint>, &mut Vec<usize>),
    ) -> Option<(usize, f64)> {
        let (tol_d, tol_p) = (self.settings.dual_tol, self.settings.pivot_tol);
        flips.clear();
        cand.clear();
        for &j in nz {
            if self.status[j] == ColStatus::Basic || self.lo[j] == self.hi[j] || alpha[j] == 0.0 {
                continue;
            }
            let a = s * alpha[j];
            let d = self.d[j];
            let r = match self.status[j] {
                ColStatus::Lower if a < -tol_p => (pos(d) / -a, (d + tol_d) / -a),
                ColStatus::Upper if a > tol_p => (pos(-d) / a, (tol_d - d) / a),
                ColStatus::Zero if a.abs() > tol_p => (0.0, tol_d / a.abs()),
                _ => continue,
            };
            cand.push((r.0, r.1, j));
        }
        if cand.is_empty() {
            return None;
        }
        // Breakpoints are passed in increasing (ratio, column) order, a strict total
        // order. A pass usually ends after a few of them, so they are drawn one at a
        // time (the least of the rest moved to position k) and only a long pass sorts
        // the rest: the same sequence as a full sort, without its O(K log K) per pivot.
        let before = |x: &Breakpoint, y: &Breakpoint| {
            cmp_f64(x.0, y.0).then(x.2.cmp(&y.2)) == std::cmp::Ordering::Less
        };
        let mut sorted = false;
        let mut k = 0;
        while k < cand.len() {
            if !sorted && k == SELECT_BREAKPOINTS {
                cand[k..].sort_unstable_by(|x, y| cmp_f64(x.0, y.0).then(x.2.cmp(&y.2)));
                sorted = true;
            }
            if !sorted {
                let mut least = k;
                for i in k + 1..cand.len() {
                    if before(&cand[i], &cand[least]) {
                        least = i;
                    }
                }
                cand.swap(k, least);
            }
            let j = cand[k].2;
            let range = self.hi[j] - self.lo[j];
            let boxed =
                range.is_finite() && !self.artificial[j] && self.status[j] != ColStatus::Zero;
            let drop = alpha[j].abs() * range;
            // Stop where the slope would no longer be positive: passing the last
            // breakpoint with a zero slope would wrongly prove infeasibility.
            if !boxed || slope - drop <= self.settings.primal_tol * (1.0 + slope.abs()) {
                break;
            }
            slope -= drop;
            k += 1;
        }
        if k == cand.len() {
            // Every breakpoint can be passed: the dual is unbounded along this ray.
            return None;
        }
        // Harris: among the breakpoints left whose ratio is within the smallest relaxed
        // ratio, the largest |α_j|, the first in (ratio, column) order on a tie (the rest
        // is not in order, so the tie is broken explicitly).
        let rest = &cand[k..];
        let tmax = rest.iter().fold(f64::INFINITY, |a, c| a.min(c.1));
        let mut best: Option<(&Breakpoint, f64)> = None;
        for c in rest {
            if c.0 > tmax {
                continue;
            }
            let a = alpha[c.2].abs();
            if best.is_none_or(|(b, ab)| a > ab || (a == ab && before(c, b))) {
                best = Some((c, a));
            }
        }
        let (&(t, _, q), _) = best?;
        flips.extend(cand[..k].iter().map(|c| c.2));
        Some((q, t))
    }

    /// Move the columns in `flips` to their other bound and update the basic values
    /// (`x_B −= B^{-1} Σ a_j Δx_j`, solved in `work`); on exit `work.nz` lists the
    /// positions whose values changed.
    fn apply_flips(&mut self, flips: &[usize], work: &mut SparseWork) {
        work.clear();
        if flips.is_empty() {
            return;
        }
        for &j in flips {
            let (to, v) = match self.status[j] {
                ColStatus::Lower => (ColStatus::Upper, self.hi[j]),
                _ => (ColStatus::Lower, self.lo[j]),
            };
            let dx = v - self.x[j];
            self.x[j] = v;
            self.status[j] = to;
            if j < self.n {
                for &(i, a) in &self.col_idx[self.col_start[j]..self.col_start[j + 1]] {
                    work.add(i, a * dx);
                }
            } else {
                work.add(j - self.n, -dx);
            }
        }
        work.ftran(&mut self.lu);
        for &i in &work.nz {
            let j = self.head[i];
            self.x[j] -= work.v[i];
        }
    }

    /// Perturb the costs of the nonbasic columns against dual degeneracy (Wolfe's
    /// method in its dual form; Koberstein 2005, §6.2.2.3): `c_j` moves by
    /// `ξ_j (1 + |c_j|)` in the direction that makes its reduced cost more feasible
    /// (up at a lower bound, down at an upper one), with `ξ_j` in
    /// `[1, 2) · PERTURB_BASE` from a hash of `j`, so the result is the same on every
    /// platform. The reduced costs move by the same amounts; the duals `y` do not
    /// change. Fixed and free nonbasic columns are left as they are.
    fn perturb(&mut self) {
        for j in 0..self.n + self.m {
            let sign = match self.status[j] {
                ColStatus::Lower => 1.0,
                ColStatus::Upper => -1.0,
                ColStatus::Basic | ColStatus::Zero => continue,
            };
            if self.lo[j] == self.hi[j] {
                continue;
            }
            let c = self.cost[j];
            let delta = sign * PERTURB_BASE * (1.0 + unit_hash(j as u64)) * (1.0 + c.abs());
            self.perturbed.push((j, c));
            self.cost[j] = c + delta;
            self.d[j] += delta;
        }
        self.perturbations += 1;
    }

    /// Restore the costs [`perturb`](Self::perturb) and the shifts changed; whether
    /// there were any. The reduced costs are left stale: the caller recomputes them or
    /// returns.
    fn unperturb(&mut self) -> bool {
        if self.perturbed.is_empty() {
            return false;
        }
        // Latest first, so a column shifted twice gets its first (real) cost back.
        for &(j, c) in self.perturbed.iter().rev() {
            self.cost[j] = c;
        }
        self.perturbed.clear();
        true
    }

    /// The dual simplex loop from the current basis. Every way out restores the real
    /// costs (a dual ray does not depend on them; the other ends report no point).
    pub(super) fn run(&mut self, cutoff: f64) -> RunEnd {
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.fit(self.n, self.m);
        let end = self.run_loop(cutoff, &mut scratch);
        scratch.reset();
        self.scratch = scratch;
        self.unperturb();
        end
    }

    /// [`run`](Self::run) without the final restore of the costs.
    fn run_loop(&mut self, cutoff: f64, scratch: &mut Scratch) -> RunEnd {
        if !self.factored && !self.refactor() {
            return RunEnd::Failed;
        }
        self.compute_duals();
        self.place_nonbasic(true);
        self.compute_primal();
        let (n, m) = (self.n, self.m);
        let Scratch {
            rho,
            alpha,
            col,
            tau,
            flip_work,
            flips,
            cand,
            infeasible,
            nz,
            mark,
        } = scratch;
        self.track_all(infeasible);
        // Consecutive pivots with a zero dual step, and whether this run may still
        // perturb the costs (once: after the clean-up it runs to the end unperturbed).
        let mut degenerate = 0usize;
        let mut may_perturb = true;
        let mut perturbed_costs = false;
        loop {
            let Some((r, low)) = self.price(infeasible) else {
                if self.unperturb() {
                    // Optimal for the perturbed costs: the true reduced costs, then the
                    // few pivots that clean up what the perturbation hid.
                    may_perturb = false;
                    self.compute_duals();
                    self.place_nonbasic(false);
                    self.compute_primal();
                    self.track_all(infeasible);
                    continue;
                }
                // Optimal for the artificially bounded problem; optimal for the real one
                // too when no artificial bound carries a reduced cost.
                let tol = self.settings.dual_tol;
                let binding = self.n_artificial > 0
                    && (0..n + m).any(|j| self.artificial[j] && self.d[j].abs() > tol);
                return if binding {
                    RunEnd::Artificial
                } else {
                    RunEnd::Optimal
                };
            };
            if self.iterations >= self.settings.max_iter {
                return RunEnd::Failed;
            }
            if self.pivot_cap.is_some_and(|c| self.iterations >= c) {
                return RunEnd::Capped;
            }
            if self.deadline.is_some_and(|d| d.expired()) {
                return RunEnd::TimeLimit;
            }
            self.iterations += 1;
            let p = self.head[r];
            let s = if low { 1.0 } else { -1.0 };
            rho.clear();
            rho.add(r, 1.0);
            rho.btran(&mut self.lu);
            self.pivot_row((&rho.v, &rho.nz), alpha, nz, mark);
            let infeas = if low {
                self.lo[p] - self.x[p]
            } else {
                self.x[p] - self.hi[p]
            };
            let res = self.long_step_ratio_test((alpha, nz), s, infeas, (cand, flips));
            let Some((q, t)) = res else {
                // Confirm a dual ray on a fresh factorisation before trusting it.
                if self.lu.updates() > 0 {
                    if !self.reinvert(may_perturb) {
                        return RunEnd::Failed;
                    }
                    self.track_all(infeasible);
                    continue;
                }
                if self.n_artificial > 0 {
                    // Infeasible only within the artificial bounds.
                    return RunEnd::Artificial;
                }
                return RunEnd::Infeasible;
            };
            col.clear();
            let a = super::column_of(&self.col_idx, &self.col_start, &self.logical, self.n, q);
            for &(i, v) in a {
                col.add(i, v);
            }
            self.lu.keep_spike(a);
            col.ftran(&mut self.lu);
            let (ac, ar) = (col.v[r], alpha[q]);
            if (ac - ar).abs() > 1e-7 * (1.0 + ac.abs()) || ac.abs() < 1e-11 {
                if self.lu.updates() == 0 || !self.reinvert(may_perturb) {
                    return RunEnd::Failed;
                }
                self.track_all(infeasible);
                continue;
            }
            self.apply_flips(flips, flip_work);
            self.track(infeasible, &flip_work.nz);
            // Dual update.
            let theta = s * t;
            for &j in nz.iter() {
                if self.pos[j] == NONE && alpha[j] != 0.0 {
                    self.d[j] += theta * alpha[j];
                }
            }
            self.d[q] = 0.0;
            self.d[p] = theta;
            // Dual steepest-edge weights (Forrest & Goldfarb): tau = B^{-1} rho.
            tau.clear();
            for &i in &rho.nz {
                tau.add(i, rho.v[i]);
            }
            tau.ftran(&mut self.lu);
            let wr = self.weights[r];
            for &i in &col.nz {
                let ci = col.v[i];
                if i == r || ci == 0.0 {
                    continue;
                }
                let k = ci / ac;
                let w = self.weights[i] - 2.0 * k * tau.v[i] + k * k * wr;
                self.weights[i] = if w.is_finite() {
                    w.clamp(1e-4, 1e12)
                } else {
                    1.0
                };
            }
            self.weights[r] = (wr / (ac * ac)).clamp(1e-12, 1e12);
            // Primal update.
            let bound = if low { self.lo[p] } else { self.hi[p] };
            let delta = (self.x[p] - bound) / ac;
            self.x[q] += delta;
            for &i in &col.nz {
                let j = self.head[i];
                self.x[j] -= delta * col.v[i];
            }
            self.x[p] = bound;
            self.head[r] = q;
            self.pos[q] = r;
            self.pos[p] = NONE;
            self.status[p] = if low {
                ColStatus::Lower
            } else {
                ColStatus::Upper
            };
            self.status[q] = ColStatus::Basic;
            if self.artificial[q] {
                self.artificial[q] = false;
                self.n_artificial -= 1;
            }
            let a = super::column_of(&self.col_idx, &self.col_start, &self.logical, self.n, q);
            self.lu.update(r, &col.v, &col.nz, a);
            // Position `r` (now `q`) is among them: `col[r] = ac ≠ 0`.
            self.track(infeasible, &col.nz);
            if self.lu.due() {
                if !self.reinvert(may_perturb) {
                    return RunEnd::Failed;
                }
                self.track_all(infeasible);
            }
            degenerate = if t > DEGENERATE_STEP {
                0
            } else {
                degenerate + 1
            };
            let after = if self.perturbations > 0 {
                self.perturb_again
            } else {
                self.perturb_after
            };
            if may_perturb && degenerate >= after && !perturbed_costs {
                perturbed_costs = true;
                self.perturb();
            }
            // The perturbed dual objective bounds the perturbed problem only.
            if cutoff.is_finite() && self.n_artificial == 0 && self.perturbed.is_empty() {
                let z = self.objective();
                if z > cutoff + 1e-9 * (1.0 + cutoff.abs()) {
                    return RunEnd::Cutoff(z);
                }
            }
        }
    }
}

#[cfg(test)]
impl DualSimplex {
    /// Test check of a final basis: (max |a_i x − s_i| over the rows, max bound
    /// violation of non-artificial columns, max dual infeasibility of freshly computed
    /// reduced costs).
    pub(super) fn consistency(&mut self) -> (f64, f64, f64) {
        let mut r: f64 = 0.0;
        for i in 0..self.m {
            let mut s = -self.x[self.n + i];
            for &(j, a) in &self.row_idx[self.row_start[i]..self.row_start[i + 1]] {
                s += a * self.x[j];
            }
            r = r.max(s.abs());
        }
        let mut b: f64 = 0.0;
        for j in 0..self.n + self.m {
            if !self.artificial[j] {
                b = b.max(self.lo[j] - self.x[j]).max(self.x[j] - self.hi[j]);
            }
        }
        self.compute_duals();
        let mut d: f64 = 0.0;
        for j in 0..self.n + self.m {
            if self.pos[j] != NONE || self.lo[j] == self.hi[j] {
                continue;
            }
            let v = match self.status[j] {
                ColStatus::Lower => -self.d[j],
                ColStatus::Upper => self.d[j],
                _ => self.d[j].abs(),
            };
            d = d.max(v);
        }
        (r, b, d)
    }
}

/// A work vector over the `m` basis positions or rows that lists the entries that may
/// be nonzero (`nz`, each once), for the LU's hypersparse solves.
#[derive(Clone, Debug, Default)]
struct SparseWork {
    v: Vec<f64>,
    nz: Vec<usize>,
    /// Entries already in `nz` while a right-hand side is assembled (all false otherwise).
    mark: Vec<bool>,
    /// Running mean of the results' density (listed entries over `m`, weight
    /// [`DENSITY_WEIGHT`] on the latest): the solves take the dense path when it is over
    /// a tenth ([`BasisLu::ftran_sparse`]).
    density: f64,
}

/// Weight of the latest solve in [`SparseWork::density`] (HiGHS's historical density
/// keeps 0.95 of the old value too).
const DENSITY_WEIGHT: f64 = 0.05;

impl SparseWork {
    fn new(m: usize) -> Self {
        SparseWork {
            v: vec![0.0; m],
            nz: Vec::new(),
            mark: vec![false; m],
            density: 0.0,
        }
    }

    /// Zero it (costs the listed entries).
    fn clear(&mut self) {
        for &i in &self.nz {
            self.v[i] = 0.0;
        }
        self.nz.clear();
    }

    /// `v[i] += a`, listing `i`.
    fn add(&mut self, i: usize, a: f64) {
        if !self.mark[i] {
            self.mark[i] = true;
            self.nz.push(i);
        }
        self.v[i] += a;
    }

    /// End of assembly: reset the marks (the solves change `nz`).
    fn seal(&mut self) {
        for &i in &self.nz {
            self.mark[i] = false;
        }
    }

    /// `v ← B⁻¹ v`.
    fn ftran(&mut self, lu: &mut BasisLu) {
        self.seal();
        lu.ftran_sparse(&mut self.v, &mut self.nz, self.density);
        self.observe();
    }

    /// `v ← B⁻ᵀ v`.
    fn btran(&mut self, lu: &mut BasisLu) {
        self.seal();
        lu.btran_sparse(&mut self.v, &mut self.nz, self.density);
        self.observe();
    }

    /// Fold the result just computed into [`SparseWork::density`].
    fn observe(&mut self) {
        let d = self.nz.len() as f64 / self.v.len().max(1) as f64;
        self.density += DENSITY_WEIGHT * (d - self.density);
    }
}

/// The work vectors of the dual loop, kept between runs so a short run (a node's few
/// pivots) does not allocate and zero `O(n + m)` memory. Hypersparse (each lists its
/// possible nonzeros, so clearing and the updates cost the nonzeros, not `m`): ρ, the
/// entering column, τ, the bound flips; the pivot row `alpha` with its list `nz` and
/// marks. Between runs every vector is zero and every mark false.
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    rho: SparseWork,
    alpha: Vec<f64>,
    col: SparseWork,
    tau: SparseWork,
    flip_work: SparseWork,
    flips: Vec<usize>,
    /// The ratio test's breakpoints.
    cand: Vec<Breakpoint>,
    /// The primal-infeasible rows, kept up to date from the positions each pivot
    /// changes, so pricing costs the infeasible rows instead of `m`.
    infeasible: InfeasibleRows,
    nz: Vec<usize>,
    mark: Vec<bool>,
}

impl Scratch {
    /// Size the vectors for `n` columns and `m` rows (a no-op after the first run).
    fn fit(&mut self, n: usize, m: usize) {
        for w in [
            &mut self.rho,
            &mut self.col,
            &mut self.tau,
            &mut self.flip_work,
        ] {
            if w.v.len() != m {
                *w = SparseWork::new(m);
            }
        }
        if self.alpha.len() != n + m {
            self.alpha = vec![0.0; n + m];
            self.mark = vec![false; n + m];
            self.nz.clear();
        }
    }

    /// Back to all zero and unmarked, at the cost of the listed entries.
    fn reset(&mut self) {
        for w in [
            &mut self.rho,
            &mut self.col,
            &mut self.tau,
            &mut self.flip_work,
        ] {
            w.seal();
            w.clear();
        }
        for &j in &self.nz {
            self.alpha[j] = 0.0;
            self.mark[j] = false;
        }
        self.nz.clear();
        self.flips.clear();
        self.cand.clear();
    }
}

/// A set of row positions (the primal-infeasible ones) with O(1) insert and remove.
#[derive(Clone, Debug, Default)]
struct InfeasibleRows {
    list: Vec<usize>,
    /// Index of each position in `list` (`NONE`: absent).
    at: Vec<usize>,
}

impl InfeasibleRows {
    /// Empty, over `m` positions.
    fn clear(&mut self, m: usize) {
        self.list.clear();
        self.at.clear();
        self.at.resize(m, NONE);
    }

    /// Put `i` in the set or take it out.
    #[inline(always)]
    fn mark(&mut self, i: usize, inside: bool) {
        let k = self.at[i];
        if inside && k == NONE {
            self.at[i] = self.list.len();
            self.list.push(i);
        } else if !inside && k != NONE {
            self.list.swap_remove(k);
            if let Some(&moved) = self.list.get(k) {
                self.at[moved] = k;
            }
            self.at[i] = NONE;
        }
    }
}

/// A dual step at most this long counts as degenerate.
const DEGENERATE_STEP: f64 = 1e-12;
/// A breakpoint of the ratio test: (ratio, Harris-relaxed ratio, column).
type Breakpoint = (f64, f64, usize);
/// Breakpoints the ratio test draws one at a time before it sorts the rest.
const SELECT_BREAKPOINTS: usize = 8;
/// Consecutive degenerate pivots after which the costs are perturbed. Long runs of zero
/// dual steps are what stalled the LPs of the larger STL planning problems (Σ‖u‖₁ with
/// T ≥ 20: 20,000 pivots, then Clarabel); shorter ones are ordinary, and perturbing
/// them measured worse on the suite (node counts up on 24 of 88 instances at 50).
pub(super) const PERTURB_AFTER: usize = 1000;
/// [`PERTURB_AFTER`] once a run of the same solver (one branch and bound's) has
/// perturbed, on a problem with a nonzero cost: its later relaxations are as
/// degenerate, and each would otherwise spend its first thousand pivots stalling. On
/// stepping-stones-t30-l1 the strong-branching LPs took 1,212–1,535 pivots each (HiGHS
/// warm-started: 1–515); the Σ‖u‖₁ suite's 44 instances (2026-12-24, one solve each,
/// the builds alternating): geometric mean 1.09 → 1.05× Gurobi, random-multitarget-s1-t30
/// 8.3 → 3.3 s, multi-target-t20 7.6 → 5.5 s, and the instances at the 10 s limit search
/// 20–50× the nodes (stepping-stones-t25 126 → 5,847). Problems without objective keep
/// [`PERTURB_AFTER`]: every step of theirs is degenerate, and perturbing changes which
/// vertex they reach (door-puzzle1-t30-feas 16 → 269 nodes at 50).
pub(super) const PERTURB_AGAIN: usize = 50;
/// Largest reduced-cost error (relative to `1 + |c_j|`) removed by a cost shift.
const SHIFT_MAX: f64 = 1e-6;
/// Relative size of a cost perturbation (HiGHS's base is 5e-7).
const PERTURB_BASE: f64 = 5e-7;

/// A number in `[0, 1)` from `k` (SplitMix64's finaliser; integer arithmetic, so the
/// same on every platform).
fn unit_hash(k: u64) -> f64 {
    let mut z = k.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// `max(v, 0)` with a positive zero on every platform.
fn pos(v: f64) -> f64 {
    if v > 0.0 {
        v
    } else {
        0.0
    }
}

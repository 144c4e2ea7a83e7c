//! Bound propagation by row activity bounds.
//!
//! For a row `l <= sum_k a_k x_k <= u` and box bounds on `x`, the activity of the other
//! terms lies in `[min_j, max_j]`, so `a_j x_j <= u - min_j` and `a_j x_j >= l - max_j`.
//! These implied bounds are rounded inwards for integral variables (`x_j <= floor(.)`),
//! which is what fixes binaries in big-M rows once the continuous states are bounded.
//! A row whose minimum activity exceeds `u` (or maximum is below `l`) proves the box
//! empty. Continuous bounds are tightened only in the working copy (they help chains of
//! implications) and only by significant steps, so the number of passes stays small.
//!
//! A row whose slack on each side is at least the widest range `|a_j| (hi_j − lo_j)` of
//! one of its terms implies no bound beyond the present ones, and is passed over after
//! its activity (`Activity::slack`; big-M rows of undecided disjuncts mostly are). This
//! is exact, so every search is the same as without it; measured 2026-12-24 on the STL
//! suite's 44 feasibility instances (same nodes and pivots on every one, best of 3,
//! alternating): 0.965× the geometric-mean time, and on `experiment paper --runs 100`
//! 0.97× the wall time (docs/milp.md).

use super::model::{is_inf, MilpProblem, VarKind, FEAS_TOL};

/// A row is proven violated only when its activity misses a side by more than
/// [`FEAS_TOL`] plus the rounding of the side (`1e-12 |side|`): the same tolerance the
/// solver accepts points with (docs/milp.md, "Tolerance policy").
fn infeas_slack(side: f64) -> f64 {
    FEAS_TOL + 1e-12 * side.abs()
}
/// Slack before rounding an implied bound of an integral variable.
const INT_SLACK: f64 = 1e-6;
/// A continuous bound moves only if it improves by this relative amount.
const MIN_STEP: f64 = 1e-3;

/// Contributions `|a_j b_j|` at least this large count as infinite in activity bounds:
/// subtracting one huge term from a sum to get the residual of the others would lose
/// all the digits of the small ones (an implied bound off by 0.1 next to a `1e15`
/// bound). Treating them as infinite only weakens propagation, never invalidates it.
const HUGE: f64 = 1e10;

/// Activity bounds of a row: finite parts and counts of infinite contributions.
struct Activity {
    min: f64,
    max: f64,
    min_inf: usize,
    max_inf: usize,
    /// Largest `max − min` of one term (`|a_j| (hi_j − lo_j)`; infinite when a term
    /// has an infinite side).
    range: f64,
    /// Largest `|a_j lo_j|`, `|a_j hi_j|` of one finite term.
    size: f64,
}

impl Activity {
    /// Whether no bound of the row's variables can move: on each side the row has
    /// at least [`Activity::range`] of slack (plus a margin far above the rounding of
    /// the residuals), or two or more infinite contributions (no residual is finite).
    /// Each implied bound is then beyond the variable's own bound, so the per-variable
    /// pass of [`propagate_row`] would change nothing; skipping it is exact.
    fn slack(&self, (lower, upper): (f64, f64)) -> bool {
        let margin =
            |side: f64, act: f64| self.range + 1e-12 * (1.0 + side.abs() + act.abs() + self.size);
        let upper_idle = is_inf(upper)
            || self.min_inf >= 2
            || (self.min_inf == 0 && upper - self.min >= margin(upper, self.min));
        let lower_idle = is_inf(lower)
            || self.max_inf >= 2
            || (self.max_inf == 0 && self.max - lower >= margin(lower, self.max));
        upper_idle && lower_idle
    }
}

fn activity(coeffs: &[(usize, f64)], lo: &[f64], hi: &[f64]) -> Activity {
    let mut act = Activity {
        min: 0.0,
        max: 0.0,
        min_inf: 0,
        max_inf: 0,
        range: 0.0,
        size: 0.0,
    };
    for &(j, a) in coeffs {
        let (mn, mx) = if a > 0.0 {
            (a * lo[j], a * hi[j])
        } else {
            (a * hi[j], a * lo[j])
        };
        let (mn_inf, mx_inf) = (huge(mn), huge(mx));
        if mn_inf {
            act.min_inf += 1;
        } else {
            act.min += mn;
        }
        if mx_inf {
            act.max_inf += 1;
        } else {
            act.max += mx;
        }
        if mn_inf || mx_inf {
            act.range = f64::INFINITY;
        } else {
            act.range = act.range.max(mx - mn);
            act.size = act.size.max(mn.abs()).max(mx.abs());
        }
    }
    act
}

/// Tighten `lo`/`hi` (one entry per variable) in place.
///
/// Returns `false` when the box is proven empty. At most `max_passes` sweeps over the
/// rows are made.
pub fn propagate(problem: &MilpProblem, lo: &mut [f64], hi: &mut [f64], max_passes: usize) -> bool {
    propagate_with_step(problem, lo, hi, max_passes, MIN_STEP)
}

/// [`propagate`] with a chosen minimum relative step for continuous bounds.
pub fn propagate_with_step(
    problem: &MilpProblem,
    lo: &mut [f64],
    hi: &mut [f64],
    max_passes: usize,
    min_step: f64,
) -> bool {
    let mut touched = Vec::new();
    for _ in 0..max_passes {
        let mut changed = false;
        for r in &problem.rows {
            touched.clear();
            match propagate_row(
                problem,
                &r.coeffs,
                (r.lower, r.upper),
                (lo, hi),
                min_step,
                &mut touched,
            ) {
                None => return false,
                Some(c) => changed |= c,
            }
        }
        if !changed {
            break;
        }
    }
    true
}

/// One row; `None` if infeasible, else whether a bound changed.
fn propagate_row(
    problem: &MilpProblem,
    coeffs: &[(usize, f64)],
    (lower, upper): (f64, f64),
    (lo, hi): (&mut [f64], &mut [f64]),
    min_step: f64,
    touched: &mut Vec<usize>,
) -> Option<bool> {
    let act = activity(coeffs, lo, hi);
    let has_u = !is_inf(upper);
    let has_l = !is_inf(lower);
    if has_u && act.min_inf == 0 && act.min > upper + infeas_slack(upper) {
        return None;
    }
    if has_l && act.max_inf == 0 && act.max < lower - infeas_slack(lower) {
        return None;
    }
    if act.slack((lower, upper)) {
        return Some(false);
    }
    tighten_terms(
        problem,
        coeffs,
        (lower, upper),
        &act,
        (lo, hi),
        min_step,
        touched,
    )
}

/// The per-variable pass of [`propagate_row`] over activity `act`.
fn tighten_terms(
    problem: &MilpProblem,
    coeffs: &[(usize, f64)],
    (lower, upper): (f64, f64),
    act: &Activity,
    (lo, hi): (&mut [f64], &mut [f64]),
    min_step: f64,
    touched: &mut Vec<usize>,
) -> Option<bool> {
    let (has_l, has_u) = (!is_inf(lower), !is_inf(upper));
    let mut changed = false;
    for &(j, a) in coeffs {
        if a == 0.0 {
            continue;
        }
        let (mn, mx) = if a > 0.0 {
            (a * lo[j], a * hi[j])
        } else {
            (a * hi[j], a * lo[j])
        };
        // Residual min/max activity of the other terms.
        let rest_min = residual(act.min, act.min_inf, mn);
        let rest_max = residual(act.max, act.max_inf, mx);
        // a x_j <= upper - rest_min ; a x_j >= lower - rest_max
        let mut new_lo = lo[j];
        let mut new_hi = hi[j];
        if has_u {
            if let Some(rm) = rest_min {
                let t = (upper - rm) / a;
                if a > 0.0 {
                    new_hi = new_hi.min(t);
                } else {
                    new_lo = new_lo.max(t);
                }
            }
        }
        if has_l {
            if let Some(rm) = rest_max {
                let t = (lower - rm) / a;
                if a > 0.0 {
                    new_lo = new_lo.max(t);
                } else {
                    new_hi = new_hi.min(t);
                }
            }
        }
        if let Some(c) = commit(
            problem.vars[j].kind,
            j,
            (new_lo, new_hi),
            (lo, hi),
            min_step,
        ) {
            if c {
                touched.push(j);
            }
            changed |= c;
        } else {
            return None;
        }
    }
    Some(changed)
}

/// Whether a contribution counts as infinite ([`HUGE`], infinite or NaN).
fn huge(v: f64) -> bool {
    v.abs() >= HUGE || v.is_nan()
}

/// Activity of the other terms, if finite.
fn residual(total: f64, n_inf: usize, own: f64) -> Option<f64> {
    let own_inf = huge(own);
    match (n_inf, own_inf) {
        (0, _) => Some(total - own),
        (1, true) => Some(total),
        _ => None,
    }
}

/// Store improved bounds; `None` if they cross.
fn commit(
    kind: VarKind,
    j: usize,
    (new_lo, new_hi): (f64, f64),
    (lo, hi): (&mut [f64], &mut [f64]),
    min_step: f64,
) -> Option<bool> {
    let mut changed = false;
    if kind == VarKind::Continuous {
        let scale = 1.0 + lo[j].abs().min(hi[j].abs()).min(1e6);
        if new_lo > lo[j] + min_step * scale && !is_inf(new_lo) {
            lo[j] = new_lo;
            changed = true;
        }
        if new_hi < hi[j] - min_step * scale && !is_inf(new_hi) {
            hi[j] = new_hi;
            changed = true;
        }
        if lo[j] > hi[j] + infeas_slack(hi[j]) {
            return None;
        }
        if lo[j] > hi[j] {
            lo[j] = hi[j];
        }
    } else {
        if !is_inf(new_lo) {
            let r = (new_lo - INT_SLACK).ceil();
            if r > lo[j] {
                lo[j] = r;
                changed = true;
            }
        }
        if !is_inf(new_hi) {
            let r = (new_hi + INT_SLACK).floor();
            if r < hi[j] {
                hi[j] = r;
                changed = true;
            }
        }
        if lo[j] > hi[j] {
            return None;
        }
    }
    Some(changed)
}

/// The rows of each column (for worklist propagation).
#[derive(Clone, Debug)]
pub struct ColumnRows {
    start: Vec<usize>,
    rows: Vec<usize>,
}

impl ColumnRows {
    /// Index the rows of `problem` by column.
    pub fn new(problem: &MilpProblem) -> Self {
        let n = problem.vars.len();
        let mut lists: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (r, row) in problem.rows.iter().enumerate() {
            for &(j, a) in &row.coeffs {
                if a != 0.0 && j < n && lists[j].last() != Some(&r) {
                    lists[j].push(r);
                }
            }
        }
        let mut start = vec![0];
        let mut rows = Vec::new();
        for l in lists {
            rows.extend(l);
            start.push(rows.len());
        }
        ColumnRows { start, rows }
    }

    fn of(&self, j: usize) -> &[usize] {
        &self.rows[self.start[j]..self.start[j + 1]]
    }
}

/// Propagation from a box that is already propagated except for the bounds of the
/// columns in `changed`: only rows reachable from changed bounds are visited (a FIFO
/// worklist), at most `max_visits` row visits. The result is the same kind of fixpoint
/// as [`propagate`] reaches from scratch (each visit applies the same row rule).
/// Returns `false` when the box is proven infeasible.
pub fn propagate_from(
    problem: &MilpProblem,
    cr: &ColumnRows,
    bounds: (&mut [f64], &mut [f64]),
    changed: &[usize],
    max_visits: usize,
) -> bool {
    Worklist::default().run(problem, cr, bounds, changed, max_visits, None)
}

/// The work state of [`propagate_from`], kept between calls by a caller that propagates
/// many times (probing), with an optional log of the columns whose bounds moved.
#[derive(Clone, Debug, Default)]
pub struct Worklist {
    queued: Vec<bool>,
    queue: std::collections::VecDeque<usize>,
    touched: Vec<usize>,
}

impl Worklist {
    /// [`propagate_from`]; every column whose bound it moves is appended to `log`
    /// (possibly more than once), also when it proves the box infeasible.
    pub fn run(
        &mut self,
        problem: &MilpProblem,
        cr: &ColumnRows,
        (lo, hi): (&mut [f64], &mut [f64]),
        changed: &[usize],
        max_visits: usize,
        mut log: Option<&mut Vec<usize>>,
    ) -> bool {
        let m = problem.rows.len();
        self.queued.clear();
        self.queued.resize(m, false);
        self.queue.clear();
        let (queued, queue, touched) = (&mut self.queued, &mut self.queue, &mut self.touched);
        for &j in changed {
            for &r in cr.of(j) {
                if !queued[r] {
                    queued[r] = true;
                    queue.push_back(r);
                }
            }
        }
        let mut visits = 0;
        while let Some(r) = queue.pop_front() {
            queued[r] = false;
            visits += 1;
            if visits > max_visits {
                break;
            }
            let row = &problem.rows[r];
            touched.clear();
            let ok = propagate_row(
                problem,
                &row.coeffs,
                (row.lower, row.upper),
                (lo, hi),
                MIN_STEP,
                touched,
            );
            if let Some(log) = log.as_deref_mut() {
                log.extend_from_slice(touched);
            }
            if ok.is_none() {
                return false;
            }
            for &j in touched.iter() {
                for &r2 in cr.of(j) {
                    if r2 != r && !queued[r2] {
                        queued[r2] = true;
                        queue.push_back(r2);
                    }
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// One row over variables 0..k of `p` with box `(lo, hi)`: (whether
    /// [`Activity::slack`] holds, what the per-variable pass returns, the box after it).
    fn run_row(
        p: &MilpProblem,
        r: usize,
        lo: &[f64],
        hi: &[f64],
    ) -> (bool, Option<bool>, Vec<f64>, Vec<f64>) {
        let row = &p.rows[r];
        let act = activity(&row.coeffs, lo, hi);
        let (mut l, mut h) = (lo.to_vec(), hi.to_vec());
        let mut touched = Vec::new();
        let out = tighten_terms(
            p,
            &row.coeffs,
            (row.lower, row.upper),
            &act,
            (&mut l, &mut h),
            0.0,
            &mut touched,
        );
        (act.slack((row.lower, row.upper)), out, l, h)
    }

    fn two_vars(upper: f64) -> MilpProblem {
        let mut p = MilpProblem::new("t");
        let x = p.add_var("x", VarKind::Continuous, 0.0, 3.0);
        let y = p.add_var("y", VarKind::Continuous, 0.0, 3.0);
        p.add_row("r", vec![(x, 1.0), (y, 1.0)], f64::NEG_INFINITY, upper);
        p
    }

    #[test]
    fn a_row_with_more_slack_than_any_term_range_is_idle() {
        // x + y <= u, x, y in [0, 3]: min activity 0, largest term range 3.
        let (lo, hi) = ([0.0, 0.0], [3.0, 3.0]);
        for u in [10.0, 4.0, 3.0 + 1e-6] {
            let (idle, out, _, h) = run_row(&two_vars(u), 0, &lo, &hi);
            assert!(idle, "u = {u}");
            assert_eq!((out, h), (Some(false), vec![3.0, 3.0]), "u = {u}");
        }
        // u = 2.5 < 3: y <= 2.5 - 0 tightens both.
        let (idle, out, _, h) = run_row(&two_vars(2.5), 0, &lo, &hi);
        assert!(!idle);
        assert_eq!((out, h), (Some(true), vec![2.5, 2.5]));
        // An infinite upper bound on y: y <= u - 0 is always news, whatever the slack.
        let (idle, out, _, h) = run_row(&two_vars(100.0), 0, &lo, &[3.0, f64::INFINITY]);
        assert!(!idle);
        assert_eq!((out, h), (Some(true), vec![3.0, 100.0]));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Whenever the row counts as idle, the full per-variable pass (with the
        /// smallest step, 0, for continuous bounds) changes no bound.
        #[test]
        fn an_idle_row_tightens_nothing(
            terms in proptest::collection::vec(
                (-8i32..=8, 0u8..4, -6i32..=6, 0i32..=6, any::<bool>()), 1..5),
            lower in proptest::option::of(-40i32..=40),
            width in proptest::option::of(0i32..=60),
            scale in prop_oneof![Just(1.0), Just(1e-3), Just(1e6)],
        ) {
            let mut p = MilpProblem::new("t");
            let (mut lo, mut hi, mut coeffs) = (Vec::new(), Vec::new(), Vec::new());
            for (k, &(a, inf, l, w, int)) in terms.iter().enumerate() {
                let a = if a == 0 { 1.0 } else { f64::from(a) * 0.37 };
                let (l, h) = (f64::from(l), f64::from(l + w));
                // inf: 0 finite, 1 no lower bound, 2 no upper bound, 3 neither.
                let l = if inf & 1 == 1 { f64::NEG_INFINITY } else { l };
                let h = if inf & 2 == 2 { f64::INFINITY } else { h };
                let kind = if int { VarKind::Integer } else { VarKind::Continuous };
                let (l, h) = if int { (l, h) } else { (l * scale, h * scale) };
                let j = p.add_var(format!("x{k}"), kind, l, h);
                lo.push(l);
                hi.push(h);
                coeffs.push((j, a));
            }
            let lower = lower.map_or(f64::NEG_INFINITY, |v| f64::from(v) * scale);
            let upper = width.map_or(f64::INFINITY, |w| {
                if lower.is_finite() { lower + f64::from(w) * scale } else { f64::from(w) * scale }
            });
            p.add_row("r", coeffs, lower, upper);
            let (idle, out, l, h) = run_row(&p, 0, &lo, &hi);
            if idle && out.is_some() {
                prop_assert_eq!(out, Some(false));
                prop_assert_eq!(&l, &lo);
                prop_assert_eq!(&h, &hi);
            }
        }
    }

    /// The property above is not vacuous: a sample of such rows has idle ones, and
    /// rows that the slack test passes to the full pass, which does tighten.
    #[test]
    fn idle_and_busy_rows_both_occur() {
        let mut idle = 0;
        let mut busy = 0;
        for u in 0..40 {
            let (i, out, _, _) =
                run_row(&two_vars(f64::from(u) * 0.25), 0, &[0.0, 0.0], &[3.0, 3.0]);
            if i {
                idle += 1;
            } else if out == Some(true) {
                busy += 1;
            }
        }
        assert!(idle >= 20 && busy >= 10, "idle {idle}, busy {busy}");
    }
}

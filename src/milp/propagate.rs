//! Bound propagation by row activity bounds.
//!
//! For a row `l <= sum_k a_k x_k <= u` and box bounds on `x`, the activity of the other
//! terms lies in `[min_j, max_j]`, so `a_j x_j <= u - min_j` and `a_j x_j >= l - max_j`.
//! These implied bounds are rounded inwards for integral variables (`x_j <= floor(.)`),
//! which is what fixes binaries in big-M rows once the continuous states are bounded.
//! A row whose minimum activity exceeds `u` (or maximum is below `l`) proves the box
//! empty. Continuous bounds are tightened only in the working copy (they help chains of
//! implications) and only by significant steps, so the number of passes stays small.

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
}

fn activity(coeffs: &[(usize, f64)], lo: &[f64], hi: &[f64]) -> Activity {
    let mut act = Activity {
        min: 0.0,
        max: 0.0,
        min_inf: 0,
        max_inf: 0,
    };
    for &(j, a) in coeffs {
        let (mn, mx) = if a > 0.0 {
            (a * lo[j], a * hi[j])
        } else {
            (a * hi[j], a * lo[j])
        };
        if huge(mn) {
            act.min_inf += 1;
        } else {
            act.min += mn;
        }
        if huge(mx) {
            act.max_inf += 1;
        } else {
            act.max += mx;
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
    (lo, hi): (&mut [f64], &mut [f64]),
    changed: &[usize],
    max_visits: usize,
) -> bool {
    let m = problem.rows.len();
    let mut queued = vec![false; m];
    let mut queue = std::collections::VecDeque::new();
    for &j in changed {
        for &r in cr.of(j) {
            if !queued[r] {
                queued[r] = true;
                queue.push_back(r);
            }
        }
    }
    let mut touched = Vec::new();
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
            &mut touched,
        );
        if ok.is_none() {
            return false;
        }
        for &j in &touched {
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

//! Root presolve: implied bounds, big-M coefficient tightening and probing.
//!
//! 1. *Implied bounds.* Row activity propagation ([`super::propagate`]) run to a fixed
//!    point at the root gives every variable the bounds the rows imply (for the STL
//!    encodings: the reachable set of the states through the dynamics rows). They are
//!    written into the problem as computed, not padded: a padded bound would let the
//!    relaxation's optimum leave the real rows (`min −x, x ≤ 4` would report
//!    −4.0000005). Rounding can only make an implied bound tighter by a few ulps, far
//!    inside the feasibility tolerance.
//! 2. *Coefficient tightening.* In a one-sided row `a^T x + a_z z <= b` with `z` binary
//!    and `a_z > 0`, let `U` be the maximum activity of `a^T x` over the box. If
//!    `d = b - U > 0`, the row is slack whenever `z = 1` is not... more precisely, for
//!    `z = 0` it reads `a^T x <= b`, redundant when `U <= b`; replacing `(a_z, b)` by
//!    `(a_z - d, b - d)` leaves the `z = 0` case redundant and the `z = 1` case unchanged,
//!    so the integer feasible set is the same while the relaxation shrinks. This turns a
//!    textbook `M = 100` into the smallest valid `M` for the box (the same for `a_z < 0`
//!    with `z = 1`, and for `>=` rows by symmetry).
//!
//! 3. *Integral rows.* In a row whose variables are all integral and whose coefficients
//!    are integers with greatest common divisor `g`, the activity is a multiple of `g`:
//!    its sides round inwards to multiples of `g`, and a row left with no multiple of `g`
//!    between its sides proves the problem infeasible (`4y + 4z ∈ [−3, −2]`), which
//!    branching alone cannot when the variables are unbounded.
//!
//! 4. *Probing at an open root* ([`probe`], on problems without objective; called by
//!    the branch and bound at the root when the root's heuristics found no incumbent:
//!    after the pump's third failed rounding, or before the root's strong branching.
//!    On the suite's feasible problems it cost 6–30 ms, more than many whole solves,
//!    so it runs only where the pump has failed a few times). Each binary still free
//!    is fixed to 0 and to 1 in turn and the rows propagated from it (the worklist of
//!    [`propagate_from`](super::propagate::propagate_from), which logs the columns it
//!    moves, so a probe costs the bounds it touches, not the number of columns); a side
//!    whose propagation empties the box is impossible, so the binary takes the other
//!    value, and the next binaries are probed in the narrowed box. When both sides of a
//!    binary are impossible the problem is infeasible. This is how the suite's
//!    infeasible STL problems (T = 14: the targets cannot all be reached) are proven at
//!    the root instead of after 7–765 nodes. The probes keep the hull of item 5, and
//!    when they fixed at least [`HULL_MIN_FIXED`] of the free integer columns
//!    ([`fixes_enough`]) the search starts over, once, on the narrowed problem,
//!    presolved again (door-puzzle1-t14-feas, infeasible: 96 nodes before, 2 after;
//!    door-puzzle1-t15-feas 118 → 9; docs/milp.md). Below that fraction only the
//!    verdict is used and a feasible problem is solved exactly as without probing:
//!    without the rule the restart sent door-puzzle2-t30-feas from 82 nodes to 14,880.
//!    At most three rounds over the binaries, skipped above [`PROBE_WORK`] and stopped
//!    by the time limit.
//! 5. *Probing's hull* ([`probe_presolve`], on problems with an objective, after
//!    items 1–3): the same probes, whose results are kept. A binary with an
//!    impossible side is fixed, and when both sides are possible every bound becomes
//!    the weaker of the two sides' propagated bounds (every feasible point has the
//!    binary at 0 or at 1, so it lies in one of the two boxes): `x + 7z ≤ 10` and
//!    `x − 5z ≤ 5` leave `x ≤ 10` to propagation over `z ∈ [0, 1]`, while the sides
//!    give `x ≤ 5` (`z = 0`) and `x ≤ 3` (`z = 1`), so `x ≤ 5`. Items 1–3 then run
//!    again, and the coefficient tightening meets the narrower box: on the STL
//!    encodings the states' bounds shrink to what each choice of the disjunctions
//!    allows, and big-M coefficients with them. A round repeats only after a fixing.
//!    The narrowed problem replaces the presolved one only when probing fixed at
//!    least [`HULL_MIN_FIXED`] (10%) of the free integer columns (SCIP restarts its
//!    presolve at the same fraction of root fixings): a few fixings change the
//!    search's path without changing its difficulty, for better or worse (the
//!    paper's step 1, tightened: 5 of 76 binaries fixed, 112 → 912 nodes; on the
//!    suite, narrow-passage-t20-l1, 1 of 283, 4,505 → 10,375). On the Σ‖u‖₁ instances
//!    of `scripts/bench-stl-suite` it fixed 47 of the 176 binaries of
//!    multi-target-t15-l1 (141 → 79 nodes) and 69 of the 78 of stepping-stones-t10-l1
//!    (31 → 1 node), and took the 24 instances solved with and without it from 1.31×
//!    to 0.99× Gurobi's time (geometric mean, docs/milp.md). Problems without
//!    objective probe only as item 4 says: their search usually ends at the root's
//!    heuristics, before probing would pay.
//!
//! The presolved problem has exactly the feasible set of the input (within the box
//! relaxation tolerance), so solutions map back unchanged.

use super::clock::Deadline;
use super::model::is_inf;
use super::model::{MilpProblem, VarKind};
use super::propagate::{propagate_with_step, ColumnRows, Worklist};

/// Probing is skipped when binaries × (columns + rows) exceeds this (each probe visits
/// at most `PROBE_VISITS · rows` rows and restores the bounds it moved).
pub const PROBE_WORK: usize = 50_000_000;
/// Row visits of one probe's propagation, per row of the problem.
const PROBE_VISITS: usize = 20;
/// Rounds of probing over the binaries.
const PROBE_ROUNDS: usize = 3;
/// Probing's hull is applied only when probing fixed at least this fraction of the free
/// integer columns (module docs, 5.; SCIP restarts its presolve at the same fraction of
/// root fixings, `presolving/immrestartfac`).
pub const HULL_MIN_FIXED: f64 = 0.1;
/// Least move of a bound, relative to `1 + |bound|`, that the hull of probing keeps
/// (the step of the presolve's propagation, so that rounding noise is not a change).
const HULL_STEP: f64 = 1e-6;

/// Outcome of the presolve.
pub enum Presolved {
    /// An equivalent (tighter) problem.
    Problem(MilpProblem),
    /// The bounds propagation proved infeasibility.
    Infeasible,
}

/// Presolve a normalised problem (see [`MilpProblem::normalized`]).
pub fn presolve(p: &MilpProblem, passes: usize) -> Presolved {
    let mut lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
    let mut hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
    if !propagate_with_step(p, &mut lo, &mut hi, passes, 1e-6) {
        return Presolved::Infeasible;
    }
    let mut q = p.clone();
    if !gcd_sides(&mut q) {
        return Presolved::Infeasible;
    }
    for (j, v) in q.vars.iter_mut().enumerate() {
        if v.kind == VarKind::Continuous {
            v.lower = v.lower.max(lo[j]);
            v.upper = v.upper.min(hi[j]).max(v.lower);
        } else {
            v.lower = lo[j];
            v.upper = hi[j];
        }
    }
    let lo: Vec<f64> = q.vars.iter().map(|v| v.lower).collect();
    let hi: Vec<f64> = q.vars.iter().map(|v| v.upper).collect();
    let kinds: Vec<VarKind> = q.vars.iter().map(|v| v.kind).collect();
    for r in &mut q.rows {
        let le = !is_inf(r.upper) && is_inf(r.lower);
        let ge = !is_inf(r.lower) && is_inf(r.upper);
        if !(le || ge) {
            continue;
        }
        // work on `sign * row <= sign * side`
        let sign = if le { 1.0 } else { -1.0 };
        let mut b = sign * if le { r.upper } else { r.lower };
        for k in 0..r.coeffs.len() {
            let (z, az) = r.coeffs[k];
            let binary = kinds[z] != VarKind::Continuous && lo[z] == 0.0 && hi[z] == 1.0;
            if !binary {
                continue;
            }
            let az = sign * az;
            // maximum of the other terms
            let (mut u, mut big) = (0.0, 0.0f64);
            for (i, &(j, a)) in r.coeffs.iter().enumerate() {
                if i != k {
                    let a = sign * a;
                    let t = if a > 0.0 { a * hi[j] } else { a * lo[j] };
                    u += t;
                    big = big.max(t.abs());
                }
            }
            // A huge term would leave no digits of the others in `u`.
            if big >= 1e10 || big.is_nan() || is_inf(u) {
                continue;
            }
            let margin = 1e-9 * (1.0 + b.abs());
            if az > 0.0 {
                // z = 0 case: rest <= b, redundant if u <= b
                let d = b - u - margin;
                if d > 0.0 && az - d >= 0.0 {
                    r.coeffs[k].1 = sign * (az - d);
                    b -= d;
                }
            } else if az < 0.0 {
                // z = 1 case: rest <= b - az, redundant if u <= b - az
                let d = b - az - u - margin;
                if d > 0.0 && -az - d >= 0.0 {
                    r.coeffs[k].1 = sign * (az + d);
                }
            }
        }
        if le {
            r.upper = b;
        } else {
            r.lower = -b;
        }
    }
    Presolved::Problem(q)
}

/// Round the sides of all-integral rows inwards to multiples of the gcd of their
/// (integer) coefficients (module docs, 3.). Returns `false` if a row has no multiple of
/// its gcd between its sides.
fn gcd_sides(q: &mut MilpProblem) -> bool {
    fn gcd(mut a: u64, mut b: u64) -> u64 {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    }
    for r in &mut q.rows {
        if r.coeffs.is_empty() {
            continue;
        }
        let mut g = 0u64;
        let integral = r.coeffs.iter().all(|&(j, a)| {
            let ok = q.vars[j].kind != VarKind::Continuous && a == a.round() && a.abs() < 1e9;
            if ok {
                g = gcd(g, a.abs() as u64);
            }
            ok
        });
        if !integral || g == 0 {
            continue;
        }
        let g = g as f64;
        if !is_inf(r.lower) {
            r.lower = (r.lower / g - 1e-9).ceil() * g;
        }
        if !is_inf(r.upper) {
            r.upper = (r.upper / g + 1e-9).floor() * g;
        }
        if r.lower > r.upper {
            return false;
        }
    }
    true
}

/// What probing keeps (module docs, 4. and 5.).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Probing {
    /// Only whether some binary can take neither value (fixings still narrow the box
    /// of the later probes).
    Verdict,
    /// Also what both values of a binary imply: every bound becomes the weaker of the
    /// two sides' propagated bounds.
    Hull,
}

/// Probing on the binaries (module docs, 4. and 5.) in the box `lo`, `hi` (already
/// propagated): `None` when some binary can take neither value, otherwise the box
/// narrowed by the fixings (and, with [`Probing::Hull`], by the hull of each binary's
/// two sides). Every point of the input box that satisfies the rows with integral
/// binaries lies in the returned box.
pub fn probe(
    p: &MilpProblem,
    lo: &[f64],
    hi: &[f64],
    deadline: &Deadline,
    mode: Probing,
) -> Option<(Vec<f64>, Vec<f64>)> {
    let (n, m) = (p.vars.len(), p.rows.len());
    let binary = |j: usize, lo: &[f64], hi: &[f64]| {
        p.vars[j].kind != VarKind::Continuous && lo[j] == 0.0 && hi[j] == 1.0
    };
    let (mut lo, mut hi) = (lo.to_vec(), hi.to_vec());
    let n_bin = (0..n).filter(|&j| binary(j, &lo, &hi)).count();
    if n_bin == 0 || n_bin.saturating_mul(n + m) > PROBE_WORK {
        return Some((lo, hi));
    }
    let cr = ColumnRows::new(p);
    let mut work = Worklist::default();
    // The two sides' boxes equal (lo, hi) outside the columns their logs list; a side
    // that failed may have moved a bound it did not log, and is copied back whole.
    let (mut lo0, mut hi0) = (lo.clone(), hi.clone());
    let (mut lo1, mut hi1) = (lo.clone(), hi.clone());
    let (mut log0, mut log1) = (Vec::new(), Vec::new());
    let visits = PROBE_VISITS * m;
    for _ in 0..PROBE_ROUNDS {
        let mut changed = false;
        for j in 0..n {
            if !binary(j, &lo, &hi) {
                continue;
            }
            if deadline.expired() {
                return Some((lo, hi));
            }
            log0.clear();
            log0.push(j);
            hi0[j] = 0.0;
            let zero = work.run(p, &cr, (&mut lo0, &mut hi0), &[j], visits, Some(&mut log0));
            log1.clear();
            log1.push(j);
            lo1[j] = 1.0;
            let one = work.run(p, &cr, (&mut lo1, &mut hi1), &[j], visits, Some(&mut log1));
            match (zero, one) {
                (false, false) => return None,
                (false, true) => {
                    for &k in &log1 {
                        lo[k] = lo1[k];
                        hi[k] = hi1[k];
                    }
                    changed = true;
                }
                (true, false) => {
                    for &k in &log0 {
                        lo[k] = lo0[k];
                        hi[k] = hi0[k];
                    }
                    changed = true;
                }
                (true, true) if mode == Probing::Hull => {
                    // A column neither side moved keeps its bounds; one that only one
                    // side moved has the other side's (unchanged) bound as the weaker.
                    // A narrowing alone starts no further round (measured: the same
                    // nodes on the suite's Σ‖u‖₁ instances, fewer probes).
                    for &k in &log0 {
                        let (l, h) = (lo0[k].min(lo1[k]), hi0[k].max(hi1[k]));
                        // Only a step the propagation itself would take.
                        let step = HULL_STEP * (1.0 + l.abs().max(h.abs()));
                        if l > lo[k] + step {
                            lo[k] = l;
                        }
                        if h < hi[k] - step {
                            hi[k] = h;
                        }
                    }
                }
                (true, true) => {}
            }
            for (ok, l, h) in [(zero, &mut lo0, &mut hi0), (one, &mut lo1, &mut hi1)] {
                if ok {
                    for &k in log0.iter().chain(&log1) {
                        l[k] = lo[k];
                        h[k] = hi[k];
                    }
                } else {
                    l.copy_from_slice(&lo);
                    h.copy_from_slice(&hi);
                }
            }
        }
        if !changed {
            break;
        }
    }
    Some((lo, hi))
}

/// The presolved problem `p` narrowed by [`Probing::Hull`] and presolved again (module
/// docs, 5.), so that the coefficient tightening sees the narrower box, when probing
/// fixed at least [`HULL_MIN_FIXED`] of the free integer columns; `p` itself otherwise
/// (also when the deadline passed before probing finished a binary), unless probing
/// proved it infeasible.
pub fn probe_presolve(p: &MilpProblem, passes: usize, deadline: &Deadline) -> Presolved {
    let lo: Vec<f64> = p.vars.iter().map(|v| v.lower).collect();
    let hi: Vec<f64> = p.vars.iter().map(|v| v.upper).collect();
    let Some((plo, phi)) = probe(p, &lo, &hi, deadline, Probing::Hull) else {
        return Presolved::Infeasible;
    };
    if !fixes_enough(p, (&lo, &hi), (&plo, &phi)) {
        return Presolved::Problem(p.clone());
    }
    presolve(&narrowed(p, &plo, &phi), passes)
}

/// Whether probing, which took the box `from` to `to`, fixed at least
/// [`HULL_MIN_FIXED`] of the integer columns free in `from` (and at least one).
pub fn fixes_enough(p: &MilpProblem, from: (&[f64], &[f64]), to: (&[f64], &[f64])) -> bool {
    let ((lo, hi), (plo, phi)) = (from, to);
    let free = |j: usize| p.vars[j].kind != VarKind::Continuous && lo[j] < hi[j];
    let n_free = (0..lo.len()).filter(|&j| free(j)).count();
    let n_fixed = (0..lo.len())
        .filter(|&j| free(j) && plo[j] == phi[j])
        .count();
    n_fixed > 0 && n_fixed as f64 >= HULL_MIN_FIXED * n_free as f64
}

/// `p` with the bounds `lo`, `hi` (an upper bound below its lower bound, by rounding,
/// raised to it).
pub fn narrowed(p: &MilpProblem, lo: &[f64], hi: &[f64]) -> MilpProblem {
    let mut q = p.clone();
    for (v, (&l, &h)) in q.vars.iter_mut().zip(lo.iter().zip(hi)) {
        v.lower = l;
        v.upper = h.max(l);
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::milp::clock::Clock;
    use proptest::prelude::*;

    fn no_deadline() -> Deadline {
        Deadline::new(Clock::start(), f64::INFINITY)
    }

    fn bounds(p: &MilpProblem) -> (Vec<f64>, Vec<f64>) {
        (
            p.vars.iter().map(|v| v.lower).collect(),
            p.vars.iter().map(|v| v.upper).collect(),
        )
    }

    /// x ∈ [0, 10], z binary, `x + 7z ≤ 10` (z = 1: x ≤ 3) and `x − 5z ≤ 5` (z = 0:
    /// x ≤ 5). Propagation over z ∈ [0, 1] leaves x ≤ 10 (each row is slack at one end
    /// of z); the hull of the two sides is x ≤ max(5, 3) = 5.
    #[test]
    fn hull_keeps_the_weaker_side_of_each_bound() {
        let mut p = MilpProblem::new("hull");
        let x = p.add_continuous("x", 0.0, 10.0);
        let z = p.add_binary("z");
        p.add_le("one", vec![(x, 1.0), (z, 7.0)], 10.0);
        p.add_le("zero", vec![(x, 1.0), (z, -5.0)], 5.0);
        let (lo, hi) = bounds(&p);
        let (vlo, vhi) = probe(&p, &lo, &hi, &no_deadline(), Probing::Verdict).unwrap();
        assert_eq!((vlo, vhi), (lo.clone(), hi.clone()));
        let (hlo, hhi) = probe(&p, &lo, &hi, &no_deadline(), Probing::Hull).unwrap();
        assert_eq!(hlo, vec![0.0, 0.0]);
        assert_eq!(hhi, vec![5.0, 1.0]);
        // No binary is fixed (0 of 1, under HULL_MIN_FIXED): the presolve keeps p.
        let Presolved::Problem(q) = probe_presolve(&p, 5, &no_deadline()) else {
            panic!("feasible problem reported infeasible");
        };
        assert_eq!(q.vars[x].upper, 10.0);
        // A second binary y that probing fixes (y = 1 forces x ≥ 11): 1 of 2 fixed, so
        // the hull applies, x ≤ 5 is written, and with it row "zero" is slack at z = 0:
        // its coefficient of z shrinks to 0 (x ≤ 5 either way), the z = 1 case
        // unchanged.
        let y = p.add_binary("y");
        p.add_ge("y_far", vec![(x, 1.0), (y, -11.0)], 0.0);
        let Presolved::Problem(q) = probe_presolve(&p, 5, &no_deadline()) else {
            panic!("feasible problem reported infeasible");
        };
        assert_eq!((q.vars[y].lower, q.vars[y].upper), (0.0, 0.0));
        assert_eq!(q.vars[x].upper, 5.0);
        let zero = &q.rows[1];
        let az = zero.coeffs.iter().find(|&&(j, _)| j == z).unwrap().1;
        assert!(az.abs() < 1e-7, "coefficient of z in row zero: {az}");
    }

    /// z = 1 forces x ≥ 1 and w ≥ 1, which `x + w ≤ 1.5` forbids: probing fixes z = 0,
    /// which the propagation alone does not (z ≤ x and z ≤ w leave z ≤ 1).
    #[test]
    fn probing_fixes_a_binary_with_one_impossible_side_and_refutes_two() {
        let mut p = MilpProblem::new("fix");
        let x = p.add_continuous("x", 0.0, 1.0);
        let w = p.add_continuous("w", 0.0, 1.0);
        let z = p.add_binary("z");
        p.add_ge("zx", vec![(x, 1.0), (z, -1.0)], 0.0);
        p.add_ge("zw", vec![(w, 1.0), (z, -1.0)], 0.0);
        p.add_le("cap", vec![(x, 1.0), (w, 1.0)], 1.5);
        let (mut lo, mut hi) = bounds(&p);
        assert!(crate::milp::propagate::propagate(&p, &mut lo, &mut hi, 10));
        assert_eq!(hi[z], 1.0);
        for mode in [Probing::Verdict, Probing::Hull] {
            let (plo, phi) = probe(&p, &lo, &hi, &no_deadline(), mode).unwrap();
            assert_eq!((plo[z], phi[z]), (0.0, 0.0), "{mode:?}");
        }
        // z = 0 now needs x + w ≥ 1.8: neither side is possible.
        p.add_ge("need", vec![(x, 1.0), (w, 1.0), (z, 1.8)], 1.8);
        for mode in [Probing::Verdict, Probing::Hull] {
            assert!(
                probe(&p, &lo, &hi, &no_deadline(), mode).is_none(),
                "{mode:?}"
            );
        }
        assert!(matches!(
            probe_presolve(&p, 5, &no_deadline()),
            Presolved::Infeasible
        ));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Soundness by enumeration: on random problems with up to 4 binaries and 2
        /// continuous variables in [−2, 2], every point of the grid (binaries 0/1,
        /// continuous values in steps of 1/4) that satisfies all rows lies in the box
        /// that probing returns (in either mode), and a problem probing refutes has no
        /// such point.
        #[test]
        fn probing_never_cuts_off_a_feasible_point(
            nb in 1usize..=4,
            rows in prop::collection::vec(
                (prop::collection::vec(-3i32..=3, 6), -4i32..=4, 0u8..3),
                1..6,
            ),
        ) {
            let mut p = MilpProblem::new("random");
            let c: Vec<usize> = (0..2)
                .map(|k| p.add_continuous(format!("c{k}"), -2.0, 2.0))
                .collect();
            let b: Vec<usize> = (0..nb).map(|k| p.add_binary(format!("b{k}"))).collect();
            let cols: Vec<usize> = c.iter().chain(&b).copied().collect();
            for (r, (a, side, kind)) in rows.iter().enumerate() {
                let coeffs: Vec<(usize, f64)> = cols
                    .iter()
                    .zip(a)
                    .filter(|&(_, &v)| v != 0)
                    .map(|(&j, &v)| (j, f64::from(v)))
                    .collect();
                let s = f64::from(*side) / 2.0;
                match kind {
                    0 => p.add_le(format!("r{r}"), coeffs, s),
                    1 => p.add_ge(format!("r{r}"), coeffs, s),
                    _ => p.add_row(format!("r{r}"), coeffs, s - 1.0, s + 1.0),
                };
            }
            let (mut lo, mut hi) = bounds(&p);
            let propagated = crate::milp::propagate::propagate(&p, &mut lo, &mut hi, 20);
            let grid: Vec<f64> = (-8..=8).map(|k| f64::from(k) / 4.0).collect();
            let mut feasible = Vec::new();
            for mask in 0..(1u32 << nb) {
                for &u in &grid {
                    for &v in &grid {
                        let mut x = vec![u, v];
                        x.extend((0..nb).map(|k| f64::from((mask >> k) & 1)));
                        let ok = p.rows.iter().all(|row| {
                            let a: f64 = row.coeffs.iter().map(|&(j, v)| v * x[j]).sum();
                            a >= row.lower - 1e-9 && a <= row.upper + 1e-9
                        });
                        if ok {
                            feasible.push(x);
                        }
                    }
                }
            }
            if !propagated {
                prop_assert!(feasible.is_empty());
                return Ok(());
            }
            for mode in [Probing::Verdict, Probing::Hull] {
                match probe(&p, &lo, &hi, &no_deadline(), mode) {
                    None => prop_assert!(
                        feasible.is_empty(),
                        "{:?} refuted, yet {:?} is feasible", mode, feasible[0]
                    ),
                    Some((plo, phi)) => {
                        for x in &feasible {
                            for j in 0..x.len() {
                                prop_assert!(
                                    x[j] >= plo[j] - 1e-9 && x[j] <= phi[j] + 1e-9,
                                    "{:?}: point {:?} outside [{}, {}] at {}",
                                    mode, x, plo[j], phi[j], j
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// The enumeration above must see boxes that the hull narrows beyond the fixings,
    /// or it would not test the hull at all: count such cases on a fixed sample.
    #[test]
    fn the_random_problems_exercise_the_hull() {
        let mut rng = 0x9e3779b97f4a7c15u64;
        let mut next = |k: i32| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % (2 * k as u64 + 1)) as i32 - k
        };
        let mut narrowed = 0;
        for _ in 0..400 {
            let mut p = MilpProblem::new("sample");
            let c: Vec<usize> = (0..2)
                .map(|k| p.add_continuous(format!("c{k}"), -2.0, 2.0))
                .collect();
            let b: Vec<usize> = (0..3).map(|k| p.add_binary(format!("b{k}"))).collect();
            let cols: Vec<usize> = c.iter().chain(&b).copied().collect();
            for r in 0..3 {
                let coeffs: Vec<(usize, f64)> =
                    cols.iter().map(|&j| (j, f64::from(next(3)))).collect();
                p.add_le(format!("r{r}"), coeffs, f64::from(next(4)) / 2.0);
            }
            let (mut lo, mut hi) = bounds(&p);
            if !crate::milp::propagate::propagate(&p, &mut lo, &mut hi, 20) {
                continue;
            }
            let v = probe(&p, &lo, &hi, &no_deadline(), Probing::Verdict);
            let h = probe(&p, &lo, &hi, &no_deadline(), Probing::Hull);
            if let (Some(v), Some(h)) = (v, h) {
                narrowed += usize::from(v != h);
            }
        }
        assert!(
            narrowed >= 20,
            "only {narrowed} of 400 boxes narrowed by the hull"
        );
    }
}

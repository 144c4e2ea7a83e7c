//! Root presolve: implied bounds and big-M coefficient tightening.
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
//! 4. *Probing for infeasibility* ([`probe_proves_infeasible`], called by the branch
//!    and bound at the root when the root's heuristics found no incumbent, before its
//!    strong branching: on the suite's feasible problems it cost 6–30 ms, more than
//!    many whole solves, so it runs only where the search would otherwise start).
//!    Each binary still free is fixed to 0 and to 1 in turn and the rows propagated
//!    from it (the worklist of [`propagate_from`]); a side whose propagation empties
//!    the box is impossible, so the binary takes the other value, and the next
//!    binaries are probed in the narrowed box. When both sides of a binary are
//!    impossible the problem is infeasible. This is how the suite's infeasible STL
//!    problems (T = 14: the targets cannot all be reached) are proven at the root
//!    instead of after 7–765 nodes. Only that verdict is used: the fixings found on
//!    the way are dropped, so a feasible problem is solved exactly as without
//!    probing. (Applying them measured mixed on the suite, 134 → 176 nodes on
//!    multi-target-t15-l1, and would change every closed loop of the paper.) At most
//!    three rounds over the binaries, skipped above [`PROBE_WORK`] and stopped by the
//!    time limit.
//!
//! The presolved problem has exactly the feasible set of the input (within the box
//! relaxation tolerance), so solutions map back unchanged.

use super::clock::Deadline;
use super::model::is_inf;
use super::model::{MilpProblem, VarKind};
use super::propagate::{propagate_from, propagate_with_step, ColumnRows};

/// Probing is skipped when binaries × (columns + rows) exceeds this (each probe copies
/// the box and visits at most `PROBE_VISITS · rows` rows).
pub const PROBE_WORK: usize = 50_000_000;
/// Row visits of one probe's propagation, per row of the problem.
const PROBE_VISITS: usize = 20;
/// Rounds of probing over the binaries.
const PROBE_ROUNDS: usize = 3;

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

/// Probing on the binaries (module docs, 4.): whether some binary can take neither
/// value in the box `lo`, `hi` (already propagated).
pub fn probe_proves_infeasible(
    p: &MilpProblem,
    lo: &[f64],
    hi: &[f64],
    deadline: &Deadline,
) -> bool {
    let (n, m) = (p.vars.len(), p.rows.len());
    let binary = |j: usize, lo: &[f64], hi: &[f64]| {
        p.vars[j].kind != VarKind::Continuous && lo[j] == 0.0 && hi[j] == 1.0
    };
    let n_bin = (0..n).filter(|&j| binary(j, lo, hi)).count();
    if n_bin == 0 || n_bin.saturating_mul(n + m) > PROBE_WORK {
        return false;
    }
    let cr = ColumnRows::new(p);
    let (mut lo, mut hi) = (lo.to_vec(), hi.to_vec());
    let (mut lo0, mut hi0) = (lo.clone(), hi.clone());
    let (mut lo1, mut hi1) = (lo.clone(), hi.clone());
    for _ in 0..PROBE_ROUNDS {
        let mut fixed = false;
        for j in 0..n {
            if !binary(j, &lo, &hi) {
                continue;
            }
            if deadline.expired() {
                return false;
            }
            lo0.copy_from_slice(&lo);
            hi0.copy_from_slice(&hi);
            hi0[j] = 0.0;
            let zero = propagate_from(p, &cr, (&mut lo0, &mut hi0), &[j], PROBE_VISITS * m);
            lo1.copy_from_slice(&lo);
            hi1.copy_from_slice(&hi);
            lo1[j] = 1.0;
            let one = propagate_from(p, &cr, (&mut lo1, &mut hi1), &[j], PROBE_VISITS * m);
            match (zero, one) {
                (false, false) => return true,
                (false, true) => {
                    std::mem::swap(&mut lo, &mut lo1);
                    std::mem::swap(&mut hi, &mut hi1);
                    fixed = true;
                }
                (true, false) => {
                    std::mem::swap(&mut lo, &mut lo0);
                    std::mem::swap(&mut hi, &mut hi0);
                    fixed = true;
                }
                (true, true) => {}
            }
        }
        if !fixed {
            break;
        }
    }
    false
}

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
//! The presolved problem has exactly the feasible set of the input (within the box
//! relaxation tolerance), so solutions map back unchanged.

use super::model::is_inf;
use super::model::{MilpProblem, VarKind};
use super::propagate::propagate_with_step;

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

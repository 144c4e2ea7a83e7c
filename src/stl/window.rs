//! Linear-time building blocks of the evaluator: sliding-window min/max with a monotone
//! deque (van Herk / Lemire style, O(n) independent of the window width) and the backward
//! recursion of the unbounded until/release.

use std::collections::VecDeque;

/// `out[t] = min` (or `max`) of `x[t+a ..= t+b]` for every `t` with `t + b < x.len()`.
/// Each index enters and leaves the deque once, so the cost is O(x.len()).
pub(crate) fn sliding(x: &[f64], a: usize, b: usize, max: bool) -> Vec<f64> {
    let m = x.len().saturating_sub(b);
    let mut out = Vec::with_capacity(m);
    if a == b {
        out.extend_from_slice(&x[a.min(x.len())..(a + m).min(x.len())]);
        return out;
    }
    // Indices whose values are strictly monotone from front (best) to back.
    let mut dq: VecDeque<usize> = VecDeque::with_capacity(b - a + 1);
    let mut next = a;
    for t in 0..m {
        while next <= t + b {
            let v = x[next];
            while let Some(&k) = dq.back() {
                let dominated = if max { v >= x[k] } else { v <= x[k] };
                if dominated {
                    dq.pop_back();
                } else {
                    break;
                }
            }
            dq.push_back(next);
            next += 1;
        }
        while dq.front().is_some_and(|&k| k < t + a) {
            dq.pop_front();
        }
        if let Some(&k) = dq.front() {
            out.push(x[k]);
        }
    }
    out
}

/// Unbounded until from `s` to the end of the shorter signal:
/// `w[s] = max_{k >= 0} min(psi[s+k], min_{j in [s, s+k]} phi[j])`, computed backwards by
/// `w[s] = min(phi[s], max(psi[s], w[s+1]))`. With `release` min and max swap places.
pub(crate) fn unbounded(phi: &[f64], psi: &[f64], release: bool) -> Vec<f64> {
    let n = phi.len().min(psi.len());
    let mut w = vec![0.0; n];
    type Op = fn(f64, f64) -> f64;
    let (lo, hi): (Op, Op) = if release {
        (f64::max, f64::min)
    } else {
        (f64::min, f64::max)
    };
    let mut acc: Option<f64> = None;
    for s in (0..n).rev() {
        let v = match acc {
            None => lo(phi[s], psi[s]),
            Some(next) => lo(phi[s], hi(psi[s], next)),
        };
        w[s] = v;
        acc = Some(v);
    }
    w
}

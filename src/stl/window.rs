//! Linear-time building blocks of the evaluator: sliding-window min/max with a monotone
//! wedge (Lemire's streaming min/max, O(n) independent of the window width) and the backward
//! recursion of the unbounded until/release.

/// `out[t] = min` (or `max`) of `x[t+a ..= t+b]` for every `t` with `t + b < x.len()`.
///
/// Monotone wedge (Lemire): `q[head..]` holds indices of a strictly monotone run of
/// values, best first; each index is pushed and popped at most once, so the cost is
/// O(x.len()) whatever the window width.
pub(crate) fn sliding(x: &[f64], a: usize, b: usize, max: bool) -> Vec<f64> {
    let m = x.len().saturating_sub(b);
    if m == 0 {
        return Vec::new();
    }
    let y = &x[a..];
    if a == b {
        return y[..m].to_vec();
    }
    let w = b - a + 1;
    let mut out = Vec::with_capacity(m);
    let mut q: Vec<usize> = Vec::with_capacity(y.len().min(m + w));
    let mut head = 0;
    for (j, &v) in y.iter().enumerate().take(m + w - 1) {
        if max {
            while q.len() > head && y[q[q.len() - 1]] <= v {
                q.pop();
            }
        } else {
            while q.len() > head && y[q[q.len() - 1]] >= v {
                q.pop();
            }
        }
        q.push(j);
        if j + 1 >= w {
            // the window is y[t ..= j]; at most one index leaves per step
            let t = j + 1 - w;
            if q[head] < t {
                head += 1;
            }
            out.push(y[q[head]]);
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

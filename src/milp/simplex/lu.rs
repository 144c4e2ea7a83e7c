//! Sparse LU factorisation of a simplex basis with product-form (eta) updates.
//!
//! The basis `B` (m × m, its columns given by *basis position*) is factorised left-looking
//! (Gilbert & Peierls 1988): columns are processed in an order `q` (sparsest first, so the
//! unit columns of logical variables come first and cost nothing), and column `k` is
//! reduced by the earlier pivots, `w = L_{k-1}^{-1} ... L_0^{-1} b_{q_k}`, then pivoted on
//! its largest remaining entry among the unpivoted rows (partial pivoting). This gives
//! `Π B Q = L U` with `L` unit lower triangular (stored by columns, indexed by original
//! rows) and `U` upper triangular (stored by columns, indexed by pivot order).
//!
//! A basis change at position `r` with entering column `a` (whose FTRAN is `α = B^{-1} a`)
//! is recorded as an eta matrix `E = I + (α − e_r) e_rᵀ`, `B' = B E`, so `B'^{-1} = E^{-1}
//! B^{-1}` (the product form of the inverse, Dantzig & Orchard-Hays 1954). The caller
//! refactorises after a number of updates.

#![allow(clippy::needless_range_loop)]

/// Entries below this magnitude are dropped from the factors.
const DROP: f64 = 1e-14;

/// One eta matrix: (position r, pivot α_r, other entries (i, α_i)).
type Eta = (usize, f64, Vec<(usize, f64)>);

/// A factorised basis.
#[derive(Clone, Debug, Default)]
pub(super) struct BasisLu {
    m: usize,
    /// Column (basis position) processed at step k.
    q: Vec<usize>,
    /// Pivot row of step k.
    p: Vec<usize>,
    /// L column of step k: (original row, multiplier), rows unpivoted at step k.
    l: Vec<Vec<(usize, f64)>>,
    /// U column of step k: (step j < k, value).
    u: Vec<Vec<(usize, f64)>>,
    /// Diagonal of U.
    diag: Vec<f64>,
    /// Eta file: (position r, pivot α_r, other entries (i, α_i)).
    etas: Vec<Eta>,
    work: Vec<f64>,
}

/// The factorisation found the basis (numerically) singular at these basis positions;
/// the rows listed were left without a pivot.
#[derive(Clone, Debug)]
pub(super) struct Singular {
    /// Basis positions whose columns are dependent.
    pub positions: Vec<usize>,
    /// Rows without a pivot (same count as `positions`).
    pub rows: Vec<usize>,
}

impl BasisLu {
    /// Factorise the basis whose position `i` has the sparse column `cols[i]` (row, value).
    ///
    /// # Errors
    /// [`Singular`] with the dependent positions and the uncovered rows; the caller
    /// replaces those columns by the logicals of the rows and factorises again.
    pub(super) fn factor(&mut self, cols: &[Vec<(usize, f64)>]) -> Result<(), Singular> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let m = cols.len();
        self.m = m;
        self.etas.clear();
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by_key(|&i| (cols[i].len(), i));
        self.q.clear();
        self.p.clear();
        self.l.clear();
        self.u.clear();
        self.diag.clear();
        // Step at which each row was pivoted (usize::MAX: not yet).
        let mut step_of = vec![usize::MAX; m];
        self.work.clear();
        self.work.resize(m, 0.0);
        let mut w = std::mem::take(&mut self.work);
        let mut nz: Vec<usize> = Vec::new();
        let mut mark = vec![false; m];
        let mut heap: BinaryHeap<Reverse<usize>> = BinaryHeap::new();
        let mut bad = Vec::new();
        for &c in &order {
            for &(r, v) in &cols[c] {
                if !mark[r] {
                    mark[r] = true;
                    nz.push(r);
                    if step_of[r] != usize::MAX {
                        heap.push(Reverse(step_of[r]));
                    }
                }
                w[r] += v;
            }
            // Eliminate with the earlier pivots in step order; fill-in can only reach
            // rows pivoted later, which join the heap.
            let mut ucol = Vec::new();
            while let Some(Reverse(j)) = heap.pop() {
                let x = w[self.p[j]];
                if x == 0.0 {
                    continue;
                }
                ucol.push((j, x));
                for &(i, lv) in &self.l[j] {
                    if !mark[i] {
                        mark[i] = true;
                        nz.push(i);
                        if step_of[i] != usize::MAX {
                            heap.push(Reverse(step_of[i]));
                        }
                    }
                    w[i] -= lv * x;
                }
            }
            // Pivot: the largest unpivoted entry.
            let mut best = (usize::MAX, 0.0f64);
            for &i in &nz {
                let x = w[i];
                if step_of[i] == usize::MAX && x.abs() > best.1 {
                    best = (i, x.abs());
                }
            }
            let scale = cols[c].iter().fold(0.0f64, |a, &(_, v)| a.max(v.abs()));
            if best.0 == usize::MAX || best.1 <= 1e-11 * scale.max(1.0) {
                bad.push(c);
            } else {
                let (pr, piv) = (best.0, w[best.0]);
                let mut lcol = Vec::new();
                for &i in &nz {
                    if i != pr && step_of[i] == usize::MAX && w[i].abs() > DROP {
                        lcol.push((i, w[i] / piv));
                    }
                }
                step_of[pr] = self.p.len();
                self.q.push(c);
                self.p.push(pr);
                self.l.push(lcol);
                ucol.retain(|&(_, x)| x.abs() > DROP);
                self.u.push(ucol);
                self.diag.push(piv);
            }
            for &i in &nz {
                w[i] = 0.0;
                mark[i] = false;
            }
            nz.clear();
        }
        self.work = w;
        if bad.is_empty() {
            Ok(())
        } else {
            let rows = (0..m).filter(|&i| step_of[i] == usize::MAX).collect();
            Err(Singular {
                positions: bad,
                rows,
            })
        }
    }

    /// Number of eta updates since the last factorisation.
    pub(super) fn updates(&self) -> usize {
        self.etas.len()
    }

    /// Solve `B z = b` in place (`b` indexed by rows on entry, by basis positions on exit).
    pub(super) fn ftran(&mut self, b: &mut [f64]) {
        let m = self.m;
        // y_k = reduced b at pivot k.
        let mut y = std::mem::take(&mut self.work);
        y.resize(m, 0.0);
        for k in 0..m {
            let x = b[self.p[k]];
            y[k] = x;
            if x != 0.0 {
                for &(i, lv) in &self.l[k] {
                    b[i] -= lv * x;
                }
            }
        }
        // Back substitution U v = y, v_k is the component of position q_k.
        for k in (0..m).rev() {
            if y[k] == 0.0 {
                continue;
            }
            let v = y[k] / self.diag[k];
            y[k] = v;
            for &(j, uv) in &self.u[k] {
                y[j] -= uv * v;
            }
        }
        for k in 0..m {
            b[self.q[k]] = y[k];
            y[k] = 0.0;
        }
        self.work = y;
        for (r, piv, col) in &self.etas {
            let zr = b[*r] / piv;
            b[*r] = zr;
            if zr != 0.0 {
                for &(i, a) in col {
                    b[i] -= a * zr;
                }
            }
        }
    }

    /// Solve `Bᵀ y = c` in place (`c` indexed by basis positions on entry, rows on exit).
    pub(super) fn btran(&mut self, c: &mut [f64]) {
        let m = self.m;
        for (r, piv, col) in self.etas.iter().rev() {
            let mut s = c[*r];
            for &(i, a) in col {
                s -= a * c[i];
            }
            c[*r] = s / piv;
        }
        let mut h = std::mem::take(&mut self.work);
        h.resize(m, 0.0);
        // Uᵀ h = g with g_k = c[q_k].
        for k in 0..m {
            let mut s = c[self.q[k]];
            for &(j, uv) in &self.u[k] {
                s -= uv * h[j];
            }
            h[k] = s / self.diag[k];
        }
        // r[p_k] = h_k − Σ l_ik r[i], in reverse pivot order.
        for k in (0..m).rev() {
            let mut s = h[k];
            for &(i, lv) in &self.l[k] {
                s -= lv * c[i];
            }
            c[self.p[k]] = s;
        }
        h.iter_mut().for_each(|x| *x = 0.0);
        self.work = h;
    }

    /// Record the replacement of basis position `r` by a column with FTRAN `alpha`.
    pub(super) fn update(&mut self, r: usize, alpha: &[f64]) {
        let col = alpha
            .iter()
            .enumerate()
            .filter(|&(i, a)| i != r && a.abs() > DROP)
            .map(|(i, &a)| (i, a))
            .collect();
        self.etas.push((r, alpha[r], col));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(cols: &[Vec<(usize, f64)>]) -> Vec<Vec<f64>> {
        let m = cols.len();
        let mut b = vec![vec![0.0; m]; m];
        for (j, c) in cols.iter().enumerate() {
            for &(i, v) in c {
                b[i][j] += v;
            }
        }
        b
    }

    fn sample() -> Vec<Vec<(usize, f64)>> {
        vec![
            vec![(0, 2.0), (2, 1.0)],
            vec![(1, -1.0)],
            vec![(0, 1.0), (1, 3.0), (2, 4.0), (3, 1.0)],
            vec![(2, 1.0), (3, -2.0)],
        ]
    }

    #[test]
    fn ftran_and_btran_solve_the_systems() {
        let cols = sample();
        let b = dense(&cols);
        let mut lu = BasisLu::default();
        lu.factor(&cols).unwrap();
        let rhs = [1.0, -2.0, 0.5, 3.0];
        let mut z = rhs;
        lu.ftran(&mut z);
        for i in 0..4 {
            let s: f64 = (0..4).map(|j| b[i][j] * z[j]).sum();
            assert!((s - rhs[i]).abs() < 1e-12, "row {i}: {s}");
        }
        let mut y = rhs;
        lu.btran(&mut y);
        for j in 0..4 {
            let s: f64 = (0..4).map(|i| b[i][j] * y[i]).sum();
            assert!((s - rhs[j]).abs() < 1e-12, "col {j}: {s}");
        }
    }

    #[test]
    fn eta_updates_match_a_fresh_factorisation() {
        let mut cols = sample();
        let mut lu = BasisLu::default();
        lu.factor(&cols).unwrap();
        let newcol = vec![(0, 1.0), (1, 1.0), (3, 5.0)];
        let mut alpha = [0.0; 4];
        for &(i, v) in &newcol {
            alpha[i] = v;
        }
        lu.ftran(&mut alpha);
        lu.update(1, &alpha);
        cols[1] = newcol;
        let b = dense(&cols);
        let rhs = [0.3, 1.0, -1.0, 2.0];
        let mut z = rhs;
        lu.ftran(&mut z);
        let mut y = rhs;
        lu.btran(&mut y);
        for i in 0..4 {
            let s: f64 = (0..4).map(|j| b[i][j] * z[j]).sum();
            assert!((s - rhs[i]).abs() < 1e-12);
            let t: f64 = (0..4).map(|k| b[k][i] * y[k]).sum();
            assert!((t - rhs[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn singular_basis_reports_positions_and_rows() {
        let cols = vec![
            vec![(0, 1.0), (1, 1.0)],
            vec![(0, 2.0), (1, 2.0)],
            vec![(2, 1.0)],
        ];
        let mut lu = BasisLu::default();
        let e = lu.factor(&cols).unwrap_err();
        assert_eq!(e.positions.len(), 1);
        assert_eq!(e.rows.len(), 1);
    }
}

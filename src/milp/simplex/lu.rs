//! Sparse LU factorisation of a simplex basis with Forrest–Tomlin or product-form updates.
//!
//! The basis `B` (m × m, its columns given by *basis position*) is factorised by right-
//! looking Gaussian elimination with Markowitz pivoting and threshold partial pivoting
//! (Markowitz 1957; Suhl & Suhl 1990, "Computing sparse LU factorizations for large-scale
//! linear programming bases"): at each step the pivot `(r, c)` of the active submatrix
//! minimises `(row count − 1)(column count − 1)` among the entries with `|a_rc| ≥ u
//! max_i |a_ic|` (`u = `[`THRESHOLD`]), searched by increasing count over at most
//! [`SEARCH`] columns and rows (columns and rows kept in count buckets). Singletons cost
//! nothing and come first, so the unit columns of logicals and the triangular part of a
//! simplex basis are taken without any fill; row singletons are taken whatever their
//! size relative to their column (they cause no fill and no growth). Once the kernel
//! left has no singleton and is at least [`DENSE`] full, it is finished as a dense matrix
//! (partial pivoting), as a random sparse kernel fills in anyway.
//!
//! The factors are `L` (unit lower triangular, by pivot step) and `U` (upper triangular,
//! by pivot step, diagonal apart), each kept by columns and by rows so that every
//! triangular solve is column-oriented and skips zero entries of the right-hand side
//! (sparse right-hand sides then cost little beyond the `O(m)` sweep). Everything is
//! indexed by original rows, so no permutation is applied inside the solves.
//! [`BasisLu::ftran_sparse`] and [`BasisLu::btran_sparse`] take and return the nonzero
//! list and, for a short list, visit only the steps reached from it (the symbolic
//! depth-first reach of Gilbert & Peierls 1988), so they cost `O(nonzeros touched)`
//! instead of `O(m)`: hypersparse solves for a simplex loop that keeps index lists.
//!
//! A basis change at position `r` with entering column `a` (whose FTRAN is `α = B^{-1} a`)
//! is, on a basis of [`HYPER_MIN_ROWS`] rows or more, a Forrest–Tomlin update (Forrest &
//! Tomlin 1972; Suhl & Suhl 1993; see [`Ft`]): the column of `U` of `r`'s step becomes
//! the spike `R L⁻¹ a`, which the FTRAN of `a` leaves behind ([`BasisLu::keep_spike`]),
//! and a row eta `R_t` eliminates the step's old row. Both are about as sparse as `a` on
//! the nearly triangular MPC and planning bases, where the product form's eta column
//! `B⁻¹ a` is 40–50% full. On smaller bases, where every solve is dense and the `O(m)`
//! sweeps cost about as much as the eta file, it is the eta matrix
//! `E = I + (α − e_r) e_rᵀ`, `B' = B E`, `B'^{-1} = E^{-1} B^{-1}` (the product form of
//! the inverse, Dantzig & Orchard-Hays 1954; the threshold's measurements are at
//! [`HYPER_MIN_ROWS`]). The caller refactorises after a number of updates, or at once
//! when a Forrest–Tomlin update fails its determinant check ([`FT_CHECK`]).

#![allow(clippy::needless_range_loop)]

use std::sync::atomic::{AtomicU64, Ordering};

/// Entries below this magnitude are dropped from the factors and etas.
const DROP: f64 = 1e-14;
/// Threshold of the partial pivoting: a pivot is at least this fraction of its column's
/// largest active entry.
const THRESHOLD: f64 = 0.1;
/// Columns and rows examined by the Markowitz search once a candidate is known.
const SEARCH: usize = 4;
/// A column whose active entries are all below this fraction of its original largest
/// entry (and below it absolutely) is numerically dependent.
const SINGULAR: f64 = 1e-11;
/// The kernel is finished as a dense matrix once its active entries reach this fraction of
/// (remaining rows × remaining columns), if it has at least [`DENSE_MIN`] columns and at
/// most [`DENSE_MAX_AREA`] cells.
const DENSE: f64 = 0.15;
/// See [`DENSE`].
const DENSE_MIN: usize = 16;
/// See [`DENSE`] (2²⁵ cells, 256 MiB).
const DENSE_MAX_AREA: usize = 1 << 25;
/// The sparse solves fall back to the dense ones when more than `1 / HYPER` of the
/// entries of the right-hand side are nonzero.
const HYPER: usize = 10;
/// Bases of this many rows or more take the Forrest–Tomlin update, the hypersparse solves
/// and the longer eta file ([`BasisLu::due`]); smaller ones the product form, the dense
/// solves and a factorisation every [`REFACTOR`](super::REFACTOR) updates. Callgrind on the
/// STL planning suite's first MPC steps at 400 nodes (docs/milp.md, 2026-12-25, later):
/// with the threshold at 400 or 600 rows instead of 1,000, 3–28% fewer instructions a
/// pivot on every instance of 407–985 rows measured (multi-target-t20-l1, 876 rows:
/// 445k → 320k); the paper's experiment (first steps 409 rows) 1.5% fewer in all. The
/// 1000-step scenario LP (9,962 rows) is 1.6× faster with the sparse solves.
const HYPER_MIN_ROWS: usize = 400;
/// Most eta updates on a basis of [`HYPER_MIN_ROWS`] rows or more (see [`BasisLu::due`]).
const REFACTOR_MAX: usize = 256;
/// A Forrest–Tomlin update's new diagonal `d` must equal the simplex pivot times the
/// replaced diagonal (`det B' = α_r det B`) to this relative tolerance; else the
/// factorisation is due at once.
const FT_CHECK: f64 = 1e-8;
/// "None" marker.
const NONE: usize = usize::MAX;

/// A sparse matrix stored by lines (columns or rows): line `k` is
/// `idx[start[k]..start[k + 1]]` with values `val[...]`.
#[derive(Clone, Debug, Default, PartialEq)]
struct Lines {
    start: Vec<usize>,
    idx: Vec<usize>,
    val: Vec<f64>,
}

impl Lines {
    fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.idx.clear();
        self.val.clear();
    }

    fn push(&mut self, i: usize, v: f64) {
        self.idx.push(i);
        self.val.push(v);
    }

    fn close(&mut self) {
        self.start.push(self.idx.len());
    }

    fn line(&self, k: usize) -> (&[usize], &[f64]) {
        let (a, b) = (self.start[k], self.start[k + 1]);
        (&self.idx[a..b], &self.val[a..b])
    }

    fn lines(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// The transpose of `self` (lines `0..lines()`, entries pointing to `0..n`) as lines
    /// indexed by `key[entry index]`, entries pointing to `at[line]`.
    fn transpose_into(&self, out: &mut Lines, n: usize, key: &[usize], at: &[usize]) {
        let mut count = vec![0usize; n + 1];
        for &i in &self.idx {
            count[key[i] + 1] += 1;
        }
        for k in 0..n {
            count[k + 1] += count[k];
        }
        out.start.clear();
        out.start.extend_from_slice(&count);
        out.idx.clear();
        out.idx.resize(self.idx.len(), 0);
        out.val.clear();
        out.val.resize(self.idx.len(), 0.0);
        for k in 0..self.lines() {
            let (idx, val) = self.line(k);
            for (&i, &v) in idx.iter().zip(val) {
                let t = key[i];
                let p = count[t];
                count[t] += 1;
                out.idx[p] = at[k];
                out.val[p] = v;
            }
        }
    }

    fn nnz(&self) -> usize {
        self.idx.len()
    }
}

/// Doubly linked buckets of items by count.
#[derive(Clone, Debug, Default)]
struct Buckets {
    head: Vec<usize>,
    next: Vec<usize>,
    prev: Vec<usize>,
    /// Bucket of each item (NONE: not in any).
    at: Vec<usize>,
}

impl Buckets {
    fn reset(&mut self, items: usize, counts: usize) {
        self.head.clear();
        self.head.resize(counts + 1, NONE);
        for v in [&mut self.next, &mut self.prev, &mut self.at] {
            v.clear();
            v.resize(items, NONE);
        }
    }

    fn insert(&mut self, x: usize, count: usize) {
        let count = count.min(self.head.len() - 1);
        let h = self.head[count];
        self.next[x] = h;
        self.prev[x] = NONE;
        if h != NONE {
            self.prev[h] = x;
        }
        self.head[count] = x;
        self.at[x] = count;
    }

    fn remove(&mut self, x: usize) {
        let b = self.at[x];
        if b == NONE {
            return;
        }
        let (p, n) = (self.prev[x], self.next[x]);
        if p == NONE {
            self.head[b] = n;
        } else {
            self.next[p] = n;
        }
        if n != NONE {
            self.prev[n] = p;
        }
        self.at[x] = NONE;
    }

    fn moveto(&mut self, x: usize, count: usize) {
        self.remove(x);
        self.insert(x, count);
    }
}

/// Work space of the factorisation (kept between factorisations for its allocations).
#[derive(Clone, Debug, Default)]
struct Active {
    /// Active entries of each column (position): (row, value).
    col: Vec<Vec<(usize, f64)>>,
    /// Active columns of each row.
    row: Vec<Vec<usize>>,
    cols: Buckets,
    rows: Buckets,
    /// Largest |entry| of each active column (NaN: to recompute).
    colmax: Vec<f64>,
    /// Singularity tolerance of each column.
    tol: Vec<f64>,
    /// Row → index in the column being updated.
    mark: Vec<usize>,
}

impl Active {
    fn colmax(&mut self, c: usize) -> f64 {
        let v = self.colmax[c];
        if !v.is_nan() {
            return v;
        }
        let v = self.col[c].iter().fold(0.0f64, |a, &(_, x)| a.max(x.abs()));
        self.colmax[c] = v;
        v
    }

    fn value(&self, r: usize, c: usize) -> f64 {
        self.col[c]
            .iter()
            .find(|&&(i, _)| i == r)
            .map_or(0.0, |&(_, v)| v)
    }
}

/// The updates since the factorisation, one line each in `lines` and `rlines`.
///
/// Product form: position `pos`, pivot `piv`, the eta column's other entries in `lines`
/// (by position); `rlines` empty. Forrest–Tomlin: the replaced basis position `pos`,
/// the new diagonal entry of `U` `piv`, the new column of `U` in `lines` (by row, the
/// row of `pos` apart) and the row eta's multipliers in `rlines` (by row).
#[derive(Clone, Debug, Default, PartialEq)]
struct Etas {
    pos: Vec<usize>,
    piv: Vec<f64>,
    /// Name of each update (see [`Mark`]).
    name: Vec<u64>,
    lines: Lines,
    rlines: Lines,
}

/// Names handed out by this process to factorisations and eta updates (see [`Mark`]).
static NAMES: AtomicU64 = AtomicU64::new(0);

fn fresh_name() -> u64 {
    NAMES.fetch_add(1, Ordering::Relaxed) + 1
}

/// A point in a factorisation's update sequence: the number of updates and the name of
/// the last one (of the factorisation when there are none). Names are unique in the
/// process and the eta file only grows at its end or is cut back, so an LU whose
/// update `count - 1` still carries that name holds the same factors and updates up
/// to the mark, whichever solver or clone made it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Mark {
    count: usize,
    name: u64,
}

/// A factorised basis.
#[derive(Clone, Debug, Default)]
pub(super) struct BasisLu {
    m: usize,
    /// Pivot row of step k.
    prow: Vec<usize>,
    /// Pivot column (basis position) of step k.
    pcol: Vec<usize>,
    /// Diagonal of U.
    diag: Vec<f64>,
    /// Step of each row (NONE: unpivoted).
    step_of_row: Vec<usize>,
    /// Step of each basis position.
    step_of_col: Vec<usize>,
    /// Depth-first search state of the sparse solves: visit stamps per step, the stamp,
    /// the stack (step, next entry) and the reached steps in topological order.
    dfs_seen: Vec<u32>,
    dfs_stamp: u32,
    dfs_stack: Vec<(usize, usize)>,
    dfs_order: Vec<usize>,
    /// Row or position marks of the sparse solves' nonzero lists (all false between
    /// calls).
    nz_mark: Vec<bool>,
    /// Values moved between row and position indexing by the sparse solves (scratch).
    moved: Vec<f64>,
    /// Tests: take the sparse paths whatever the size (see [`HYPER_MIN_ROWS`]).
    #[cfg(test)]
    pub(super) force_sparse: bool,
    /// L by columns: line k = column of step k, entries (row, multiplier).
    lcol: Lines,
    /// L by rows: line k = row `prow[k]`, entries (pivot row of the earlier step, l).
    lrow: Lines,
    /// U by rows: line k = row of step k without the diagonal, entries (pivot row of the
    /// later column's step, value).
    urow: Lines,
    /// U by columns: line k = column of step k, entries (pivot row of the earlier step, value).
    ucol: Lines,
    /// The dense solves' shortcuts (most basis columns of an MPC or planning LP are
    /// logicals or singletons, whose L and U lines are empty): the steps with a nonempty
    /// line of `lcol`, `lrow`, `ucol` and `urow`, ascending.
    steps: SolveSteps,
    etas: Etas,
    /// Forrest–Tomlin state (see [`Ft`]).
    ft: Ft,
    work: Vec<f64>,
    active: Active,
    /// Name of the factorisation (see [`Mark`]).
    name: u64,
}

/// The Forrest–Tomlin update (Forrest & Tomlin 1972; Suhl & Suhl 1993), used on bases of
/// [`HYPER_MIN_ROWS`] rows or more (the tests force it on small ones). Replacing basis position
/// `p` by column `a` replaces the column of `U` of `p`'s step by the spike
/// `s = R L⁻¹ a` (`R` the row etas so far), moves that step, row and column, to the end
/// of the order, and eliminates the row's entries right of the old place by a row eta
/// `R_t = I − e_r μᵀ` (`μ` solves `μᵀ U_after = (row r of U)_after`). A position keeps
/// its row for good, so only the order and the columns change, and both only by
/// appending: the base steps keep their place and are marked `dead` when replaced, the
/// appended steps (update `t` is step `m + t`, its column line `t` of the eta file) are
/// listed in `tail` in order. The eliminated entries are not deleted: they sit in
/// columns earlier in the order than their row's step, where the solves read them
/// only after the row's value is final (FTRAN, backwards) or not yet computed and zero
/// (BTRAN, forwards, the tail by dot products). Truncating undoes updates from the
/// end ([`Ft::undo`]), and replaying applies recorded ones: no numerics are recomputed.
///
/// The spike stays about as sparse as `a` where `L` is nearly empty (the planning and
/// MPC bases, nearly triangular), while a product-form eta column, `B⁻¹ a`, is as dense
/// as the inverse of the dynamics chain in `U` (40–50% on door-puzzle1-t30).
///
/// The sparse solves ([`BasisLu::ftran_sparse`], [`BasisLu::btran_sparse`]) take the
/// same steps over the depth-first reaches of `L` and of the live steps of `U`; the
/// row etas and the tail are applied entry by entry. The multipliers `μ` of an update
/// are found over the reach of row `r` in `U`'s rows.
#[derive(Clone, Debug, Default)]
struct Ft {
    /// Whether this factorisation takes Forrest–Tomlin updates (else product form).
    on: bool,
    /// Base steps replaced by an update.
    dead: Vec<bool>,
    /// Updates whose appended step is live, in the order.
    tail: Vec<usize>,
    /// Step owning each basis position (base `k < m`, appended `m + t`).
    owner: Vec<usize>,
    /// Per update: the row of its position (`row_of(pos[t])`, read by every solve).
    row: Vec<usize>,
    /// Per update: the step it replaced and that step's index in `tail` (NONE: base).
    undo: Vec<(usize, usize)>,
    /// First update whose new diagonal failed the determinant check ([`FT_CHECK`]):
    /// the factorisation is due from there on. NONE: none.
    bad: usize,
    /// The next FTRAN keeps its spike ([`BasisLu::keep_spike`]).
    keep: bool,
    /// The mark at which `spike` was kept (taken by the next update), and the column
    /// it was kept for (a copy: the update compares it with its column).
    kept: Option<Mark>,
    kept_for: Vec<(usize, f64)>,
    /// The spike (by rows, zero outside `spike_nz`) and the rows where it may be
    /// nonzero, each once.
    spike: Vec<f64>,
    spike_nz: Vec<usize>,
    /// Scratch: the multipliers (by rows), tail values.
    mu: Vec<f64>,
    side: Vec<f64>,
}

/// See [`BasisLu::steps`].
#[derive(Clone, Debug, Default)]
struct SolveSteps {
    lcol: Vec<usize>,
    lrow: Vec<usize>,
    ucol: Vec<usize>,
    urow: Vec<usize>,
    /// Steps with an empty `urow` line: the transposed solve divides them by their
    /// pivot in a pass of their own.
    urow_empty: Owed,
    /// Steps with an empty `ucol` line, which the U solve skips: their division by the
    /// pivot is owed when the value moves to its position.
    ucol_empty: Owed,
}

/// Steps whose value is still to be divided by their pivot, split by the pivot: a
/// division by −1 is the negation bit for bit (logical columns, the most common pivots,
/// are −1), and one by 1 is nothing, so only the other pivots pay for a division.
#[derive(Clone, Debug, Default)]
struct Owed {
    /// Pivot −1.
    negate: Vec<usize>,
    /// Pivot neither 1 nor −1.
    divide: Vec<usize>,
}

impl Owed {
    fn build(&mut self, steps: impl Iterator<Item = usize>, diag: &[f64]) {
        self.negate.clear();
        self.divide.clear();
        for k in steps {
            if diag[k] == -1.0 {
                self.negate.push(k);
            } else if diag[k] != 1.0 {
                self.divide.push(k);
            }
        }
    }

    /// Divide `v[at(k)]` by `diag[k]` for every owed step `k`.
    fn pay(&self, v: &mut [f64], diag: &[f64], at: impl Fn(usize) -> usize) {
        for &k in &self.negate {
            let i = at(k);
            v[i] = -v[i];
        }
        for &k in &self.divide {
            let i = at(k);
            v[i] /= diag[k];
        }
    }
}

impl SolveSteps {
    fn build(&mut self, lcol: &Lines, lrow: &Lines, ucol: &Lines, urow: &Lines, diag: &[f64]) {
        let n = diag.len();
        let nonempty = |l: &Lines, out: &mut Vec<usize>| {
            out.clear();
            out.extend((0..n.min(l.lines())).filter(|&k| l.start[k + 1] > l.start[k]));
        };
        nonempty(lcol, &mut self.lcol);
        nonempty(lrow, &mut self.lrow);
        nonempty(ucol, &mut self.ucol);
        nonempty(urow, &mut self.urow);
        let empty = |l: &Lines, k: usize| k >= l.lines() || l.start[k + 1] == l.start[k];
        self.urow_empty
            .build((0..n).filter(|&k| empty(urow, k)), diag);
        self.ucol_empty
            .build((0..n).filter(|&k| empty(ucol, k)), diag);
    }
}

/// Eta updates on top of a [`Mark`] (see [`BasisLu::updates_since`]): what turns the
/// LU at `base` into a later one, kept so that a strong-branching child's basis can be
/// recovered after its sibling's pivots replaced those updates.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct EtaSuffix {
    base: Mark,
    /// The updates after `base`, their lines starting at 0.
    etas: Etas,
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
    pub(super) fn factor<C: AsRef<[(usize, f64)]>>(&mut self, cols: &[C]) -> Result<(), Singular> {
        let m = cols.len();
        self.m = m;
        self.name = fresh_name();
        self.etas.pos.clear();
        self.etas.piv.clear();
        self.etas.name.clear();
        self.etas.lines.clear();
        self.etas.rlines.clear();
        self.ft.on = false;
        self.prow.clear();
        self.pcol.clear();
        self.diag.clear();
        self.lcol.clear();
        self.urow.clear();
        let mut a = std::mem::take(&mut self.active);
        a.col.resize_with(m, Vec::new);
        a.row.resize_with(m, Vec::new);
        a.col.truncate(m);
        a.row.truncate(m);
        a.col.iter_mut().for_each(Vec::clear);
        a.row.iter_mut().for_each(Vec::clear);
        a.mark.clear();
        a.mark.resize(m, NONE);
        a.tol.clear();
        a.colmax.clear();
        // Columns with duplicate rows summed, zeros dropped.
        for (c, col) in cols.iter().enumerate() {
            let dst = &mut a.col[c];
            for &(r, v) in col.as_ref() {
                if r >= m {
                    continue;
                }
                if a.mark[r] == NONE {
                    a.mark[r] = dst.len();
                    dst.push((r, v));
                } else {
                    dst[a.mark[r]].1 += v;
                }
            }
            for &(r, _) in dst.iter() {
                a.mark[r] = NONE;
            }
            dst.retain(|&(_, v)| v != 0.0);
            let big = dst.iter().fold(0.0f64, |s, &(_, v)| s.max(v.abs()));
            a.tol.push(SINGULAR * big.max(1.0));
            a.colmax.push(big);
            for &(r, _) in dst.iter() {
                a.row[r].push(c);
            }
        }
        a.cols.reset(m, m);
        a.rows.reset(m, m);
        for c in 0..m {
            a.cols.insert(c, a.col[c].len());
        }
        for r in 0..m {
            a.rows.insert(r, a.row[r].len());
        }
        let mut bad = Vec::new();
        let mut touched_rows: Vec<usize> = Vec::new();
        let mut lrows: Vec<(usize, f64)> = Vec::new();
        let mut ucols: Vec<(usize, f64)> = Vec::new();
        let mut left = m;
        let mut nnz: usize = a.col.iter().map(Vec::len).sum();
        while left > 0 {
            // A dense enough kernel without singletons is finished as a dense matrix.
            let rows_left = m - self.prow.len();
            let area = rows_left * left;
            let singletons = a.cols.head[1] != NONE || a.rows.head[1] != NONE;
            if !singletons
                && left >= DENSE_MIN
                && area <= DENSE_MAX_AREA
                && nnz as f64 >= DENSE * area as f64
            {
                self.dense_kernel(&mut a, &mut bad);
                break;
            }
            left -= 1;
            let (r, c, piv) = match search(&mut a) {
                Pick::Pivot(r, c, v) => (r, c, v),
                Pick::Dependent(c) => {
                    // Drop the column: its entries leave their rows.
                    a.cols.remove(c);
                    let col = std::mem::take(&mut a.col[c]);
                    nnz -= col.len();
                    for &(i, _) in &col {
                        remove_from(&mut a.row[i], c);
                        a.rows.moveto(i, a.row[i].len());
                    }
                    a.col[c] = col;
                    a.col[c].clear();
                    bad.push(c);
                    continue;
                }
            };
            // L: the pivot column below the pivot.
            a.cols.remove(c);
            a.rows.remove(r);
            let col = std::mem::take(&mut a.col[c]);
            nnz -= col.len();
            lrows.clear();
            touched_rows.clear();
            for &(i, v) in &col {
                if i == r {
                    continue;
                }
                remove_from(&mut a.row[i], c);
                touched_rows.push(i);
                let l = v / piv;
                if l.abs() > DROP {
                    lrows.push((i, l));
                }
            }
            a.col[c] = col;
            a.col[c].clear();
            // U: the pivot row right of the pivot.
            let row = std::mem::take(&mut a.row[r]);
            ucols.clear();
            for &j in &row {
                if j == c {
                    continue;
                }
                let cj = &mut a.col[j];
                if let Some(p) = cj.iter().position(|&(i, _)| i == r) {
                    let (_, u) = cj.swap_remove(p);
                    ucols.push((j, u));
                    nnz -= 1;
                }
            }
            a.row[r] = row;
            a.row[r].clear();
            // Rank-one update of the columns of U by the rows of L.
            for &(j, u) in &ucols {
                if !lrows.is_empty() {
                    for (p, &(i, _)) in a.col[j].iter().enumerate() {
                        a.mark[i] = p;
                    }
                    for &(i, l) in &lrows {
                        let p = a.mark[i];
                        if p == NONE {
                            a.col[j].push((i, -l * u));
                            a.row[i].push(j);
                            nnz += 1;
                        } else {
                            a.col[j][p].1 -= l * u;
                        }
                    }
                    for &(i, _) in &a.col[j] {
                        a.mark[i] = NONE;
                    }
                }
                a.colmax[j] = f64::NAN;
                a.cols.moveto(j, a.col[j].len());
            }
            for &i in &touched_rows {
                a.rows.moveto(i, a.row[i].len());
            }
            // Record the step.
            self.push_step(r, c, piv);
            for &(i, l) in &lrows {
                self.lcol.push(i, l);
            }
            self.lcol.close();
            for &(j, u) in &ucols {
                if u.abs() > DROP {
                    self.urow.push(j, u);
                }
            }
            self.urow.close();
        }
        self.active = a;
        self.step_of_row.clear();
        self.step_of_row.resize(m, NONE);
        for (k, &r) in self.prow.iter().enumerate() {
            self.step_of_row[r] = k;
        }
        if !bad.is_empty() {
            let rows = (0..m).filter(|&i| self.step_of_row[i] == NONE).collect();
            return Err(Singular {
                positions: bad,
                rows,
            });
        }
        // U's entries point to positions: make them point to the pivot rows of those
        // positions' steps, and build the other orientations.
        self.step_of_col.clear();
        self.step_of_col.resize(m, NONE);
        for (k, &c) in self.pcol.iter().enumerate() {
            self.step_of_col[c] = k;
        }
        for j in self.urow.idx.iter_mut() {
            *j = self.prow[self.step_of_col[*j]];
        }
        // lrow: line = step of the entry's row, entries = prow of the column's step.
        self.lcol
            .transpose_into(&mut self.lrow, m, &self.step_of_row, &self.prow);
        self.urow
            .transpose_into(&mut self.ucol, m, &self.step_of_row, &self.prow);
        self.steps
            .build(&self.lcol, &self.lrow, &self.ucol, &self.urow, &self.diag);
        self.work.clear();
        self.work.resize(m, 0.0);
        let on = m >= self.hyper_min_rows();
        let ft = &mut self.ft;
        ft.on = on;
        ft.dead.clear();
        ft.dead.resize(m, false);
        ft.spike.clear();
        ft.spike.resize(m, 0.0);
        ft.spike_nz.clear();
        ft.tail.clear();
        ft.row.clear();
        ft.owner.clear();
        ft.owner.extend_from_slice(&self.step_of_col);
        ft.undo.clear();
        ft.bad = NONE;
        ft.keep = false;
        ft.kept = None;
        Ok(())
    }

    /// Finish the factorisation of the active submatrix as a dense matrix: right-looking
    /// elimination with partial pivoting (largest entry of the column), columns sparsest
    /// first; a column whose largest remaining entry is below its tolerance is dependent.
    fn dense_kernel(&mut self, a: &mut Active, bad: &mut Vec<usize>) {
        let m = self.m;
        let mut done_row = vec![false; m];
        for &r in &self.prow {
            done_row[r] = true;
        }
        let rows: Vec<usize> = (0..m).filter(|&r| !done_row[r]).collect();
        let mut cols: Vec<usize> = (0..m).filter(|&c| a.cols.at[c] != NONE).collect();
        cols.sort_by_key(|&c| (a.col[c].len(), c));
        let (nr, nc) = (rows.len(), cols.len());
        // Column-major nr × nc; `rmap[i]` is the original row now in dense row i.
        let mut d = vec![0.0; nr * nc];
        let mut local = vec![NONE; m];
        for (i, &r) in rows.iter().enumerate() {
            local[r] = i;
        }
        for (j, &c) in cols.iter().enumerate() {
            for &(r, v) in &a.col[c] {
                d[j * nr + local[r]] = v;
            }
            a.col[c].clear();
            a.cols.remove(c);
        }
        for &r in &rows {
            a.row[r].clear();
            a.rows.remove(r);
        }
        let mut rmap = rows;
        let mut k = 0; // pivots done in the dense phase (= next pivot's dense row)
        for j in 0..nc {
            let c = cols[j];
            let col = &d[j * nr..(j + 1) * nr];
            let mut p = k;
            let mut big = 0.0f64;
            for i in k..nr {
                if col[i].abs() > big {
                    big = col[i].abs();
                    p = i;
                }
            }
            if k >= nr || big <= a.tol[c] {
                bad.push(c);
                continue;
            }
            if p != k {
                for jj in 0..nc {
                    d.swap(jj * nr + p, jj * nr + k);
                }
                rmap.swap(p, k);
            }
            let piv = d[j * nr + k];
            for i in k + 1..nr {
                d[j * nr + i] /= piv;
            }
            self.push_step(rmap[k], c, piv);
            for i in k + 1..nr {
                let l = d[j * nr + i];
                if l.abs() > DROP {
                    self.lcol.push(rmap[i], l);
                }
            }
            self.lcol.close();
            let (head, tail) = d.split_at_mut((j + 1) * nr);
            let lcol = &head[j * nr..];
            for jj in j + 1..nc {
                let dst = &mut tail[(jj - j - 1) * nr..(jj - j) * nr];
                let u = dst[k];
                if u == 0.0 {
                    continue;
                }
                if u.abs() > DROP {
                    self.urow.push(cols[jj], u);
                }
                for i in k + 1..nr {
                    dst[i] -= lcol[i] * u;
                }
            }
            self.urow.close();
            k += 1;
        }
    }

    fn push_step(&mut self, r: usize, c: usize, piv: f64) {
        self.prow.push(r);
        self.pcol.push(c);
        self.diag.push(piv);
    }

    /// Number of eta updates since the last factorisation.
    pub(super) fn updates(&self) -> usize {
        self.etas.pos.len()
    }

    /// Whether the eta file is due for a factorisation: at once after an update failed
    /// its determinant check ([`FT_CHECK`]); below [`HYPER_MIN_ROWS`] rows after
    /// [`REFACTOR`](super::REFACTOR) updates. On larger bases the updates are short
    /// beside `L` and `U` (product-form eta columns on the 1000-step scenario LP were
    /// about 1% of a 9,962-row factorisation each; spikes and row etas are shorter), so
    /// the file grows until it holds as many nonzeros as `L` and `U` together, or
    /// [`REFACTOR_MAX`] updates.
    pub(super) fn due(&self) -> bool {
        let k = self.updates();
        if self.ft.on && self.ft.bad != NONE {
            return true;
        }
        if k < super::REFACTOR {
            return false;
        }
        if self.m < self.hyper_min_rows() || k >= REFACTOR_MAX {
            return true;
        }
        let (l, u, e) = self.nnz();
        e >= l + u
    }

    /// Where this LU is in its update sequence: a basis snapshot taken here can be
    /// recovered with [`truncate`](Self::truncate) while those updates are still held.
    pub(super) fn mark(&self) -> Mark {
        let count = self.updates();
        let name = count
            .checked_sub(1)
            .map_or(self.name, |k| self.etas.name[k]);
        Mark { count, name }
    }

    /// Return to the basis of `mark` by dropping the updates made since; `false` (and
    /// nothing changed) when this LU no longer holds the updates up to `mark`.
    pub(super) fn truncate(&mut self, mark: Mark) -> bool {
        let k = mark.count;
        if !self.holds(mark) {
            return false;
        }
        if self.ft.on {
            for t in (k..self.updates()).rev() {
                self.ft_undo(t);
            }
            if self.ft.bad != NONE && self.ft.bad >= k {
                self.ft.bad = NONE;
            }
        }
        let e = &mut self.etas;
        e.pos.truncate(k);
        e.piv.truncate(k);
        e.name.truncate(k);
        for l in [&mut e.lines, &mut e.rlines] {
            let end = l.start[k];
            l.start.truncate(k + 1);
            l.idx.truncate(end);
            l.val.truncate(end);
        }
        true
    }

    /// The updates made since `base` (held by this LU), to be replayed with
    /// [`replay`](Self::replay) after the LU has been cut back to `base`; `None` when
    /// `base` is not held.
    pub(super) fn updates_since(&self, base: Mark) -> Option<EtaSuffix> {
        if !self.holds(base) {
            return None;
        }
        let (k, e) = (base.count, &self.etas);
        let from = |l: &Lines| {
            let a = l.start[k];
            Lines {
                start: l.start[k..].iter().map(|&s| s - a).collect(),
                idx: l.idx[a..].to_vec(),
                val: l.val[a..].to_vec(),
            }
        };
        Some(EtaSuffix {
            base,
            etas: Etas {
                pos: e.pos[k..].to_vec(),
                piv: e.piv[k..].to_vec(),
                name: e.name[k..].to_vec(),
                lines: from(&e.lines),
                rlines: from(&e.rlines),
            },
        })
    }

    /// Cut back to `suffix.base` and append its updates, names included, so that the
    /// LU is again the one [`updates_since`](Self::updates_since) saw; `false` (and
    /// nothing changed) when `suffix.base` is no longer held.
    pub(super) fn replay(&mut self, suffix: &EtaSuffix) -> bool {
        if !self.truncate(suffix.base) {
            return false;
        }
        let first = self.updates();
        let (e, add) = (&mut self.etas, &suffix.etas);
        e.pos.extend_from_slice(&add.pos);
        e.piv.extend_from_slice(&add.piv);
        e.name.extend_from_slice(&add.name);
        for (l, more) in [(&mut e.lines, &add.lines), (&mut e.rlines, &add.rlines)] {
            let a = l.idx.len();
            l.idx.extend_from_slice(&more.idx);
            l.val.extend_from_slice(&more.val);
            l.start.extend(more.start[1..].iter().map(|&s| a + s));
        }
        if self.ft.on {
            for t in first..self.updates() {
                self.ft_apply(t);
            }
        }
        true
    }

    /// Whether this LU holds the updates up to `mark`.
    fn holds(&self, mark: Mark) -> bool {
        match mark.count.checked_sub(1) {
            None => self.name == mark.name,
            Some(i) => self.etas.name.get(i) == Some(&mark.name),
        }
    }

    /// Nonzeros of `L`, `U` (diagonal included) and the eta file.
    pub(super) fn nnz(&self) -> (usize, usize, usize) {
        (
            self.lcol.nnz(),
            self.urow.nnz() + self.diag.len(),
            self.etas.lines.nnz() + self.etas.rlines.nnz() + self.etas.pos.len(),
        )
    }

    /// Solve `L U v = b` in place, `b` indexed by rows, except that a step with an empty
    /// `ucol` line is left undivided by its pivot ([`SolveSteps::ucol_empty`] is owed).
    fn solve_lu_owing(&self, b: &mut [f64]) {
        self.solve_l(b);
        for &k in self.steps.ucol.iter().rev() {
            let r = self.prow[k];
            let x = b[r];
            if x != 0.0 {
                let v = x / self.diag[k];
                b[r] = v;
                let (idx, val) = self.ucol.line(k);
                for (&i, &u) in idx.iter().zip(val) {
                    b[i] -= u * v;
                }
            }
        }
    }

    /// Solve `(L U)ᵀ y = g` in place, `g` indexed by rows (`g_k` at row `prow[k]`).
    fn solve_lu_t(&self, w: &mut [f64]) {
        for &k in &self.steps.urow {
            let r = self.prow[k];
            let x = w[r];
            if x != 0.0 {
                let v = x / self.diag[k];
                w[r] = v;
                let (idx, val) = self.urow.line(k);
                for (&i, &u) in idx.iter().zip(val) {
                    w[i] -= u * v;
                }
            }
        }
        // Steps whose U row is empty pass nothing on: their division can wait until
        // the steps before them are done.
        self.steps.urow_empty.pay(w, &self.diag, |k| self.prow[k]);
        self.solve_lt(w);
    }

    /// Solve `B z = b` in place (`b` indexed by rows on entry, by basis positions on exit).
    pub(super) fn ftran(&mut self, b: &mut [f64]) {
        if self.ft.on && (self.updates() > 0 || self.ft.keep) {
            self.ftran_ft(b);
            return;
        }
        self.solve_lu_owing(b);
        let mut w = std::mem::take(&mut self.work);
        w.resize(self.m, 0.0);
        // Every position is written when every step has its pivot (always, outside a
        // failed factorisation).
        if self.prow.len() < self.m {
            w.iter_mut().for_each(|x| *x = 0.0);
        }
        for (&r, &c) in self.prow.iter().zip(&self.pcol) {
            w[c] = b[r];
        }
        self.steps
            .ucol_empty
            .pay(&mut w, &self.diag, |k| self.pcol[k]);
        b.copy_from_slice(&w[..b.len()]);
        self.work = w;
        // Product-form etas (none in Forrest–Tomlin form, which took the branch above).
        for (e, &r) in self.etas.pos.iter().enumerate() {
            let zr = b[r] / self.etas.piv[e];
            b[r] = zr;
            if zr != 0.0 {
                let (idx, val) = self.etas.lines.line(e);
                for (&i, &a) in idx.iter().zip(val) {
                    b[i] -= a * zr;
                }
            }
        }
    }

    /// Solve `Bᵀ y = c` in place (`c` indexed by basis positions on entry, rows on exit).
    pub(super) fn btran(&mut self, c: &mut [f64]) {
        if self.ft.on && self.updates() > 0 {
            self.btran_ft(c);
            return;
        }
        // Product-form etas, last first: position r takes a dot product with the eta.
        for e in (0..self.etas.pos.len()).rev() {
            let r = self.etas.pos[e];
            let (idx, val) = self.etas.lines.line(e);
            let mut s = c[r];
            for (&i, &a) in idx.iter().zip(val) {
                s -= a * c[i];
            }
            c[r] = s / self.etas.piv[e];
        }
        let mut w = std::mem::take(&mut self.work);
        w.resize(self.m, 0.0);
        if self.prow.len() < self.m {
            w.iter_mut().for_each(|x| *x = 0.0);
        }
        for (k, &r) in self.prow.iter().enumerate() {
            w[r] = c[self.pcol[k]];
        }
        self.solve_lu_t(&mut w);
        c.copy_from_slice(&w[..c.len()]);
        self.work = w;
    }

    /// Row of basis position `p` (fixed under Forrest–Tomlin updates).
    fn row_of(&self, p: usize) -> usize {
        self.prow[self.step_of_col[p]]
    }

    /// `b ← L⁻¹ b` (dense, by the steps with a nonempty `lcol` line).
    fn solve_l(&self, b: &mut [f64]) {
        self.l_sweep(b, &self.lcol, self.steps.lcol.iter());
    }

    /// `w ← L⁻ᵀ w` (dense, by the steps with a nonempty `lrow` line, last first).
    fn solve_lt(&self, w: &mut [f64]) {
        self.l_sweep(w, &self.lrow, self.steps.lrow.iter().rev());
    }

    /// The unit-triangular sweep of [`solve_l`](Self::solve_l) and
    /// [`solve_lt`](Self::solve_lt): for each step `k` in order, the value at its row
    /// times its line of `g` is subtracted from `b`.
    #[inline(always)]
    fn l_sweep<'a>(&self, b: &mut [f64], g: &Lines, steps: impl Iterator<Item = &'a usize>) {
        for &k in steps {
            let x = b[self.prow[k]];
            if x != 0.0 {
                let (idx, val) = g.line(k);
                for (&i, &l) in idx.iter().zip(val) {
                    b[i] -= l * x;
                }
            }
        }
    }

    /// `b ← R L⁻¹ b` (by rows): the part of a Forrest–Tomlin FTRAN before `U`.
    fn solve_l_r(&self, b: &mut [f64]) {
        self.solve_l(b);
        self.r_forward(b, |_| {});
    }

    /// `b ← R b`, the row etas first to last; `wrote(row)` for each row changed.
    fn r_forward(&self, b: &mut [f64], mut wrote: impl FnMut(usize)) {
        for t in 0..self.etas.pos.len() {
            let (idx, val) = self.etas.rlines.line(t);
            if idx.is_empty() {
                continue;
            }
            let mut s = 0.0;
            for (&i, &mu) in idx.iter().zip(val) {
                s += mu * b[i];
            }
            if s != 0.0 {
                let r = self.ft.row[t];
                b[r] -= s;
                wrote(r);
            }
        }
    }

    /// The tail's part of the U solve, backwards: each appended step's value into
    /// `side` (last step first), its spike subtracted from `b`; `wrote(row)` for each
    /// entry subtracted.
    fn tail_back(&self, b: &mut [f64], side: &mut Vec<f64>, mut wrote: impl FnMut(usize)) {
        side.clear();
        for &t in self.ft.tail.iter().rev() {
            let x = b[self.ft.row[t]];
            if x == 0.0 {
                side.push(0.0);
                continue;
            }
            let v = x / self.etas.piv[t];
            side.push(v);
            if v != 0.0 {
                let (idx, val) = self.etas.lines.line(t);
                for (&i, &u) in idx.iter().zip(val) {
                    b[i] -= u * v;
                    wrote(i);
                }
            }
        }
    }

    /// The tail's part of the transposed U solve, after the base steps: each appended
    /// step's row from its right-hand side in `side` (tail order) by a dot product with
    /// its spike, rows not yet computed reading 0; `wrote(row)` for each nonzero.
    fn tail_dots(&self, c: &mut [f64], side: &[f64], mut wrote: impl FnMut(usize)) {
        for &t in &self.ft.tail {
            c[self.ft.row[t]] = 0.0;
        }
        for (&t, &g) in self.ft.tail.iter().zip(side) {
            let (idx, val) = self.etas.lines.line(t);
            let mut s = g;
            for (&i, &u) in idx.iter().zip(val) {
                s -= u * c[i];
            }
            let r = self.ft.row[t];
            c[r] = s / self.etas.piv[t];
            if s != 0.0 {
                wrote(r);
            }
        }
    }

    /// `c ← Rᵀ c`, the row etas last first; `wrote(row)` for each entry changed.
    fn r_backward(&self, c: &mut [f64], mut wrote: impl FnMut(usize)) {
        for t in (0..self.etas.pos.len()).rev() {
            let (idx, val) = self.etas.rlines.line(t);
            if idx.is_empty() {
                continue;
            }
            let y = c[self.ft.row[t]];
            if y != 0.0 {
                for (&i, &mu) in idx.iter().zip(val) {
                    c[i] -= mu * y;
                    wrote(i);
                }
            }
        }
    }

    /// The dense solve by the live base steps of `U` with a nonempty line: backwards
    /// by columns, or (`transposed`) forwards by rows; values left at their rows.
    fn live_u(&self, b: &mut [f64], transposed: bool) {
        if transposed {
            for &k in &self.steps.urow {
                self.live_u_step(b, &self.urow, k);
            }
        } else {
            for &k in self.steps.ucol.iter().rev() {
                self.live_u_step(b, &self.ucol, k);
            }
        }
    }

    /// Step `k` of [`live_u`](Self::live_u) by its line of `g`.
    #[inline(always)]
    fn live_u_step(&self, b: &mut [f64], g: &Lines, k: usize) {
        let r = self.prow[k];
        let x = b[r];
        if x != 0.0 && !self.ft.dead[k] {
            let v = x / self.diag[k];
            b[r] = v;
            let (idx, val) = g.line(k);
            for (&i, &u) in idx.iter().zip(val) {
                b[i] -= u * v;
            }
        }
    }

    /// [`ftran`](Self::ftran) after Forrest–Tomlin updates.
    fn ftran_ft(&mut self, b: &mut [f64]) {
        self.solve_l_r(b);
        if self.ft.keep {
            self.ft.keep = false;
            let ft = &mut self.ft;
            for &i in &ft.spike_nz {
                ft.spike[i] = 0.0;
            }
            ft.spike_nz.clear();
            for (i, &v) in b[..self.m].iter().enumerate() {
                if v != 0.0 {
                    ft.spike[i] = v;
                    ft.spike_nz.push(i);
                }
            }
            self.ft.kept = Some(self.mark());
        }
        // U, backwards: the appended steps first (they come last in the order). Their
        // values are final when read, and kept aside: earlier columns may still hold
        // eliminated entries in their rows.
        let mut side = std::mem::take(&mut self.ft.side);
        self.tail_back(b, &mut side, |_| {});
        self.live_u(b, false);
        let mut w = std::mem::take(&mut self.work);
        w.resize(self.m, 0.0);
        for (&r, &c) in self.prow.iter().zip(&self.pcol) {
            w[c] = b[r];
        }
        self.steps
            .ucol_empty
            .pay(&mut w, &self.diag, |k| self.pcol[k]);
        // The replaced base steps' positions were written above; the tail overwrites.
        for (&t, &v) in self.ft.tail.iter().rev().zip(&side) {
            w[self.etas.pos[t]] = v;
        }
        b.copy_from_slice(&w[..b.len()]);
        self.work = w;
        self.ft.side = side;
    }

    /// [`btran`](Self::btran) after Forrest–Tomlin updates.
    fn btran_ft(&mut self, c: &mut [f64]) {
        let mut w = std::mem::take(&mut self.work);
        w.resize(self.m, 0.0);
        for (k, &r) in self.prow.iter().enumerate() {
            w[r] = c[self.pcol[k]];
        }
        // The tail's right-hand sides, before the base steps write into their rows.
        let mut side = std::mem::take(&mut self.ft.side);
        side.clear();
        for &t in &self.ft.tail {
            side.push(w[self.ft.row[t]]);
        }
        // Uᵀ forwards over the live base steps.
        self.live_u(&mut w, true);
        self.steps
            .urow_empty
            .pay(&mut w, &self.diag, |k| self.prow[k]);
        self.tail_dots(&mut w, &side, |_| {});
        self.ft.side = side;
        self.r_backward(&mut w, |_| {});
        self.solve_lt(&mut w);
        c.copy_from_slice(&w[..c.len()]);
        self.work = w;
    }

    /// The Forrest–Tomlin update replacing position `p` by `column` (see [`Ft`]);
    /// `pivot` is the simplex pivot `(B⁻¹ a)_p`, checked against the new diagonal.
    fn update_ft(&mut self, p: usize, pivot: f64, column: &[(usize, f64)]) {
        let m = self.m;
        let t = self.updates();
        let kept = self.ft.kept.take() == Some(self.mark()) && self.ft.kept_for == column;
        if !kept || cfg!(debug_assertions) {
            let mut fresh = vec![0.0; m];
            for &(i, v) in column {
                if i < m {
                    fresh[i] += v;
                }
            }
            self.solve_l_r(&mut fresh);
            if kept {
                debug_assert!(
                    fresh
                        .iter()
                        .zip(&self.ft.spike)
                        .all(|(a, b)| (a - b).abs() <= 1e-9 * (1.0 + a.abs())),
                    "the kept spike is not the column's"
                );
            } else {
                nonzeros_into(&fresh[..m], &mut self.ft.spike_nz);
                self.ft.spike = fresh;
            }
        }
        let k_old = self.ft.owner[p];
        let r = self.row_of(p);
        let old_diag = if k_old < m {
            self.diag[k_old]
        } else {
            self.etas.piv[k_old - m]
        };
        // μ over the live steps after `k_old`, in order: μᵀ U_after = (row r of U)_after.
        let mut w = std::mem::take(&mut self.ft.mu);
        w.resize(m, 0.0);
        let mut d = self.ft.spike[r];
        let mut order = Vec::new();
        let tail_from = if k_old < m {
            // Base steps by rows, forwards: w starts as row r (urow line of k_old) and
            // each μ_k passes −μ_k (row k of U) on. Keys of dead columns point to tail
            // rows, which are zeroed below before the tail reads them. Only the steps
            // reachable from row r by the rows of U (Gilbert & Peierls), k_old first.
            self.reach(Which::Urow, &[r], true);
            order = std::mem::take(&mut self.dfs_order);
            let (idx, val) = self.urow.line(k_old);
            for (&i, &u) in idx.iter().zip(val) {
                w[i] = u;
            }
            for &k in order.iter().filter(|&&k| k != k_old) {
                let row = self.prow[k];
                let x = w[row];
                if x == 0.0 {
                    continue;
                }
                let mu = x / self.diag[k];
                if mu.abs() <= DROP {
                    w[row] = 0.0;
                    continue;
                }
                w[row] = mu;
                self.etas.rlines.push(row, mu);
                d -= mu * self.ft.spike[row];
                let (idx, val) = self.urow.line(k);
                for (&i, &u) in idx.iter().zip(val) {
                    w[i] -= u * mu;
                }
            }
            for &u in &self.ft.tail {
                w[self.ft.row[u]] = 0.0;
            }
            0
        } else {
            // A live appended step is always in the tail: μ covers the steps after it.
            let at = self.ft.tail.iter().position(|&x| x == k_old - m);
            at.map_or(self.ft.tail.len(), |i| i + 1)
        };
        // The tail by dot products with its columns (row r's entry is U_rj).
        for &u in &self.ft.tail[tail_from..] {
            let (idx, val) = self.etas.lines.line(u);
            let (mut urj, mut dot) = (0.0, 0.0);
            for (&i, &v) in idx.iter().zip(val) {
                if i == r {
                    urj = v;
                } else {
                    dot += w[i] * v;
                }
            }
            let mu = (urj - dot) / self.etas.piv[u];
            if mu != 0.0 && mu.abs() > DROP {
                let row = self.ft.row[u];
                w[row] = mu;
                self.etas.rlines.push(row, mu);
                d -= mu * self.ft.spike[row];
            }
        }
        self.etas.rlines.close();
        // Back to zero: the base rows after k_old (reached) and the tail rows.
        for &k in &order {
            w[self.prow[k]] = 0.0;
        }
        if k_old < m {
            self.dfs_order = order;
        }
        let (ridx, _) = self.etas.rlines.line(t);
        for &i in ridx {
            w[i] = 0.0;
        }
        self.ft.mu = w;
        for &i in &self.ft.spike_nz {
            let v = self.ft.spike[i];
            if i != r && v.abs() > DROP {
                self.etas.lines.push(i, v);
            }
        }
        self.etas.lines.close();
        let expect = pivot * old_diag;
        let scale = d.abs().max(expect.abs());
        let ok = d.is_finite() && (d - expect).abs() <= FT_CHECK * scale && scale > 0.0;
        if !ok && self.ft.bad == NONE {
            self.ft.bad = t;
        }
        self.etas.pos.push(p);
        self.etas.piv.push(d);
        self.etas.name.push(fresh_name());
        self.ft_apply(t);
    }

    /// Keep the spike `R L⁻¹ a` of the next FTRAN, whose right-hand side is `column`
    /// (`a`), for the [`update`](Self::update) by the same column before any other
    /// update (Forrest–Tomlin; no effect in product form). The update recomputes the
    /// spike otherwise.
    pub(super) fn keep_spike(&mut self, column: &[(usize, f64)]) {
        self.ft.keep = self.ft.on;
        self.ft.kept = None;
        self.ft.kept_for.clear();
        self.ft.kept_for.extend_from_slice(column);
    }

    /// Make update `t` (recorded in the eta file) the current step of its position.
    fn ft_apply(&mut self, t: usize) {
        let m = self.m;
        let p = self.etas.pos[t];
        let row = self.row_of(p);
        let ft = &mut self.ft;
        debug_assert_eq!(ft.row.len(), t);
        ft.row.push(row);
        let k_old = ft.owner[p];
        if k_old < m {
            ft.dead[k_old] = true;
            ft.undo.push((k_old, NONE));
        } else {
            // A live appended step is always in the tail.
            let at = ft.tail.iter().position(|&x| x == k_old - m);
            let at = at.unwrap_or(ft.tail.len());
            if at < ft.tail.len() {
                ft.tail.remove(at);
            }
            ft.undo.push((k_old, at));
        }
        ft.tail.push(t);
        ft.owner[p] = m + t;
    }

    /// Undo update `t`, the last one applied.
    fn ft_undo(&mut self, t: usize) {
        let ft = &mut self.ft;
        let Some((k_old, at)) = ft.undo.pop() else {
            return;
        };
        debug_assert_eq!(ft.tail.last(), Some(&t));
        ft.tail.pop();
        ft.row.pop();
        if at == NONE {
            ft.dead[k_old] = false;
        } else {
            ft.tail.insert(at, k_old - self.m);
        }
        ft.owner[self.etas.pos[t]] = k_old;
    }

    /// The steps reachable from the steps of rows `start` in the graph of `lines` (an edge
    /// from step k to the step of every row in line k), in topological order, into
    /// `self.dfs_order` (Gilbert & Peierls 1988: the nonzero pattern of a triangular
    /// solve with a sparse right-hand side).
    fn reach(&mut self, lines: Which, start: &[usize], live_only: bool) {
        let m = self.prow.len();
        if self.dfs_seen.len() != self.m {
            self.dfs_seen.clear();
            self.dfs_seen.resize(self.m, 0);
            self.dfs_stamp = 0;
        }
        self.dfs_stamp = self.dfs_stamp.wrapping_add(1);
        if self.dfs_stamp == 0 {
            self.dfs_seen.iter_mut().for_each(|s| *s = 0);
            self.dfs_stamp = 1;
        }
        let stamp = self.dfs_stamp;
        let g = match lines {
            Which::Lcol => &self.lcol,
            Which::Ucol => &self.ucol,
            Which::Urow => &self.urow,
            Which::Lrow => &self.lrow,
        };
        self.dfs_order.clear();
        for &r in start {
            let k0 = self.step_of_row[r];
            if k0 >= m || self.dfs_seen[k0] == stamp || (live_only && self.ft.dead[k0]) {
                continue;
            }
            self.dfs_seen[k0] = stamp;
            self.dfs_stack.push((k0, g.start[k0]));
            while let Some(&mut (k, ref mut p)) = self.dfs_stack.last_mut() {
                let end = g.start[k + 1];
                let mut pushed = false;
                while *p < end {
                    let i = g.idx[*p];
                    *p += 1;
                    let t = self.step_of_row[i];
                    if t < m && self.dfs_seen[t] != stamp && !(live_only && self.ft.dead[t]) {
                        self.dfs_seen[t] = stamp;
                        self.dfs_stack.push((t, g.start[t]));
                        pushed = true;
                        break;
                    }
                }
                if !pushed {
                    self.dfs_order.push(k);
                    self.dfs_stack.pop();
                }
            }
        }
        // Postorder reversed is a topological order.
        self.dfs_order.reverse();
    }

    /// The marks of `nz_mark` (all false between calls: each solve clears the marks it
    /// set), taken out for a solve to hand back, sized to the basis.
    fn take_marks(&mut self) -> Vec<bool> {
        let mut mark = std::mem::take(&mut self.nz_mark);
        mark.resize(self.m, false);
        mark
    }

    /// Move the entries of `c` listed in `nz` from their basis positions to their rows
    /// (a position keeps its row under Forrest–Tomlin updates); `nz` becomes the rows.
    fn positions_to_rows(&mut self, c: &mut [f64], nz: &mut [usize]) {
        let mut moved = std::mem::take(&mut self.moved);
        moved.clear();
        for &p in nz.iter() {
            moved.push(c[p]);
            c[p] = 0.0;
        }
        for (q, &v) in nz.iter_mut().zip(&moved) {
            let r = self.row_of(*q);
            c[r] = v;
            *q = r;
        }
        self.moved = moved;
    }

    /// The triangular solve by `lines` (`L` or `U` by columns, `Uᵀ` or `Lᵀ` by rows)
    /// over the reach of the rows `nz`, in topological order (the live steps only when
    /// `live_only`), each value left at its step's row and divided by the pivot for `U`;
    /// the steps reached in `dfs_order`.
    fn over_reach(&mut self, b: &mut [f64], nz: &[usize], lines: Which, live_only: bool) {
        self.reach(lines, nz, live_only);
        let (g, divide) = match lines {
            Which::Lcol => (&self.lcol, false),
            Which::Ucol => (&self.ucol, true),
            Which::Urow => (&self.urow, true),
            Which::Lrow => (&self.lrow, false),
        };
        for &k in &self.dfs_order {
            let r = self.prow[k];
            let mut x = b[r];
            if x != 0.0 {
                if divide {
                    x /= self.diag[k];
                    b[r] = x;
                }
                let (idx, val) = g.line(k);
                for (&i, &u) in idx.iter().zip(val) {
                    b[i] -= u * x;
                }
            }
        }
    }

    /// `c ← L⁻ᵀ c` over the reach of the rows `nz` in `L`'s rows; `nz` becomes the rows
    /// reached.
    fn lt_over_reach(&mut self, c: &mut [f64], nz: &mut Vec<usize>) {
        self.over_reach(c, nz, Which::Lrow, false);
        nz.clear();
        nz.extend(self.dfs_order.iter().map(|&k| self.prow[k]));
    }

    /// [`BasisLu::ftran`] for a sparse right-hand side: `nz` lists (each once) the rows
    /// where `b` may be nonzero on entry and, on exit, the basis positions where the result may be
    /// nonzero (every nonzero is listed, each once; some listed entries may be zero).
    /// Costs about the work of the nonzeros reached instead of `O(m)` when `nz` is short
    /// (Gilbert & Peierls' depth-first reach); falls back to the dense solve otherwise.
    pub(super) fn ftran_sparse(&mut self, b: &mut [f64], nz: &mut Vec<usize>, density: f64) {
        let m = self.m;
        if self.dense_solve(nz.len(), density) {
            self.ftran(b);
            nonzeros_into(&b[..m], nz);
            return;
        }
        if self.ft.on && (self.updates() > 0 || self.ft.keep) {
            self.ftran_sparse_ft(b, nz);
            return;
        }
        // Product form only below HYPER_MIN_ROWS, where the dense solve ran above.
        debug_assert_eq!(self.updates(), 0);
        // L: in topological order of the reach of the nonzero rows.
        self.over_reach(b, nz, Which::Lcol, false);
        // U: from the rows reached by L.
        nz.clear();
        nz.extend(self.dfs_order.iter().map(|&k| self.prow[k]));
        self.over_reach(b, nz, Which::Ucol, false);
        let order = std::mem::take(&mut self.dfs_order);
        // Rows to positions.
        let mut moved = std::mem::take(&mut self.moved);
        moved.clear();
        for &k in &order {
            let r = self.prow[k];
            moved.push(b[r]);
            b[r] = 0.0;
        }
        nz.clear();
        for (&k, &v) in order.iter().zip(&moved) {
            let c = self.pcol[k];
            b[c] = v;
            nz.push(c);
        }
        self.moved = moved;
        self.dfs_order = order;
    }

    /// [`BasisLu::btran`] for a sparse right-hand side: `nz` lists (each once) the basis
    /// positions where `c` may be nonzero on entry and, on exit, the rows where the result may be
    /// nonzero (as in [`BasisLu::ftran_sparse`]).
    pub(super) fn btran_sparse(&mut self, c: &mut [f64], nz: &mut Vec<usize>, density: f64) {
        let m = self.m;
        if self.dense_solve(nz.len(), density) {
            self.btran(c);
            nonzeros_into(&c[..m], nz);
            return;
        }
        if self.ft.on && self.updates() > 0 {
            self.btran_sparse_ft(c, nz);
            return;
        }
        debug_assert_eq!(self.updates(), 0);
        self.positions_to_rows(c, nz);
        // Uᵀ forward, then Lᵀ backward, each over its reach.
        self.over_reach(c, nz, Which::Urow, false);
        nz.clear();
        nz.extend(self.dfs_order.iter().map(|&k| self.prow[k]));
        self.lt_over_reach(c, nz);
    }

    /// Mark row or position `i` in `nz_mark`, listing it in `nz` if it was not.
    fn list(nz_mark: &mut [bool], nz: &mut Vec<usize>, i: usize) {
        if !nz_mark[i] {
            nz_mark[i] = true;
            nz.push(i);
        }
    }

    /// [`ftran_sparse`](Self::ftran_sparse) after Forrest–Tomlin updates: `L` and `U`
    /// over their reaches (`U`'s over the live steps), the row etas and the tail's
    /// spikes entry by entry.
    fn ftran_sparse_ft(&mut self, b: &mut [f64], nz: &mut Vec<usize>) {
        self.over_reach(b, nz, Which::Lcol, false);
        let mut mark = self.take_marks();
        nz.clear();
        for &k in &self.dfs_order {
            Self::list(&mut mark, nz, self.prow[k]);
        }
        // R: row etas read the rows listed so far and write their row.
        self.r_forward(b, |r| Self::list(&mut mark, nz, r));
        if self.ft.keep {
            self.ft.keep = false;
            for &i in &self.ft.spike_nz {
                self.ft.spike[i] = 0.0;
            }
            for &i in nz.iter() {
                self.ft.spike[i] = b[i];
            }
            self.ft.spike_nz.clear();
            self.ft.spike_nz.extend_from_slice(nz);
            self.ft.kept = Some(self.mark());
        }
        // The tail, backwards (as in ftran_ft).
        let mut side = std::mem::take(&mut self.ft.side);
        self.tail_back(b, &mut side, |i| Self::list(&mut mark, nz, i));
        // The live base steps of U over their reach.
        self.over_reach(b, nz, Which::Ucol, true);
        let order = std::mem::take(&mut self.dfs_order);
        // Rows to positions: every row written is listed, reached or a tail row.
        let mut moved = std::mem::take(&mut self.moved);
        moved.clear();
        for &k in &order {
            let r = self.prow[k];
            moved.push(b[r]);
            b[r] = 0.0;
        }
        for &i in nz.iter() {
            b[i] = 0.0;
            mark[i] = false;
        }
        // The replaced steps' rows, where U's columns may still hold eliminated entries.
        for &t in &self.ft.tail {
            b[self.ft.row[t]] = 0.0;
        }
        nz.clear();
        for (&k, &v) in order.iter().zip(&moved) {
            Self::list(&mut mark, nz, self.pcol[k]);
            b[self.pcol[k]] = v;
        }
        for (&t, &v) in self.ft.tail.iter().rev().zip(&side) {
            let p = self.etas.pos[t];
            Self::list(&mut mark, nz, p);
            b[p] = v;
        }
        for &i in nz.iter() {
            mark[i] = false;
        }
        self.nz_mark = mark;
        self.moved = moved;
        self.dfs_order = order;
        self.ft.side = side;
    }

    /// [`btran_sparse`](Self::btran_sparse) after Forrest–Tomlin updates (the steps of
    /// [`btran_ft`](Self::btran_ft) over the reaches, as in `ftran_sparse_ft`).
    fn btran_sparse_ft(&mut self, c: &mut [f64], nz: &mut Vec<usize>) {
        self.positions_to_rows(c, nz);
        let mut side = std::mem::take(&mut self.ft.side);
        side.clear();
        for &t in &self.ft.tail {
            side.push(c[self.ft.row[t]]);
        }
        // Uᵀ forwards over the live base steps reached.
        self.over_reach(c, nz, Which::Urow, true);
        let mut mark = self.take_marks();
        nz.clear();
        for &k in &self.dfs_order {
            Self::list(&mut mark, nz, self.prow[k]);
        }
        // The tail by dot products, then Rᵀ.
        self.tail_dots(c, &side, |r| Self::list(&mut mark, nz, r));
        self.ft.side = side;
        self.r_backward(c, |i| Self::list(&mut mark, nz, i));
        for &i in nz.iter() {
            mark[i] = false;
        }
        self.nz_mark = mark;
        // Lᵀ backwards over its reach.
        self.lt_over_reach(c, nz);
    }

    /// Whether a sparse solve takes the dense path: a small basis, a right-hand side with
    /// `nnz` entries over `1 / HYPER` of `m`, a result predicted (`density`, the
    /// caller's running mean of this solve's result density) over `1 / HYPER` full, or
    /// an incomplete factorisation.
    fn dense_solve(&self, nnz: usize, density: f64) -> bool {
        let m = self.m;
        m < self.hyper_min_rows()
            || nnz * HYPER > m
            || density * HYPER as f64 > 1.0
            || self.prow.len() < m
    }

    /// [`HYPER_MIN_ROWS`], or 0 in tests that exercise the sparse paths on small bases.
    fn hyper_min_rows(&self) -> usize {
        #[cfg(test)]
        if self.force_sparse {
            return 0;
        }
        HYPER_MIN_ROWS
    }

    /// Record the replacement of basis position `r` by `column` (row, value), whose
    /// FTRAN is `alpha` with its nonzeros all among the positions `nz`: a Forrest–Tomlin
    /// update (see [`Ft`]) on a basis of [`HYPER_MIN_ROWS`] rows or more, else a
    /// product-form eta `E = I + (α − e_r) e_rᵀ`. A Forrest–Tomlin update whose
    /// determinant check fails makes the factorisation [`due`](Self::due) at once.
    pub(super) fn update(
        &mut self,
        r: usize,
        alpha: &[f64],
        nz: &[usize],
        column: &[(usize, f64)],
    ) {
        if self.ft.on {
            self.update_ft(r, alpha[r], column);
            return;
        }
        self.etas.rlines.close();
        for &i in nz {
            let a = alpha[i];
            if i != r && a.abs() > DROP {
                self.etas.lines.push(i, a);
            }
        }
        self.etas.lines.close();
        self.etas.pos.push(r);
        self.etas.piv.push(alpha[r]);
        self.etas.name.push(fresh_name());
    }
}

/// Remove `x` from `v` (order not kept).
fn remove_from(v: &mut Vec<usize>, x: usize) {
    if let Some(p) = v.iter().position(|&y| y == x) {
        v.swap_remove(p);
    }
}

/// Which factor orientation a reach walks.
#[derive(Clone, Copy)]
enum Which {
    Lcol,
    Ucol,
    Urow,
    Lrow,
}

/// What the Markowitz search found.
enum Pick {
    /// Pivot row, column and value.
    Pivot(usize, usize, f64),
    /// A column with no acceptable entry left.
    Dependent(usize),
}

/// The Markowitz search with threshold pivoting (see the module documentation).
fn search(a: &mut Active) -> Pick {
    if let Some(&c) = a.cols.head.first().filter(|&&c| c != NONE) {
        return Pick::Dependent(c);
    }
    let m = a.cols.head.len() - 1;
    // (cost, row, column, value)
    let mut best: Option<(usize, usize, usize, f64)> = None;
    let mut seen = 0;
    for cnt in 1..=m {
        let mut c = a.cols.head[cnt];
        while c != NONE {
            let next = a.cols.next[c];
            let big = a.colmax(c);
            if big <= a.tol[c] {
                return Pick::Dependent(c);
            }
            for &(i, v) in &a.col[c] {
                if v.abs() >= THRESHOLD * big {
                    let cost = (a.row[i].len() - 1) * (cnt - 1);
                    if best.is_none_or(|b| cost < b.0) {
                        best = Some((cost, i, c, v));
                    }
                }
            }
            seen += 1;
            if let Some(b) = best {
                if b.0 <= (cnt - 1) * (cnt - 1) || seen >= SEARCH {
                    return Pick::Pivot(b.1, b.2, b.3);
                }
            }
            c = next;
        }
        let mut r = a.rows.head[cnt];
        while r != NONE {
            let next = a.rows.next[r];
            for k in 0..a.row[r].len() {
                let j = a.row[r][k];
                let v = a.value(r, j);
                let ok = if cnt == 1 {
                    v.abs() > a.tol[j]
                } else {
                    v.abs() >= THRESHOLD * a.colmax(j) && v.abs() > a.tol[j]
                };
                if ok {
                    let cost = (cnt - 1) * (a.col[j].len() - 1);
                    if best.is_none_or(|b| cost < b.0) {
                        best = Some((cost, r, j, v));
                    }
                }
            }
            seen += 1;
            if let Some(b) = best {
                if b.0 <= cnt * (cnt - 1) || seen >= SEARCH {
                    return Pick::Pivot(b.1, b.2, b.3);
                }
            }
            r = next;
        }
    }
    match best {
        Some(b) => Pick::Pivot(b.1, b.2, b.3),
        // Unreachable while an active column remains (the bucket-0 test above), kept total.
        None => Pick::Dependent(
            (0..a.col.len())
                .find(|&c| a.cols.at[c] != NONE)
                .unwrap_or(0),
        ),
    }
}

/// `nz` ← the indices of the nonzero entries of `v`, in order. (A branch-free version
/// took 5% more instructions on multi-target-t20-l1 and measured no faster.)
pub(super) fn nonzeros_into(v: &[f64], nz: &mut Vec<usize>) {
    nz.clear();
    nz.extend((0..v.len()).filter(|&i| v[i] != 0.0));
}

#[cfg(test)]
mod tests {
    use super::*;

    type Cols = Vec<Vec<(usize, f64)>>;

    /// xorshift64*: a small deterministic generator for the tests.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        fn unif(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
    }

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

    fn transpose(a: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let m = a.len();
        (0..m).map(|j| (0..m).map(|i| a[i][j]).collect()).collect()
    }

    /// Dense Gaussian elimination with partial pivoting: the solution of `a x = b`, or
    /// `None` if a pivot is below `1e-9` times the largest entry (numerically singular).
    fn dense_solve(a: &[Vec<f64>], b: &[f64]) -> Option<Vec<f64>> {
        let m = a.len();
        let mut a: Vec<Vec<f64>> = a.to_vec();
        let mut b = b.to_vec();
        let scale = a
            .iter()
            .flatten()
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(1.0);
        for k in 0..m {
            let p = (k..m).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
            if a[p][k].abs() <= 1e-9 * scale {
                return None;
            }
            a.swap(k, p);
            b.swap(k, p);
            for i in k + 1..m {
                let f = a[i][k] / a[k][k];
                if f != 0.0 {
                    for j in k..m {
                        a[i][j] -= f * a[k][j];
                    }
                    b[i] -= f * b[k];
                }
            }
        }
        let mut x = vec![0.0; m];
        for k in (0..m).rev() {
            let s: f64 = (k + 1..m).map(|j| a[k][j] * x[j]).sum();
            x[k] = (b[k] - s) / a[k][k];
        }
        Some(x)
    }

    /// Rank of a dense matrix (elimination with full pivoting, relative tolerance 1e-9).
    fn rank(a: &[Vec<f64>]) -> usize {
        let m = a.len();
        let mut a: Vec<Vec<f64>> = a.to_vec();
        let scale = a
            .iter()
            .flatten()
            .fold(0.0f64, |s, v| s.max(v.abs()))
            .max(1.0);
        let mut r = 0;
        let mut used_row = vec![false; m];
        let mut used_col = vec![false; m];
        loop {
            let mut best = (0, 0, 0.0f64);
            for i in (0..m).filter(|&i| !used_row[i]) {
                for j in (0..m).filter(|&j| !used_col[j]) {
                    if a[i][j].abs() > best.2 {
                        best = (i, j, a[i][j].abs());
                    }
                }
            }
            if best.2 <= 1e-9 * scale {
                return r;
            }
            let (p, q, _) = best;
            used_row[p] = true;
            used_col[q] = true;
            r += 1;
            for i in (0..m).filter(|&i| !used_row[i]) {
                let f = a[i][q] / a[p][q];
                for j in 0..m {
                    a[i][j] -= f * a[p][j];
                }
            }
        }
    }

    /// A random sparse basis of order `m`: about a third unit columns (logicals, −1 at a
    /// row of their own), the rest with a few entries in [−1, 1]; nonsingular by the
    /// dense oracle (retried until it is).
    fn random_basis(rng: &mut Rng, m: usize, per_col: usize) -> Cols {
        loop {
            let mut rows: Vec<usize> = (0..m).collect();
            for i in (1..m).rev() {
                rows.swap(i, rng.below(i + 1));
            }
            let cols: Cols = (0..m)
                .map(|c| {
                    if rng.unif() < 0.33 {
                        vec![(rows[c], -1.0)]
                    } else {
                        let k = 1 + rng.below(per_col);
                        let mut v: Vec<(usize, f64)> = (0..k)
                            .map(|_| (rng.below(m), 2.0 * rng.unif() - 1.0))
                            .collect();
                        v.push((rows[c], 0.5 + rng.unif()));
                        v
                    }
                })
                .collect();
            if rank(&dense(&cols)) == m {
                return cols;
            }
        }
    }

    fn random_vec(rng: &mut Rng, m: usize, density: f64) -> Vec<f64> {
        (0..m)
            .map(|_| {
                if rng.unif() < density {
                    2.0 * rng.unif() - 1.0
                } else {
                    0.0
                }
            })
            .collect()
    }

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        let s = b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol * s)
    }

    /// FTRAN and BTRAN of `lu` against the dense oracle on `cols`, for a dense and a
    /// sparse right-hand side.
    fn check_solves(lu: &mut BasisLu, cols: &Cols, rng: &mut Rng) {
        let m = cols.len();
        let b = dense(cols);
        let bt = transpose(&b);
        for density in [1.0, 0.1] {
            let rhs = random_vec(rng, m, density);
            let want = dense_solve(&b, &rhs).expect("nonsingular basis");
            let mut z = rhs.clone();
            lu.ftran(&mut z);
            assert!(close(&z, &want, 1e-8), "ftran m={m}\n{z:?}\n{want:?}");
            let want = dense_solve(&bt, &rhs).expect("nonsingular basis");
            let mut y = rhs.clone();
            lu.btran(&mut y);
            assert!(close(&y, &want, 1e-8), "btran m={m}\n{y:?}\n{want:?}");
        }
    }

    fn sample() -> Cols {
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
        } // The empty basis (a problem without rows).
        lu.factor::<Vec<(usize, f64)>>(&[]).unwrap();
        let mut e: [f64; 0] = [];
        lu.ftran(&mut e);
        lu.btran(&mut e);
    }

    #[test]
    fn random_sparse_bases_match_the_dense_oracle() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let mut lu = BasisLu::default();
        for trial in 0..200 {
            let m = 1 + trial % 40;
            let cols = random_basis(&mut rng, m, 1 + trial % 5);
            lu.factor(&cols)
                .unwrap_or_else(|e| panic!("trial {trial}: {e:?}"));
            check_solves(&mut lu, &cols, &mut rng);
        }
        // Larger and denser: the Markowitz kernel, not only singletons.
        for trial in 0..6 {
            let m = 120;
            let cols = random_basis(&mut rng, m, 12);
            lu.factor(&cols)
                .unwrap_or_else(|e| panic!("large trial {trial}: {e:?}"));
            check_solves(&mut lu, &cols, &mut rng);
        }
    }

    #[test]
    fn permuted_triangular_bases_factor_without_fill() {
        // B = P T Q with T upper triangular: the singleton passes must find the order, so
        // L and U together hold exactly the entries of B.
        let mut rng = Rng(3);
        for trial in 0..30 {
            let m = 2 + trial * 7;
            let mut prow: Vec<usize> = (0..m).collect();
            let mut pcol: Vec<usize> = (0..m).collect();
            for i in (1..m).rev() {
                prow.swap(i, rng.below(i + 1));
                pcol.swap(i, rng.below(i + 1));
            }
            let mut cols: Cols = vec![Vec::new(); m];
            let mut entries = 0;
            for j in 0..m {
                for i in 0..j {
                    if rng.unif() < 0.2 {
                        cols[pcol[j]].push((prow[i], 2.0 * rng.unif() - 1.0));
                        entries += 1;
                    }
                }
                cols[pcol[j]].push((prow[j], 0.5 + rng.unif()));
                entries += 1;
            }
            let mut lu = BasisLu::default();
            lu.factor(&cols).unwrap();
            let (l, u, eta) = lu.nnz();
            assert_eq!((l + u, eta), (entries, 0), "trial {trial}");
            check_solves(&mut lu, &cols, &mut rng);
        }
    }

    /// The sparse solves give the dense solves' values and list every nonzero once.
    fn check_sparse(lu: &mut BasisLu, m: usize, rng: &mut Rng) {
        for k in [1, 2, m / 20 + 1, m / 2] {
            let mut rhs = vec![0.0; m];
            let mut nz = Vec::new();
            for _ in 0..k {
                let i = rng.below(m);
                if rhs[i] == 0.0 {
                    rhs[i] = 2.0 * rng.unif() - 1.0;
                    nz.push(i);
                }
            }
            for transposed in [false, true] {
                let (mut a, mut b, mut list) = (rhs.clone(), rhs.clone(), nz.clone());
                if transposed {
                    lu.btran(&mut a);
                    lu.btran_sparse(&mut b, &mut list, 0.0);
                } else {
                    lu.ftran(&mut a);
                    lu.ftran_sparse(&mut b, &mut list, 0.0);
                }
                assert!(close(&a, &b, 1e-12), "m={m} k={k} transposed={transposed}");
                let mut seen = vec![false; m];
                for &i in &list {
                    assert!(!seen[i], "listed twice: {i}");
                    seen[i] = true;
                }
                assert!(
                    (0..m).all(|i| b[i] == 0.0 || seen[i]),
                    "unlisted nonzero m={m} k={k} transposed={transposed}"
                );
            }
        }
    }

    #[test]
    fn sparse_solves_match_the_dense_solves() {
        let mut rng = Rng(11);
        for trial in 0..24 {
            let m = 10 + trial * 8;
            let mut cols = random_basis(&mut rng, m, 2);
            let mut lu = BasisLu {
                force_sparse: true,
                ..BasisLu::default()
            };
            lu.factor(&cols).unwrap();
            check_sparse(&mut lu, m, &mut rng);
            // And through Forrest–Tomlin updates, half of them replacing one of three
            // positions again (appended steps replaced), half keeping the spike of a
            // sparse FTRAN; checked after each.
            let mut done = 0;
            while done < 12 {
                let r = if rng.unif() < 0.5 {
                    rng.below(3)
                } else {
                    rng.below(m)
                };
                let newcol = vec![(rng.below(m), 1.0), (rng.below(m), -0.5)];
                let mut alpha = vec![0.0; m];
                let mut nz = Vec::new();
                for &(i, v) in &newcol {
                    if alpha[i] == 0.0 {
                        nz.push(i);
                    }
                    alpha[i] += v;
                }
                if rng.unif() < 0.5 {
                    lu.keep_spike(&newcol);
                    lu.ftran_sparse(&mut alpha, &mut nz, 0.0);
                } else {
                    lu.ftran(&mut alpha);
                    nz = (0..m).collect();
                }
                if alpha[r].abs() < 0.1 {
                    continue;
                }
                lu.update(r, &alpha, &nz, &newcol);
                assert!(!lu.due(), "m={m}: the determinant check failed");
                cols[r] = newcol;
                done += 1;
                check_sparse(&mut lu, m, &mut rng);
                check_solves(&mut lu, &cols, &mut rng);
            }
            assert!(lu.etas.rlines.nnz() > 0 || m < 20, "m={m}: no row eta");
        }
    }

    #[test]
    fn duplicate_rows_in_a_column_are_summed() {
        // Column 0 is (1 + 2) e_0 + e_1, given with row 0 twice.
        let cols = vec![vec![(0, 1.0), (1, 1.0), (0, 2.0)], vec![(1, 2.0)]];
        let mut lu = BasisLu::default();
        lu.factor(&cols).unwrap();
        let mut z = vec![3.0, 3.0];
        lu.ftran(&mut z);
        // 3 z0 = 3, z0 + 2 z1 = 3.
        assert!(close(&z, &[1.0, 1.0], 1e-14), "{z:?}");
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
        lu.update(1, &alpha, &(0..alpha.len()).collect::<Vec<_>>(), &newcol);
        assert_eq!(lu.updates(), 1);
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

    /// One random eta update of `lu` (a pivot of safe size), mirrored in `cols`.
    /// The new column has 1 to `max_entries` entries.
    fn random_update(lu: &mut BasisLu, cols: &mut Cols, rng: &mut Rng, max_entries: usize) {
        let m = cols.len();
        loop {
            let r = rng.below(m);
            let newcol: Vec<(usize, f64)> = (0..1 + rng.below(max_entries))
                .map(|_| (rng.below(m), 2.0 * rng.unif() - 1.0))
                .collect();
            let mut alpha = vec![0.0; m];
            for &(i, v) in &newcol {
                alpha[i] += v;
            }
            lu.ftran(&mut alpha);
            // The simplex only pivots on entries of a safe size.
            if alpha[r].abs() >= 0.1 {
                lu.update(r, &alpha, &(0..m).collect::<Vec<_>>(), &newcol);
                cols[r] = newcol;
                return;
            }
        }
    }

    #[test]
    fn truncation_returns_to_the_marked_basis_and_refuses_stale_marks() {
        let mut rng = Rng(7);
        for trial in 0..12 {
            let m = 6 + trial * 4;
            let mut cols = random_basis(&mut rng, m, 3);
            let mut lu = BasisLu::default();
            lu.factor(&cols).unwrap();
            let (m0, c0) = (lu.mark(), cols.clone());
            for _ in 0..3 {
                random_update(&mut lu, &mut cols, &mut rng, 3);
            }
            let (m3, c3) = (lu.mark(), cols.clone());
            for _ in 0..4 {
                random_update(&mut lu, &mut cols, &mut rng, 3);
            }
            let m7 = lu.mark();
            // Back to update 3: the solves are those of the basis at the mark.
            assert!(lu.truncate(m3));
            assert_eq!(lu.updates(), 3);
            check_solves(&mut lu, &c3, &mut rng);
            // Grown again to 7 updates along another path: the old mark at 7 names
            // updates this LU no longer holds (restoring it was a real bug).
            cols = c3.clone();
            for _ in 0..4 {
                random_update(&mut lu, &mut cols, &mut rng, 3);
            }
            assert_eq!(lu.updates(), 7);
            assert!(!lu.truncate(m7));
            check_solves(&mut lu, &cols, &mut rng);
            // A clone shares the updates made before it, not those made after.
            let mut twin = lu.clone();
            let mut twin_cols = cols.clone();
            random_update(&mut twin, &mut twin_cols, &mut rng, 3);
            random_update(&mut lu, &mut cols, &mut rng, 3);
            assert!(!lu.truncate(twin.mark()));
            assert!(twin.truncate(m3));
            check_solves(&mut twin, &c3, &mut rng);
            // Back to the factorisation itself, until the next factorisation.
            assert!(lu.truncate(m0));
            assert_eq!(lu.updates(), 0);
            check_solves(&mut lu, &c0, &mut rng);
            lu.factor(&c0).unwrap();
            assert!(!lu.truncate(m0));
        }
    }

    #[test]
    fn replayed_updates_return_to_their_basis() {
        let mut rng = Rng(9);
        for trial in 0..10 {
            let m = 8 + trial * 5;
            let c0 = random_basis(&mut rng, m, 3);
            let mut cols = c0.clone();
            let mut lu = BasisLu::default();
            lu.factor(&cols).unwrap();
            random_update(&mut lu, &mut cols, &mut rng, 3);
            let (base, cb) = (lu.mark(), cols.clone());
            for _ in 0..1 + trial % 4 {
                random_update(&mut lu, &mut cols, &mut rng, 3);
            }
            let (child, cc) = (lu.mark(), cols.clone());
            let suffix = lu.updates_since(base).unwrap();
            // The sibling: back to the base, other pivots.
            assert!(lu.truncate(base));
            cols = cb.clone();
            for _ in 0..3 {
                random_update(&mut lu, &mut cols, &mut rng, 3);
            }
            assert!(!lu.truncate(child));
            assert!(lu.replay(&suffix));
            assert_eq!(lu.mark(), child);
            check_solves(&mut lu, &cc, &mut rng);
            // The child's mark is held again, and so is the base.
            assert!(lu.truncate(base));
            check_solves(&mut lu, &cb, &mut rng);
            // A new factorisation holds neither.
            lu.factor(&c0).unwrap();
            assert!(!lu.replay(&suffix));
            assert!(lu.updates_since(base).is_none());
        }
    }

    #[test]
    fn update_sequences_match_the_oracle_and_a_refactorisation() {
        let mut rng = Rng(42);
        for trial in 0..20 {
            let m = 5 + trial * 3;
            let mut cols = random_basis(&mut rng, m, 4);
            let mut lu = BasisLu::default();
            lu.factor(&cols).unwrap();
            for done in 1..=40 {
                random_update(&mut lu, &mut cols, &mut rng, 4);
                assert_eq!(lu.updates(), done);
                check_solves(&mut lu, &cols, &mut rng);
            }
            let mut fresh = BasisLu::default();
            fresh.factor(&cols).unwrap();
            assert_eq!(fresh.updates(), 0);
            for _ in 0..3 {
                let rhs = random_vec(&mut rng, m, 0.5);
                let (mut a, mut b) = (rhs.clone(), rhs.clone());
                lu.ftran(&mut a);
                fresh.ftran(&mut b);
                assert!(close(&a, &b, 1e-8), "trial {trial}");
                let (mut a, mut b) = (rhs.clone(), rhs);
                lu.btran(&mut a);
                fresh.btran(&mut b);
                assert!(close(&a, &b, 1e-8), "trial {trial}");
            }
        }
    }

    /// Replace the reported positions by unit columns at the reported rows, as the
    /// simplex's repair does (its logicals are −e_row).
    fn repair(cols: &mut Cols, s: &Singular) {
        for (&p, &r) in s.positions.iter().zip(&s.rows) {
            cols[p] = vec![(r, -1.0)];
        }
    }

    #[test]
    fn singular_basis_reports_positions_and_rows() {
        let mut cols = vec![
            vec![(0, 1.0), (1, 1.0)],
            vec![(0, 2.0), (1, 2.0)],
            vec![(2, 1.0)],
        ];
        let mut lu = BasisLu::default();
        let e = lu.factor(&cols).unwrap_err();
        assert_eq!(e.positions.len(), 1);
        assert!(e.positions[0] < 2, "{e:?}");
        assert_eq!(e.rows.len(), 1);
        assert!(e.rows[0] < 2, "{e:?}");
        repair(&mut cols, &e);
        lu.factor(&cols).unwrap();
        // A zero column and an empty row: that position and that row.
        let cols = vec![vec![(0, 1.0)], vec![], vec![(2, 3.0), (0, 1.0)]];
        let e = lu.factor(&cols).unwrap_err();
        assert_eq!(e.positions, vec![1]);
        assert_eq!(e.rows, vec![1]);
        // Numerically zero: 1e-13 is a zero next to the original entries of size 1.
        let cols = vec![vec![(0, 1.0), (1, 1.0)], vec![(0, 1.0), (1, 1.0 + 1e-13)]];
        let e = lu.factor(&cols).unwrap_err();
        assert_eq!(e.positions.len(), 1);
        assert_eq!(e.rows.len(), 1);
    }

    #[test]
    fn random_rank_deficient_bases_are_repaired() {
        let mut rng = Rng(7);
        let mut lu = BasisLu::default();
        for trial in 0..60 {
            let m = 4 + trial % 30;
            let mut cols = random_basis(&mut rng, m, 4);
            // Make `k` columns combinations of two others.
            let k = 1 + trial % 3;
            for _ in 0..k {
                let (t, a, b) = (rng.below(m), rng.below(m), rng.below(m));
                if t == a || t == b {
                    continue;
                }
                let (fa, fb) = (2.0 * rng.unif() - 1.0, 2.0 * rng.unif() - 1.0);
                let mut v: Vec<(usize, f64)> = cols[a].iter().map(|&(i, x)| (i, fa * x)).collect();
                v.extend(cols[b].iter().map(|&(i, x)| (i, fb * x)));
                cols[t] = v;
            }
            let r = rank(&dense(&cols));
            match lu.factor(&cols) {
                Ok(()) => {
                    assert_eq!(r, m, "trial {trial}: factorised a singular basis");
                    check_solves(&mut lu, &cols, &mut rng);
                }
                Err(e) => {
                    assert_eq!(e.positions.len(), e.rows.len(), "trial {trial}");
                    assert_eq!(e.positions.len(), m - r, "trial {trial}: {e:?}");
                    repair(&mut cols, &e);
                    assert_eq!(rank(&dense(&cols)), m, "trial {trial}");
                    lu.factor(&cols)
                        .unwrap_or_else(|e| panic!("trial {trial}: {e:?}"));
                    check_solves(&mut lu, &cols, &mut rng);
                }
            }
        }
    }
}

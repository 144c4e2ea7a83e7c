//! [`BranchingMemory`]: what one solve of a sequence of similar problems (the steps of
//! a receding-horizon loop) hands to the next, keyed by name so that it survives the
//! change of problem (module docs of `bnb.rs`, "Branching memory").
//!
//! * The per-unit pseudo-cost gains of the integer variables (`pseudocost.rs` takes and
//!   gives them).
//! * The optimal basis of the root relaxation: the status of every column and of every
//!   row's logical. The next solve's root LP starts from it instead of the all-logical
//!   basis. A column the previous problem did not have starts nonbasic, a row it did not
//!   have starts with its logical basic; the count of basic columns is then made equal
//!   to the row count (surplus: the new rows' logicals, then structural columns from the
//!   last, leave; shortage: logicals of the first nonbasic rows enter), and a singular
//!   start is repaired by the factorisation (logicals replace the dependent columns). A
//!   wrong match costs pivots, never a wrong answer: any basis is a valid start of the
//!   dual simplex.

use crate::milp::model::MilpProblem;
use crate::milp::simplex::{Basis, ColStatus};
use std::collections::BTreeMap;

/// What earlier solves learned, by variable and row key: see
/// [`crate::milp::BranchAndBound::solve_remembering`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BranchingMemory {
    /// Per-unit (down, up) gains by integer-variable key (NaN: never observed).
    pub(super) gains: BTreeMap<String, [f64; 2]>,
    /// Root basis statuses by column key ([`basis_keys`]).
    basis: BTreeMap<String, ColStatus>,
}

impl BranchingMemory {
    /// Nothing remembered.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of integer variables with remembered gains.
    pub fn len(&self) -> usize {
        self.gains.len()
    }

    /// Whether nothing is remembered.
    pub fn is_empty(&self) -> bool {
        self.gains.is_empty() && self.basis.is_empty()
    }

    /// The remembered per-unit (down, up) gains of the variable with key `key` (NaN for
    /// a direction never observed).
    pub fn get(&self, key: &str) -> Option<[f64; 2]> {
        self.gains.get(key).copied()
    }

    /// Number of columns (structural and logical) with a remembered root basis status.
    pub fn basis_len(&self) -> usize {
        self.basis.len()
    }

    /// Replace the remembered root basis by `b`, whose columns have keys `keys`.
    pub(super) fn remember_basis(&mut self, b: &Basis, keys: &[String]) {
        self.basis.clear();
        for (key, &s) in keys.iter().zip(&b.status) {
            self.basis.insert(key.clone(), s);
        }
    }

    /// A start for the root relaxation of `p` (column keys `keys`, from [`basis_keys`])
    /// from the remembered basis (module docs); `None` when none is remembered.
    pub(super) fn recall_basis(&self, p: &MilpProblem, keys: &[String]) -> Option<Basis> {
        let (n, m) = (p.vars.len(), p.rows.len());
        if self.basis.is_empty() || keys.len() != n + m {
            return None;
        }
        let bounds = |j: usize| {
            if j < n {
                (p.vars[j].lower, p.vars[j].upper)
            } else {
                (p.rows[j - n].lower, p.rows[j - n].upper)
            }
        };
        let nonbasic = |j: usize| {
            let (l, h) = bounds(j);
            if l.is_finite() {
                ColStatus::Lower
            } else if h.is_finite() {
                ColStatus::Upper
            } else {
                ColStatus::Zero
            }
        };
        let mut known = vec![false; n + m];
        let mut status: Vec<ColStatus> = (0..n + m)
            .map(|j| match self.basis.get(&keys[j]) {
                Some(&ColStatus::Basic) => {
                    known[j] = true;
                    ColStatus::Basic
                }
                Some(_) => {
                    known[j] = true;
                    nonbasic(j)
                }
                None if j >= n => ColStatus::Basic,
                None => nonbasic(j),
            })
            .collect();
        let mut basic = status.iter().filter(|&&s| s == ColStatus::Basic).count();
        let surplus = (n..n + m).filter(|&j| !known[j]).chain((0..n).rev());
        for j in surplus {
            if basic <= m {
                break;
            }
            if status[j] == ColStatus::Basic {
                status[j] = nonbasic(j);
                basic -= 1;
            }
        }
        for s in &mut status[n..] {
            if basic >= m {
                break;
            }
            if *s != ColStatus::Basic {
                *s = ColStatus::Basic;
                basic += 1;
            }
        }
        let head: Vec<usize> = (0..n + m)
            .filter(|&j| status[j] == ColStatus::Basic)
            .collect();
        (head.len() == m).then_some(Basis { head, status })
    }
}

/// `name@rank` for each name: the rank counts the earlier occurrences of the same name
/// among `names`, from 1.
fn ranked<'a>(prefix: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    names
        .map(|name| {
            let rank = seen.entry(name).or_insert(0);
            *rank += 1;
            format!("{prefix}{name}@{rank}")
        })
        .collect()
}

/// The memory key of each integer variable of `p` (positions as `ints`): its name and
/// its rank among the integer variables of that name (`"or[6]#0@2"` for the second
/// `or[6]#0`), so that the same encoder gives the same key to the same disjunct at the
/// same absolute step in consecutive MPC problems. A key that names another variable
/// in the next problem costs only a worse ranking, never a wrong answer.
pub(super) fn memory_keys(p: &MilpProblem, ints: &[usize]) -> Vec<String> {
    ranked("", ints.iter().map(|&j| p.vars[j].name.as_str()))
}

/// The basis key of every column of `p`'s relaxation, structural columns first
/// (`"c:x[3][0]@1"`), then the logical of each row (`"r:dyn[3][0]@1"`), ranked as
/// [`memory_keys`] among the columns, respectively rows, of the same name.
pub(super) fn basis_keys(p: &MilpProblem) -> Vec<String> {
    let mut keys = ranked("c:", p.vars.iter().map(|v| v.name.as_str()));
    keys.extend(ranked("r:", p.rows.iter().map(|r| r.name.as_str())));
    keys
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::milp::model::VarKind;
    use ColStatus::{Basic, Lower, Upper, Zero};

    #[test]
    fn memory_keys_rank_repeated_names() {
        let mut p = MilpProblem::new("keys");
        let a = p.add_binary("or[6]#0");
        p.add_continuous("x", 0.0, 1.0);
        let b = p.add_binary("or[6]#0");
        let c = p.add_var("n", VarKind::Integer, 0.0, 3.0);
        let keys = memory_keys(&p, &[a, b, c]);
        assert_eq!(keys, ["or[6]#0@1", "or[6]#0@2", "n@1"]);
        p.add_row("r", vec![(a, 1.0)], 0.0, 1.0);
        p.add_row("r", vec![(b, 1.0)], 0.0, 1.0);
        assert_eq!(
            basis_keys(&p),
            [
                "c:or[6]#0@1",
                "c:x@1",
                "c:or[6]#0@2",
                "c:n@1",
                "r:r@1",
                "r:r@2"
            ]
        );
    }

    /// A problem with the named columns (bounds `[0, 1]`, or free for names starting
    /// with `f`) and rows (`<= 1`, or `>= 0` for names starting with `g`).
    fn problem(cols: &[&str], rows: &[&str]) -> MilpProblem {
        let mut p = MilpProblem::new("basis");
        for c in cols {
            if c.starts_with('f') {
                p.add_continuous(*c, f64::NEG_INFINITY, f64::INFINITY);
            } else {
                p.add_continuous(*c, 0.0, 1.0);
            }
        }
        let all: Vec<(usize, f64)> = (0..cols.len()).map(|j| (j, 1.0)).collect();
        for r in rows {
            if r.starts_with('g') {
                p.add_row(*r, all.clone(), 0.0, f64::INFINITY);
            } else {
                p.add_row(*r, all.clone(), f64::NEG_INFINITY, 1.0);
            }
        }
        p
    }

    fn remembered(p: &MilpProblem, status: Vec<ColStatus>) -> BranchingMemory {
        let head = (0..status.len()).filter(|&j| status[j] == Basic).collect();
        let mut memory = BranchingMemory::new();
        memory.remember_basis(&Basis { head, status }, &basis_keys(p));
        memory
    }

    #[test]
    fn the_same_problem_gets_its_basis_back() {
        let p = problem(&["a", "b", "c"], &["r", "s"]);
        let status = vec![Basic, Upper, Basic, Lower, Lower];
        let memory = remembered(&p, status.clone());
        assert_eq!(memory.basis_len(), 5);
        let b = memory.recall_basis(&p, &basis_keys(&p)).unwrap();
        assert_eq!(b.head, [0, 2]);
        // Nonbasic columns are placed by their bounds (the simplex places them by their
        // reduced costs anyway).
        assert_eq!(b.status, [Basic, Lower, Basic, Upper, Upper]);
    }

    #[test]
    fn new_columns_start_nonbasic_and_new_rows_with_their_logical() {
        // Remembered: a basic, b nonbasic, row r's logical basic.
        let old = problem(&["a", "b"], &["r"]);
        let memory = remembered(&old, vec![Basic, Lower, Lower]);
        // Now: columns f (free, new) and a, rows r (remembered nonbasic) and g (new).
        // Basic: a (remembered) and g's logical (new row), 2 = the row count.
        let p = problem(&["f", "a"], &["r", "g"]);
        let b = memory.recall_basis(&p, &basis_keys(&p)).unwrap();
        assert_eq!(b.head, [1, 3]);
        assert_eq!(b.status, [Zero, Basic, Upper, Basic]);
    }

    #[test]
    fn the_basic_count_is_repaired_both_ways() {
        // Surplus: a, b, c and the logicals of r and s basic (a 5-row problem).
        let old = problem(&["a", "b", "c"], &["r", "s", "t", "u", "v"]);
        let memory = remembered(
            &old,
            vec![Basic, Basic, Basic, Basic, Basic, Lower, Lower, Lower],
        );
        // Two rows, r and g (new): 5 basic (a, b, c, r's and g's logicals). g's logical
        // leaves first, then structural columns from the last (c, b) until 2 remain:
        // a and r's logical.
        let p = problem(&["a", "b", "c"], &["r", "g"]);
        let b = memory.recall_basis(&p, &basis_keys(&p)).unwrap();
        assert_eq!(b.head, [0, 3]);
        assert_eq!(b.status, [Basic, Lower, Lower, Basic, Lower]);
        // Shortage: nothing basic remembered for the columns, the logicals of s and t
        // nonbasic; with rows s, t, w (new) only w's logical is basic, and the first
        // nonbasic logicals (s, then t) enter.
        let old = problem(&["a"], &["s", "t"]);
        let memory = remembered(&old, vec![Basic, Lower, Lower]);
        let p = problem(&["a"], &["s", "t", "w"]);
        let b = memory.recall_basis(&p, &basis_keys(&p)).unwrap();
        // a (basic), w (new row), then s enters: 3.
        assert_eq!(b.head, [0, 1, 3]);
        assert_eq!(b.status, [Basic, Basic, Upper, Basic]);
    }

    #[test]
    fn a_repeated_solve_starts_its_root_at_the_remembered_optimum() {
        use crate::milp::{BnbSettings, BranchAndBound};
        // min -x - y  s.t.  x + 2y <= 4,  3x + y <= 6,  x, y in [0, 10]: the optimum
        // (8/5, 6/5), objective -14/5, is two pivots from the all-logical basis.
        let mut p = MilpProblem::new("lp");
        let x = p.add_continuous("x", 0.0, 10.0);
        let y = p.add_continuous("y", 0.0, 10.0);
        p.add_row("a", vec![(x, 1.0), (y, 2.0)], f64::NEG_INFINITY, 4.0);
        p.add_row("b", vec![(x, 3.0), (y, 1.0)], f64::NEG_INFINITY, 6.0);
        p.objective = vec![(x, -1.0), (y, -1.0)];
        let solver = BranchAndBound::new(BnbSettings {
            presolve_passes: 0,
            ..BnbSettings::default()
        });
        let mut memory = BranchingMemory::new();
        let first = solver.solve_remembering(&p, None, &mut memory).unwrap();
        assert!(first.simplex_iterations >= 2, "{first:?}");
        assert_eq!(memory.basis_len(), 4);
        let again = solver.solve_remembering(&p, None, &mut memory).unwrap();
        assert_eq!(again.simplex_iterations, 0, "{again:?}");
        for sol in [first, again] {
            assert!((sol.objective.unwrap() + 2.8).abs() < 1e-9, "{sol:?}");
        }
    }

    #[test]
    fn nothing_remembered_gives_no_start() {
        let p = problem(&["a"], &["r"]);
        assert_eq!(
            BranchingMemory::new().recall_basis(&p, &basis_keys(&p)),
            None
        );
        assert!(BranchingMemory::new().is_empty());
    }
}

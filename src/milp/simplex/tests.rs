#![allow(clippy::needless_range_loop)]

use super::*;
use crate::milp::conic::{solve_relaxation, LpOutcome, LpTuning};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn unif(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn bounds(p: &MilpProblem) -> (Vec<f64>, Vec<f64>) {
    (
        p.vars.iter().map(|v| v.lower).collect(),
        p.vars.iter().map(|v| v.upper).collect(),
    )
}

#[test]
fn textbook_lp_by_hand() {
    // min -x - y  s.t.  x + 2y <= 4, 3x + y <= 6, x, y >= 0: optimum (8/5, 6/5), -14/5.
    let p = textbook_lp();
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    let (lo, hi) = bounds(&p);
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { x: v, objective } => {
            assert!(
                (v[0] - 1.6).abs() < 1e-8 && (v[1] - 1.2).abs() < 1e-8,
                "{v:?}"
            );
            assert!((objective + 2.8).abs() < 1e-8);
        }
        o => panic!("{o:?}"),
    }
    // Tighten x <= 1: optimum (1, 1.5), -2.5, from the warm basis.
    let hi2 = vec![1.0, f64::INFINITY];
    match s.solve(&lo, &hi2, f64::INFINITY) {
        SimplexOutcome::Optimal { x: v, objective } => {
            assert!(
                (v[0] - 1.0).abs() < 1e-8 && (v[1] - 1.5).abs() < 1e-8,
                "{v:?}"
            );
            assert!((objective + 2.5).abs() < 1e-8);
        }
        o => panic!("{o:?}"),
    }
    // Cutoff at -2.6 with x <= 1: the optimum -2.5 is above it.
    match s.solve(&lo, &hi2, -2.6) {
        SimplexOutcome::Cutoff { bound } => assert!(bound > -2.6),
        SimplexOutcome::Optimal { objective, .. } => assert!((objective + 2.5).abs() < 1e-8),
        o => panic!("{o:?}"),
    }
    // x >= 3 contradicts 3x + y <= 6.
    let lo3 = vec![3.0, 0.0];
    assert_eq!(
        s.solve(&lo3, &hi, f64::INFINITY),
        SimplexOutcome::Infeasible
    );
}

/// A random LP with equality, ranged and one-sided rows over boxed and half-bounded
/// columns. (No binaries: Clarabel's relaxation tightens big-M coefficients of binaries,
/// which changes the LP.)
fn random_lp(rng: &mut ChaCha8Rng) -> MilpProblem {
    let n = 3 + (rng.next_u32() % 10) as usize;
    let m = 2 + (rng.next_u32() % 10) as usize;
    let mut p = MilpProblem::new("r");
    for j in 0..n {
        match rng.next_u32() % 4 {
            0 => p.add_continuous(format!("b{j}"), 0.0, 1.0),
            1 => p.add_continuous(format!("x{j}"), -5.0 * unif(rng), 5.0 * unif(rng)),
            2 => p.add_continuous(format!("x{j}"), 0.0, f64::INFINITY),
            _ => p.add_continuous(format!("x{j}"), -10.0, 10.0),
        };
    }
    let x0: Vec<f64> = p
        .vars
        .iter()
        .map(|v| {
            let h = if v.upper.is_finite() {
                v.upper
            } else {
                v.lower + 3.0
            };
            v.lower + (h - v.lower) * unif(rng)
        })
        .collect();
    for r in 0..m {
        let mut coeffs = Vec::new();
        for j in 0..n {
            if rng.next_u32().is_multiple_of(3) {
                coeffs.push((j, (unif(rng) * 8.0 - 4.0).round() + 0.5 * unif(rng)));
            }
        }
        if coeffs.is_empty() {
            coeffs.push((r % n, 1.0));
        }
        let act: f64 = coeffs.iter().map(|&(j, a)| a * x0[j]).sum();
        // Mostly feasible at x0, sometimes shifted to make the LP infeasible.
        let shift = if rng.next_u32().is_multiple_of(8) {
            6.0
        } else {
            0.0
        };
        match rng.next_u32() % 4 {
            0 => p.add_eq(format!("e{r}"), coeffs, act + shift),
            1 => p.add_row(
                format!("g{r}"),
                coeffs,
                act - 2.0 * unif(rng) + shift,
                act + 1.0,
            ),
            2 => p.add_ge(format!("l{r}"), coeffs, act - unif(rng) + shift),
            _ => p.add_le(format!("u{r}"), coeffs, act + unif(rng) - shift),
        };
    }
    p.objective = (0..n)
        .map(|j| (j, (unif(rng) * 6.0 - 2.0).round()))
        .collect();
    p
}

/// Compare with Clarabel; returns whether the simplex concluded.
fn agree(s: &mut DualSimplex, p: &MilpProblem, lo: &[f64], hi: &[f64], tag: &str) -> bool {
    let ours = s.solve(lo, hi, f64::INFINITY);
    let tuning = LpTuning {
        tol_gap: 1e-10,
        tol_feas: 1e-10,
        max_iter: 400,
        ..LpTuning::default()
    };
    let theirs = solve_relaxation(p, lo, hi, &tuning);
    match (&ours, &theirs) {
        (SimplexOutcome::Failed, _) => return false,
        (SimplexOutcome::Optimal { x, objective }, LpOutcome::Optimal { objective: z, .. }) => {
            if (objective - z).abs() > 1e-6 * (1.0 + z.abs()) {
                eprintln!("{p:#?}\n{lo:?}\n{hi:?}\nours {x:?}");
            }
            assert!(
                (objective - z).abs() <= 1e-6 * (1.0 + z.abs()),
                "{tag}: simplex {objective} vs clarabel {z}"
            );
            assert!(
                p.max_scaled_violation(x) <= 1e-7,
                "{tag}: point violates rows"
            );
            let (rows, bounds, dual) = s.consistency();
            assert!(
                rows < 1e-7 && bounds < 1e-7 && dual < 1e-7,
                "{tag}: residual {rows}, bound violation {bounds}, dual infeasibility {dual}"
            );
            assert!((p.objective_value(x) - objective).abs() < 1e-7);
        }
        (SimplexOutcome::Infeasible, LpOutcome::Infeasible) => {}
        (SimplexOutcome::Unbounded, LpOutcome::Unbounded) => {}
        (SimplexOutcome::Infeasible, LpOutcome::Unbounded) => {
            // Clarabel found an improving ray; feasibility decides.
            let mut f = p.clone();
            f.objective.clear();
            let feas = solve_relaxation(&f, lo, hi, &tuning);
            assert_eq!(feas, LpOutcome::Infeasible, "{tag}: the LP is feasible");
        }
        (SimplexOutcome::Optimal { .. }, LpOutcome::Unbounded) => {
            panic!("{tag}: simplex optimal on an unbounded LP")
        }
        (o, t) => {
            if let SimplexOutcome::Optimal { x, .. } = o {
                eprintln!("violation {}", p.max_scaled_violation(x));
                eprintln!("{p:#?}\n{lo:?}\n{hi:?}");
            }
            panic!("{tag}: simplex {o:?} vs clarabel {t:?}")
        }
    }
    true
}

#[test]
fn random_lps_agree_with_clarabel_cold_and_warm() {
    random_lp_sequences(false, false);
}

/// The same LPs with the hypersparse solves forced on (the dual loop's nonzero lists
/// then hold results of the depth-first reach; natively they start at 400 rows).
#[test]
fn random_lps_agree_with_clarabel_with_hypersparse_solves() {
    random_lp_sequences(true, false);
}

/// The same LPs with the costs perturbed after the first pivot (natively after 1000
/// degenerate ones in a row), so the perturbation, the cost shifts and the clean-up on
/// the real costs run on most of them: the answers must be those of the real LP.
#[test]
fn random_lps_agree_with_clarabel_with_perturbed_costs() {
    random_lp_sequences(false, true);
}

/// A single integrator over 1200 steps, `x_{t+1} = x_t + u_t`, `|u_t| <= 1`, `x_t` in a
/// box, a random linear cost: 1200 rows, so the hypersparse solves run as in a real
/// long-horizon LP. Checked against Clarabel, cold and after bound changes.
#[test]
fn long_horizon_lp_agrees_with_clarabel() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let t_max = 1200;
    let mut p = MilpProblem::new("chain");
    let x: Vec<usize> = (0..=t_max)
        .map(|t| p.add_continuous(format!("x{t}"), -3.0, 3.0))
        .collect();
    let u: Vec<usize> = (0..t_max)
        .map(|t| p.add_continuous(format!("u{t}"), -1.0, 1.0))
        .collect();
    p.add_eq("x0", vec![(x[0], 1.0)], 0.5);
    for t in 0..t_max {
        p.add_eq(
            format!("d{t}"),
            vec![(x[t + 1], 1.0), (x[t], -1.0), (u[t], -1.0)],
            0.0,
        );
    }
    let mut objective = Vec::new();
    for &j in &x {
        objective.push((j, (unif(&mut rng) * 4.0 - 2.0).round()));
    }
    for &j in &u {
        objective.push((j, 0.1 * unif(&mut rng)));
    }
    p.objective = objective;
    assert!(p.rows.len() >= 1000);
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    let (mut lo, mut hi) = bounds(&p);
    assert!(agree(&mut s, &p, &lo, &hi, "chain cold"));
    for step in 0..4 {
        let t = 1 + (rng.next_u32() as usize) % t_max;
        lo[x[t]] = 1.0 + unif(&mut rng);
        hi[x[t]] = lo[x[t]] + 0.5;
        assert!(agree(&mut s, &p, &lo, &hi, &format!("chain step {step}")));
    }
}

fn random_lp_sequences(sparse: bool, perturb_early: bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut solved, mut total, mut perturbed, mut by_updates) = (0, 0, 0, 0);
    for case in 0..300 {
        let p = random_lp(&mut rng);
        let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
        if sparse {
            s.force_sparse_solves();
        }
        if perturb_early {
            s.perturb_after_first_pivot();
        }
        let (mut lo, mut hi) = bounds(&p);
        total += 1;
        solved += agree(&mut s, &p, &lo, &hi, &format!("case {case} cold")) as usize;
        // A branch-and-bound-like sequence of bound changes, warm from the last basis
        // or, as after a backtrack, from an earlier one (the LU then drops the updates
        // made since, or refactorises when it no longer holds them).
        let mut saved = vec![s.warm_start()];
        for step in 0..12 {
            if rng.next_u32().is_multiple_of(2) {
                let k = (rng.next_u32() as usize) % saved.len();
                s.restore(&saved[k]);
            }
            let j = (rng.next_u32() as usize) % p.vars.len();
            let (l, h) = (p.vars[j].lower, p.vars[j].upper);
            if rng.next_u32().is_multiple_of(3) {
                lo[j] = l;
                hi[j] = h;
            } else if l.is_finite() && h.is_finite() {
                let mid = l + (h - l) * unif(&mut rng);
                if rng.next_u32().is_multiple_of(2) {
                    hi[j] = mid.max(lo[j]);
                } else {
                    lo[j] = mid.min(hi[j]);
                }
            } else {
                lo[j] = lo[j].max(0.5);
                hi[j] = hi[j].max(lo[j]);
            }
            total += 1;
            let tag = format!("case {case} step {step}");
            solved += agree(&mut s, &p, &lo, &hi, &tag) as usize;
            saved.push(s.warm_start());
        }
        perturbed += usize::from(s.perturbations > 0);
        by_updates += s.restores_by_updates;
    }
    // Restores of a snapshot whose updates the LU no longer holds reach its basis by
    // eta updates; the oracle above checked every solve after them.
    eprintln!("{by_updates} restores by eta updates");
    assert!(
        by_updates >= 50,
        "only {by_updates} restores by eta updates"
    );
    if perturb_early {
        eprintln!("{perturbed} of 300 LPs perturbed");
        assert!(
            perturbed >= 100,
            "the perturbation ran on {perturbed} LPs only"
        );
    }
    // Failures (artificial bounds left active) go to Clarabel; they must stay rare.
    eprintln!("{solved} of {total} concluded");
    assert!(
        solved * 10 >= total * 9,
        "only {solved} of {total} concluded"
    );
}

#[test]
fn degenerate_assignment_lp() {
    // 4x4 assignment LP: min sum c_ij x_ij, rows and columns sum to 1; the LP optimum is
    // the assignment optimum (totally unimodular), found by enumerating 24 permutations.
    let c = [
        [4.0, 1.0, 3.0, 2.0],
        [2.0, 0.0, 5.0, 3.0],
        [3.0, 2.0, 2.0, 1.0],
        [1.0, 3.0, 4.0, 2.0],
    ];
    let mut p = MilpProblem::new("a");
    for i in 0..4 {
        for j in 0..4 {
            p.add_continuous(format!("x{i}{j}"), 0.0, 1.0);
            p.objective.push((4 * i + j, c[i][j]));
        }
    }
    for i in 0..4 {
        p.add_eq(
            format!("r{i}"),
            (0..4).map(|j| (4 * i + j, 1.0)).collect(),
            1.0,
        );
        p.add_eq(
            format!("c{i}"),
            (0..4).map(|j| (4 * j + i, 1.0)).collect(),
            1.0,
        );
    }
    let mut best = f64::INFINITY;
    let mut perm = [0, 1, 2, 3];
    permutations(&mut perm, 0, &mut |pm| {
        best = best.min((0..4).map(|i| c[i][pm[i]]).sum());
    });
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    let (lo, hi) = bounds(&p);
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { objective, .. } => assert!((objective - best).abs() < 1e-9),
        o => panic!("{o:?}"),
    }
}

fn permutations(a: &mut [usize; 4], k: usize, f: &mut dyn FnMut(&[usize; 4])) {
    if k == 4 {
        f(a);
        return;
    }
    for i in k..4 {
        a.swap(k, i);
        permutations(a, k + 1, f);
        a.swap(k, i);
    }
}

#[test]
fn regression_feasible_lp_not_declared_infeasible() {
    // A random MILP's root relaxation (seed 1003 of tests/milp_bruteforce.rs) that an
    // early bound-flipping ratio test declared infeasible; HiGHS: optimum -55.36538250768662.
    let mut p = MilpProblem::new("rand1003");
    for (name, l, h) in [
        ("b0", 0.0, 1.0),
        ("b1", 0.0, 1.0),
        ("b2", 0.0, 1.0),
        ("c0", -8.0, 9.0),
        ("c1", -4.0, 10.0),
        ("c2", -2.0, 10.0),
    ] {
        p.add_continuous(name, l, h);
    }
    let inf = f64::INFINITY;
    p.add_row("r0", vec![(2, 2.0), (3, 6.0)], -42.54954511500773, inf);
    p.add_row(
        "r1",
        vec![(1, -2.0), (3, 6.0), (4, 6.0), (5, 1.0)],
        -inf,
        -24.24365614336037,
    );
    p.add_row(
        "r2",
        vec![(0, -5.0), (1, -4.0), (4, 1.0), (5, -6.0)],
        -inf,
        -21.438067394572247,
    );
    p.add_row(
        "r3",
        vec![(0, -5.0), (1, 5.0), (2, 6.0), (3, -5.0), (5, -4.0)],
        24.523616243867068,
        32.52361624386707,
    );
    p.add_row("r4", vec![(1, 4.0)], 4.0, inf);
    p.objective = vec![
        (0, -6.731935140653416),
        (1, 8.189917770158065),
        (2, -8.761685010023385),
        (3, 0.20378000835166654),
        (4, 9.446740858134625),
        (5, -2.5292538292451905),
    ];
    p.objective_offset = 3.0;
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    let (lo, hi) = bounds(&p);
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { objective, .. } => {
            assert!((objective + 55.36538250768662).abs() < 1e-7, "{objective}")
        }
        o => panic!("{o:?}"),
    }
}

#[test]
fn problems_without_rows_and_with_free_columns() {
    // No rows: each column sits at the bound its cost asks for.
    let mut p = MilpProblem::new("box");
    p.add_continuous("x", -1.0, 2.0);
    p.add_continuous("y", -3.0, 4.0);
    p.objective = vec![(0, 1.0), (1, -2.0)];
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    let (lo, hi) = bounds(&p);
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { x, objective } => {
            assert_eq!(x, vec![-1.0, 4.0]);
            assert_eq!(objective, -9.0);
        }
        o => panic!("{o:?}"),
    }
    // A free column with a cost and no row to stop it: unbounded (the ray LP finds the
    // direction z -> -inf, the feasibility LP the point z = 0).
    let mut q = MilpProblem::new("free");
    q.add_continuous("z", f64::NEG_INFINITY, f64::INFINITY);
    q.objective = vec![(0, 1.0)];
    let mut s = DualSimplex::new(&q, SimplexSettings::default()).unwrap();
    let (lo, hi) = bounds(&q);
    assert_eq!(s.solve(&lo, &hi, f64::INFINITY), SimplexOutcome::Unbounded);
    // A free column held by rows: z >= 1 and z <= 5, min z.
    q.add_ge("l", vec![(0, 1.0)], 1.0);
    q.add_le("u", vec![(0, 1.0)], 5.0);
    let mut s = DualSimplex::new(&q, SimplexSettings::default()).unwrap();
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { objective, .. } => assert!((objective - 1.0).abs() < 1e-12),
        o => panic!("{o:?}"),
    }
    // Wrong lengths and crossed or NaN bounds are statuses, not panics.
    assert_eq!(
        s.solve(&[0.0, 1.0], &[1.0], f64::INFINITY),
        SimplexOutcome::Failed
    );
    assert_eq!(
        s.solve(&[2.0], &[1.0], f64::INFINITY),
        SimplexOutcome::Infeasible
    );
    assert_eq!(
        s.solve(&[f64::NAN], &[1.0], f64::INFINITY),
        SimplexOutcome::Infeasible
    );
    // Quadratic objectives are not for the simplex.
    q.quadratic = vec![(0, 0, 1.0)];
    assert!(DualSimplex::new(&q, SimplexSettings::default()).is_none());
}

/// `min -x - y  s.t.  x + 2y <= 4, 3x + y <= 6, x, y >= 0` (2 columns, 2 rows).
fn textbook_lp() -> MilpProblem {
    let mut p = MilpProblem::new("t");
    let x = p.add_continuous("x", 0.0, f64::INFINITY);
    let y = p.add_continuous("y", 0.0, f64::INFINITY);
    p.add_le("a", vec![(x, 1.0), (y, 2.0)], 4.0);
    p.add_le("b", vec![(x, 3.0), (y, 1.0)], 6.0);
    p.objective = vec![(x, -1.0), (y, -1.0)];
    p
}

/// The dual simplex of [`textbook_lp`].
fn two_by_two() -> DualSimplex {
    DualSimplex::new(&textbook_lp(), SimplexSettings::default()).unwrap()
}

/// `set_basis` with the slack basis after `edit`.
fn set_edited(edit: impl FnOnce(&mut Basis)) -> DualSimplex {
    let mut s = two_by_two();
    let mut b = s.slack_basis();
    edit(&mut b);
    s.set_basis(&b);
    s
}

#[test]
fn set_basis_accepts_a_consistent_basis() {
    // columns 0, 1 structural, 2, 3 the row logicals: {x, y} basic is a valid basis
    let s = set_edited(|b| {
        b.status.swap(0, 2);
        b.status.swap(1, 3);
        b.head = vec![0, 1];
    });
    assert_eq!(s.basis().head, [0, 1]);
}

#[test]
#[cfg(debug_assertions)]
#[should_panic(expected = "set_basis: basis of the wrong shape")]
fn set_basis_of_the_wrong_shape_is_a_bug_not_ignored() {
    // issue 14: a basis of another LP used to be ignored silently
    set_edited(|b| b.head.push(0));
}

#[test]
#[cfg(debug_assertions)]
#[should_panic(expected = "set_basis: head entry 1 inconsistent")]
fn set_basis_with_a_repeated_column_is_a_bug_not_ignored() {
    set_edited(|b| b.head = vec![2, 2]);
}

#[test]
fn a_pivot_cap_stops_the_solve_and_lifting_it_concludes() {
    // The textbook LP needs two pivots from the all-logical basis (x and y enter, the
    // logicals of both rows leave): a cap of one stops it, a cap of two does not.
    let p = textbook_lp();
    let (lo, hi) = bounds(&p);
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    s.set_pivot_cap(Some(1));
    assert_eq!(s.solve(&lo, &hi, f64::INFINITY), SimplexOutcome::Capped);
    assert_eq!(s.iterations, 1);
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    s.set_pivot_cap(Some(2));
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { objective, .. } => assert!((objective + 2.8).abs() < 1e-8),
        o => panic!("{o:?}"),
    }
    assert_eq!(s.iterations, 2);
    // Lifted, a capped solver goes on from where it stopped to the same optimum.
    let mut s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    s.set_pivot_cap(Some(1));
    assert_eq!(s.solve(&lo, &hi, f64::INFINITY), SimplexOutcome::Capped);
    s.set_pivot_cap(None);
    match s.solve(&lo, &hi, f64::INFINITY) {
        SimplexOutcome::Optimal { x, objective } => {
            assert!(
                (x[0] - 1.6).abs() < 1e-8 && (x[1] - 1.2).abs() < 1e-8,
                "{x:?}"
            );
            assert!((objective + 2.8).abs() < 1e-8);
        }
        o => panic!("{o:?}"),
    }
}

/// After a perturbed run, a solver perturbs its later degenerate runs after
/// [`dual::PERTURB_AGAIN`] pivots on a problem with costs, and keeps
/// [`dual::PERTURB_AFTER`] on one without (every step of which is degenerate).
#[test]
fn perturbing_again_sooner_only_with_costs() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut p = random_lp(&mut rng);
    assert!(p.objective.iter().any(|&(_, c)| c != 0.0));
    let s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    assert_eq!(
        (s.perturb_after, s.perturb_again),
        (dual::PERTURB_AFTER, dual::PERTURB_AGAIN)
    );
    const { assert!(dual::PERTURB_AGAIN < dual::PERTURB_AFTER) };
    p.objective.clear();
    let s = DualSimplex::new(&p, SimplexSettings::default()).unwrap();
    assert_eq!(
        (s.perturb_after, s.perturb_again),
        (dual::PERTURB_AFTER, dual::PERTURB_AFTER)
    );
}

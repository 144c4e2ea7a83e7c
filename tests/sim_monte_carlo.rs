//! Monte Carlo: ordering, determinism, thread-count independence, cancellation, and the
//! aggregation of hand-made runs.
use riskstl::mpc::ControllerKind;
use riskstl::scenario::preset;
use riskstl::sim::{
    aggregate, run_closed_loop, run_monte_carlo, wilson, ClosedLoopProblem, MonteCarlo, RunResult,
    SimError, MAX_RUNS,
};

/// The paper's problem with a small node limit: these tests check bookkeeping, not plan
/// quality, and must stay fast.
fn paper() -> ClosedLoopProblem {
    let mut s = preset("paper").expect("preset");
    s.solver.node_limit = 8;
    s.prepare().expect("valid").problem
}

fn states(rs: &[RunResult]) -> Vec<Vec<Vec<f64>>> {
    rs.iter().map(|r| r.states.clone()).collect()
}

#[test]
fn runs_come_back_in_index_order_and_reproduce() {
    let p = paper();
    let a = run_monte_carlo(&p, ControllerKind::Nominal, 2..5, &mut |_| true).expect("runs");
    assert_eq!(a.iter().map(|r| r.run).collect::<Vec<_>>(), [2, 3, 4]);
    let b = run_monte_carlo(&p, ControllerKind::Nominal, 4..5, &mut |_| true).expect("runs");
    assert_eq!(a[2].states, b[0].states);
}

#[cfg(feature = "parallel")]
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let p = paper();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| run_monte_carlo(&p, ControllerKind::Tightened, 0..4, &mut |_| true))
            .expect("runs")
    };
    assert_eq!(states(&run(1)), states(&run(2)));
}

#[test]
fn progress_can_cancel_between_runs() {
    let p = paper();
    let mut calls = 0;
    let r = run_monte_carlo(&p, ControllerKind::Nominal, 0..50, &mut |_| {
        calls += 1;
        false
    });
    match r {
        Err(SimError::Cancelled { completed }) => assert!((1..50).contains(&completed)),
        other => panic!("expected cancellation, got {other:?}"),
    }
    assert_eq!(calls, 1);
}

#[test]
fn aggregate_counts_hand_made_runs() {
    let p = paper();
    let template = run_monte_carlo(&p, ControllerKind::Nominal, 0..1, &mut |_| true)
        .expect("one run")
        .remove(0);
    let g = p
        .checks
        .iter()
        .position(|c| c.name == "avoid1")
        .expect("avoid1");
    let units = p.checks[g].units.len();
    // 4 runs: run 0 violates avoid1 at unit 3 and 5, run 1 at unit 3, others nothing
    let mut runs = Vec::new();
    for i in 0..4 {
        let mut r = template.clone();
        r.run = i;
        r.satisfied = i >= 1;
        for v in r.violations.iter_mut() {
            v.iter_mut().for_each(|b| *b = false);
        }
        if i == 0 {
            r.violations[g][3] = true;
            r.violations[g][5] = true;
        }
        if i == 1 {
            r.violations[g][3] = true;
        }
        r.fallbacks = if i == 2 { 2 } else { 0 };
        runs.push(r);
    }
    let rep = aggregate(&p, ControllerKind::Nominal, &runs).expect("valid runs");
    assert_eq!((rep.runs, rep.satisfied), (4, 3));
    assert_eq!(rep.satisfied_ci, wilson(3, 4));
    assert_eq!((rep.fallbacks, rep.runs_with_fallback), (2, 1));
    let v = &rep.violation_rate["avoid1"];
    // worst unit: 2 of 4 runs at unit 3 (step 3 of G[0,3])
    assert_eq!((v.rate, v.step, v.checks), (0.5, 3, units));
    assert_eq!(v.ci, wilson(2, 4));
    assert!((v.mean_rate - 3.0 / (4.0 * units as f64)).abs() < 1e-15);
    assert!(!v.within_delta);
    assert_eq!(rep.violation_rate["avoid2"].rate, 0.0);
    // no runs: zero counts, the uninformative interval
    let none = aggregate(&p, ControllerKind::Tightened, &[]).expect("no runs");
    assert_eq!((none.runs, none.satisfied_ci), (0, [0.0, 1.0]));
}

#[test]
fn aggregate_rejects_runs_that_do_not_belong() {
    let p = paper();
    let run = run_monte_carlo(&p, ControllerKind::Nominal, 0..1, &mut |_| true)
        .expect("one run")
        .remove(0);
    let invalid = |runs: &[RunResult], kind| match aggregate(&p, kind, runs) {
        Err(SimError::InvalidRun { position, reason }) => (position, reason),
        other => panic!("expected an invalid run, got {other:?}"),
    };
    // a nominal run given as tightened
    let (pos, why) = invalid(std::slice::from_ref(&run), ControllerKind::Tightened);
    assert_eq!(pos, 0);
    assert!(why.contains("nominal"), "{why}");
    // the same run twice
    let (pos, why) = invalid(&[run.clone(), run.clone()], ControllerKind::Nominal);
    assert_eq!(pos, 1);
    assert!(why.contains("twice"), "{why}");
    // a missing step record, a missing violation flag, an unknown definition
    let mut short = run.clone();
    short.steps.pop();
    assert!(invalid(&[short], ControllerKind::Nominal)
        .1
        .contains("step records"));
    let mut flags = run.clone();
    flags.violations[0].pop();
    assert!(invalid(&[flags], ControllerKind::Nominal)
        .1
        .contains("violation flags"));
    let mut groups = run.clone();
    groups.violations.push(vec![true]);
    assert!(invalid(&[groups], ControllerKind::Nominal)
        .1
        .contains("violation flags"));
    let mut names = run.clone();
    names.subformulas.insert("bogus".into(), true);
    assert!(invalid(&[names], ControllerKind::Nominal)
        .1
        .contains("definitions"));
    let mut renamed = run;
    let (k, v) = renamed
        .subformulas
        .pop_first()
        .expect("paper reports definitions");
    renamed.subformulas.insert(format!("{k}x"), v);
    assert!(invalid(&[renamed], ControllerKind::Nominal)
        .1
        .contains("definitions"));
}

#[test]
fn batches_larger_than_the_limit_are_refused_up_front() {
    let p = paper();
    let mut calls = 0;
    let r = run_monte_carlo(&p, ControllerKind::Nominal, 0..usize::MAX, &mut |_| {
        calls += 1;
        true
    });
    assert!(
        matches!(
            r,
            Err(SimError::TooManyRuns {
                limit: MAX_RUNS,
                ..
            })
        ),
        "{r:?}"
    );
    assert_eq!(calls, 0);
}

#[test]
fn a_runner_solves_the_first_step_once_and_the_runs_equal_single_runs() {
    let p = paper();
    let mc = MonteCarlo::new(p.clone());
    let batch = mc
        .runs(ControllerKind::Tightened, 0..3, &mut |_| true)
        .expect("runs");
    // run 0 computed step 0; the later runs, and later calls, reuse it
    let reused: Vec<bool> = batch.iter().map(|r| r.steps[0].reused).collect();
    assert_eq!(reused, [false, true, true]);
    assert!(mc.run(ControllerKind::Tightened, 7).expect("run").steps[0].reused);
    // the other controller type has its own first step
    assert!(!mc.run(ControllerKind::Nominal, 0).expect("run").steps[0].reused);
    // a single run solves step 0 itself and gets the same numbers
    for r in &batch {
        let single = run_closed_loop(&p, ControllerKind::Tightened, r.run).expect("run");
        assert!(!single.steps[0].reused);
        assert_eq!(single.states, r.states);
        assert_eq!(single.steps[0].input, r.steps[0].input);
        assert_eq!(single.steps[0].nodes, r.steps[0].nodes);
    }
}

//! Monte Carlo: ordering, determinism, thread-count independence, cancellation, and the
//! aggregation of hand-made runs.
use riskstl::mpc::ControllerKind;
use riskstl::scenario::{preset, Prepared};
use riskstl::sim::{aggregate, run_monte_carlo, wilson, RunResult, SimError};

fn paper() -> Prepared {
    preset("paper").expect("preset").prepare().expect("valid")
}

fn states(rs: &[RunResult]) -> Vec<Vec<Vec<f64>>> {
    rs.iter().map(|r| r.states.clone()).collect()
}

#[test]
#[ignore = "PENDING-ENCODER: needs milestone encode"]
fn runs_come_back_in_index_order_and_reproduce() {
    let p = paper();
    let a = run_monte_carlo(&p, ControllerKind::Nominal, 2..5, &mut |_| true).expect("runs");
    assert_eq!(a.iter().map(|r| r.run).collect::<Vec<_>>(), [2, 3, 4]);
    let b = run_monte_carlo(&p, ControllerKind::Nominal, 4..5, &mut |_| true).expect("runs");
    assert_eq!(a[2].states, b[0].states);
}

#[cfg(feature = "parallel")]
#[test]
#[ignore = "PENDING-ENCODER: needs milestone encode"]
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
#[ignore = "PENDING-ENCODER: needs milestone encode"]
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
#[ignore = "PENDING-ENCODER: needs milestone encode"]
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
    let rep = aggregate(&p, ControllerKind::Nominal, &runs);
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
    // runs of the other kind are ignored
    let other = aggregate(&p, ControllerKind::Tightened, &runs);
    assert_eq!(other.runs, 0);
}

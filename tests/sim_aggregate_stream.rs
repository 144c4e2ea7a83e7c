//! Aggregation as you go (issue 12 item 4): the streaming [`Aggregator`] and
//! [`MonteCarlo::experiment_streaming`] give the same reports as a list-based computation
//! written out here independently (the aggregation as it was before streaming), and a
//! one-step scenario with many runs keeps only a bounded sample.
use riskstl::mpc::ControllerKind;
use riskstl::scenario::{preset, Scenario};
use riskstl::sim::{
    aggregate, wilson, Aggregator, ClosedLoopProblem, MonteCarlo, MonteCarloReport, RunResult,
    RunsJson, Summary, ViolationStat, FIGURE_RUNS,
};
use std::collections::BTreeMap;

/// The aggregation of a full list of runs, computed directly (the pre-streaming code).
fn reference(p: &ClosedLoopProblem, kind: ControllerKind, runs: &[RunResult]) -> MonteCarloReport {
    let n = runs.len();
    let satisfied = runs.iter().filter(|r| r.satisfied).count();
    let mut subformulas = BTreeMap::new();
    let mut subformulas_ci = BTreeMap::new();
    for def in &p.subformulas {
        let k = runs.iter().filter(|r| r.subformulas[&def.name]).count();
        subformulas.insert(def.name.clone(), k);
        subformulas_ci.insert(def.name.clone(), wilson(k, n));
    }
    let mut violation_rate = BTreeMap::new();
    for (g, check) in p.checks.iter().enumerate() {
        let units = check.units.len();
        let counts: Vec<usize> = (0..units)
            .map(|j| runs.iter().filter(|r| r.violations[g][j]).count())
            .collect();
        // the first unit with the largest count
        let mut worst = 0;
        for j in 0..units {
            if counts[j] > counts[worst] {
                worst = j;
            }
        }
        let k = counts.get(worst).copied().unwrap_or(0);
        let rate = k as f64 / n as f64;
        let total: usize = counts.iter().sum();
        violation_rate.insert(
            check.name.clone(),
            ViolationStat {
                delta: check.delta,
                kind: check.kind,
                rate,
                ci: wilson(k, n),
                step: check.units.get(worst).map(|u| u.1).unwrap_or(0),
                mean_rate: total as f64 / (n * units) as f64,
                checks: units,
                within_delta: rate <= check.delta,
            },
        );
    }
    // step 0 counted once, from the first run
    let solves: Vec<_> = runs
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.steps.iter().filter(move |s| s.t != 0 || i == 0))
        .filter(|s| s.status.is_some())
        .collect();
    MonteCarloReport {
        controller: kind,
        runs: n,
        satisfied,
        satisfied_ci: wilson(satisfied, n),
        subformulas,
        subformulas_ci,
        violation_rate,
        fallbacks: runs.iter().map(|r| r.fallbacks).sum(),
        runs_with_fallback: runs.iter().filter(|r| r.fallbacks > 0).count(),
        fallback_kinds: {
            let mut kinds = std::collections::BTreeMap::new();
            for s in runs.iter().flat_map(|r| &r.steps) {
                if let Some(f) = s.fallback {
                    let name = serde_json::to_value(f).expect("a kind serialises");
                    let name = name.as_str().expect("a string").to_string();
                    *kinds.entry(name).or_insert(0) += 1;
                }
            }
            kinds
        },
        solve_ms: Summary::of(&solves.iter().map(|s| s.solve_ms).collect::<Vec<_>>()),
        nodes: Summary::of(&solves.iter().map(|s| s.nodes as f64).collect::<Vec<_>>()),
        robustness: Summary::of(&runs.iter().map(|r| r.robustness).collect::<Vec<_>>()),
    }
}

fn small(name: &str, node_limit: usize) -> ClosedLoopProblem {
    let mut s = preset(name).expect("preset");
    s.solver.node_limit = node_limit;
    s.prepare().expect("valid").problem
}

/// reach-avoid with the formula cut to one control step: the first step is shared, so
/// a run is a plant step and an evaluation.
fn one_step() -> ClosedLoopProblem {
    let mut s: Scenario = preset("reach-avoid").expect("preset");
    s.formula = "let avoid [delta = 0.05] = x <= 1 | x >= 2 | y <= 1 | y >= 2;\nG[0,0.2] avoid\n"
        .to_string();
    s.risk_bounds = Default::default();
    s.prepare().expect("valid").problem
}

/// Two reports equal apart from solve times (wall times differ between two computations
/// of the same runs).
fn same_but_timing(mut a: MonteCarloReport, b: &MonteCarloReport) {
    a.solve_ms = b.solve_ms.clone();
    assert_eq!(&a, b);
}

#[test]
fn streaming_reports_equal_the_list_aggregation() {
    for (name, limit, runs) in [("reach-avoid", 20, 9), ("paper", 8, 5)] {
        let p = small(name, limit);
        let mc = MonteCarlo::new(p.clone());
        let mut seen: Vec<RunResult> = Vec::new();
        let keep = 2;
        let streamed = mc
            .experiment_streaming(
                0..runs,
                keep,
                &mut |r| {
                    seen.push(r.clone());
                    Ok(())
                },
                &mut |_| true,
            )
            .expect("runs");
        let (nominal, tightened): (Vec<RunResult>, Vec<RunResult>) = seen
            .iter()
            .cloned()
            .partition(|r| r.controller == ControllerKind::Nominal);
        // the sink saw every run once, nominal first, in index order
        let order: Vec<_> = seen.iter().map(|r| (r.controller, r.run)).collect();
        let expected: Vec<_> = [ControllerKind::Nominal, ControllerKind::Tightened]
            .into_iter()
            .flat_map(|k| (0..runs).map(move |i| (k, i)))
            .collect();
        assert_eq!(order, expected);
        for (kind, list, report) in [
            (ControllerKind::Nominal, &nominal, &streamed.nominal),
            (ControllerKind::Tightened, &tightened, &streamed.tightened),
        ] {
            let want = reference(&p, kind, list);
            assert_eq!(report, &want, "{name} {kind:?}: streaming");
            assert_eq!(
                aggregate(&p, kind, list).expect("valid"),
                want,
                "{name}: aggregate"
            );
            // step 0 counted once: 1 + the solves of later steps
            let later: usize = list
                .iter()
                .map(|r| {
                    r.steps
                        .iter()
                        .filter(|s| s.t > 0 && s.status.is_some())
                        .count()
                })
                .sum();
            assert_eq!(want.nodes.count, later + 1);
        }
        // the kept sample is the first `keep` runs
        assert_eq!(streamed.nominal_runs, nominal[..keep]);
        assert_eq!(streamed.tightened_runs, tightened[..keep]);
        // and a fresh run of the whole list gives the same reports, timings aside
        let full = MonteCarlo::new(p.clone())
            .experiment(runs, &mut |_| true)
            .expect("runs");
        same_but_timing(full.nominal, &streamed.nominal);
        same_but_timing(full.tightened, &streamed.tightened);
    }
}

#[test]
fn aggregator_folds_in_any_split() {
    // Folding a range in two halves through two runners (as two shards do, each solving
    // step 0 itself) gives the report of one pass, timings aside.
    let p = small("reach-avoid", 20);
    let one = MonteCarlo::new(p.clone());
    let all = one
        .runs(ControllerKind::Tightened, 0..8, &mut |_| true)
        .expect("runs");
    let mut split = Aggregator::new(&p, ControllerKind::Tightened);
    for range in [0..3, 3..8] {
        let shard = MonteCarlo::new(p.clone());
        let runs = shard
            .runs(ControllerKind::Tightened, range, &mut |_| true)
            .expect("runs");
        runs.iter().for_each(|r| split.push_run(&p, r));
    }
    same_but_timing(
        split.report(),
        &reference(&p, ControllerKind::Tightened, &all),
    );
}

#[test]
fn one_step_scenario_with_many_runs_keeps_a_bounded_sample() {
    let p = one_step();
    assert_eq!(p.mpc.steps, 1);
    let mc = MonteCarlo::new(p.clone());
    let runs = 3 * FIGURE_RUNS + 17;
    let mut out = RunsJson::new(Vec::new());
    let mut nominal = Vec::new();
    let mut tightened = Vec::new();
    let streamed = mc
        .experiment_streaming(
            0..runs,
            FIGURE_RUNS,
            &mut |r| {
                match r.controller {
                    ControllerKind::Nominal => nominal.push(r.clone()),
                    ControllerKind::Tightened => tightened.push(r.clone()),
                }
                out.push(r)
                    .map_err(|e| riskstl::sim::SimError::Output(e.to_string()))
            },
            &mut |_| true,
        )
        .expect("runs");
    assert_eq!((nominal.len(), tightened.len()), (runs, runs));
    assert_eq!(streamed.nominal_runs.len(), FIGURE_RUNS);
    assert_eq!(streamed.tightened_runs.len(), FIGURE_RUNS);
    assert_eq!(
        (streamed.nominal.runs, streamed.tightened.runs),
        (runs, runs)
    );
    // one solve in all per controller type: the shared first step
    assert_eq!(streamed.nominal.nodes.count, 1);
    assert_eq!(
        streamed.nominal,
        reference(&p, ControllerKind::Nominal, &nominal)
    );
    assert_eq!(
        streamed.tightened,
        reference(&p, ControllerKind::Tightened, &tightened)
    );
    // runs.json holds every run
    let json: serde_json::Value = serde_json::from_slice(&out.finish().expect("ok")).expect("json");
    let want = serde_json::json!({"nominal": nominal, "tightened": tightened});
    assert_eq!(json, want);
}

#[test]
fn runs_json_rejects_a_nominal_run_after_tightened_ones() {
    let p = one_step();
    let mc = MonteCarlo::new(p);
    let mut out = RunsJson::new(Vec::new());
    out.push(&mc.run(ControllerKind::Tightened, 0).expect("run"))
        .expect("ok");
    let e = out
        .push(&mc.run(ControllerKind::Nominal, 1).expect("run"))
        .expect_err("out of order");
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    // an empty document is still well formed
    let empty = RunsJson::new(Vec::new()).finish().expect("ok");
    assert_eq!(empty, br#"{"nominal":[],"tightened":[]}"#);
}

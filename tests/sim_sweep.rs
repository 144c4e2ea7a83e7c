//! The δ sweep (`sim::sweep`): the closed-loop cost by hand, common random numbers (the
//! point at the scenario's own δ is the experiment's tightened controller), and errors.
use riskstl::scenario::Scenario;
use riskstl::sim::{
    closed_loop_cost, run_experiment, run_sweep, run_sweep_streaming, ControllerKind, RunResult,
    SweepAccumulator,
};

fn corridor() -> Scenario {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenario.json"
    ))
    .expect("examples/scenario.json");
    Scenario::from_json(&text).expect("valid")
}

#[test]
fn closed_loop_cost_by_hand() {
    // inputs (1, -2) and (0.5, 0); final state (2, -1); goal (1.75, 0) with weight 2:
    // 1 * (3 + 0.5) + 2 * (0.25 + 1) = 6
    let run: RunResult = serde_json::from_value(serde_json::json!({
        "run": 0, "seed": 1, "controller": "nominal", "satisfied": true, "robustness": 0.0,
        "subformulas": {}, "violations": [], "fallbacks": 0,
        "steps": [
            {"t": 0, "status": null, "solve_ms": 0.0, "nodes": 0, "warm_start": false, "input": [1.0, -2.0]},
            {"t": 1, "status": null, "solve_ms": 0.0, "nodes": 0, "warm_start": false, "input": [0.5, 0.0]}
        ],
        "states": [[0.0, 0.0], [1.0, 1.0], [2.0, -1.0]],
        "fine_states": []
    }))
    .expect("a run");
    let cost: riskstl::milp::encode::StlCost = serde_json::from_value(serde_json::json!({
        "input_l1": 1.0, "input_quadratic": 0.0,
        "goals": [{"variables": [0, 1], "point": [1.75, 0.0], "weight": 2.0, "step": null}]
    }))
    .expect("a cost");
    assert!((closed_loop_cost(&cost, &run) - 6.0).abs() < 1e-12);
}

#[test]
fn sweep_point_at_the_scenario_delta_is_the_experiment() {
    let mut s = corridor();
    s.solver.node_limit = 40;
    let runs = 3;
    let p = s.prepare().expect("valid");
    let deltas = [0.05, 0.3];
    let mut problem_of = |d: f64| {
        let mut t = s.clone();
        t.risk_bounds.definitions.insert("avoid".into(), d);
        Ok(t.prepare().expect("valid").problem)
    };
    let mut seen = Vec::new();
    let sweep = run_sweep(
        &p.problem,
        "avoid",
        &deltas,
        runs,
        &mut problem_of,
        &mut |done, total| {
            assert_eq!(total, runs * 3);
            seen.push(done);
            true
        },
    )
    .expect("sweep");
    // progress after every batch of runs: at least once per point, ending at the total
    assert!(
        seen.len() >= 3 && seen.windows(2).all(|w| w[0] < w[1]),
        "{seen:?}"
    );
    assert_eq!(seen.last(), Some(&(runs * 3)));
    assert_eq!(sweep.nominal.delta, None);
    assert_eq!(
        sweep.points.iter().map(|q| q.delta).collect::<Vec<_>>(),
        [Some(0.05), Some(0.3)]
    );
    // examples/scenario.json has avoid's δ = 0.05: the first point is its experiment
    let exp = run_experiment(&p.problem, runs, &mut |_| true).expect("experiment");
    let at = &sweep.points[0];
    assert_eq!(at.satisfied, exp.tightened.satisfied);
    assert_eq!(
        at.violation_rate,
        exp.tightened.violation_rate["avoid"].rate
    );
    assert_eq!(at.fallbacks, exp.tightened.fallbacks);
    assert_eq!(sweep.nominal.satisfied, exp.nominal.satisfied);
    let mean: f64 = exp
        .tightened_runs
        .iter()
        .map(|r| closed_loop_cost(&p.problem.mpc.cost, r))
        .sum::<f64>()
        / runs as f64;
    assert_eq!(at.mean_cost, mean);
    for q in sweep.points.iter().chain([&sweep.nominal]) {
        assert_eq!(q.runs, runs);
        assert_eq!(q.violation_rate, q.violations as f64 / runs as f64);
        assert!(q.violation_ci[0] <= q.violation_rate && q.violation_rate <= q.violation_ci[1]);
    }
    assert_eq!(exp.tightened_runs[0].controller, ControllerKind::Tightened);
}

#[test]
fn unknown_definition_names_the_risk_bounded_ones() {
    let p = corridor().prepare().expect("valid");
    let e = run_sweep(
        &p.problem,
        "nope",
        &[0.1],
        1,
        &mut |_| unreachable!(),
        &mut |_, _| true,
    )
    .expect_err("unknown");
    let msg = e.to_string();
    assert!(
        msg.contains("'nope'") && msg.contains("avoid") && msg.contains("goal"),
        "{msg}"
    );
}

#[test]
fn a_sweep_split_into_run_ranges_folds_back_to_one_pass() {
    // the shard property at library level: runs 0..2 and 2..5 of every point, handed out
    // by run_sweep_streaming and folded into one accumulator per point, give run_sweep's
    // points for runs 0..5
    let mut s = corridor();
    s.solver.node_limit = 40;
    let p = s.prepare().expect("valid").problem;
    let deltas = [0.05, 0.3];
    let mut problems = Vec::new();
    for &d in &deltas {
        let mut t = s.clone();
        t.risk_bounds.definitions.insert("avoid".into(), d);
        problems.push(t.prepare().expect("valid").problem);
    }
    let problem_of = || {
        let mut next = problems.clone().into_iter();
        move |_: f64| Ok(next.next().expect("a problem per δ"))
    };
    let whole =
        run_sweep(&p, "avoid", &deltas, 5, &mut problem_of(), &mut |_, _| true).expect("sweep");
    let mut points: Vec<SweepAccumulator> = std::iter::once(&p)
        .chain(&problems)
        .zip([None, Some(0.05), Some(0.3)])
        .map(|(q, d)| SweepAccumulator::new(q, "avoid", d).expect("sweepable"))
        .collect();
    let mut seen = Vec::new();
    for range in [0..2, 2..5] {
        let part = run_sweep_streaming(
            &p,
            "avoid",
            &deltas,
            range,
            &mut problem_of(),
            &mut |point, r| {
                seen.push((point, r.run));
                points[point].push(r);
                Ok(())
            },
            &mut |_, _| true,
        )
        .expect("part");
        assert_eq!(part.runs, if seen.len() == 6 { 2 } else { 3 });
    }
    // each part hands out its runs point by point, in index order
    let want: Vec<(usize, usize)> = [0..2, 2..5]
        .into_iter()
        .flat_map(|r| (0..3).flat_map(move |q| r.clone().map(move |i| (q, i))))
        .collect();
    assert_eq!(seen, want);
    assert_eq!(points[0].point(), whole.nominal);
    assert_eq!(points[1].point(), whole.points[0]);
    assert_eq!(points[2].point(), whole.points[1]);
}

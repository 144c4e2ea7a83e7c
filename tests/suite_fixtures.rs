//! The STL planning benchmark suite (`benches/stl-suite/problems.rs`): the fixtures in
//! `tests/fixtures/scenarios/suite/` are exactly the generator's output, every instance
//! is a valid scenario of horizon T, and the specifications accept and reject
//! trajectories worked out by hand from the geometry of stlpy's benchmarks.

#[allow(dead_code)]
#[path = "../benches/stl-suite/problems.rs"]
mod problems;

use problems::{Cost, Family, Instance, Set};
use riskstl::scenario::{Prepared, Scenario};
use riskstl::stl::{satisfied, Trace};
use std::path::Path;

fn prepare(i: &Instance) -> Prepared {
    Scenario::from_json(&i.scenario_json())
        .and_then(|s| s.prepare())
        .unwrap_or_else(|e| panic!("{}: {e}", i.name()))
}

#[test]
fn fixtures_are_the_generators_output() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenarios/suite");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .expect("fixture dir")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .collect();
    on_disk.sort();
    let fixtures = Set::Fixtures.instances();
    let mut expected: Vec<String> = fixtures
        .iter()
        .map(|i| format!("{}.json", i.name()))
        .collect();
    expected.sort();
    let regenerate = "regenerate with `cargo bench --bench stl-suite -- fixtures`";
    assert_eq!(on_disk, expected, "{regenerate}");
    for i in &fixtures {
        let text = std::fs::read_to_string(dir.join(format!("{}.json", i.name()))).expect("read");
        assert!(
            text == i.scenario_json(),
            "{} differs: {regenerate}",
            i.name()
        );
    }
    // at least one per family, T within 10..=20, both costs
    for f in problems::FAMILIES {
        for c in [Cost::Feasibility, Cost::InputL1] {
            assert!(fixtures
                .iter()
                .any(|i| i.family == f && i.cost == c && (10..=20).contains(&i.t)));
        }
    }
}

#[test]
fn every_instance_is_a_deterministic_double_integrator_of_horizon_t() {
    for set in [Set::Full, Set::Fixtures] {
        for i in set.instances() {
            let p = prepare(&i);
            assert_eq!(p.problem.mpc.steps, i.t, "{}", i.name());
            assert_eq!(p.problem.system.variables(), ["x", "y", "vx", "vy"]);
            assert!(p.problem.disturbance.is_none() && p.problem.ratio == 1);
            // p+ = p + v, v+ = v + u, from rest
            let x = nalgebra::DVector::from_vec(vec![1.0, 2.0, 0.5, -0.25]);
            let u = nalgebra::DVector::from_vec(vec![0.5, -0.5]);
            let w = nalgebra::DVector::zeros(4);
            let next = p.problem.system.try_step(0, &x, &u, &w).unwrap();
            assert_eq!(next.as_slice(), [1.5, 1.75, 1.0, -0.75]);
            assert_eq!(p.problem.x0[2..], [0.0, 0.0]);
            let weight = if i.cost == Cost::InputL1 { 1.0 } else { 0.0 };
            assert_eq!(p.problem.mpc.cost.input_l1, weight, "{}", i.name());
        }
    }
}

/// A trace of `n` samples, position `at(k)` at step `k`, velocity 0.
fn trace(n: usize, at: impl Fn(usize) -> (f64, f64)) -> Trace {
    let data = (0..n)
        .flat_map(|k| {
            let (x, y) = at(k);
            [x, y, 0.0, 0.0]
        })
        .collect();
    Trace::new(["x", "y", "vx", "vy"].map(String::from).to_vec(), data).expect("finite rows")
}

fn sat(i: Instance, at: impl Fn(usize) -> (f64, f64)) -> bool {
    let p = prepare(&i);
    satisfied(&p.problem.mpc.formula, &trace(i.t + 1, at), 0).expect("long enough")
}

#[test]
fn reach_avoid_and_narrow_passage_mean_what_stlpy_means() {
    let ra = Instance::new(Family::ReachAvoid, 10, Cost::Feasibility);
    // wait at the start, be in the goal [7,8]x[8,9] at the last step
    assert!(sat(ra, |k| if k == 10 { (7.5, 8.5) } else { (1.0, 2.0) }));
    // never in the goal
    assert!(!sat(ra, |_| (1.0, 2.0)));
    // one step inside the obstacle [3,5]x[4,6]
    assert!(!sat(ra, |k| match k {
        5 => (4.0, 5.0),
        10 => (7.5, 8.5),
        _ => (1.0, 2.0),
    }));
    let np = Instance::new(Family::NarrowPassage, 10, Cost::Feasibility);
    // the second goal [9.5,10.5]x[1.5,2.5] will do; the gap y in (3.5,3.8) at x = 6 is free
    assert!(sat(np, |k| match k {
        5 => (6.0, 3.65),
        10 => (9.7, 2.0),
        _ => (3.0, 3.6),
    }));
    // y = 3.4 at x = 6 is inside the obstacle [4.6,8]x[0.5,3.5]
    assert!(!sat(np, |k| match k {
        5 => (6.0, 3.4),
        10 => (9.7, 2.0),
        _ => (3.0, 3.6),
    }));
}

#[test]
fn either_or_dwells_six_samples_in_one_target() {
    let eo = Instance::new(Family::EitherOr, 16, Cost::Feasibility);
    let path = |first: usize, last: usize, goal: usize| {
        move |k: usize| match k {
            k if k == goal => (7.5, 8.5),                   // goal [7,8]x[8,9]
            k if (first..=last).contains(&k) => (7.5, 5.0), // target [7,8]x[4.5,5.5]
            _ => (2.0, 2.0),
        }
    };
    assert!(sat(eo, path(3, 8, 16)));
    // G[0,5] holds on samples t..t+5: five samples are not enough
    assert!(!sat(eo, path(3, 7, 16)));
    // the dwell may start as late as T - 5 = 11 (the goal visited before it)
    assert!(sat(eo, path(11, 16, 1)));
    assert!(!sat(eo, path(12, 16, 1)));
    // the goal is required too
    assert!(!sat(eo, path(3, 8, 99)));
}

#[test]
fn door_puzzle_needs_the_key_before_the_door() {
    let dp = Instance::new(Family::DoorPuzzle(1), 16, Cost::Feasibility);
    let key = (1.5, 1.5); // key 1 [1,2]x[1,2]
    let door = (13.4, 5.0); // door 1 [12.8,14]x[3.99,6.01]
    let goal = (14.5, 5.0); // goal [14.1,14.9]x[4.1,5.9]
    let start = (6.0, 1.0);
    assert!(sat(dp, |k| match k {
        0 => start,
        1..=4 => key,
        5..=9 => (7.0, 5.0),
        10 => door,
        _ => goal,
    }));
    assert!(!sat(dp, |k| match k {
        0 => start,
        1..=4 => (7.0, 5.0),
        5 => door,
        6 => key,
        _ => goal,
    }));
}

#[test]
fn multi_target_visits_one_target_of_every_group() {
    // stlpy's seed-0 targets (corners): one of each group, in order, then stay
    let visit = [
        (5.425, 4.904),
        (8.673, 3.451),
        (7.126, 4.76),
        (0.639, 0.784),
        (7.003, 7.83),
    ];
    let mt = Instance::new(Family::MultiTarget, 15, Cost::Feasibility);
    let at = |skip: Option<usize>| {
        move |k: usize| match k.checked_sub(1).filter(|&g| g < 5 && Some(g) != skip) {
            Some(g) => (visit[g].0 + 0.5, visit[g].1 + 0.5),
            None => (5.0, 2.0),
        }
    };
    assert!(sat(mt, at(None)));
    for g in 0..5 {
        assert!(!sat(mt, at(Some(g))), "group {g} not visited");
    }
}

#[test]
fn stepping_stones_allow_no_step_off_the_stones() {
    let ss = Instance::new(Family::SteppingStones, 12, Cost::Feasibility);
    let target = (2.0, 8.4); // the last stone [1.528,2.528]x[7.903,8.903]
    assert!(sat(ss, |k| if k == 12 { target } else { (2.0, 1.3) }));
    // (5, 1) is on no stone
    assert!(!sat(ss, |k| match k {
        6 => (5.0, 1.0),
        12 => target,
        _ => (2.0, 1.3),
    }));
}

#[test]
fn random_multitarget_is_seeded_and_leaves_the_start_free() {
    let at = |seed| Instance::new(Family::RandomMultiTarget, 10, Cost::InputL1).seeded(seed);
    assert_eq!(at(7).scenario_json(), at(7).scenario_json());
    let formulas: Vec<String> = (1..=5)
        .map(|s| prepare(&at(s)).problem.mpc.formula.to_string())
        .collect();
    for (a, fa) in formulas.iter().enumerate() {
        for fb in &formulas[a + 1..] {
            assert_ne!(fa, fb);
        }
    }
    for seed in 1..=50 {
        let p = prepare(&at(seed));
        let still = trace(11, |_| (5.0, 1.0));
        for d in p
            .spec
            .definitions
            .iter()
            .filter(|d| d.name.starts_with("avoid"))
        {
            assert!(satisfied(&d.formula, &still, 0).expect("state formula"));
        }
    }
}

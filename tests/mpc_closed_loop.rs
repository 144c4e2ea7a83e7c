//! Closed-loop behaviour of the MPC on the presets.
use nalgebra::DVector;
use riskstl::mpc::ControllerKind;
use riskstl::scenario::preset;
use riskstl::sim::{run_closed_loop, step_problem, ClosedLoopProblem, RunResult};

fn prepared(name: &str, noise: bool) -> ClosedLoopProblem {
    let mut s = preset(name).expect("preset");
    if !noise {
        s.disturbance = None;
    } else {
        // the noisy tests check bookkeeping, not plan quality: keep them fast
        s.solver.node_limit = 8;
    }
    s.prepare().expect("preset validates").problem
}

fn inputs(r: &RunResult) -> Vec<Vec<f64>> {
    r.steps.iter().map(|s| s.input.clone()).collect()
}

#[test]
fn reach_avoid_without_noise_satisfies_its_spec() {
    let p = prepared("reach-avoid", false);
    let r = run_closed_loop(&p, ControllerKind::Nominal, 0).expect("runs");
    assert_eq!(r.steps.len(), p.mpc.steps);
    assert_eq!(r.states.len(), p.mpc.steps + 1);
    assert_eq!(r.fine_states.len(), p.ratio * p.mpc.steps + 1);
    assert_eq!(r.fallbacks, 0, "{:?}", r.steps);
    assert!(r.satisfied, "robustness {}", r.robustness);
    assert!(r.robustness >= -1e-6);
    assert_eq!(r.subformulas.get("safe"), Some(&true));
    assert_eq!(r.subformulas.get("arrive"), Some(&true));
    // checked by hand on the trajectory: some state in [2,3] s lies in [3,4] x [1,2],
    // and no state lies inside the obstacle (1,2) x (1,2)
    let inside = |x: &[f64], lo: f64, hi: f64, ylo: f64, yhi: f64| {
        x[0] >= lo && x[0] <= hi && x[1] >= ylo && x[1] <= yhi
    };
    assert!(r.states[10..=15]
        .iter()
        .any(|x| inside(x, 3.0, 4.0, 1.0, 2.0)));
    assert!(!r
        .states
        .iter()
        .any(|x| x[0] > 1.0 && x[0] < 2.0 && x[1] > 1.0 && x[1] < 2.0));
    // inputs respect |a| <= 2
    for u in inputs(&r) {
        assert!(u.iter().all(|v| v.abs() <= 2.0 + 1e-9), "{u:?}");
    }
}

#[test]
fn without_noise_the_tightened_controller_is_the_nominal_one() {
    // no disturbance: every margin is zero, so both controllers plan identically
    let p = prepared("reach-avoid", false);
    let a = run_closed_loop(&p, ControllerKind::Nominal, 0).expect("runs");
    let b = run_closed_loop(&p, ControllerKind::Tightened, 0).expect("runs");
    assert_eq!(a.states, b.states);
}

#[test]
fn the_realised_trajectory_follows_the_model_with_inputs_held() {
    // reconstruct the disturbance from the trajectory: w = x+ - A x - B u, for each of
    // the two model steps of a control period; with no noise it is zero
    let p = prepared("reach-avoid", false);
    let r = run_closed_loop(&p, ControllerKind::Nominal, 0).expect("runs");
    for (k, pair) in r.fine_states.windows(2).enumerate() {
        let u = DVector::from_vec(r.steps[k / p.ratio].input.clone());
        let x = DVector::from_vec(pair[0].clone());
        let pred = p.system.a_at(k) * x + p.system.b_at(k) * u;
        let diff = (DVector::from_vec(pair[1].clone()) - pred).amax();
        assert!(diff < 1e-12, "step {k}: {diff}");
    }
}

#[test]
fn both_controllers_see_the_same_disturbance_sequence() {
    let p = prepared("paper", true);
    let noise = |r: &RunResult| -> Vec<Vec<f64>> {
        r.fine_states
            .windows(2)
            .enumerate()
            .map(|(k, w)| {
                let u = DVector::from_vec(r.steps[k / p.ratio].input.clone());
                let x = DVector::from_vec(w[0].clone());
                let pred = p.system.a_at(k) * x + p.system.b_at(k) * u;
                (DVector::from_vec(w[1].clone()) - pred)
                    .iter()
                    .copied()
                    .collect()
            })
            .collect()
    };
    let a = noise(&run_closed_loop(&p, ControllerKind::Nominal, 3).expect("runs"));
    let b = noise(&run_closed_loop(&p, ControllerKind::Tightened, 3).expect("runs"));
    assert_eq!(a.len(), 30);
    for (wa, wb) in a.iter().zip(&b) {
        for (x, y) in wa.iter().zip(wb) {
            assert!((x - y).abs() < 1e-9, "{wa:?} vs {wb:?}");
        }
        // positions are not disturbed in the paper's model
        assert!(wa[0].abs() < 1e-12 && wa[1].abs() < 1e-12);
    }
    assert!(
        a.iter().any(|w| w[2].abs() > 1e-6),
        "velocity noise is present"
    );
    let c = noise(&run_closed_loop(&p, ControllerKind::Nominal, 4).expect("runs"));
    assert!(
        a.iter().zip(&c).any(|(x, y)| (x[2] - y[2]).abs() > 1e-9),
        "runs differ"
    );
}

#[test]
fn same_seed_same_run() {
    let p = prepared("paper", true);
    let a = run_closed_loop(&p, ControllerKind::Tightened, 1).expect("runs");
    let b = run_closed_loop(&p, ControllerKind::Tightened, 1).expect("runs");
    assert_eq!(a.states, b.states);
    assert_eq!(inputs(&a), inputs(&b));
    assert_eq!((a.satisfied, a.fallbacks), (b.satisfied, b.fallbacks));
}

#[test]
fn step_problem_fixes_the_past_and_is_out_of_range_past_the_end() {
    let p = prepared("paper", true);
    let m = step_problem(&p, ControllerKind::Tightened, 2).expect("step 2 problem");
    assert_eq!(m.t0, 2);
    assert_eq!(m.state_vars.len(), p.mpc.steps + 1);
    assert_eq!(m.input_vars.len(), p.mpc.steps - 2);
    assert!(step_problem(&p, ControllerKind::Nominal, p.mpc.steps).is_err());
}

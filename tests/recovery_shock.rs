//! Recovery after a large disturbance (issue 11): a velocity shock pushes agent 2 of the
//! paper preset past the velocity bound used for big-M; every step problem is then
//! infeasible, and the controller must brake back into the box (recovery steps), not
//! coast away on the previous plan.

use nalgebra::DVector;
use riskstl::mpc::{ControllerKind, Fallback, MpcController};
use riskstl::scenario::preset;

/// Run the nominal controller of the paper preset on its control model, adding `shock`
/// to state `i` on the transition into step `at` (no other disturbance).
fn run_with_shock(i: usize, at: usize, shock: f64) -> (Vec<Vec<f64>>, Vec<Option<Fallback>>) {
    let prepared = preset("paper")
        .expect("preset")
        .prepare()
        .expect("prepares");
    let mpc = &prepared.problem.mpc;
    let mut ctrl = MpcController::new(mpc, ControllerKind::Nominal);
    let n = mpc.system.n_states();
    let mut states = vec![prepared.problem.x0.clone()];
    let mut fallbacks = Vec::new();
    for t in 0..mpc.steps {
        let record = ctrl.step(t, &states);
        let mut w = DVector::zeros(n);
        if t + 1 == at {
            w[i] = shock;
        }
        let x = DVector::from_vec(states[t].clone());
        let next = mpc
            .system
            .try_step(t, &x, &DVector::from_vec(record.input.clone()), &w)
            .unwrap();
        states.push(next.iter().copied().collect());
        fallbacks.push(record.fallback);
    }
    (states, fallbacks)
}

#[test]
fn a_velocity_shock_out_of_the_box_is_recovered_by_braking() {
    let prepared = preset("paper")
        .expect("preset")
        .prepare()
        .expect("prepares");
    let sys = &prepared.problem.mpc.system;
    let idx = |name: &str| sys.variables().iter().position(|v| v == name).expect(name);
    let vx2 = idx("vx2");
    let (vlo, vhi) = sys.state_bounds()[vx2];
    assert_eq!((vlo, vhi), (-3.0, 3.0));
    // 0.2 s control period, |ax| <= 2: braking takes at most 0.4 m/s off per step.
    let dv = 0.2 * 2.0;
    let at = 3;
    let (states, fallbacks) = run_with_shock(vx2, at, 3.0);
    let v_shock = states[at][vx2];
    assert!(
        v_shock > vhi + 0.5,
        "the shock leaves the box: vx2 = {v_shock}"
    );
    // Out of the box the step problem is infeasible and the controller recovers.
    assert_eq!(fallbacks[at], Some(Fallback::Recovery), "{fallbacks:?}");
    assert!(fallbacks
        .iter()
        .all(|f| !matches!(f, Some(Fallback::PreviousPlan | Fallback::ZeroInput))));
    // It brakes at full deceleration until back in the box (the slack is charged per
    // step, so braking less leaves more of it): vx2 falls by exactly 0.4 per step.
    let back = (0..)
        .find(|&k| v_shock - dv * k as f64 <= vhi)
        .expect("braking reaches the box");
    for k in 0..back {
        let (a, b) = (states[at + k][vx2], states[at + k + 1][vx2]);
        assert!((a - b - dv).abs() < 1e-6, "step {}: vx2 {a} -> {b}", at + k);
    }
    // Back inside the box from then on, and the positions never leave ±5 m.
    for (t, x) in states.iter().enumerate() {
        for (j, &(lo, hi)) in sys.state_bounds().iter().enumerate() {
            let inside = x[j] >= lo - 1e-6 && x[j] <= hi + 1e-6;
            if t < at || t >= at + back {
                assert!(
                    inside,
                    "step {t}: {} = {} outside [{lo}, {hi}]",
                    sys.variables()[j],
                    x[j]
                );
            } else if sys.variables()[j].starts_with(['x', 'y']) {
                assert!(
                    inside,
                    "step {t}: position {} = {}",
                    sys.variables()[j],
                    x[j]
                );
            }
        }
    }
}

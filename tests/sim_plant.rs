//! The simulated plant: input held over the control period, noise at every model step.
use nalgebra::DVector;
use riskstl::scenario::preset;
use riskstl::sim::{ClosedLoopProblem, Plant, SimError};
use riskstl::system::{Disturbance, SystemError};

fn prepared(name: &str, noise: bool) -> ClosedLoopProblem {
    let mut s = preset(name).expect("preset");
    if !noise {
        s.disturbance = None;
    }
    s.prepare().expect("valid").problem
}

/// `w_k = x_{k+1} - A x_k - B u` for every model step of a run with constant input `u`.
fn noise_of(p: &ClosedLoopProblem, run: usize, u: &[f64]) -> Vec<Vec<f64>> {
    let mut plant = Plant::new(p, run).expect("plant");
    for _ in 0..p.mpc.steps {
        plant.advance(u).expect("input");
    }
    let u = DVector::from_vec(u.to_vec());
    plant
        .fine_states
        .windows(2)
        .map(|w| {
            let pred = p.system.a_at(0) * DVector::from_vec(w[0].clone()) + p.system.b_at(0) * &u;
            (DVector::from_vec(w[1].clone()) - pred)
                .iter()
                .copied()
                .collect()
        })
        .collect()
}

#[test]
fn input_is_held_over_the_control_period() {
    // double integrator from rest with a = (1, -2) for 0.2 s: p = a t²/2, v = a t
    let p = prepared("reach-avoid", false);
    let mut plant = Plant::new(&p, 0).expect("plant");
    let x = plant.advance(&[1.0, -2.0]).expect("input");
    let expect = [0.02, 1.5 - 0.04, 0.2, -0.4];
    for (a, b) in x.iter().zip(expect) {
        assert!((a - b).abs() < 1e-12, "{x:?}");
    }
    // the intermediate model step at 0.1 s: p = a 0.01/2, v = a 0.1
    assert!((plant.fine_states[1][0] - 0.005).abs() < 1e-12);
    assert_eq!(plant.fine_states.len(), 3);
}

#[test]
fn noise_has_the_scenario_covariance_and_only_on_velocities() {
    // reach-avoid: Gaussian, variance 0.002 on vx and vy per 0.1 s step
    let p = prepared("reach-avoid", true);
    let mut sum = [0.0; 4];
    let mut sq = [0.0; 4];
    let mut n = 0.0;
    for run in 0..2000 {
        for w in noise_of(&p, run, &[0.0, 0.0]) {
            for i in 0..4 {
                sum[i] += w[i];
                sq[i] += w[i] * w[i];
            }
            n += 1.0;
        }
    }
    assert_eq!(n, 2000.0 * 30.0); // len = 3 s: 15 control steps, 30 model steps
    assert_eq!((sq[0], sq[1]), (0.0, 0.0), "positions are not disturbed");
    for i in [2, 3] {
        let var = sq[i] / n - (sum[i] / n).powi(2);
        // 60000 Gaussian samples: relative sd of the variance sqrt(2/n) = 0.7%
        assert!(
            (var / 0.002 - 1.0).abs() < 0.04,
            "state {i}: variance {var}"
        );
        assert!(
            (sum[i] / n).abs() < 5.0 * (0.002 / n).sqrt(),
            "state {i}: mean"
        );
    }
}

#[test]
fn noise_depends_only_on_the_run_index() {
    let p = prepared("paper", true);
    let a = noise_of(&p, 5, &[0.0; 4]);
    assert_eq!(a.len(), 30);
    assert_eq!(a, noise_of(&p, 5, &[0.0; 4]));
    // the disturbance does not depend on the input applied (common random numbers)
    let b = noise_of(&p, 5, &[1.0, 0.5, -1.0, 0.0]);
    for (x, y) in a.iter().zip(&b) {
        for (u, v) in x.iter().zip(y) {
            assert!((u - v).abs() < 1e-12);
        }
    }
    assert_ne!(a, noise_of(&p, 6, &[0.0; 4]));
}

#[test]
fn an_input_of_the_wrong_length_is_an_error_not_padded() {
    let p = prepared("reach-avoid", false);
    let mut plant = Plant::new(&p, 0).expect("plant");
    for u in [&[1.0][..], &[1.0, 2.0, 3.0], &[]] {
        match plant.advance(u) {
            Err(SimError::Dimension {
                expected, found, ..
            }) => assert_eq!((expected, found), (2, u.len())),
            other => panic!("{u:?}: expected a dimension error, got {other:?}"),
        }
    }
    // nothing was simulated by the rejected calls
    assert_eq!(plant.fine_states.len(), 1);
}

#[test]
fn a_disturbance_that_cannot_be_sampled_is_an_error_not_zero_noise() {
    // a covariance with a negative eigenvalue has no square root to sample with; such a
    // disturbance cannot be built at all (its fields are private), so cannot reach a plant
    let p = prepared("reach-avoid", true);
    let d = p.disturbance.as_ref().expect("noise");
    let mut cov = d.cov().clone();
    cov[(2, 2)] = -1.0;
    assert!(matches!(
        Disturbance::new(d.mean().clone(), cov, d.model().clone()),
        Err(SystemError::NotPsd(_))
    ));
    let mut p = prepared("reach-avoid", true);
    p.x0.pop();
    assert!(matches!(
        Plant::new(&p, 0),
        Err(SimError::Dimension {
            expected: 4,
            found: 3,
            ..
        })
    ));
}

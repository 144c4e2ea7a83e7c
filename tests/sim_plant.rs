//! The simulated plant: input held over the control period, noise at every model step.
use nalgebra::DVector;
use riskstl::scenario::{preset, Prepared};
use riskstl::sim::Plant;

fn prepared(name: &str, noise: bool) -> Prepared {
    let mut s = preset(name).expect("preset");
    if !noise {
        s.disturbance = None;
    }
    s.prepare().expect("valid")
}

/// `w_k = x_{k+1} - A x_k - B u` for every model step of a run with constant input `u`.
fn noise_of(p: &Prepared, run: usize, u: &[f64]) -> Vec<Vec<f64>> {
    let mut plant = Plant::new(p, run);
    for _ in 0..p.steps {
        plant.advance(u);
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
    let mut plant = Plant::new(&p, 0);
    let x = plant.advance(&[1.0, -2.0]);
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
    assert_eq!(n, 2000.0 * 40.0); // len = 4 s: 20 control steps, 40 model steps
    assert_eq!((sq[0], sq[1]), (0.0, 0.0), "positions are not disturbed");
    for i in [2, 3] {
        let var = sq[i] / n - (sum[i] / n).powi(2);
        // 80000 Gaussian samples: relative sd of the variance sqrt(2/n) = 0.7%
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

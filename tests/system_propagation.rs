//! Φ(τ, t), G/H/L of eq. (X_reform), the mean system (x_det_sys) and prediction
//! covariances, against closed forms, direct simulation and Monte Carlo.
mod system_support;
use nalgebra::{DMatrix, DVector};
use riskstl::system::presets::{double_integrator_2d, paper_agents, paper_disturbance};
use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
use system_support::{assert_cov, mat, max_diff};

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// A deterministic pseudo-random stream for test data (not for sampling laws).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn mat(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }
    fn vec(&mut self, n: usize) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.next())
    }
}

/// A time-varying 3-state, 2-input system with four distinct A_t and three B_t.
fn tv_system() -> LinearSystem {
    let mut g = Lcg(42);
    let a = (0..4).map(|_| g.mat(3, 3) * 0.8).collect();
    let b = (0..3).map(|_| g.mat(3, 2)).collect();
    LinearSystem::time_varying(names(&["p", "q", "r"]), names(&["u", "v"]), a, b, 0.5).unwrap()
}

#[test]
fn transition_scalar_factorial() {
    // a_t = t + 1  =>  Φ(τ, t) = τ! / t!.
    let a = (1..=6)
        .map(|k| DMatrix::from_element(1, 1, k as f64))
        .collect();
    let sys = LinearSystem::time_varying(names(&["x"]), vec![], a, vec![DMatrix::zeros(1, 0)], 1.0)
        .unwrap();
    let fact = |n: usize| (1..=n).product::<usize>() as f64;
    for t in 0..6 {
        for tau in t..=6 {
            assert_eq!(sys.transition(tau, t).unwrap()[(0, 0)], fact(tau) / fact(t));
        }
    }
    assert!(sys.transition(1, 2).is_err());
}

#[test]
fn transition_composes() {
    let sys = tv_system();
    for (t, s, tau) in [(0, 2, 5), (1, 1, 3), (2, 4, 9)] {
        let lhs = sys.transition(tau, s).unwrap() * sys.transition(s, t).unwrap();
        assert!(max_diff(&lhs, &sys.transition(tau, t).unwrap()) < 1e-12);
    }
    assert_eq!(sys.transition(3, 3).unwrap(), DMatrix::identity(3, 3));
}

#[test]
fn ghl_reproduces_simulation() {
    let sys = tv_system();
    let mut g = Lcg(7);
    for t in [0usize, 1, 2, 6] {
        let x0 = g.vec(3);
        let us: Vec<_> = (0..t).map(|_| g.vec(2)).collect();
        let ws: Vec<_> = (0..t).map(|_| g.vec(3)).collect();
        let mut x = x0.clone();
        for k in 0..t {
            x = sys.try_step(k, &x, &us[k], &ws[k]).unwrap();
        }
        let (gm, h, l) = sys.ghl(t);
        assert_eq!((h.nrows(), h.ncols(), l.ncols()), (3, 2 * t, 3 * t));
        let u_stack = DVector::from_iterator(2 * t, us.iter().flat_map(|u| u.iter().copied()));
        let w_stack = DVector::from_iterator(3 * t, ws.iter().flat_map(|w| w.iter().copied()));
        let pred = &gm * &x0 + &h * u_stack + &l * w_stack;
        assert!((pred - &x).abs().max() < 1e-12, "t = {t}");
        // Last blocks of H and L are B_{t-1} and I (eq. X_reform).
        if t > 0 {
            assert_eq!(
                h.view((0, 2 * (t - 1)), (3, 2)),
                sys.b_at(t - 1).view((0, 0), (3, 2))
            );
            assert_eq!(
                l.view((0, 3 * (t - 1)), (3, 3)).into_owned(),
                DMatrix::identity(3, 3)
            );
        }
    }
}

#[test]
fn mean_trajectory_equals_g_h_l_form() {
    let sys = tv_system();
    let mut g = Lcg(9);
    let x0 = g.vec(3);
    let w_mean = g.vec(3);
    let us: Vec<_> = (0..7).map(|_| g.vec(2)).collect();
    let traj = sys.mean_trajectory(&x0, &us, &w_mean).unwrap();
    assert_eq!(traj.len(), 8);
    for (t, xt) in traj.iter().enumerate() {
        let (gm, h, l) = sys.ghl(t);
        let u_stack = DVector::from_iterator(2 * t, us[..t].iter().flat_map(|u| u.iter().copied()));
        let w_stack = DVector::from_iterator(3 * t, (0..t).flat_map(|_| w_mean.iter().copied()));
        let expect = &gm * &x0 + &h * u_stack + &l * w_stack;
        assert!((expect - xt).abs().max() < 1e-12, "t = {t}");
    }
    assert!(sys.mean_trajectory(&g.vec(2), &us, &w_mean).is_err());
    assert!(sys.mean_trajectory(&x0, &[g.vec(3)], &w_mean).is_err());
    assert!(sys.mean_trajectory(&x0, &us, &g.vec(4)).is_err());
}

#[test]
fn prediction_covariance_equals_l_sigma_lt() {
    let sys = tv_system();
    let mut g = Lcg(11);
    let f = g.mat(3, 3);
    let cov_w = &f * f.transpose();
    for k in [0usize, 1, 3, 8] {
        let (_, _, l) = sys.ghl(k);
        let mut big = DMatrix::zeros(3 * k, 3 * k);
        for i in 0..k {
            big.view_mut((3 * i, 3 * i), (3, 3)).copy_from(&cov_w);
        }
        let expect = &l * big * l.transpose();
        let got = sys.prediction_covariance(&cov_w, 0, k).unwrap();
        assert!(max_diff(&got, &expect) < 1e-10, "k = {k}");
    }
    // From t0 = 2: Σ_i Φ(2+k, 3+i) Σ Φᵀ written out with transition().
    let k = 4;
    let mut expect = DMatrix::zeros(3, 3);
    for i in 0..k {
        let phi = sys.transition(2 + k, 2 + i + 1).unwrap();
        expect += &phi * &cov_w * phi.transpose();
    }
    let all = sys.prediction_covariances(&cov_w, 2, k).unwrap();
    assert_eq!(all.len(), k + 1);
    assert!(max_diff(&all[k], &expect) < 1e-12);
    assert_eq!(all[0], DMatrix::zeros(3, 3));
    assert!(sys
        .prediction_covariance(&DMatrix::zeros(2, 2), 0, 1)
        .is_err());
}

#[test]
fn prediction_covariance_double_integrator_closed_form() {
    // Velocity noise q on each axis: after k steps
    // var(x) = q dt² (k−1)k(2k−1)/6, cov(x, vx) = q dt k(k−1)/2, var(vx) = k q.
    let sys = paper_agents().unwrap();
    let w = paper_disturbance().unwrap();
    let (q, dt) = (0.005, 0.1);
    for k in [1usize, 2, 5, 10] {
        let p = sys.prediction_covariance(w.cov(), 0, k).unwrap();
        let kf = k as f64;
        let vx = q * dt * dt * (kf - 1.0) * kf * (2.0 * kf - 1.0) / 6.0;
        let cxv = q * dt * kf * (kf - 1.0) / 2.0;
        for agent in 0..2 {
            let o = 4 * agent;
            for axis in 0..2 {
                let (x, v) = (o + axis, o + 2 + axis);
                assert!((p[(x, x)] - vx).abs() < 1e-15);
                assert!((p[(x, v)] - cxv).abs() < 1e-15);
                assert!((p[(v, v)] - kf * q).abs() < 1e-15);
            }
        }
        assert_eq!(p[(0, 1)], 0.0);
        assert_eq!(p[(0, 4)], 0.0);
    }
}

#[test]
fn prediction_covariance_scalar_geometric() {
    // X_{t+1} = a X_t + W_t: var_k = σ² (1 − a^{2k}) / (1 − a²).
    let (a, s2) = (0.9_f64, 0.3);
    let sys = LinearSystem::new(
        names(&["x"]),
        vec![],
        mat(1, 1, &[a]),
        DMatrix::zeros(1, 0),
        1.0,
    )
    .unwrap();
    for k in [1, 4, 20] {
        let p = sys.prediction_covariance(&mat(1, 1, &[s2]), 0, k).unwrap();
        let expect = s2 * (1.0 - a.powi(2 * k as i32)) / (1.0 - a * a);
        assert!((p[(0, 0)] - expect).abs() < 1e-14);
    }
}

#[test]
fn prediction_covariance_matches_monte_carlo() {
    // 2-D double integrator with a correlated, singular Gaussian disturbance; 1e5 runs of
    // k = 6 steps from a known state; every covariance entry within 5 standard errors.
    let sys = double_integrator_2d(0.1).unwrap();
    let mut cov = DMatrix::zeros(4, 4);
    cov[(2, 2)] = 0.02;
    cov[(3, 3)] = 0.01;
    cov[(2, 3)] = 0.008;
    cov[(3, 2)] = 0.008;
    cov[(0, 0)] = 0.001;
    let w = Disturbance::new(DVector::zeros(4), cov.clone(), NoiseModel::Gaussian).unwrap();
    let mut s = w.sampler(2024).unwrap();
    let k = 6;
    let u = DVector::from_vec(vec![0.3, -0.2]);
    let x0 = DVector::from_vec(vec![1.0, 2.0, 0.0, 0.5]);
    let mean = sys
        .mean_trajectory(&x0, &vec![u.clone(); k], w.mean())
        .unwrap();
    let finals: Vec<_> = (0..100_000)
        .map(|_| {
            let mut x = x0.clone();
            for t in 0..k {
                x = sys.try_step(t, &x, &u, &s.sample()).unwrap();
            }
            x
        })
        .collect();
    let p = sys.prediction_covariance(&cov, 0, k).unwrap();
    system_support::assert_mean(&finals, &mean[k], &p, 5.0);
    assert_cov(&finals, &p, 3.0, 5.0);
}

#[test]
fn coarsening_composes() {
    // n1 then n2 steps = n1·n2 steps, for the system and for the aggregated noise.
    let mut g = Lcg(5);
    let a = g.mat(3, 3) * 0.7;
    let b = g.mat(3, 2);
    let sys = LinearSystem::new(names(&["p", "q", "r"]), names(&["u", "v"]), a, b, 0.1).unwrap();
    let f = g.mat(3, 3);
    let w = Disturbance::new(g.vec(3), &f * f.transpose(), NoiseModel::Gaussian).unwrap();
    let (n1, n2) = (2, 3);
    let once = sys.coarsen(n1 * n2).unwrap();
    let fine_then = sys.coarsen(n1).unwrap();
    let twice = fine_then.coarsen(n2).unwrap();
    assert!(max_diff(once.a_at(0), twice.a_at(0)) < 1e-12);
    assert!(max_diff(once.b_at(0), twice.b_at(0)) < 1e-12);
    assert!((once.dt() - twice.dt()).abs() < 1e-15);
    let w_once = w.coarsen(&sys, n1 * n2).unwrap();
    let w_twice = w
        .coarsen(&sys, n1)
        .unwrap()
        .coarsen(&fine_then, n2)
        .unwrap();
    assert!((w_once.mean() - w_twice.mean()).abs().max() < 1e-12);
    assert!(max_diff(w_once.cov(), w_twice.cov()) < 1e-12);
    // The coarse covariance is k·n-step prediction covariance of the fine system.
    let k = 4;
    let coarse_w = w.coarsen(&sys, n1).unwrap();
    let p_coarse = fine_then
        .prediction_covariance(coarse_w.cov(), 0, k)
        .unwrap();
    let p_fine = sys.prediction_covariance(w.cov(), 0, k * n1).unwrap();
    assert!(max_diff(&p_coarse, &p_fine) < 1e-12);
}

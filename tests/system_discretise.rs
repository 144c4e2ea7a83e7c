//! Matrix exponential and zero-order-hold discretisation against closed forms and a
//! second algorithm (Taylor series).
mod system_support;
use nalgebra::DMatrix;
use proptest::prelude::*;
use riskstl::system::{discretise_zoh, expm, LinearSystem, SystemError};
use system_support::{mat, max_diff};

/// Taylor series of e^M with many terms (for small ‖M‖; a second algorithm).
fn expm_taylor(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.nrows();
    let mut term = DMatrix::identity(n, n);
    let mut sum = term.clone();
    for k in 1..60 {
        term = &term * m / k as f64;
        sum += &term;
    }
    sum
}

#[test]
fn expm_closed_forms() {
    // Rotation generator: e^{[[0,-θ],[θ,0]]} = [[cos θ, −sin θ], [sin θ, cos θ]].
    for theta in [0.3, 2.0, 11.0] {
        let e = expm(&mat(2, 2, &[0.0, -theta, theta, 0.0])).unwrap();
        let (c, s) = (theta.cos(), theta.sin());
        assert!(
            max_diff(&e, &mat(2, 2, &[c, -s, s, c])) < 1e-13,
            "theta {theta}"
        );
    }
    // Jordan block: e^{[[a,1],[0,a]]} = e^a [[1,1],[0,1]].
    let a: f64 = 1.7;
    let e = expm(&mat(2, 2, &[a, 1.0, 0.0, a])).unwrap();
    let ea = a.exp();
    assert!(max_diff(&e, &mat(2, 2, &[ea, ea, 0.0, ea])) < 1e-13 * ea);
    // Large diagonal (exercises scaling and squaring): relative accuracy.
    let e = expm(&mat(2, 2, &[10.0, 0.0, 0.0, -20.0])).unwrap();
    assert!((e[(0, 0)] / 10.0_f64.exp() - 1.0).abs() < 1e-13);
    assert!((e[(1, 1)] / (-20.0_f64).exp() - 1.0).abs() < 1e-12);
    assert_eq!(e[(0, 1)], 0.0);
    // Zero matrix.
    assert_eq!(
        expm(&DMatrix::zeros(3, 3)).unwrap(),
        DMatrix::identity(3, 3)
    );
}

#[test]
fn expm_errors() {
    assert!(matches!(
        expm(&DMatrix::zeros(2, 3)),
        Err(SystemError::Dimension(_))
    ));
    assert!(matches!(
        expm(&mat(1, 1, &[f64::NAN])),
        Err(SystemError::NonFinite(_))
    ));
    assert!(expm(&mat(1, 1, &[1000.0])).is_err()); // e^1000 overflows
}

proptest! {
    #[test]
    fn expm_matches_taylor_and_inverse(v in proptest::collection::vec(-1.0f64..1.0, 9)) {
        let m = DMatrix::from_row_slice(3, 3, &v);
        let e = expm(&m).unwrap();
        prop_assert!(max_diff(&e, &expm_taylor(&m)) < 1e-13);
        let inv = expm(&(-&m)).unwrap();
        prop_assert!(max_diff(&(&e * inv), &DMatrix::identity(3, 3)) < 1e-13);
    }
}

#[test]
fn zoh_double_integrator() {
    for dt in [0.1, 0.2, 1.5] {
        let ac = mat(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let bc = mat(2, 1, &[0.0, 1.0]);
        let (ad, bd) = discretise_zoh(&ac, &bc, dt).unwrap();
        assert!(max_diff(&ad, &mat(2, 2, &[1.0, dt, 0.0, 1.0])) < 1e-15);
        assert!(max_diff(&bd, &mat(2, 1, &[dt * dt / 2.0, dt])) < 1e-15);
    }
}

#[test]
fn zoh_scalar_closed_form() {
    for (a, b, dt) in [(-2.0_f64, 3.0, 0.1), (0.5, -1.0, 2.0), (-30.0, 1.0, 0.5)] {
        let (ad, bd) = discretise_zoh(&mat(1, 1, &[a]), &mat(1, 1, &[b]), dt).unwrap();
        let e = (a * dt).exp();
        assert!((ad[(0, 0)] - e).abs() < 1e-14 * e.max(1.0));
        let expect = (e - 1.0) / a * b;
        assert!((bd[(0, 0)] - expect).abs() < 1e-14 * expect.abs().max(1.0));
    }
}

#[test]
fn zoh_2d_double_integrator_matches_preset() {
    let mut ac = DMatrix::zeros(4, 4);
    ac[(0, 2)] = 1.0;
    ac[(1, 3)] = 1.0;
    let mut bc = DMatrix::zeros(4, 2);
    bc[(2, 0)] = 1.0;
    bc[(3, 1)] = 1.0;
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let sys = LinearSystem::from_continuous(
        names(&["x", "y", "vx", "vy"]),
        names(&["ax", "ay"]),
        &ac,
        &bc,
        0.1,
    )
    .unwrap();
    let di = riskstl::system::presets::double_integrator_2d(0.1).unwrap();
    assert!(max_diff(sys.a_at(0), di.a_at(0)) < 1e-15);
    assert!(max_diff(sys.b_at(0), di.b_at(0)) < 1e-15);
}

#[test]
fn zoh_errors() {
    let a = DMatrix::identity(2, 2);
    assert!(discretise_zoh(&DMatrix::zeros(2, 3), &DMatrix::zeros(2, 1), 0.1).is_err());
    assert!(discretise_zoh(&a, &DMatrix::zeros(3, 1), 0.1).is_err());
    assert!(discretise_zoh(&a, &DMatrix::zeros(2, 1), 0.0).is_err());
    assert!(discretise_zoh(&a, &mat(2, 1, &[f64::NAN, 0.0]), 0.1).is_err());
}

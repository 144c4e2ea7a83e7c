//! LinearSystem construction, validation, bounds, presets, stacking and coarsening.
mod system_support;
use nalgebra::{DMatrix, DVector};
use riskstl::system::presets::{double_integrator_2d, paper_agents, single_integrator, stack};
use riskstl::system::{LinearSystem, SystemError};
use system_support::mat;

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn non_square_a_is_a_dimension_error() {
    let r = LinearSystem::new(
        names(&["x", "y"]),
        names(&["u"]),
        DMatrix::zeros(2, 3),
        DMatrix::zeros(2, 1),
        0.1,
    );
    assert!(matches!(r, Err(SystemError::Dimension(m)) if m.contains("A[0] is 2x3")));
}

#[test]
fn a_not_matching_variables_is_an_error() {
    let r = LinearSystem::new(
        names(&["x"]),
        names(&["u"]),
        DMatrix::zeros(2, 2),
        DMatrix::zeros(1, 1),
        0.1,
    );
    assert!(matches!(r, Err(SystemError::Dimension(_))));
}

#[test]
fn mismatched_b_is_a_dimension_error() {
    for b in [DMatrix::zeros(3, 1), DMatrix::zeros(2, 2)] {
        let r = LinearSystem::new(
            names(&["x", "y"]),
            names(&["u"]),
            DMatrix::identity(2, 2),
            b,
            0.1,
        );
        assert!(matches!(r, Err(SystemError::Dimension(m)) if m.contains("B[0]")));
    }
}

#[test]
fn nan_and_infinity_are_rejected() {
    let mut a = DMatrix::identity(2, 2);
    a[(1, 0)] = f64::NAN;
    let r = LinearSystem::new(names(&["x", "y"]), vec![], a, DMatrix::zeros(2, 0), 0.1);
    assert!(matches!(r, Err(SystemError::NonFinite(m)) if m.contains("A[0]: entry (1, 0)")));
    let b = mat(2, 1, &[f64::INFINITY, 0.0]);
    let r = LinearSystem::new(
        names(&["x", "y"]),
        names(&["u"]),
        DMatrix::identity(2, 2),
        b,
        0.1,
    );
    assert!(matches!(r, Err(SystemError::NonFinite(_))));
}

#[test]
fn bad_dt_and_names_are_rejected() {
    let mk = |vars: Vec<String>, dt: f64| {
        LinearSystem::new(
            vars,
            vec![],
            DMatrix::identity(2, 2),
            DMatrix::zeros(2, 0),
            dt,
        )
    };
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            mk(names(&["x", "y"]), dt),
            Err(SystemError::Invalid(_))
        ));
    }
    assert!(
        matches!(mk(names(&["x", "x"]), 0.1), Err(SystemError::Invalid(m)) if m.contains("twice"))
    );
    assert!(matches!(
        mk(names(&["x", ""]), 0.1),
        Err(SystemError::Invalid(_))
    ));
    let empty = LinearSystem::new(
        vec![],
        vec![],
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 0),
        0.1,
    );
    assert!(matches!(empty, Err(SystemError::Dimension(_))));
}

#[test]
fn bounds_are_validated() {
    let di = double_integrator_2d(0.1).unwrap();
    let inf = f64::INFINITY;
    assert!(di.clone().with_input_bounds(vec![(-1.0, 1.0)]).is_err()); // count
    assert!(di
        .clone()
        .with_input_bounds(vec![(1.0, -1.0), (0.0, 0.0)])
        .is_err());
    assert!(di
        .clone()
        .with_input_bounds(vec![(f64::NAN, 1.0), (0.0, 0.0)])
        .is_err());
    let ok = di
        .with_state_bounds(vec![(-inf, inf), (-5.0, 5.0), (-1.0, 1.0), (0.0, 0.0)])
        .unwrap()
        .with_input_bounds(vec![(-2.0, 2.0), (-inf, 3.0)])
        .unwrap();
    assert_eq!(ok.state_bounds()[1], (-5.0, 5.0));
    assert_eq!(ok.input_bounds()[1], (-inf, 3.0));
}

#[test]
fn time_varying_uses_last_entry_after_the_end() {
    let a: Vec<_> = (1..=3)
        .map(|k| DMatrix::from_element(1, 1, k as f64))
        .collect();
    let sys = LinearSystem::time_varying(
        names(&["x"]),
        names(&["u"]),
        a,
        vec![DMatrix::from_element(1, 1, 1.0)],
        1.0,
    )
    .unwrap();
    assert!(!sys.is_time_invariant());
    assert_eq!(sys.a_at(0)[(0, 0)], 1.0);
    assert_eq!(sys.a_at(2)[(0, 0)], 3.0);
    assert_eq!(sys.a_at(100)[(0, 0)], 3.0);
    assert_eq!(sys.b_at(7)[(0, 0)], 1.0);
}

#[test]
fn double_integrator_matches_closed_form() {
    let dt = 0.1;
    let di = double_integrator_2d(dt).unwrap();
    assert_eq!(di.variables(), names(&["x", "y", "vx", "vy"]));
    assert_eq!(di.inputs(), names(&["ax", "ay"]));
    let a = mat(
        4,
        4,
        &[
            1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ],
    );
    let h = dt * dt / 2.0;
    let b = mat(4, 2, &[h, 0.0, 0.0, h, dt, 0.0, 0.0, dt]);
    assert_eq!(di.a_at(0), &a);
    assert_eq!(di.b_at(0), &b);
    // Constant acceleration 2 in x from rest for 1 s: x = a t^2 / 2 = 1, vx = 2.
    let mut x = DVector::zeros(4);
    let u = DVector::from_vec(vec![2.0, 0.0]);
    for t in 0..10 {
        x = di.try_step(t, &x, &u, &DVector::zeros(4)).unwrap();
    }
    assert!((x[0] - 1.0).abs() < 1e-12 && (x[2] - 2.0).abs() < 1e-12);
    assert!(di
        .try_step(0, &x, &DVector::zeros(3), &DVector::zeros(4))
        .is_err());
}

#[test]
fn single_integrator_names_and_matrices() {
    let s = single_integrator(2, 0.5).unwrap();
    assert_eq!(s.variables(), names(&["x", "y"]));
    assert_eq!(s.inputs(), names(&["vx", "vy"]));
    assert_eq!(s.b_at(0), &(DMatrix::identity(2, 2) * 0.5));
    let s5 = single_integrator(5, 0.5).unwrap();
    assert_eq!(s5.variables()[4], "x5");
    assert_eq!(s5.inputs()[0], "u1");
    assert!(single_integrator(0, 0.5).is_err());
    assert!(double_integrator_2d(-1.0).is_err());
}

#[test]
fn stack_is_block_diagonal_with_suffixes_and_bounds() {
    let di = double_integrator_2d(0.1)
        .unwrap()
        .with_input_bounds(vec![(-1.0, 1.0), (-2.0, 2.0)])
        .unwrap();
    let si = single_integrator(1, 0.1).unwrap();
    let sys = stack(&[("_a", di.clone()), ("_b", si)]).unwrap();
    assert_eq!(
        sys.variables(),
        names(&["x_a", "y_a", "vx_a", "vy_a", "x_b"])
    );
    assert_eq!(sys.inputs(), names(&["ax_a", "ay_a", "vx_b"]));
    assert_eq!(sys.input_bounds()[1], (-2.0, 2.0));
    assert_eq!(sys.input_bounds()[2], (f64::NEG_INFINITY, f64::INFINITY));
    let a = sys.a_at(0);
    assert_eq!(a.view((0, 0), (4, 4)), di.a_at(0).view((0, 0), (4, 4)));
    assert_eq!(a[(4, 4)], 1.0);
    assert_eq!(a.view((0, 4), (4, 1)).abs().max(), 0.0);
    let b = sys.b_at(0);
    assert_eq!(b.view((0, 2), (4, 1)).abs().max(), 0.0);
    assert_eq!(b[(4, 2)], 0.1);

    let paper = paper_agents().unwrap();
    assert_eq!(
        paper.variables(),
        names(&["x1", "y1", "vx1", "vy1", "x2", "y2", "vx2", "vy2"])
    );
    assert_eq!(paper.inputs(), names(&["ax1", "ay1", "ax2", "ay2"]));
    assert_eq!(paper.a_at(0)[(4, 6)], 0.1);
}

#[test]
fn stack_errors() {
    let di = double_integrator_2d(0.1).unwrap();
    assert!(stack(&[]).is_err());
    assert!(stack(&[("1", di.clone()), ("1", di.clone())]).is_err()); // name collision
    let slow = double_integrator_2d(0.2).unwrap();
    assert!(stack(&[("1", di), ("2", slow)]).is_err());
}

#[test]
fn coarsen_double_integrator_equals_the_longer_step() {
    let coarse = double_integrator_2d(0.1).unwrap().coarsen(2).unwrap();
    let exact = double_integrator_2d(0.2).unwrap();
    assert!((coarse.a_at(0) - exact.a_at(0)).abs().max() < 1e-15);
    assert!((coarse.b_at(0) - exact.b_at(0)).abs().max() < 1e-15);
    assert!((coarse.dt() - 0.2).abs() < 1e-15);
    assert!(double_integrator_2d(0.1).unwrap().coarsen(0).is_err());
}

#[test]
fn coarsen_time_varying_by_hand() {
    // a_t = t+1 for t < 4, then 4; b_t = 1.
    let a: Vec<_> = (1..=4)
        .map(|k| DMatrix::from_element(1, 1, k as f64))
        .collect();
    let one = DMatrix::from_element(1, 1, 1.0);
    let sys = LinearSystem::time_varying(names(&["x"]), names(&["u"]), a, vec![one], 1.0).unwrap();
    let c = sys.coarsen(2).unwrap();
    // A'_0 = a1 a0 = 2, B'_0 = a1 + 1 = 3; A'_1 = a3 a2 = 12, B'_1 = a3 + 1 = 5;
    // A'_2 = 4*4 = 16, B'_2 = 5 and the same afterwards.
    let expect = [(2.0, 3.0), (12.0, 5.0), (16.0, 5.0), (16.0, 5.0)];
    for (k, (ea, eb)) in expect.iter().enumerate() {
        assert_eq!(c.a_at(k)[(0, 0)], *ea, "A'_{k}");
        assert_eq!(c.b_at(k)[(0, 0)], *eb, "B'_{k}");
    }
    // Two fine steps with the input held equal one coarse step, from any step 2k.
    let u = DVector::from_element(1, 0.7);
    let z = DVector::zeros(1);
    for k in 0..5 {
        let x0 = DVector::from_element(1, 0.3);
        let fine = sys
            .try_step(
                2 * k + 1,
                &sys.try_step(2 * k, &x0, &u, &z).unwrap(),
                &u,
                &z,
            )
            .unwrap();
        let coarse = c.try_step(k, &x0, &u, &z).unwrap();
        assert!((fine[0] - coarse[0]).abs() < 1e-12);
    }
}

#[test]
fn accessors_return_what_the_constructor_was_given() {
    // fields are private (issue 14): reads go through accessors, builds through constructors
    let a = vec![mat(1, 1, &[2.0]), mat(1, 1, &[3.0])];
    let sys = LinearSystem::time_varying(
        names(&["p"]),
        names(&["u", "v"]),
        a,
        vec![mat(1, 2, &[1.0, -1.0])],
        0.25,
    )
    .and_then(|s| s.with_state_bounds(vec![(-1.0, 4.0)]))
    .and_then(|s| s.with_input_bounds(vec![(0.0, 1.0), (-2.0, 2.0)]))
    .unwrap();
    assert_eq!(sys.variables(), ["p"]);
    assert_eq!(sys.inputs(), ["u", "v"]);
    assert_eq!(sys.dt(), 0.25);
    assert_eq!(sys.a_matrices().len(), 2);
    assert_eq!(sys.a_matrices()[1][(0, 0)], 3.0);
    assert_eq!(sys.b_matrices().len(), 1);
    assert_eq!(sys.b_matrices()[0][(0, 1)], -1.0);
    assert_eq!(sys.state_bounds(), [(-1.0, 4.0)]);
    assert_eq!(sys.input_bounds(), [(0.0, 1.0), (-2.0, 2.0)]);
    // opening the state box keeps everything else
    let open = sys.clone().without_state_bounds();
    let inf = f64::INFINITY;
    assert_eq!(open.state_bounds(), [(-inf, inf)]);
    assert_eq!(open.input_bounds(), sys.input_bounds());
    assert_eq!(open.a_matrices(), sys.a_matrices());
    // a bound list of the wrong length is an error, not padded or truncated
    let e = sys.with_state_bounds(vec![(0.0, 1.0); 2]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "dimension mismatch: state_bounds: 2 bounds, expected 1"
    );
}

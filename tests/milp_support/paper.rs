//! The paper's first MPC step (Section V, eq. ex_formula) as a benchmark model.
//!
//! Two planar double integrators, states `(x1, y1, x2, y2, vx1, vy1, vx2, vy2)` (the
//! positions first, so the formula's `X = (X_x1, X_y1, X_x2, X_y2)` are states 0..3),
//! inputs the four accelerations with `|a| <= 2`, exact zero-order-hold discretisation
//! at `dt = 0.2 s` (`p+ = p + dt v + dt²/2 a`, `v+ = v + dt a`), 16 knots over
//! `[0, 3] s` (horizon 15 steps). State box (our choice; the paper gives none):
//! positions in `[-5, 5]`, velocities in `[-3, 3]`. Start `(-1.5, -0.25)` and `(-2, -1)`
//! at rest. Formula, in steps:
//! `G[0,15](φ_a1 ∧ φ_a2) ∧ F[10,15] φ_r ∧ G[5,15] φ_f` with the predicates α1..α16 of
//! the paper. Cost: `Σ|u|_1 + |x1(15) - 2| + |y1(15)|`.
//!
//! With `tightened_margins`, every predicate carries a stand-in for the DR-VaR margin of
//! Lemma 1, `Δ(δ) ‖Σ^{1/2} L_{t-1}^T a‖₂` with `Δ(δ) = sqrt((1-δ)/δ)`, for a disturbance of
//! variance 0.005 per 0.2 s step on each velocity (so a position's prediction variance is
//! `0.005 dt² Σ_{m<k} m²` after `k` steps), saturated after 1 s (k = 5) as in the paper;
//! `δ = 0.1` for the obstacle, `δ = 0.5` for the goal and the formation. The risk
//! module's tightening gives the margins used in the real closed loop; this copy only
//! makes the benchmark self-contained.

use nalgebra::DMatrix;
use riskstl::milp::encode::{
    encode, DisjunctionEncoding, EncodeSettings, GoalCost, HorizonProblem, StlCost, StlMilp,
};
use riskstl::milp::MilpError;
use riskstl::stl::{Formula, Interval, Predicate};
use riskstl::system::LinearSystem;

/// Horizon of the paper's problem in steps (3 s at 0.2 s).
pub const PAPER_HORIZON: usize = 15;

const DT: f64 = 0.2;

/// The two double integrators of the paper's experiment (see the module docs).
pub fn paper_system() -> LinearSystem {
    let mut a = DMatrix::<f64>::identity(8, 8);
    let mut b = DMatrix::<f64>::zeros(8, 4);
    for k in 0..4 {
        a[(k, k + 4)] = DT;
        b[(k, k)] = DT * DT / 2.0;
        b[(k + 4, k)] = DT;
    }
    let names = ["x1", "y1", "x2", "y2", "vx1", "vy1", "vx2", "vy2"];
    let mut state_bounds = vec![(-5.0, 5.0); 4];
    state_bounds.extend([(-3.0, 3.0); 4]);
    let inputs = ["ax1", "ay1", "ax2", "ay2"].map(String::from).to_vec();
    LinearSystem::new(names.map(String::from).to_vec(), inputs, a, b, DT)
        .and_then(|s| s.with_state_bounds(state_bounds))
        .and_then(|s| s.with_input_bounds(vec![(-2.0, 2.0); 4]))
        .expect("the paper's system is valid")
}

/// Margin stand-in per absolute step for a predicate over `n_pos` positions.
fn margin(delta: f64, n_pos: f64) -> Vec<f64> {
    let big_delta = ((1.0 - delta) / delta).sqrt();
    (0..=PAPER_HORIZON)
        .map(|t| {
            let k = t.min(5);
            let var: f64 = (0..k).map(|m| (m * m) as f64).sum::<f64>() * 0.005 * DT * DT;
            big_delta * (n_pos * var).sqrt()
        })
        .collect()
}

fn pred(coeffs: &[(usize, f64)], constant: f64, margin: Option<Vec<f64>>) -> Formula {
    Formula::Pred(Predicate {
        coeffs: coeffs.to_vec(),
        constant,
        margin: margin.unwrap_or_default(),
        delta: None,
        origin: None,
    })
}

/// The formula of eq. ex_formula in steps of 0.2 s, optionally with tightening margins.
pub fn paper_formula(tightened_margins: bool) -> Formula {
    let m = |delta: f64, n: f64| tightened_margins.then(|| margin(delta, n));
    let avoid = |x: usize, y: usize| {
        Formula::Or(vec![
            pred(&[(x, -1.0)], -0.5, m(0.1, 1.0)),
            pred(&[(x, 1.0)], -0.5, m(0.1, 1.0)),
            pred(&[(y, -1.0)], -0.5, m(0.1, 1.0)),
            pred(&[(y, 1.0)], -0.5, m(0.1, 1.0)),
        ])
    };
    let reach = Formula::And(vec![
        pred(&[(0, 1.0)], -1.5, m(0.5, 1.0)),
        pred(&[(0, -1.0)], 2.5, m(0.5, 1.0)),
        pred(&[(1, 1.0)], 0.5, m(0.5, 1.0)),
        pred(&[(1, -1.0)], 0.5, m(0.5, 1.0)),
    ]);
    let formation = Formula::And(vec![
        pred(&[(0, -1.0), (2, 1.0)], 1.0, m(0.5, 2.0)),
        pred(&[(0, 1.0), (2, -1.0)], 1.0, m(0.5, 2.0)),
        pred(&[(1, -1.0), (3, 1.0)], 1.0, m(0.5, 2.0)),
        pred(&[(1, 1.0), (3, -1.0)], 1.0, m(0.5, 2.0)),
    ]);
    Formula::And(vec![
        Formula::Always(
            Interval { a: 0, b: 15 },
            Box::new(Formula::And(vec![avoid(0, 1), avoid(2, 3)])),
        ),
        Formula::Eventually(Interval { a: 10, b: 15 }, Box::new(reach)),
        Formula::Always(Interval { a: 5, b: 15 }, Box::new(formation)),
    ])
}

/// The paper's first MPC step: the model above from the initial state, satisfy mode,
/// cost `Σ|u| + ‖(x1, y1)(15) - (2, 0)‖₁`.
///
/// # Errors
/// None in practice (the data are fixed); the encoder's errors are passed on.
pub fn paper_first_step(
    encoding: DisjunctionEncoding,
    tightened_margins: bool,
) -> Result<StlMilp, MilpError> {
    let system = paper_system();
    let formula = paper_formula(tightened_margins);
    let past = vec![vec![-1.5, -0.25, -2.0, -1.0, 0.0, 0.0, 0.0, 0.0]];
    let p = HorizonProblem {
        formula: &formula,
        system: &system,
        past: &past,
        horizon: PAPER_HORIZON,
        offset: None,
    };
    let cost = StlCost {
        input_l1: 1.0,
        goals: vec![GoalCost {
            variables: vec![0, 1],
            point: vec![2.0, 0.0],
            weight: 1.0,
            step: None,
        }],
        input_quadratic: 0.0,
    };
    let settings = EncodeSettings {
        disjunction: encoding,
        ..Default::default()
    };
    encode(&p, &cost, &settings)
}

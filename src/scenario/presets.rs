//! Built-in scenarios: the paper's experiment (Section VI, eq. ex_formula) and two
//! smaller single-agent problems.
//!
//! Choices the paper leaves open (initial states, input bounds, the formation's risk
//! bound, the exact goal cost, state bounds, solver limits) follow issue 5 and are listed
//! in each preset's `description` and in `docs/scenario.md`.

use super::format::{
    Agent, CostSpec, Distribution, DisturbanceSpec, Dynamics, GoalSpec, MpcSpec, RiskBounds,
    Scenario, TighteningSpec,
};
use crate::milp::encode::DisjunctionEncoding;
use crate::milp::BnbSettings;
use crate::risk::TighteningMethod;

/// Names accepted by [`preset`].
pub const PRESETS: &[&str] = &["paper", "reach-avoid", "narrow-passage"];

/// The built-in scenario of that name.
///
/// ```
/// let s = riskstl::scenario::preset("reach-avoid").unwrap();
/// assert_eq!(s.agents.len(), 1);
/// assert!(riskstl::scenario::preset("nope").is_none());
/// ```
pub fn preset(name: &str) -> Option<Scenario> {
    match name {
        "paper" => Some(paper()),
        "reach-avoid" => Some(reach_avoid()),
        "narrow-passage" => Some(narrow_passage()),
        _ => None,
    }
}

/// The formula of eq. ex_formula with α1..α16 in the paper's order (each comparison is
/// normalised by the parser to α(x) ≥ 0: `x1 <= -0.5` is α1 = −x1 − 0.5, ...).
pub const PAPER_FORMULA: &str = "\
# eq. (ex_formula): two agents avoid the unit square at (0,0), agent 1 reaches the unit
# square at (2,0) during [2,3] s, and the agents stay within infinity-distance 1.
let avoid1 = x1 <= -0.5 | x1 >= 0.5 | y1 <= -0.5 | y1 >= 0.5;      # alpha1..alpha4
let avoid2 = x2 <= -0.5 | x2 >= 0.5 | y2 <= -0.5 | y2 >= 0.5;      # alpha5..alpha8
let reach = x1 >= 1.5 & x1 <= 2.5 & y1 >= -0.5 & y1 <= 0.5;        # alpha9..alpha12
let formation = x1 - x2 <= 1 & x1 - x2 >= -1 & y1 - y2 <= 1 & y1 - y2 >= -1; # alpha13..16
let safety = G[0,3](avoid1 & avoid2);
let goal = F[2,3] reach;
let keep_formation = G[1,3] formation;
safety & goal & keep_formation
";

fn double_integrator(name: &str, x: f64, y: f64, amax: f64) -> Agent {
    Agent {
        name: name.into(),
        dynamics: Dynamics::DoubleIntegrator2d,
        initial_state: vec![x, y, 0.0, 0.0],
        input_bounds: Some(vec![(Some(-amax), Some(amax)); 2]),
        state_bounds: Some(vec![
            (Some(-5.0), Some(5.0)),
            (Some(-5.0), Some(5.0)),
            (Some(-3.0), Some(3.0)),
            (Some(-3.0), Some(3.0)),
        ]),
        position: None,
    }
}

fn solver_with(node_limit: usize) -> BnbSettings {
    BnbSettings {
        node_limit,
        ..solver()
    }
}

fn solver() -> BnbSettings {
    // node_limit bounds the work deterministically (the time limit is only a safety net:
    // results must not depend on timing); a 1% gap is plenty for a receding horizon
    BnbSettings {
        node_limit: 300,
        time_limit: 30.0,
        abs_gap: 1e-6,
        rel_gap: 1e-2,
        int_tol: 1e-6,
        ..BnbSettings::default()
    }
}

fn paper() -> Scenario {
    let definitions = [
        ("avoid1", 0.1),
        ("avoid2", 0.1),
        ("reach", 0.5),
        ("formation", 0.5),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    Scenario {
        name: "paper".into(),
        description: "Section VI of the paper, eq. (ex_formula). Two 2-D double integrators \
            (states x,y,vx,vy; inputs ax,ay) simulated at 0.1 s, MPC every 0.2 s. Choices the \
            paper does not state (issue 5): agent 1 starts at (-1.5,-0.25), agent 2 at (-2,-1), \
            both at rest; |ax|,|ay| <= 2 m/s^2; positions in [-5,5] m and velocities in [-3,3] \
            m/s (bounds for big-M); Student-t(3) noise scaled to variance 0.005 on the four \
            velocity states at every 0.1 s step; delta = 0.1 for the obstacle predicates \
            (avoid1, avoid2), 0.5 for the goal (reach) and 0.5 for the formation; DR-VaR \
            margins (Lemma 1) saturated after 1 s; cost = sum of |u|_1 over the plan + the \
            1-norm distance of agent 1's final position to (2,0), both weight 1; plans end at \
            len(phi) = 3 s (15 control steps, 15 solves per run); branch and bound limited to \
            300 nodes and a 1% gap per solve (deterministic); 100 runs per type, seed 1."
            .into(),
        model_step: 0.1,
        control_period: 0.2,
        agents: vec![
            double_integrator("1", -1.5, -0.25, 2.0),
            double_integrator("2", -2.0, -1.0, 2.0),
        ],
        disturbance: Some(DisturbanceSpec {
            distribution: Distribution::StudentT { nu: 3.0 },
            variance: Some(0.005),
            states: Some(["vx1", "vy1", "vx2", "vy2"].map(String::from).to_vec()),
            covariance: None,
            mean: None,
        }),
        formula: PAPER_FORMULA.into(),
        risk_bounds: RiskBounds {
            default: None,
            definitions,
        },
        tightening: TighteningSpec {
            method: TighteningMethod::DrVar,
            saturate_after: Some(1.0),
            ..TighteningSpec::default()
        },
        mpc: MpcSpec {
            horizon: None,
            encoding: DisjunctionEncoding::BigM,
        },
        cost: CostSpec {
            input_l1: 1.0,
            goals: vec![GoalSpec {
                states: vec!["x1".into(), "y1".into()],
                point: vec![2.0, 0.0],
                weight: 1.0,
                at: None,
            }],
            input_quadratic: 0.0,
        },
        solver: solver(),
        runs: 100,
        seed: 1,
    }
}

fn reach_avoid() -> Scenario {
    Scenario {
        name: "reach-avoid".into(),
        description:
            "One 2-D double integrator from (0,1.5) at rest must avoid the square \
            [1,2]x[1,2] for 3 s and be in the target [3,4]x[1,2] some time in [2,3] s. \
            |a| <= 2 per axis, Gaussian noise of variance 0.002 on the velocities, \
            delta = 0.05 on the obstacle (annotation in the text), 0.2 on the target \
            (risk_bounds), DR-VaR margins saturated after 1 s; cost = sum |u|_1 + distance \
            of the final position to (3.5,1.5); branch and bound limited to 120 nodes and a 1% gap."
                .into(),
        model_step: 0.1,
        control_period: 0.2,
        agents: vec![double_integrator("", 0.0, 1.5, 2.0)],
        disturbance: Some(DisturbanceSpec {
            distribution: Distribution::Gaussian,
            variance: Some(0.002),
            states: Some(vec!["vx".into(), "vy".into()]),
            covariance: None,
            mean: None,
        }),
        formula: "let avoid [delta = 0.05] = x <= 1 | x >= 2 | y <= 1 | y >= 2;\n\
                  let target = x >= 3 & x <= 4 & y >= 1 & y <= 2;\n\
                  let safe = G[0,3] avoid;\n\
                  let arrive = F[2,3] target;\n\
                  safe & arrive\n"
            .into(),
        risk_bounds: RiskBounds {
            default: None,
            definitions: [("target".to_string(), 0.2)].into_iter().collect(),
        },
        tightening: TighteningSpec {
            saturate_after: Some(1.0),
            ..TighteningSpec::default()
        },
        mpc: MpcSpec::default(),
        cost: CostSpec {
            input_l1: 1.0,
            goals: vec![GoalSpec {
                states: vec!["x".into(), "y".into()],
                point: vec![3.5, 1.5],
                weight: 1.0,
                at: None,
            }],
            input_quadratic: 0.0,
        },
        solver: solver_with(120),
        runs: 50,
        seed: 7,
    }
}

fn narrow_passage() -> Scenario {
    Scenario {
        name: "narrow-passage".into(),
        description: "A 2-D single integrator (states x,y; inputs vx,vy with |v| <= 1.5) \
            passes a gap |y| < 0.3 between two walls occupying 1 <= x <= 2 and must be in \
            [3,3.6]x[-0.5,0.5] some time in [3,4] s. Uniform noise of variance 0.0002 on both \
            positions; delta = 0.05 for the walls, 0.3 for the target (default); DR-VaR \
            margins saturated after 0.6 s; cost = sum |u|_1 + distance to (3.3,0); branch and bound limited to 120 nodes and a 1% gap."
            .into(),
        model_step: 0.1,
        control_period: 0.2,
        agents: vec![Agent {
            name: String::new(),
            dynamics: Dynamics::SingleIntegrator,
            initial_state: vec![0.0, 1.0],
            input_bounds: Some(vec![(Some(-1.5), Some(1.5)); 2]),
            state_bounds: Some(vec![(Some(-5.0), Some(5.0)); 2]),
            position: None,
        }],
        disturbance: Some(DisturbanceSpec {
            distribution: Distribution::Uniform,
            variance: Some(0.0002),
            states: None,
            covariance: None,
            mean: None,
        }),
        formula: "let wall_top = x <= 1 | x >= 2 | y <= 0.3;\n\
                  let wall_bottom = x <= 1 | x >= 2 | y >= -0.3;\n\
                  let target = x >= 3 & x <= 3.6 & y >= -0.5 & y <= 0.5;\n\
                  let pass = G[0,4](wall_top & wall_bottom);\n\
                  let arrive = F[3,4] target;\n\
                  pass & arrive\n"
            .into(),
        risk_bounds: RiskBounds {
            default: Some(0.3),
            definitions: [("wall_top", 0.05), ("wall_bottom", 0.05)]
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        },
        tightening: TighteningSpec {
            saturate_after: Some(0.6),
            ..TighteningSpec::default()
        },
        mpc: MpcSpec::default(),
        cost: CostSpec {
            input_l1: 1.0,
            goals: vec![GoalSpec {
                states: vec!["x".into(), "y".into()],
                point: vec![3.3, 0.0],
                weight: 1.0,
                at: None,
            }],
            input_quadratic: 0.0,
        },
        solver: solver_with(120),
        runs: 50,
        seed: 3,
    }
}

//! A synthetic STL-like MILP for benchmarks and tests (not the paper's encoder; see
//! `riskstl::milp::encode` and [`super::paper`] for that).
//!
//! `agents` planar double integrators (`p_{k+1} = p_k + dt v_k + dt^2/2 u_k`,
//! `v_{k+1} = v_k + dt u_k`, `|u| <= 2`, `|v| <= 5`, `|p| <= 10`) over `steps` knots with
//! `dt = 0.2`, starting at rest, must satisfy
//! `G[0,T] (avoid_1 ∧ avoid_2) ∧ F[2,3] reach`, where `avoid_i` (outside an axis-aligned
//! box) is a disjunction of four half-planes — one binary per half-plane and step, with the
//! textbook big-M rows `h(p) <= M (1 - z)`, `M = 100`, and `sum z >= 1` — and `reach`
//! (inside the goal box at some knot of `[2, 3]` s) is a disjunction over knots. The cost is
//! `sum |u|` (split into `t >= ±u`) plus the 1-norm distance of the final position to the
//! goal's centre, the structure of the paper's MPC step (Sec. "Case study").

use riskstl::milp::MilpProblem;

const DT: f64 = 0.2;
const BIG_M: f64 = 100.0;

/// `x_lo <= px <= x_hi` and `y_lo <= py <= y_hi`.
#[derive(Clone, Copy)]
struct BoxRegion {
    x: (f64, f64),
    y: (f64, f64),
}

const OBSTACLES: [BoxRegion; 2] = [
    BoxRegion {
        x: (1.5, 3.0),
        y: (1.5, 3.0),
    },
    BoxRegion {
        x: (3.5, 4.5),
        y: (-1.0, 2.5),
    },
];
const GOAL: BoxRegion = BoxRegion {
    x: (4.0, 5.0),
    y: (4.0, 5.0),
};

/// The avoid/reach MILP for `agents` (>= 1) double integrators over `steps` (>= 2) knots.
pub fn avoid_reach(agents: usize, steps: usize) -> MilpProblem {
    let mut p = MilpProblem::new(format!("avoid_reach_{agents}x{steps}"));
    for a in 0..agents {
        agent(&mut p, a, steps.max(2));
    }
    p
}

fn agent(p: &mut MilpProblem, a: usize, steps: usize) {
    let start_y = a as f64 * 0.5;
    // position/velocity variables per knot
    let mut st = Vec::with_capacity(steps);
    for k in 0..steps {
        let (lo, hi) = if k == 0 { (0.0, 0.0) } else { (-10.0, 10.0) };
        let px = p.add_continuous(format!("a{a}_px{k}"), lo, hi);
        let (ylo, yhi) = if k == 0 {
            (start_y, start_y)
        } else {
            (-10.0, 10.0)
        };
        let py = p.add_continuous(format!("a{a}_py{k}"), ylo, yhi);
        let (vlo, vhi) = if k == 0 { (0.0, 0.0) } else { (-5.0, 5.0) };
        let vx = p.add_continuous(format!("a{a}_vx{k}"), vlo, vhi);
        let vy = p.add_continuous(format!("a{a}_vy{k}"), vlo, vhi);
        st.push([px, py, vx, vy]);
    }
    for k in 0..steps - 1 {
        let [px, py, vx, vy] = st[k];
        let [nx, ny, nvx, nvy] = st[k + 1];
        for (d, (pos, vel, npos, nvel)) in [(px, vx, nx, nvx), (py, vy, ny, nvy)]
            .into_iter()
            .enumerate()
        {
            let u = p.add_continuous(format!("a{a}_u{d}_{k}"), -2.0, 2.0);
            let t = p.add_continuous(format!("a{a}_t{d}_{k}"), 0.0, 2.0);
            p.objective.push((t, 1.0));
            p.add_ge(format!("a{a}_tp{d}_{k}"), vec![(t, 1.0), (u, -1.0)], 0.0);
            p.add_ge(format!("a{a}_tn{d}_{k}"), vec![(t, 1.0), (u, 1.0)], 0.0);
            p.add_eq(
                format!("a{a}_dp{d}_{k}"),
                vec![(npos, 1.0), (pos, -1.0), (vel, -DT), (u, -0.5 * DT * DT)],
                0.0,
            );
            p.add_eq(
                format!("a{a}_dv{d}_{k}"),
                vec![(nvel, 1.0), (vel, -1.0), (u, -DT)],
                0.0,
            );
        }
    }
    for (o, ob) in OBSTACLES.iter().enumerate() {
        for (k, s) in st.iter().enumerate() {
            outside(p, &format!("a{a}_o{o}_{k}"), s[0], s[1], ob);
        }
    }
    // F[2,3] reach: some knot with time in [2, 3] s is inside the goal
    let first = ((2.0 / DT) as usize).min(steps - 1);
    let mut any = Vec::new();
    for (k, s) in st.iter().enumerate().skip(first) {
        let z = p.add_binary(format!("a{a}_reach{k}"));
        any.push((z, 1.0));
        let m = BIG_M;
        // px >= x_lo - M(1-z)  <=>  px - M z >= x_lo - M, etc.
        p.add_ge(
            format!("a{a}_rxl{k}"),
            vec![(s[0], 1.0), (z, -m)],
            GOAL.x.0 - m,
        );
        p.add_le(
            format!("a{a}_rxh{k}"),
            vec![(s[0], 1.0), (z, m)],
            GOAL.x.1 + m,
        );
        p.add_ge(
            format!("a{a}_ryl{k}"),
            vec![(s[1], 1.0), (z, -m)],
            GOAL.y.0 - m,
        );
        p.add_le(
            format!("a{a}_ryh{k}"),
            vec![(s[1], 1.0), (z, m)],
            GOAL.y.1 + m,
        );
    }
    p.add_ge(format!("a{a}_reach"), any, 1.0);
    // 1-norm distance of the final position to the goal centre
    let last = st[steps - 1];
    for (d, c) in [
        (0, 0.5 * (GOAL.x.0 + GOAL.x.1)),
        (1, 0.5 * (GOAL.y.0 + GOAL.y.1)),
    ] {
        let e = p.add_continuous(format!("a{a}_e{d}"), 0.0, 30.0);
        p.objective.push((e, 1.0));
        p.add_ge(format!("a{a}_ep{d}"), vec![(e, 1.0), (last[d], -1.0)], -c);
        p.add_ge(format!("a{a}_en{d}"), vec![(e, 1.0), (last[d], 1.0)], c);
    }
}

/// `(px, py)` outside `b`: one of four half-planes, big-M.
fn outside(p: &mut MilpProblem, name: &str, px: usize, py: usize, b: &BoxRegion) {
    let m = BIG_M;
    let z: Vec<usize> = (0..4)
        .map(|i| p.add_binary(format!("{name}_z{i}")))
        .collect();
    // px <= x_lo + M(1 - z0)
    p.add_le(format!("{name}_l"), vec![(px, 1.0), (z[0], m)], b.x.0 + m);
    // px >= x_hi - M(1 - z1)
    p.add_ge(format!("{name}_r"), vec![(px, 1.0), (z[1], -m)], b.x.1 - m);
    p.add_le(format!("{name}_b"), vec![(py, 1.0), (z[2], m)], b.y.0 + m);
    p.add_ge(format!("{name}_t"), vec![(py, 1.0), (z[3], -m)], b.y.1 - m);
    p.add_ge(
        format!("{name}_or"),
        z.iter().map(|&j| (j, 1.0)).collect(),
        1.0,
    );
}

//! The cost of [`StlCost`]: `input_l1 Σ_t |u_t|_1` and the goal terms
//! `w Σ_i |x_{s,i} - g_i|` by the standard epigraph reformulations `s >= ±u`,
//! `d >= ±(x_i - g_i)` (minimised, so `s = |u|`, `d = |x - g|` at an optimum), and
//! `input_quadratic Σ u²` as the diagonal `P = 2 w I` of `1/2 uᵀ P u`.

use super::builder::Encoder;
use super::{GoalCost, StlCost};
use crate::milp::model::{MilpError, VarKind};

impl Encoder<'_> {
    /// Add the cost of [`StlCost`].
    pub(crate) fn add_cost(&mut self, cost: &StlCost) -> Result<(), MilpError> {
        let sys = self.p.system;
        for (name, w) in [
            ("input_l1", cost.input_l1),
            ("input_quadratic", cost.input_quadratic),
        ] {
            if !w.is_finite() || w < 0.0 {
                return Err(MilpError::Encoding(format!(
                    "cost weight {name} = {w} must be finite and >= 0"
                )));
            }
        }
        if cost.input_l1 > 0.0 {
            for k in 0..self.input_vars.len() {
                for j in 0..sys.n_inputs() {
                    let u = self.input_vars[k][j];
                    let val = self.value_of(u).abs();
                    let s = self.var(
                        format!("abs_u[{}][{j}]", self.t0 + k),
                        VarKind::Continuous,
                        0.0,
                        f64::INFINITY,
                        val,
                    );
                    self.prob.add_ge(
                        format!("abs_u+[{}][{j}]", self.t0 + k),
                        vec![(s, 1.0), (u, -1.0)],
                        0.0,
                    );
                    self.prob.add_ge(
                        format!("abs_u-[{}][{j}]", self.t0 + k),
                        vec![(s, 1.0), (u, 1.0)],
                        0.0,
                    );
                    self.prob.objective.push((s, cost.input_l1));
                }
            }
        }
        if cost.input_quadratic > 0.0 {
            for row in &self.input_vars {
                for &u in row {
                    self.prob.quadratic.push((u, u, 2.0 * cost.input_quadratic));
                }
            }
        }
        for (g_idx, g) in cost.goals.iter().enumerate() {
            self.add_goal(g_idx, g)?;
        }
        Ok(())
    }

    fn add_goal(&mut self, g_idx: usize, g: &GoalCost) -> Result<(), MilpError> {
        let n = self.p.system.n_states();
        let step = g.step.unwrap_or(self.p.horizon);
        if step > self.p.horizon
            || g.variables.len() != g.point.len()
            || g.variables.iter().any(|&i| i >= n)
            || !g.weight.is_finite()
            || g.weight < 0.0
            || g.point.iter().any(|v| !v.is_finite())
        {
            return Err(MilpError::Encoding(format!(
                "goal cost {g_idx}: step beyond the horizon, mismatched lengths, bad index or non-finite value"
            )));
        }
        for (&i, &gi) in g.variables.iter().zip(&g.point) {
            if step <= self.t0 {
                self.prob.objective_offset += g.weight * (self.p.past[step][i] - gi).abs();
                continue;
            }
            let x = self.state_vars[step][i];
            let val = (self.value_of(x) - gi).abs();
            let d = self.var(
                format!("goal{g_idx}[{step}][{i}]"),
                VarKind::Continuous,
                0.0,
                f64::INFINITY,
                val,
            );
            self.prob.add_ge(
                format!("goal{g_idx}+[{step}][{i}]"),
                vec![(d, 1.0), (x, -1.0)],
                -gi,
            );
            self.prob.add_ge(
                format!("goal{g_idx}-[{step}][{i}]"),
                vec![(d, 1.0), (x, 1.0)],
                gi,
            );
            self.prob.objective.push((d, g.weight));
        }
        Ok(())
    }
}

//! The encoder's state: the program under construction, state/input variables,
//! dynamics rows, the cost, and (for warm starts) the value of every variable created.
//!
//! Variables: `x_t` for `t = 0..=horizon` (fixed to `past` for `t <= t0`, bounded by
//! the state box after), `u_t` for `t = t0..horizon` in the input box, and the rows
//! `x_{t+1} = A_t x_t + B_t u_t + w̄` for `t >= t0` (eq. x_det_sys).

use super::bounds::{propagate, Iv, RhoBounds};
use super::{EncodeMode, EncodeSettings, HorizonProblem};
use crate::milp::model::{MilpError, MilpProblem, VarKind};
use crate::stl::Formula;

/// A plan: states for every step and inputs for the free steps.
pub(crate) type Plan<'a> = (&'a [Vec<f64>], &'a [Vec<f64>]);

/// Maximum formula nesting accepted (the encoder recurses over the formula).
pub(crate) const MAX_DEPTH: usize = 200;

/// The robustness target `r` of the constraints `r <= ρ(φ, t)`: the constant 0 in
/// satisfy mode, a variable in robustness mode.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Target {
    /// The variable, if any.
    pub var: Option<usize>,
    /// Lower bound of `r`.
    pub lo: f64,
    /// Upper bound of `r`.
    pub hi: f64,
    /// Value of `r` in a valuation pass.
    pub value: f64,
}

/// An indicator `z` in `[0, 1]`: when `z = 1` the constraint it guards must hold.
/// `var == None` is the constant 1.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ind {
    /// The variable, if any.
    pub var: Option<usize>,
    /// Its value in a valuation pass (0 or 1).
    pub value: f64,
}

impl Ind {
    /// The constant 1.
    pub(crate) const ONE: Ind = Ind {
        var: None,
        value: 1.0,
    };
}

/// The encoder.
pub(crate) struct Encoder<'p> {
    pub p: &'p HorizonProblem<'p>,
    pub settings: &'p EncodeSettings,
    pub prob: MilpProblem,
    /// Variable values of a valuation pass (warm start), parallel to `prob.vars`.
    pub values: Option<Vec<f64>>,
    pub t0: usize,
    pub state_vars: Vec<Vec<usize>>,
    pub input_vars: Vec<Vec<usize>>,
    /// Robustness intervals over the per-step state boxes (for big-M and folding).
    pub bounds: RhoBounds,
    /// Robustness values on the valuation trace (point boxes).
    pub trace_rho: Option<RhoBounds>,
    pub r: Target,
    pub robustness_var: Option<usize>,
    pub infeasible_marked: bool,
}

fn finite_or_inf(v: f64) -> bool {
    !v.is_nan()
}

/// Check the formula: NNF operators only, predicate indices `< n`, finite data,
/// depth at most [`MAX_DEPTH`]; returns `len(φ)`.
pub(crate) fn validate_formula(f: &Formula, n: usize, depth: usize) -> Result<usize, MilpError> {
    if depth > MAX_DEPTH {
        return Err(MilpError::Encoding(format!(
            "formula nesting deeper than {MAX_DEPTH}"
        )));
    }
    let check_pred = |p: &crate::stl::Predicate| -> Result<usize, MilpError> {
        let ok = p.constant.is_finite()
            && p.margin.iter().all(|m| m.is_finite())
            && p.coeffs.iter().all(|&(i, c)| i < n && c.is_finite());
        if ok {
            Ok(0)
        } else {
            Err(MilpError::Encoding(format!(
                "predicate with a non-finite value or a variable index >= {n}"
            )))
        }
    };
    let d = depth + 1;
    match f {
        Formula::True | Formula::False => Ok(0),
        Formula::Pred(p) | Formula::NotPred(p) => check_pred(p),
        Formula::And(cs) | Formula::Or(cs) => cs
            .iter()
            .try_fold(0, |m, c| Ok(m.max(validate_formula(c, n, d)?))),
        Formula::Always(iv, c) | Formula::Eventually(iv, c) => {
            check_interval(iv.a, iv.b)?;
            Ok(iv.b + validate_formula(c, n, d)?)
        }
        Formula::Until(iv, l, r) | Formula::Release(iv, l, r) => {
            check_interval(iv.a, iv.b)?;
            Ok(iv.b + validate_formula(l, n, d)?.max(validate_formula(r, n, d)?))
        }
        Formula::Not(_) | Formula::Implies(_, _) => Err(MilpError::Encoding(
            "formula is not in negation normal form (use Formula::nnf first)".into(),
        )),
    }
}

fn check_interval(a: usize, b: usize) -> Result<(), MilpError> {
    if a > b {
        Err(MilpError::Encoding(format!(
            "interval [{a}, {b}] has a > b"
        )))
    } else {
        Ok(())
    }
}

impl<'p> Encoder<'p> {
    /// Validate the problem, create state and input variables and the dynamics.
    ///
    /// `trace`: states and inputs of a plan for a valuation (warm-start) pass.
    pub(crate) fn new(
        p: &'p HorizonProblem<'p>,
        settings: &'p EncodeSettings,
        trace: Option<Plan<'_>>,
    ) -> Result<Self, MilpError> {
        let sys = p.system;
        let (n, m) = (sys.n_states(), sys.n_inputs());
        check_system(p)?;
        let len = validate_formula(p.formula, n, 0)?;
        if p.horizon < len {
            return Err(MilpError::Encoding(format!(
                "horizon {} is shorter than the formula length {len}",
                p.horizon
            )));
        }
        let t0 = p.past.len() - 1;
        let mut enc = Encoder {
            p,
            settings,
            prob: MilpProblem::new("stl"),
            values: trace.map(|_| Vec::new()),
            t0,
            state_vars: Vec::new(),
            input_vars: Vec::new(),
            bounds: RhoBounds::new(Vec::new()),
            trace_rho: None,
            r: Target {
                var: None,
                lo: 0.0,
                hi: 0.0,
                value: 0.0,
            },
            robustness_var: None,
            infeasible_marked: false,
        };
        if let Some((xs, us)) = trace {
            if xs.len() != p.horizon + 1
                || xs.iter().any(|x| x.len() != n)
                || us.len() != p.horizon - t0
                || us.iter().any(|u| u.len() != m)
            {
                return Err(MilpError::Encoding("plan has the wrong shape".into()));
            }
            enc.trace_rho = Some(RhoBounds::new(
                xs.iter()
                    .map(|x| x.iter().map(|&v| (v, v)).collect())
                    .collect(),
            ));
        }
        enc.add_states_inputs(trace)?;
        enc.add_dynamics();
        Ok(enc)
    }

    /// Add a variable (with its valuation value when in a valuation pass).
    pub(crate) fn var(
        &mut self,
        name: String,
        kind: VarKind,
        lo: f64,
        hi: f64,
        value: f64,
    ) -> usize {
        if let Some(v) = self.values.as_mut() {
            v.push(value);
        }
        self.prob.add_var(name, kind, lo, hi)
    }

    /// Whether this is a valuation pass.
    pub(crate) fn valuing(&self) -> bool {
        self.values.is_some()
    }

    /// Robustness of `f` at `t` on the valuation trace (`+inf` outside a valuation).
    pub(crate) fn value_rho(&mut self, f: &Formula, t: usize) -> f64 {
        match self.trace_rho.as_mut() {
            Some(rb) => rb.get(f, t).0,
            None => f64::INFINITY,
        }
    }

    /// Interval of `ρ(f, t)` over the state boxes.
    pub(crate) fn rho_bounds(&mut self, f: &Formula, t: usize) -> Iv {
        self.bounds.get(f, t)
    }

    fn add_states_inputs(&mut self, trace: Option<Plan<'_>>) -> Result<(), MilpError> {
        let sys = self.p.system;
        let (n, m) = (sys.n_states(), sys.n_inputs());
        let t0 = self.t0;
        let input_box: Vec<Iv> = sys.input_bounds().to_vec();
        let mut boxes: Vec<Vec<Iv>> = self
            .p
            .past
            .iter()
            .map(|x| x.iter().map(|&v| (v, v)).collect())
            .collect();
        for t in t0..self.p.horizon {
            let prev = boxes.last().cloned().unwrap_or_default();
            let (next, empty) = propagate(
                sys.a_at(t),
                sys.b_at(t),
                &prev,
                &input_box,
                self.p.offset,
                sys.state_bounds(),
            );
            if empty {
                self.mark_infeasible("reachable set and state box are disjoint");
            }
            boxes.push(next);
        }
        for t in 0..=self.p.horizon {
            let row: Vec<usize> = (0..n)
                .map(|i| {
                    let val = trace.map_or(0.0, |(xs, _)| xs[t][i]);
                    let (lo, hi) = if t <= t0 {
                        (self.p.past[t][i], self.p.past[t][i])
                    } else {
                        sys.state_bounds()[i]
                    };
                    self.var(format!("x[{t}][{i}]"), VarKind::Continuous, lo, hi, val)
                })
                .collect();
            self.state_vars.push(row);
        }
        for t in t0..self.p.horizon {
            let row: Vec<usize> = (0..m)
                .map(|j| {
                    let val = trace.map_or(0.0, |(_, us)| us[t - t0][j]);
                    let (lo, hi) = sys.input_bounds()[j];
                    self.var(format!("u[{t}][{j}]"), VarKind::Continuous, lo, hi, val)
                })
                .collect();
            self.input_vars.push(row);
        }
        self.bounds = RhoBounds::new(boxes);
        Ok(())
    }

    fn add_dynamics(&mut self) {
        let sys = self.p.system;
        let (n, m) = (sys.n_states(), sys.n_inputs());
        for t in self.t0..self.p.horizon {
            let (a, b) = (sys.a_at(t), sys.b_at(t));
            for i in 0..n {
                let mut coeffs = vec![(self.state_vars[t + 1][i], 1.0)];
                for j in 0..n {
                    if a[(i, j)] != 0.0 {
                        coeffs.push((self.state_vars[t][j], -a[(i, j)]));
                    }
                }
                for k in 0..m {
                    if b[(i, k)] != 0.0 {
                        coeffs.push((self.input_vars[t - self.t0][k], -b[(i, k)]));
                    }
                }
                let w = self.p.offset.map_or(0.0, |o| o[i]);
                self.prob.add_eq(format!("dyn[{t}][{i}]"), coeffs, w);
            }
        }
    }

    /// Make the program infeasible (once): a variable fixed to 0 that must be >= 1.
    pub(crate) fn mark_infeasible(&mut self, why: &str) {
        if self.infeasible_marked {
            return;
        }
        self.infeasible_marked = true;
        let v = self.var(
            format!("infeasible: {why}"),
            VarKind::Continuous,
            0.0,
            0.0,
            0.0,
        );
        self.prob
            .add_ge(format!("infeasible: {why}"), vec![(v, 1.0)], 1.0);
    }

    /// Create the robustness variable (robustness mode) with bounds from the formula's
    /// robustness interval and the objective term `-weight * r`.
    pub(crate) fn add_robustness_target(&mut self) -> Result<(), MilpError> {
        let EncodeMode::Robustness { weight } = self.settings.mode else {
            return Ok(());
        };
        if !weight.is_finite() || weight < 0.0 {
            return Err(MilpError::Encoding(format!(
                "robustness weight {weight} must be finite and >= 0"
            )));
        }
        let (rlo, rhi) = self.bounds.get(self.p.formula, 0);
        let mut lo = if self.settings.allow_negative_robustness {
            rlo
        } else {
            rlo.max(0.0)
        };
        let mut hi = rhi;
        if hi == f64::NEG_INFINITY {
            // ρ ≡ -inf (the formula is decided false): no finite r exists.
            self.mark_infeasible("the formula cannot hold (robustness -inf)");
            (lo, hi) = (0.0, 0.0);
        }
        if lo == f64::INFINITY {
            // ρ ≡ +inf (the formula is decided true): r is unbounded above.
            lo = if self.settings.allow_negative_robustness {
                f64::NEG_INFINITY
            } else {
                0.0
            };
        }
        let value = match self.trace_rho.as_mut() {
            Some(tb) => tb.get(self.p.formula, 0).0.clamp(lo, hi.max(lo)),
            None => 0.0,
        };
        if hi < lo {
            self.mark_infeasible("robustness upper bound below its lower bound");
        }
        let v = self.var("r".into(), VarKind::Continuous, lo, hi.max(lo), value);
        if weight != 0.0 {
            self.prob.objective.push((v, -weight));
        }
        self.r = Target {
            var: Some(v),
            lo,
            hi: hi.max(lo),
            value,
        };
        self.robustness_var = Some(v);
        Ok(())
    }

    /// Value of variable `j` in the valuation pass (0 otherwise).
    pub(crate) fn value_of(&self, j: usize) -> f64 {
        self.values
            .as_ref()
            .and_then(|v| v.get(j))
            .copied()
            .unwrap_or(0.0)
    }
}

/// Check dimensions and finiteness of the system, past and offset.
fn check_system(p: &HorizonProblem<'_>) -> Result<(), MilpError> {
    let sys = p.system;
    let (n, m) = (sys.n_states(), sys.n_inputs());
    let bad = |s: &str| Err(MilpError::Encoding(s.to_string()));
    if sys.a_matrices().is_empty() || sys.b_matrices().is_empty() {
        return bad("system has no A or B matrix");
    }
    if sys
        .a_matrices()
        .iter()
        .any(|a| a.nrows() != n || a.ncols() != n || a.iter().any(|v| !v.is_finite()))
    {
        return bad("an A matrix is not n x n or has a non-finite entry");
    }
    if sys
        .b_matrices()
        .iter()
        .any(|b| b.nrows() != n || b.ncols() != m || b.iter().any(|v| !v.is_finite()))
    {
        return bad("a B matrix is not n x m or has a non-finite entry");
    }
    let bounds_ok = |bs: &[(f64, f64)], k: usize| {
        bs.len() == k
            && bs
                .iter()
                .all(|&(l, h)| finite_or_inf(l) && finite_or_inf(h) && l <= h)
    };
    if !bounds_ok(sys.state_bounds(), n) || !bounds_ok(sys.input_bounds(), m) {
        return bad("state or input bounds have the wrong length, NaN, or lower > upper");
    }
    if p.past.is_empty()
        || p.past
            .iter()
            .any(|x| x.len() != n || x.iter().any(|v| !v.is_finite()))
    {
        return bad(
            "past must hold at least the current state, each of the state dimension and finite",
        );
    }
    if p.past.len() - 1 > p.horizon {
        return bad("past is longer than the horizon");
    }
    if let Some(o) = p.offset {
        if o.len() != n || o.iter().any(|v| !v.is_finite()) {
            return bad("offset must have the state dimension and be finite");
        }
    }
    Ok(())
}

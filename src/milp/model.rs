//! The solver-neutral sparse MILP model.
//!
//! minimise (or maximise, [`ObjectiveSense`]) `c^T x + c0 (+ 1/2 x^T P x)` subject to
//! `lower_r <= a_r^T x <= upper_r` for every row and `lower_j <= x_j <= upper_j`, with
//! `x_j` integral for binary and integer variables. A bound or side of magnitude at least
//! [`INFINITE_BOUND`] (1e20, as in HiGHS) is infinite; `f64::INFINITY` is the usual way
//! to write one. Solutions report objectives and bounds in the problem's own sense.

use serde::{Deserialize, Serialize};

/// The feasibility tolerance, one for the whole MILP layer (absolute, on row activities
/// and variable bounds): the encoder's folds and big-M room, presolve, propagation and
/// the simplex all accept a value within `FEAS_TOL` of a bound as on the bound's side.
/// See docs/milp.md, "Tolerance policy".
pub const FEAS_TOL: f64 = 1e-6;

/// Bounds and row sides whose magnitude is at least this are infinite (HiGHS's rule);
/// smaller ones are finite. One rule everywhere: the model, MPS, presolve and simplex.
pub const INFINITE_BOUND: f64 = 1e20;

/// Whether `v` counts as an infinite bound (`|v| >= INFINITE_BOUND`).
pub fn is_inf(v: f64) -> bool {
    v.abs() >= INFINITE_BOUND
}

/// Errors of the MILP layer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MilpError {
    /// The model is malformed (bad index, NaN coefficient, lower > upper, ...).
    #[error("invalid model: {0}")]
    InvalidModel(String),
    /// An encoding needs a finite bound that is missing.
    #[error("missing bound: {0}")]
    MissingBound(String),
    /// MPS text could not be read.
    #[error("MPS line {line}: {message}")]
    Mps {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Anything the encoder cannot represent.
    #[error("encoding: {0}")]
    Encoding(String),
}

/// Variable type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VarKind {
    /// Real-valued.
    Continuous,
    /// In {0, 1}.
    Binary,
    /// Integral.
    Integer,
}

/// A decision variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// Name (for debugging and export).
    pub name: String,
    /// Type.
    pub kind: VarKind,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// A linear row `lower <= sum coeffs <= upper`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Name.
    pub name: String,
    /// Sparse coefficients (variable index, value).
    pub coeffs: Vec<(usize, f64)>,
    /// Lower side (may be -inf).
    pub lower: f64,
    /// Upper side (may be +inf).
    pub upper: f64,
}

/// Whether the objective is minimised or maximised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveSense {
    /// Minimise (the default).
    #[default]
    Minimize,
    /// Maximise (MPS `OBJSENSE MAX`).
    Maximize,
}

/// A MILP.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MilpProblem {
    /// Problem name.
    pub name: String,
    /// Minimise or maximise the objective.
    #[serde(default)]
    pub sense: ObjectiveSense,
    /// Variables.
    pub vars: Vec<Variable>,
    /// Rows.
    pub rows: Vec<Row>,
    /// Linear objective (variable index, coefficient).
    pub objective: Vec<(usize, f64)>,
    /// Constant objective term.
    pub objective_offset: f64,
    /// Upper-triangular entries `(i, j, p_ij)`, `i <= j`, of a PSD `P` for `1/2 x^T P x`.
    pub quadratic: Vec<(usize, usize, f64)>,
}

impl MilpProblem {
    /// An empty problem.
    pub fn new(name: impl Into<String>) -> Self {
        MilpProblem {
            name: name.into(),
            ..Default::default()
        }
    }

    /// Add a variable; returns its index.
    pub fn add_var(
        &mut self,
        name: impl Into<String>,
        kind: VarKind,
        lower: f64,
        upper: f64,
    ) -> usize {
        let (lower, upper) = match kind {
            VarKind::Binary => (lower.max(0.0), upper.min(1.0)),
            _ => (lower, upper),
        };
        self.vars.push(Variable {
            name: name.into(),
            kind,
            lower,
            upper,
        });
        self.vars.len() - 1
    }

    /// Add a continuous variable.
    pub fn add_continuous(&mut self, name: impl Into<String>, lower: f64, upper: f64) -> usize {
        self.add_var(name, VarKind::Continuous, lower, upper)
    }

    /// Add a binary variable.
    pub fn add_binary(&mut self, name: impl Into<String>) -> usize {
        self.add_var(name, VarKind::Binary, 0.0, 1.0)
    }

    /// Add a row `lower <= a x <= upper`; returns its index.
    pub fn add_row(
        &mut self,
        name: impl Into<String>,
        coeffs: Vec<(usize, f64)>,
        lower: f64,
        upper: f64,
    ) -> usize {
        self.rows.push(Row {
            name: name.into(),
            coeffs,
            lower,
            upper,
        });
        self.rows.len() - 1
    }

    /// `a x <= rhs`.
    pub fn add_le(
        &mut self,
        name: impl Into<String>,
        coeffs: Vec<(usize, f64)>,
        rhs: f64,
    ) -> usize {
        self.add_row(name, coeffs, f64::NEG_INFINITY, rhs)
    }

    /// `a x >= rhs`.
    pub fn add_ge(
        &mut self,
        name: impl Into<String>,
        coeffs: Vec<(usize, f64)>,
        rhs: f64,
    ) -> usize {
        self.add_row(name, coeffs, rhs, f64::INFINITY)
    }

    /// `a x == rhs`.
    pub fn add_eq(
        &mut self,
        name: impl Into<String>,
        coeffs: Vec<(usize, f64)>,
        rhs: f64,
    ) -> usize {
        self.add_row(name, coeffs, rhs, rhs)
    }

    /// Number of integral (binary or integer) variables.
    pub fn n_integer(&self) -> usize {
        self.vars
            .iter()
            .filter(|v| v.kind != VarKind::Continuous)
            .count()
    }

    /// Objective value `c^T x + c0 + 1/2 x^T P x` at `x`.
    pub fn objective_value(&self, x: &[f64]) -> f64 {
        let lin: f64 = self.objective.iter().map(|&(j, c)| c * x[j]).sum();
        let quad: f64 = self
            .quadratic
            .iter()
            .map(|&(i, j, p)| {
                if i == j {
                    0.5 * p * x[i] * x[i]
                } else {
                    p * x[i] * x[j]
                }
            })
            .sum();
        lin + self.objective_offset + quad
    }

    /// Largest violation of any bound, row or integrality at `x` (0 when feasible).
    pub fn max_violation(&self, x: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for (v, &xj) in self.vars.iter().zip(x) {
            worst = worst.max(v.lower - xj).max(xj - v.upper);
            if v.kind != VarKind::Continuous {
                worst = worst.max((xj - xj.round()).abs());
            }
        }
        for r in &self.rows {
            let ax: f64 = r.coeffs.iter().map(|&(j, c)| c * x[j]).sum();
            worst = worst.max(r.lower - ax).max(ax - r.upper);
        }
        worst
    }

    /// Check indices, finiteness and bound order.
    ///
    /// # Errors
    /// [`MilpError::InvalidModel`] naming the first offending variable or row.
    pub fn validate(&self) -> Result<(), MilpError> {
        let n = self.vars.len();
        for v in &self.vars {
            if v.lower.is_nan()
                || v.upper.is_nan()
                || v.lower > v.upper
                || v.lower >= INFINITE_BOUND
                || v.upper <= -INFINITE_BOUND
            {
                return Err(MilpError::InvalidModel(format!(
                    "variable '{}' has bounds [{}, {}]",
                    v.name, v.lower, v.upper
                )));
            }
        }
        for r in &self.rows {
            if r.lower.is_nan()
                || r.upper.is_nan()
                || r.lower > r.upper
                || r.lower >= INFINITE_BOUND
                || r.upper <= -INFINITE_BOUND
            {
                return Err(MilpError::InvalidModel(format!(
                    "row '{}' has sides [{}, {}]",
                    r.name, r.lower, r.upper
                )));
            }
            for &(j, c) in &r.coeffs {
                if j >= n || !c.is_finite() {
                    return Err(MilpError::InvalidModel(format!(
                        "row '{}' has coefficient {} on variable index {}",
                        r.name, c, j
                    )));
                }
            }
        }
        for &(j, c) in &self.objective {
            if j >= n || !c.is_finite() {
                return Err(MilpError::InvalidModel(format!(
                    "objective has coefficient {} on variable index {}",
                    c, j
                )));
            }
        }
        for &(i, j, p) in &self.quadratic {
            if i > j || j >= n || !p.is_finite() {
                return Err(MilpError::InvalidModel(format!(
                    "quadratic entry ({}, {}, {}) is not upper-triangular or out of range",
                    i, j, p
                )));
            }
        }
        if !self.objective_offset.is_finite() {
            return Err(MilpError::InvalidModel(
                "objective offset is not finite".into(),
            ));
        }
        if self.sense == ObjectiveSense::Maximize && !self.quadratic.is_empty() {
            return Err(MilpError::InvalidModel(
                "a quadratic objective must be minimised (maximising a convex quadratic is not a convex problem)".into(),
            ));
        }
        Ok(())
    }
}

impl MilpProblem {
    /// Whether `x` meets every bound and row within `tol` (absolute, plus the rounding
    /// error of the row's dot product, `1e-14 · (|side| + Σ|a_j x_j|)`); integrality is
    /// not checked. Infinite sides (`|side| >= INFINITE_BOUND`) are not constraints.
    pub fn is_feasible_within(&self, x: &[f64], tol: f64) -> bool {
        if x.len() != self.vars.len() || x.iter().any(|v| !v.is_finite()) {
            return false;
        }
        for (v, &xj) in self.vars.iter().zip(x) {
            let slack = tol + 1e-14 * xj.abs();
            if (!is_inf(v.lower) && xj < v.lower - slack)
                || (!is_inf(v.upper) && xj > v.upper + slack)
            {
                return false;
            }
        }
        for r in &self.rows {
            let (mut ax, mut mag) = (0.0, 0.0);
            for &(j, c) in &r.coeffs {
                let t = c * x[j];
                ax += t;
                mag += t.abs();
            }
            let ok =
                |side: f64, excess: f64| is_inf(side) || excess <= tol + 1e-14 * (side.abs() + mag);
            if !ok(r.lower, r.lower - ax) || !ok(r.upper, ax - r.upper) {
                return false;
            }
        }
        true
    }

    /// Largest bound or row violation at `x`, each scaled by `1 + |bound|` (integrality
    /// is not checked). `x` must have one entry per variable; a wrong length gives
    /// `f64::INFINITY`.
    pub fn max_scaled_violation(&self, x: &[f64]) -> f64 {
        if x.len() != self.vars.len() || x.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        let side = |excess: f64, b: f64| {
            if b.is_finite() {
                excess / (1.0 + b.abs())
            } else {
                0.0
            }
        };
        let mut worst: f64 = 0.0;
        for (v, &xj) in self.vars.iter().zip(x) {
            worst = worst.max(side(v.lower - xj, v.lower));
            worst = worst.max(side(xj - v.upper, v.upper));
        }
        for r in &self.rows {
            let ax: f64 = r
                .coeffs
                .iter()
                .map(|&(j, c)| c * x.get(j).copied().unwrap_or(f64::NAN))
                .sum();
            if ax.is_nan() {
                return f64::INFINITY;
            }
            worst = worst.max(side(r.lower - ax, r.lower));
            worst = worst.max(side(ax - r.upper, r.upper));
        }
        worst
    }

    /// The minimisation form the solver works on: a copy with duplicate coefficients
    /// merged (rows, objective, quadratic), zero coefficients dropped, bounds and sides
    /// of magnitude at least [`INFINITE_BOUND`] made infinite, integral variables' bounds
    /// rounded inwards, and a maximisation negated (`max f = −min −f`, sense
    /// [`ObjectiveSense::Minimize`]). Assumes [`MilpProblem::validate`] passed.
    pub fn normalized(&self) -> MilpProblem {
        let mut p = self.clone();
        if p.sense == ObjectiveSense::Maximize {
            p.objective.iter_mut().for_each(|c| c.1 = -c.1);
            p.objective_offset = -p.objective_offset;
            p.sense = ObjectiveSense::Minimize;
        }
        let inf = |v: &mut f64| {
            if is_inf(*v) {
                *v = v.signum() * f64::INFINITY;
            }
        };
        for v in &mut p.vars {
            inf(&mut v.lower);
            inf(&mut v.upper);
        }
        for r in &mut p.rows {
            inf(&mut r.lower);
            inf(&mut r.upper);
        }
        for v in &mut p.vars {
            if v.kind != VarKind::Continuous {
                if v.lower.is_finite() {
                    v.lower = (v.lower - 1e-9).ceil();
                }
                if v.upper.is_finite() {
                    v.upper = (v.upper + 1e-9).floor();
                }
            }
        }
        for r in &mut p.rows {
            r.coeffs = merge_linear(&r.coeffs);
        }
        p.objective = merge_linear(&p.objective);
        let mut q = p.quadratic.clone();
        q.sort_by_key(|a| (a.0, a.1));
        let mut merged: Vec<(usize, usize, f64)> = Vec::with_capacity(q.len());
        for (i, j, v) in q {
            match merged.last_mut() {
                Some(last) if last.0 == i && last.1 == j => last.2 += v,
                _ => merged.push((i, j, v)),
            }
        }
        merged.retain(|t| t.2 != 0.0);
        p.quadratic = merged;
        p
    }
}

/// Sort by index, sum duplicates, drop zeros.
fn merge_linear(c: &[(usize, f64)]) -> Vec<(usize, f64)> {
    let mut c = c.to_vec();
    c.sort_by_key(|t| t.0);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(c.len());
    for (j, v) in c {
        match out.last_mut() {
            Some(last) if last.0 == j => last.1 += v,
            _ => out.push((j, v)),
        }
    }
    out.retain(|t| t.1 != 0.0);
    out
}

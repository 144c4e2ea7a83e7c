//! Discrete-time linear (time-varying) systems `X_{t+1} = A_t X_t + B_t u_t + W_t`
//! (eq. (dts_lin_sys)) with named states and inputs and box bounds.
//!
//! A system stores the lists `A_0, A_1, …` and `B_0, B_1, …`; a list of one entry is a
//! time-invariant system, and in general the last entry holds for every later step.
//! [`LinearSystem::coarsen`] gives the model of `n` system steps with the input held
//! (the paper's 0.2 s controller step over the 0.1 s system step):
//! `A' = Φ(t+n, t)`, `B' = Σ_{i<n} Φ(t+n, t+i+1) B_{t+i}` (eq. (lin_sys_soln) with a
//! constant input).
use super::linalg::{fixed_matmul, fixed_matvec};
use nalgebra::{DMatrix, DVector};

/// Errors of the system layer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SystemError {
    /// Matrix or vector dimensions do not agree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A NaN or infinite entry.
    #[error("non-finite value in {0}")]
    NonFinite(String),
    /// A covariance that is not symmetric positive semidefinite.
    #[error("covariance is not symmetric positive semidefinite: {0}")]
    NotPsd(String),
    /// Any other invalid parameter.
    #[error("invalid parameter: {0}")]
    Invalid(String),
}

/// A discrete-time linear system with named states and inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSystem {
    /// State names (formula variables).
    variables: Vec<String>,
    /// Input names.
    inputs: Vec<String>,
    /// `A_t`; one entry means time-invariant, otherwise the last entry holds after the end.
    a: Vec<DMatrix<f64>>,
    /// `B_t`, same convention.
    b: Vec<DMatrix<f64>>,
    /// Step in seconds.
    dt: f64,
    /// Box bounds per state (may be infinite).
    state_bounds: Vec<(f64, f64)>,
    /// Box bounds per input (may be infinite).
    input_bounds: Vec<(f64, f64)>,
}

/// Errors unless every entry of `m` is finite; `what` names the matrix in the message.
pub(crate) fn check_finite(what: &str, m: &DMatrix<f64>) -> Result<(), SystemError> {
    match m.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(SystemError::NonFinite(format!(
            "{what}: entry ({}, {}) is {}",
            k % m.nrows().max(1),
            k / m.nrows().max(1),
            m[k]
        ))),
    }
}

/// Errors unless `names` are non-empty strings without repetition.
fn check_names(what: &str, names: &[String]) -> Result<(), SystemError> {
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(SystemError::Invalid(format!("{what}: name {i} is empty")));
        }
        if names[..i].contains(name) {
            return Err(SystemError::Invalid(format!(
                "{what}: name \"{name}\" appears twice"
            )));
        }
    }
    Ok(())
}

/// Errors unless `dt` is finite and positive.
pub(crate) fn check_dt(dt: f64) -> Result<(), SystemError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SystemError::Invalid(format!(
            "dt: must be finite and positive, got {dt}"
        )))
    }
}

/// Validated box bounds: one pair per name, no NaN, `lo <= hi`.
fn check_bounds(what: &str, bounds: &[(f64, f64)], expected: usize) -> Result<(), SystemError> {
    if bounds.len() != expected {
        return Err(SystemError::Dimension(format!(
            "{what}: {} bounds, expected {expected}",
            bounds.len()
        )));
    }
    for (i, &(lo, hi)) in bounds.iter().enumerate() {
        if lo.is_nan() || hi.is_nan() {
            return Err(SystemError::NonFinite(format!("{what}: bound {i} is NaN")));
        }
        if lo > hi {
            return Err(SystemError::Invalid(format!(
                "{what}: bound {i} has lower {lo} > upper {hi}"
            )));
        }
    }
    Ok(())
}

impl LinearSystem {
    /// A time-invariant system with infinite bounds.
    ///
    /// # Errors
    /// [`SystemError`] on mismatched dimensions or non-finite entries.
    ///
    /// # Example
    /// ```
    /// use nalgebra::DMatrix;
    /// use riskstl::system::LinearSystem;
    /// let sys = LinearSystem::new(
    ///     vec!["x".into()], vec!["u".into()],
    ///     DMatrix::from_element(1, 1, 1.0), DMatrix::from_element(1, 1, 0.1), 0.1,
    /// ).unwrap();
    /// assert_eq!(sys.n_states(), 1);
    /// ```
    pub fn new(
        variables: Vec<String>,
        inputs: Vec<String>,
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        dt: f64,
    ) -> Result<Self, SystemError> {
        Self::time_varying(variables, inputs, vec![a], vec![b], dt)
    }

    /// A time-varying system: `a[t]`, `b[t]` for `t = 0, 1, …`, the last entry of each
    /// list holding for all later steps. The lists may differ in length.
    ///
    /// # Errors
    /// [`SystemError`] on empty lists, mismatched dimensions, non-finite entries,
    /// repeated or empty names, or a non-positive `dt`.
    pub fn time_varying(
        variables: Vec<String>,
        inputs: Vec<String>,
        a: Vec<DMatrix<f64>>,
        b: Vec<DMatrix<f64>>,
        dt: f64,
    ) -> Result<Self, SystemError> {
        let n = variables.len();
        let m = inputs.len();
        if n == 0 {
            return Err(SystemError::Dimension(
                "variables: at least one state".into(),
            ));
        }
        check_names("variables", &variables)?;
        check_names("inputs", &inputs)?;
        check_dt(dt)?;
        if a.is_empty() || b.is_empty() {
            return Err(SystemError::Dimension(
                "A and B need at least one matrix".into(),
            ));
        }
        for (t, at) in a.iter().enumerate() {
            if at.shape() != (n, n) {
                return Err(SystemError::Dimension(format!(
                    "A[{t}] is {}x{}, expected {n}x{n} (one row and column per variable)",
                    at.nrows(),
                    at.ncols()
                )));
            }
            check_finite(&format!("A[{t}]"), at)?;
        }
        for (t, bt) in b.iter().enumerate() {
            if bt.shape() != (n, m) {
                return Err(SystemError::Dimension(format!(
                    "B[{t}] is {}x{}, expected {n}x{m} (rows per variable, columns per input)",
                    bt.nrows(),
                    bt.ncols()
                )));
            }
            check_finite(&format!("B[{t}]"), bt)?;
        }
        Ok(LinearSystem {
            variables,
            inputs,
            a,
            b,
            dt,
            state_bounds: vec![(f64::NEG_INFINITY, f64::INFINITY); n],
            input_bounds: vec![(f64::NEG_INFINITY, f64::INFINITY); m],
        })
    }

    /// Replace the state bounds (one `(lower, upper)` per state; infinities allowed).
    ///
    /// # Errors
    /// [`SystemError`] on a wrong count, a NaN or `lower > upper`.
    pub fn with_state_bounds(mut self, bounds: Vec<(f64, f64)>) -> Result<Self, SystemError> {
        check_bounds("state_bounds", &bounds, self.n_states())?;
        self.state_bounds = bounds;
        Ok(self)
    }

    /// The same system with every state bound open (`(-∞, ∞)`).
    pub fn without_state_bounds(mut self) -> Self {
        self.state_bounds = vec![(f64::NEG_INFINITY, f64::INFINITY); self.n_states()];
        self
    }

    /// Replace the input bounds (one `(lower, upper)` per input; infinities allowed).
    ///
    /// # Errors
    /// [`SystemError`] on a wrong count, a NaN or `lower > upper`.
    pub fn with_input_bounds(mut self, bounds: Vec<(f64, f64)>) -> Result<Self, SystemError> {
        check_bounds("input_bounds", &bounds, self.n_inputs())?;
        self.input_bounds = bounds;
        Ok(self)
    }

    /// State names (formula variables), one per state.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// Input names, one per input.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }

    /// The list `A_0, A_1, …` (at least one entry, each `n × n`; the last holds after the
    /// end). [`a_at`](Self::a_at) reads step `t`.
    pub fn a_matrices(&self) -> &[DMatrix<f64>] {
        &self.a
    }

    /// The list `B_0, B_1, …` (at least one entry, each `n × m`; the last holds after the
    /// end). [`b_at`](Self::b_at) reads step `t`.
    pub fn b_matrices(&self) -> &[DMatrix<f64>] {
        &self.b
    }

    /// Step in seconds (finite, positive).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Box bounds per state, `(lower, upper)` (infinite when unbounded).
    pub fn state_bounds(&self) -> &[(f64, f64)] {
        &self.state_bounds
    }

    /// Box bounds per input, `(lower, upper)` (infinite when unbounded).
    pub fn input_bounds(&self) -> &[(f64, f64)] {
        &self.input_bounds
    }

    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.variables.len()
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Whether `A_t` and `B_t` are the same for all `t`.
    pub fn is_time_invariant(&self) -> bool {
        self.a.len() == 1 && self.b.len() == 1
    }

    /// Index of the state called `name`.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v == name)
    }

    /// Index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|v| v == name)
    }

    /// `A_t`.
    pub fn a_at(&self, t: usize) -> &DMatrix<f64> {
        &self.a[t.min(self.a.len() - 1)]
    }

    /// `B_t`.
    pub fn b_at(&self, t: usize) -> &DMatrix<f64> {
        &self.b[t.min(self.b.len() - 1)]
    }

    /// One step `A_t x + B_t u + w` (fixed-order products, bit-identical on every
    /// platform; see [`matmul`](super::linalg::matmul)) for vectors whose lengths the
    /// caller has checked (a mismatch is a bug: `debug_assert!`). The public, checked
    /// step is [`try_step`](Self::try_step).
    pub(crate) fn step(
        &self,
        t: usize,
        x: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> DVector<f64> {
        debug_assert_eq!(x.len(), self.n_states(), "step: x");
        debug_assert_eq!(u.len(), self.n_inputs(), "step: u");
        debug_assert_eq!(w.len(), self.n_states(), "step: w");
        fixed_matvec(self.a_at(t), x) + fixed_matvec(self.b_at(t), u) + w
    }

    /// One step `A_t x + B_t u + w` with dimension checks (fixed-order products,
    /// bit-identical on every platform; see [`matmul`](super::linalg::matmul)).
    ///
    /// # Errors
    /// [`SystemError::Dimension`] when `x`, `u` or `w` has the wrong length (never a
    /// product over the common prefix).
    ///
    /// # Example
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use riskstl::system::LinearSystem;
    /// let sys = LinearSystem::new(vec!["x".into()], vec!["u".into()],
    ///     DMatrix::from_element(1, 1, 0.5), DMatrix::from_element(1, 1, 2.0), 1.0).unwrap();
    /// let x = DVector::from_element(1, 4.0);
    /// let (u, w) = (DVector::from_element(1, 1.0), DVector::from_element(1, 0.25));
    /// assert_eq!(sys.try_step(0, &x, &u, &w).unwrap()[0], 4.25); // 0.5·4 + 2·1 + 0.25
    /// assert!(sys.try_step(0, &x, &DVector::zeros(2), &w).is_err());
    /// ```
    pub fn try_step(
        &self,
        t: usize,
        x: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<DVector<f64>, SystemError> {
        self.check_state("x", x)?;
        self.check_state("w", w)?;
        self.check_input("u", u)?;
        Ok(self.step(t, x, u, w))
    }

    /// Errors unless `v` has one entry per state.
    pub(crate) fn check_state(&self, what: &str, v: &DVector<f64>) -> Result<(), SystemError> {
        if v.len() == self.n_states() {
            Ok(())
        } else {
            Err(SystemError::Dimension(format!(
                "{what}: {} entries, expected {} (one per state)",
                v.len(),
                self.n_states()
            )))
        }
    }

    /// Errors unless `v` has one entry per input.
    pub(crate) fn check_input(&self, what: &str, v: &DVector<f64>) -> Result<(), SystemError> {
        if v.len() == self.n_inputs() {
            Ok(())
        } else {
            Err(SystemError::Dimension(format!(
                "{what}: {} entries, expected {} (one per input)",
                v.len(),
                self.n_inputs()
            )))
        }
    }

    /// The model of `n` steps of this system with the input held constant:
    /// step `k` of the result is `A'_k = Φ(kn+n, kn)`,
    /// `B'_k = Σ_{i<n} Φ(kn+n, kn+i+1) B_{kn+i}`, and `dt' = n·dt`. Names and bounds are
    /// kept. A time-varying system gives a time-varying result (as many coarse entries as
    /// needed until the fine matrices stop changing).
    ///
    /// # Errors
    /// [`SystemError::Invalid`] when `n == 0`.
    ///
    /// # Example
    /// ```
    /// use riskstl::system::presets;
    /// let fine = presets::double_integrator_2d(0.1).unwrap();
    /// let coarse = fine.coarsen(2).unwrap();
    /// let exact = presets::double_integrator_2d(0.2).unwrap();
    /// assert!((coarse.a_at(0) - exact.a_at(0)).abs().max() < 1e-15);
    /// assert!((coarse.b_at(0) - exact.b_at(0)).abs().max() < 1e-15);
    /// ```
    pub fn coarsen(&self, n: usize) -> Result<Self, SystemError> {
        if n == 0 {
            return Err(SystemError::Invalid("coarsen: n must be at least 1".into()));
        }
        let len = self.a.len().max(self.b.len());
        // Coarse step k reads fine steps kn..kn+n-1; once kn >= len-1 they are all the
        // last entries, so k = 0..=ceil((len-1)/n) covers every distinct coarse step.
        let count = (len - 1).div_ceil(n) + 1;
        let mut a = Vec::with_capacity(count);
        let mut b = Vec::with_capacity(count);
        for k in 0..count {
            let (ak, bk) = self.held_input_step(k * n, n);
            a.push(ak);
            b.push(bk);
        }
        Ok(LinearSystem {
            variables: self.variables.clone(),
            inputs: self.inputs.clone(),
            a,
            b,
            dt: self.dt * n as f64,
            state_bounds: self.state_bounds.clone(),
            input_bounds: self.input_bounds.clone(),
        })
    }

    /// `(Φ(t+n, t), Σ_{i<n} Φ(t+n, t+i+1) B_{t+i})`.
    fn held_input_step(&self, t: usize, n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut phi = DMatrix::identity(self.n_states(), self.n_states());
        let mut gamma = DMatrix::zeros(self.n_states(), self.n_inputs());
        for i in 0..n {
            let a = self.a_at(t + i);
            gamma = fixed_matmul(a, &gamma) + self.b_at(t + i);
            phi = fixed_matmul(a, &phi);
        }
        (phi, gamma)
    }
}

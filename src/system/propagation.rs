//! State-transition matrices, the stacked form of eq. (X_reform), the mean system of
//! eq. (x_det_sys) and prediction-error covariances.
//!
//! * eq. (state_trans_mat): `Φ(τ, t) = A_{τ−1} A_{τ−2} ⋯ A_t` for `τ > t`, `Φ(t, t) = I`.
//! * eq. (X_reform): `X_t = G_{t−1} x_0 + H_{t−1} u_{0:t−1} + L_{t−1} W_{0:t−1}` with
//!   `G_{t−1} = Φ(t, 0)`, `H_{t−1} = [Φ(t,1)B_0 ⋯ Φ(t,t−1)B_{t−2}  B_{t−1}]`,
//!   `L_{t−1} = [Φ(t,1) ⋯ Φ(t,t−1)  I]`.
//! * eq. (X_mean)/(x_det_sys): `x̄_t = A_{t−1} x̄_{t−1} + B_{t−1} u_{t−1} + W̄`.
//! * Prediction-error covariance `k` steps after a known state at `t0`, for independent
//!   `W_t` with covariance `Σ_W`: `Cov(X_{t0+k}) = Σ_{i<k} Φ(t0+k, t0+i+1) Σ_W Φ(t0+k, t0+i+1)ᵀ`,
//!   which for `t0 = 0` is `L_{k−1} Σ_{W_{0:k−1}} L_{k−1}ᵀ` with the block-diagonal
//!   `Σ_{W_{0:k−1}} = diag(Σ_W, …, Σ_W)` (the `Σ_{W_{0:t−1}}` of Lemma 1). It is computed
//!   by the recursion `P_0 = 0`, `P_{j+1} = A_{t0+j} P_j A_{t0+j}ᵀ + Σ_W`.
use super::linalg::{fixed_congruence, fixed_matmul};
use super::linear::{LinearSystem, SystemError};
use nalgebra::{DMatrix, DVector};

impl LinearSystem {
    /// The state-transition matrix `Φ(τ, t)` of eq. (state_trans_mat).
    ///
    /// # Errors
    /// [`SystemError::Invalid`] when `tau < t`.
    ///
    /// # Example
    /// ```
    /// use nalgebra::DMatrix;
    /// use riskstl::system::LinearSystem;
    /// let sys = LinearSystem::new(vec!["x".into()], vec![],
    ///     DMatrix::from_element(1, 1, 2.0), DMatrix::zeros(1, 0), 1.0).unwrap();
    /// assert_eq!(sys.transition(3, 0).unwrap()[(0, 0)], 8.0);
    /// ```
    pub fn transition(&self, tau: usize, t: usize) -> Result<DMatrix<f64>, SystemError> {
        if tau < t {
            return Err(SystemError::Invalid(format!(
                "transition: tau = {tau} is before t = {t}"
            )));
        }
        let n = self.n_states();
        let mut phi = DMatrix::identity(n, n);
        for s in t..tau {
            phi = fixed_matmul(self.a_at(s), &phi);
        }
        Ok(phi)
    }

    /// `(G_{t−1}, H_{t−1}, L_{t−1})` of eq. (X_reform): `G` is `n×n`, `H` is `n×(t·m)`
    /// with block `j` equal to `Φ(t, j+1) B_j`, and `L` is `n×(t·n)` with block `j` equal
    /// to `Φ(t, j+1)`. For `t = 0`, `G = I` and `H`, `L` have no columns.
    pub fn ghl(&self, t: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let n = self.n_states();
        let m = self.n_inputs();
        let mut h = DMatrix::zeros(n, t * m);
        let mut l = DMatrix::zeros(n, t * n);
        // Walk j = t-1 down to 0 keeping phi = Φ(t, j+1).
        let mut phi = DMatrix::identity(n, n);
        for j in (0..t).rev() {
            h.view_mut((0, j * m), (n, m))
                .copy_from(&fixed_matmul(&phi, self.b_at(j)));
            l.view_mut((0, j * n), (n, n)).copy_from(&phi);
            phi = fixed_matmul(&phi, self.a_at(j));
        }
        (phi, h, l)
    }

    /// The mean (nominal) trajectory of eq. (x_det_sys): `x̄_0 = x0`,
    /// `x̄_{t+1} = A_t x̄_t + B_t u_t + W̄`, one state per input plus the initial one.
    ///
    /// # Errors
    /// [`SystemError::Dimension`] when `x0`, an input or `w_mean` has the wrong length.
    pub fn mean_trajectory(
        &self,
        x0: &DVector<f64>,
        inputs: &[DVector<f64>],
        w_mean: &DVector<f64>,
    ) -> Result<Vec<DVector<f64>>, SystemError> {
        self.check_state("x0", x0)?;
        self.check_state("w_mean", w_mean)?;
        let mut out = Vec::with_capacity(inputs.len() + 1);
        out.push(x0.clone());
        for (t, u) in inputs.iter().enumerate() {
            self.check_input(&format!("inputs[{t}]"), u)?;
            let next = self.step(t, &out[t], u, w_mean);
            out.push(next);
        }
        Ok(out)
    }

    /// Covariance of the state `k` steps after a known state at step `t0`, for
    /// independent disturbances of covariance `cov_w`:
    /// `Σ_{i<k} Φ(t0+k, t0+i+1) Σ_W Φ(t0+k, t0+i+1)ᵀ` (zero for `k = 0`).
    ///
    /// # Errors
    /// [`SystemError::Dimension`] when `cov_w` is not `n×n`.
    pub fn prediction_covariance(
        &self,
        cov_w: &DMatrix<f64>,
        t0: usize,
        k: usize,
    ) -> Result<DMatrix<f64>, SystemError> {
        let mut all = self.prediction_covariances(cov_w, t0, k)?;
        Ok(all.pop().unwrap_or_else(|| DMatrix::zeros(0, 0)))
    }

    /// The covariances of [`prediction_covariance`](Self::prediction_covariance) for
    /// every `j = 0..=k` (entry `j` is `j` steps ahead; entry 0 is zero).
    ///
    /// # Errors
    /// [`SystemError::Dimension`] when `cov_w` is not `n×n`.
    pub fn prediction_covariances(
        &self,
        cov_w: &DMatrix<f64>,
        t0: usize,
        k: usize,
    ) -> Result<Vec<DMatrix<f64>>, SystemError> {
        let n = self.n_states();
        if cov_w.shape() != (n, n) {
            return Err(SystemError::Dimension(format!(
                "cov_w is {}x{}, expected {n}x{n}",
                cov_w.nrows(),
                cov_w.ncols()
            )));
        }
        let mut out = Vec::with_capacity(k + 1);
        let mut p = DMatrix::zeros(n, n);
        out.push(p.clone());
        for j in 0..k {
            p = fixed_congruence(self.a_at(t0 + j), &p) + cov_w;
            // Keep the result exactly symmetric (rounding can break it by an ulp).
            p = (&p + p.transpose()) * 0.5;
            out.push(p.clone());
        }
        Ok(out)
    }
}

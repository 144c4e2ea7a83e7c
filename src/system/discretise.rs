//! Zero-order-hold discretisation of `ẋ = A_c x + B_c u`.
//!
//! With the input held over a step of length `dt`,
//! `x(t+dt) = e^{A_c dt} x(t) + (∫_0^dt e^{A_c s} ds) B_c u(t)`, and both blocks are read
//! off one matrix exponential (Van Loan):
//! `exp([[A_c, B_c], [0, 0]]·dt) = [[A_d, B_d], [0, I]]`.
//! The exponential is the scaling-and-squaring Padé(13) method of Higham (2005): scale by
//! `2^{−s}` until `‖M‖₁ ≤ θ₁₃ = 5.37`, take the [13/13] Padé approximant
//! `(V − U)^{−1}(V + U)`, square `s` times. Only `+ − × /` are used, so results are the same
//! natively and on wasm32.
use super::linalg::fixed_matmul;
use super::linear::{check_dt, check_finite, LinearSystem, SystemError};
use nalgebra::DMatrix;

/// Padé(13) numerator coefficients `b_0..b_13` (Higham 2005, Table 2.3 setup).
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// `θ₁₃`: the largest 1-norm for which Padé(13) is accurate to double precision.
const THETA13: f64 = 5.371_920_351_148_152;

/// Maximum absolute column sum.
fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The matrix exponential `e^M` of a square matrix.
///
/// # Errors
/// [`SystemError`] when `m` is not square, has non-finite entries, or is so large that
/// the result overflows.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// let e = riskstl::system::expm(&DMatrix::from_element(1, 1, 1.0)).unwrap();
/// assert!((e[(0, 0)] - std::f64::consts::E).abs() < 1e-15);
/// ```
pub fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, SystemError> {
    if !m.is_square() {
        return Err(SystemError::Dimension(format!(
            "expm: matrix is {}x{}, expected square",
            m.nrows(),
            m.ncols()
        )));
    }
    check_finite("expm argument", m)?;
    let n = m.nrows();
    let mut norm = norm1(m);
    let mut scale = 1.0;
    let mut squarings = 0u32;
    while norm > THETA13 {
        norm *= 0.5;
        scale *= 0.5;
        squarings += 1;
    }
    let a = m * scale;
    let b = &PADE13;
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = fixed_matmul(&a, &a);
    let a4 = fixed_matmul(&a2, &a2);
    let a6 = fixed_matmul(&a4, &a2);
    let u_inner = fixed_matmul(&a6, &(&a6 * b[13] + &a4 * b[11] + &a2 * b[9]))
        + &a6 * b[7]
        + &a4 * b[5]
        + &a2 * b[3]
        + &id * b[1];
    let u = fixed_matmul(&a, &u_inner);
    let v = fixed_matmul(&a6, &(&a6 * b[12] + &a4 * b[10] + &a2 * b[8]))
        + &a6 * b[6]
        + &a4 * b[4]
        + &a2 * b[2]
        + &id * b[0];
    let mut r = (&v - &u)
        .lu()
        .solve(&(&v + &u))
        .ok_or_else(|| SystemError::Invalid("expm: singular Padé denominator".into()))?;
    for _ in 0..squarings {
        r = fixed_matmul(&r, &r);
    }
    check_finite("expm result (overflow)", &r)?;
    Ok(r)
}

/// Zero-order-hold discretisation: `(A_d, B_d)` with `A_d = e^{A_c dt}` and
/// `B_d = ∫_0^dt e^{A_c s} ds B_c`.
///
/// # Errors
/// [`SystemError`] when `ac` is not square, `bc` has a different row count, an entry is
/// non-finite, or `dt` is not finite and positive.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// let ac = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let bc = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// let (ad, bd) = riskstl::system::discretise_zoh(&ac, &bc, 0.1).unwrap();
/// assert!((ad[(0, 1)] - 0.1).abs() < 1e-15 && (bd[(0, 0)] - 0.005).abs() < 1e-15);
/// ```
pub fn discretise_zoh(
    ac: &DMatrix<f64>,
    bc: &DMatrix<f64>,
    dt: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SystemError> {
    check_dt(dt)?;
    let n = ac.nrows();
    if ac.ncols() != n {
        return Err(SystemError::Dimension(format!(
            "A: {}x{}, expected square",
            n,
            ac.ncols()
        )));
    }
    if bc.nrows() != n {
        return Err(SystemError::Dimension(format!(
            "B: {} rows, expected {n} (as many as A)",
            bc.nrows()
        )));
    }
    check_finite("A", ac)?;
    check_finite("B", bc)?;
    let m = bc.ncols();
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(ac * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(bc * dt));
    let e = expm(&aug)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

impl LinearSystem {
    /// The ZOH discretisation (step `dt`) of the continuous-time `ẋ = A_c x + B_c u`.
    ///
    /// # Errors
    /// As [`discretise_zoh`] and [`LinearSystem::new`].
    pub fn from_continuous(
        variables: Vec<String>,
        inputs: Vec<String>,
        ac: &DMatrix<f64>,
        bc: &DMatrix<f64>,
        dt: f64,
    ) -> Result<Self, SystemError> {
        let (ad, bd) = discretise_zoh(ac, bc, dt)?;
        LinearSystem::new(variables, inputs, ad, bd, dt)
    }
}

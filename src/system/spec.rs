//! `system.json`: a serialisable description of a stochastic linear system
//! (eq. (dts_lin_sys)) and its disturbance. The format is documented in
//! `docs/system-json.md`; [`SystemSpec::build`] validates it and names the offending
//! field in every error (`"A: row 2 has 3 entries, expected 4"`, row and entry indices
//! 0-based).
use super::discretise::discretise_zoh;
use super::disturbance::{Disturbance, NoiseModel};
use super::linear::{check_finite, LinearSystem, SystemError};
use super::presets;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// One `[lower, upper]` bound; `null` on either side (or for the whole pair) = unbounded.
pub type BoundSpec = Option<[Option<f64>; 2]>;

/// The distribution family in `system.json`: `"gaussian"`, `{"student-t": {"nu": 3}}`,
/// `"uniform"` or `{"empirical": [[...], ...]}` (samples, one per row).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum DistributionSpec {
    /// Gaussian (the default).
    #[default]
    Gaussian,
    /// Student-t scaled to the given covariance.
    StudentT {
        /// Degrees of freedom, > 2.
        nu: f64,
    },
    /// Uniform with independent coordinates through a covariance square root.
    Uniform,
    /// Resampling of the given samples.
    Empirical(Vec<Vec<f64>>),
}

/// The `disturbance` object of `system.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Mean `W̄`; default zero (empirical: the sample mean).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<Vec<f64>>,
    /// Covariance `Σ_W` (row-major); required except for empirical (the sample covariance).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cov: Option<Vec<Vec<f64>>>,
    /// Family; default `"gaussian"`.
    #[serde(default)]
    pub distribution: DistributionSpec,
}

/// The `system.json` document.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// State names in order (the formula variables).
    pub variables: Vec<String>,
    /// Input names; default `u1..um` with `m` the column count of `B`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inputs: Option<Vec<String>>,
    /// `A` (row-major), time-invariant; give `A` or `A_t`.
    #[serde(rename = "A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<Vec<Vec<f64>>>,
    /// `B` (row-major), time-invariant; give `B` or `B_t`.
    #[serde(rename = "B", default, skip_serializing_if = "Option::is_none")]
    pub b: Option<Vec<Vec<f64>>>,
    /// `A_0, A_1, …` of a time-varying system (the last holds afterwards).
    #[serde(rename = "A_t", default, skip_serializing_if = "Option::is_none")]
    pub a_t: Option<Vec<Vec<Vec<f64>>>>,
    /// `B_0, B_1, …` of a time-varying system (the last holds afterwards).
    #[serde(rename = "B_t", default, skip_serializing_if = "Option::is_none")]
    pub b_t: Option<Vec<Vec<Vec<f64>>>>,
    /// Step in seconds.
    pub dt: f64,
    /// `true`: the matrices are continuous-time and are discretised by ZOH with `dt`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub continuous: bool,
    /// One bound per state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub state_bounds: Option<Vec<BoundSpec>>,
    /// One bound per input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_bounds: Option<Vec<BoundSpec>>,
    /// The disturbance `W_t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<DisturbanceSpec>,
}

/// A matrix from row-major rows: `rows` rows of `cols` entries (`None`: as the first row).
fn matrix(
    field: &str,
    data: &[Vec<f64>],
    rows: usize,
    cols: Option<usize>,
    what_rows: &str,
) -> Result<DMatrix<f64>, SystemError> {
    if data.len() != rows {
        return Err(SystemError::Dimension(format!(
            "{field}: {} rows, expected {rows} ({what_rows})",
            data.len()
        )));
    }
    let cols = cols.unwrap_or_else(|| data.first().map_or(0, |r| r.len()));
    for (i, row) in data.iter().enumerate() {
        if row.len() != cols {
            return Err(SystemError::Dimension(format!(
                "{field}: row {i} has {} entries, expected {cols}",
                row.len()
            )));
        }
    }
    let m = DMatrix::from_fn(rows, cols, |i, j| data[i][j]);
    check_finite(field, &m)?;
    Ok(m)
}

/// A field name and its row-major rows.
type NamedRows<'a> = (String, &'a [Vec<f64>]);

/// The `A_t` and `B_t` lists.
type MatrixLists = (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>);

/// The matrix list of `single` (field `name`) or `list` (field `name_t`), exactly one.
fn matrix_list<'a>(
    name: &str,
    single: &'a Option<Vec<Vec<f64>>>,
    list: &'a Option<Vec<Vec<Vec<f64>>>>,
) -> Result<Vec<NamedRows<'a>>, SystemError> {
    match (single, list) {
        (Some(m), None) => Ok(vec![(name.to_string(), m.as_slice())]),
        (None, Some(l)) if !l.is_empty() => Ok(l
            .iter()
            .enumerate()
            .map(|(k, m)| (format!("{name}_t[{k}]"), m.as_slice()))
            .collect()),
        (None, Some(_)) => Err(SystemError::Invalid(format!("{name}_t: empty list"))),
        (Some(_), Some(_)) => Err(SystemError::Invalid(format!(
            "{name} and {name}_t: give one of them, not both"
        ))),
        (None, None) => Err(SystemError::Invalid(format!(
            "{name}: missing (give {name} or {name}_t)"
        ))),
    }
}

/// Bounds with `null` as infinite.
fn bounds(
    field: &str,
    spec: &[BoundSpec],
    expected: usize,
) -> Result<Vec<(f64, f64)>, SystemError> {
    if spec.len() != expected {
        return Err(SystemError::Dimension(format!(
            "{field}: {} entries, expected {expected}",
            spec.len()
        )));
    }
    Ok(spec
        .iter()
        .map(|b| match b {
            None => (f64::NEG_INFINITY, f64::INFINITY),
            Some([lo, hi]) => (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY)),
        })
        .collect())
}

impl SystemSpec {
    /// Parse JSON text.
    ///
    /// # Errors
    /// [`SystemError::Invalid`] with serde's message (unknown fields, wrong types, line and
    /// column).
    pub fn from_json(text: &str) -> Result<Self, SystemError> {
        serde_json::from_str(text).map_err(|e| {
            let e = crate::stl::print::clip(&e.to_string(), 300);
            SystemError::Invalid(format!("system.json: {e}"))
        })
    }

    /// Validate and build the system and (if given) the disturbance.
    ///
    /// # Errors
    /// [`SystemError`] naming the field: wrong row counts or row lengths of `A`/`B`
    /// (`A_t[k]`, `B_t[k]`), both or neither of `A`/`A_t`, non-finite entries, bad `dt`,
    /// repeated names, bounds with `lower > upper`, and every disturbance error of
    /// [`Disturbance::new`] (prefixed `disturbance.`).
    ///
    /// # Example
    /// ```
    /// let spec = riskstl::system::SystemSpec::from_json(r#"{
    ///   "variables": ["x", "v"], "A": [[1, 0.1], [0, 1]], "B": [[0.005], [0.1]], "dt": 0.1,
    ///   "disturbance": { "cov": [[0, 0], [0, 0.01]], "distribution": {"student-t": {"nu": 3}} }
    /// }"#).unwrap();
    /// let (sys, w) = spec.build().unwrap();
    /// assert_eq!(sys.inputs(), ["u1"]);
    /// assert_eq!(w.unwrap().cov()[(1, 1)], 0.01);
    /// ```
    pub fn build(&self) -> Result<(LinearSystem, Option<Disturbance>), SystemError> {
        let n = self.variables.len();
        if n == 0 {
            return Err(SystemError::Dimension(
                "variables: at least one state".into(),
            ));
        }
        let m_expected = self.inputs.as_ref().map(Vec::len);
        let a = matrix_list("A", &self.a, &self.a_t)?
            .into_iter()
            .map(|(f, d)| matrix(&f, d, n, Some(n), "one per variable"))
            .collect::<Result<Vec<_>, _>>()?;
        let b_raw = matrix_list("B", &self.b, &self.b_t)?;
        let mut m = m_expected;
        let mut b = Vec::with_capacity(b_raw.len());
        for (f, d) in b_raw {
            let mat = matrix(&f, d, n, m, "one per variable")?;
            m = Some(mat.ncols());
            b.push(mat);
        }
        let m = m.unwrap_or(0);
        let inputs = self
            .inputs
            .clone()
            .unwrap_or_else(|| (1..=m).map(|i| format!("u{i}")).collect());
        let (a, b) = if self.continuous {
            discretise_lists(&a, &b, self.dt)?
        } else {
            (a, b)
        };
        let mut sys = LinearSystem::time_varying(self.variables.clone(), inputs, a, b, self.dt)?;
        if let Some(sb) = &self.state_bounds {
            sys = sys.with_state_bounds(bounds("state_bounds", sb, n)?)?;
        }
        if let Some(ib) = &self.input_bounds {
            sys = sys.with_input_bounds(bounds("input_bounds", ib, m)?)?;
        }
        let w = self.disturbance.as_ref().map(|d| d.build(n)).transpose()?;
        Ok((sys, w))
    }

    /// The description of a built system (and disturbance); `build` of the result gives
    /// them back (discrete-time, `continuous` false; infinite bounds become `null`).
    pub fn from_system(sys: &LinearSystem, disturbance: Option<&Disturbance>) -> Self {
        let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
            m.row_iter().map(|r| r.iter().copied().collect()).collect()
        };
        let bound = |&(lo, hi): &(f64, f64)| -> BoundSpec {
            let side = |v: f64| v.is_finite().then_some(v);
            match (side(lo), side(hi)) {
                (None, None) => None,
                (l, h) => Some([l, h]),
            }
        };
        let all_open = |b: &[(f64, f64)]| b.iter().all(|x| bound(x).is_none());
        let (a, a_t) = if sys.a_matrices().len() == 1 {
            (Some(rows(&sys.a_matrices()[0])), None)
        } else {
            (None, Some(sys.a_matrices().iter().map(rows).collect()))
        };
        let (b, b_t) = if sys.b_matrices().len() == 1 {
            (Some(rows(&sys.b_matrices()[0])), None)
        } else {
            (None, Some(sys.b_matrices().iter().map(rows).collect()))
        };
        SystemSpec {
            variables: sys.variables().to_vec(),
            inputs: Some(sys.inputs().to_vec()),
            a,
            b,
            a_t,
            b_t,
            dt: sys.dt(),
            continuous: false,
            state_bounds: (!all_open(sys.state_bounds()))
                .then(|| sys.state_bounds().iter().map(bound).collect()),
            input_bounds: (!all_open(sys.input_bounds()))
                .then(|| sys.input_bounds().iter().map(bound).collect()),
            disturbance: disturbance.map(|d| DisturbanceSpec {
                mean: Some(d.mean().iter().copied().collect()),
                cov: Some(rows(d.cov())),
                distribution: match d.model() {
                    NoiseModel::Gaussian => DistributionSpec::Gaussian,
                    NoiseModel::StudentT { nu } => DistributionSpec::StudentT { nu: *nu },
                    NoiseModel::Uniform => DistributionSpec::Uniform,
                    NoiseModel::Empirical { samples } => {
                        DistributionSpec::Empirical(samples.clone())
                    }
                },
            }),
        }
    }

    /// The paper's experiment (Section VII): two stacked 2-D double integrators at
    /// `dt = 0.1` ([`presets::paper_agents`]) and zero-mean Student-t (ν = 3) noise of
    /// variance 0.005 on the four velocity states ([`presets::paper_disturbance`]).
    ///
    /// # Errors
    /// Never in practice; kept a `Result` for uniformity.
    pub fn paper() -> Result<Self, SystemError> {
        let sys = presets::paper_agents()?;
        let w = presets::paper_disturbance()?;
        Ok(SystemSpec::from_system(&sys, Some(&w)))
    }
}

/// ZOH-discretise paired entries `(A_t, B_t)` (the shorter list's last entry repeats).
fn discretise_lists(
    a: &[DMatrix<f64>],
    b: &[DMatrix<f64>],
    dt: f64,
) -> Result<MatrixLists, SystemError> {
    let len = a.len().max(b.len());
    let (mut ad, mut bd) = (Vec::with_capacity(len), Vec::with_capacity(len));
    for t in 0..len {
        let at = &a[t.min(a.len() - 1)];
        let bt = &b[t.min(b.len() - 1)];
        let (x, y) = discretise_zoh(at, bt, dt)?;
        ad.push(x);
        bd.push(y);
    }
    Ok((ad, bd))
}

impl DisturbanceSpec {
    /// Validate and build for `n` states.
    ///
    /// # Errors
    /// [`SystemError`] with fields named `disturbance.mean`, `disturbance.cov`,
    /// `disturbance.distribution`.
    pub fn build(&self, n: usize) -> Result<Disturbance, SystemError> {
        if let DistributionSpec::Empirical(samples) = &self.distribution {
            let d = Disturbance::empirical(samples.clone())?;
            if d.dim() != n {
                return Err(SystemError::Dimension(format!(
                    "disturbance.distribution.empirical: samples have {} entries, expected {n}",
                    d.dim()
                )));
            }
            // Given moments must be the samples'; `new` checks that.
            let mean = self
                .mean
                .as_ref()
                .map_or(Ok(d.mean().clone()), |m| self.mean_vec(m, n))?;
            let cov = match &self.cov {
                Some(c) => matrix("disturbance.cov", c, n, Some(n), "one per variable")?,
                None => d.cov().clone(),
            };
            return Disturbance::new(mean, cov, d.model().clone());
        }
        let mean = match &self.mean {
            Some(m) => self.mean_vec(m, n)?,
            None => DVector::zeros(n),
        };
        let Some(cov) = &self.cov else {
            return Err(SystemError::Invalid("disturbance.cov: missing".into()));
        };
        let cov = matrix("disturbance.cov", cov, n, Some(n), "one per variable")?;
        let model = match &self.distribution {
            DistributionSpec::Gaussian => NoiseModel::Gaussian,
            DistributionSpec::StudentT { nu } => NoiseModel::StudentT { nu: *nu },
            DistributionSpec::Uniform => NoiseModel::Uniform,
            DistributionSpec::Empirical(_) => NoiseModel::Gaussian, // handled above
        };
        Disturbance::new(mean, cov, model)
    }

    fn mean_vec(&self, m: &[f64], n: usize) -> Result<DVector<f64>, SystemError> {
        if m.len() != n {
            return Err(SystemError::Dimension(format!(
                "disturbance.mean: {} entries, expected {n} (one per variable)",
                m.len()
            )));
        }
        Ok(DVector::from_column_slice(m))
    }
}

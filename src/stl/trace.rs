//! Discrete-time traces `x_0 x_1 … x_{N}` (the paper's `ξ_N`): one row of state values
//! per sampling step, columns in [`crate::stl::Spec::variables`] order, and a CSV reader.

use serde::{Deserialize, Serialize};

/// A discrete-time trace: `data[t * variables.len() + i]` is variable `i` at step `t`.
///
/// Built only by [`Trace::new`], [`Trace::from_rows`] or [`Trace::from_csv`], so it always
/// has at least one variable, whole rows and finite samples; deserialising goes through
/// [`Trace::new`] too:
///
/// ```
/// use riskstl::stl::Trace;
/// let ok: Trace = serde_json::from_str(r#"{"variables": ["x"], "data": [1, 2]}"#).unwrap();
/// assert_eq!(ok.len(), 2);
/// let e = serde_json::from_str::<Trace>(r#"{"variables": ["x", "y"], "data": [1, 2, 3]}"#);
/// assert!(e.unwrap_err().to_string().contains("3 values do not fill rows of 2 variables"));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TraceFields")]
pub struct Trace {
    /// Column names.
    variables: Vec<String>,
    /// Row-major samples.
    data: Vec<f64>,
}

/// The serialised form of a [`Trace`], validated by [`Trace::new`] on the way in.
#[derive(Deserialize)]
struct TraceFields {
    variables: Vec<String>,
    data: Vec<f64>,
}

impl TryFrom<TraceFields> for Trace {
    type Error = TraceError;
    fn try_from(f: TraceFields) -> Result<Self, TraceError> {
        Trace::new(f.variables, f.data)
    }
}

/// Why a trace could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TraceError {
    /// A trace needs at least one column.
    #[error("a trace needs at least one variable")]
    NoVariables,
    /// The number of samples is not a multiple of the number of variables.
    #[error("{values} values do not fill rows of {width} variables")]
    Ragged {
        /// values given
        values: usize,
        /// variables per row
        width: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite")]
    NotFinite {
        /// index into `data`
        index: usize,
    },
    /// The CSV has no header line.
    #[error("the CSV is empty: expected a header line with the variable names")]
    EmptyCsv,
    /// A variable has no column in the CSV header.
    #[error("the CSV has no column '{name}' (header: {header})")]
    MissingColumn {
        /// the variable
        name: String,
        /// the header line
        header: String,
    },
    /// A header names the same column twice.
    #[error("the CSV header names column '{name}' twice")]
    DuplicateColumn {
        /// the column
        name: String,
    },
    /// A row has the wrong number of fields.
    #[error("line {line}: expected {expected} fields, found {found}")]
    FieldCount {
        /// 1-based line number
        line: usize,
        /// header width
        expected: usize,
        /// fields found
        found: usize,
    },
    /// A field is not a finite number.
    #[error("line {line}, column '{column}': '{text}' is not a finite number")]
    BadNumber {
        /// 1-based line number
        line: usize,
        /// column name
        column: String,
        /// the field
        text: String,
    },
}

impl Trace {
    /// A trace from row-major samples.
    ///
    /// # Errors
    /// [`TraceError::NoVariables`], [`TraceError::Ragged`], [`TraceError::NotFinite`].
    pub fn new(variables: Vec<String>, data: Vec<f64>) -> Result<Trace, TraceError> {
        if variables.is_empty() {
            return Err(TraceError::NoVariables);
        }
        if !data.len().is_multiple_of(variables.len()) {
            return Err(TraceError::Ragged {
                values: data.len(),
                width: variables.len(),
            });
        }
        if let Some(index) = data.iter().position(|x| !x.is_finite()) {
            return Err(TraceError::NotFinite { index });
        }
        Ok(Trace { variables, data })
    }

    /// A trace from one row per step.
    ///
    /// # Errors
    /// As [`Trace::new`]; a row of the wrong width is [`TraceError::Ragged`].
    pub fn from_rows(variables: Vec<String>, rows: &[Vec<f64>]) -> Result<Trace, TraceError> {
        if let Some(r) = rows.iter().find(|r| r.len() != variables.len()) {
            return Err(TraceError::Ragged {
                values: r.len(),
                width: variables.len(),
            });
        }
        Trace::new(variables, rows.concat())
    }

    /// Read a CSV with a header line of column names and one row per step. The columns
    /// named in `variables` are taken in that order (so the trace matches
    /// [`crate::stl::Spec::variables`]); other columns, such as a time column `t`, are
    /// ignored. Blank lines and `#` comment lines are skipped; fields are trimmed.
    ///
    /// ```
    /// use riskstl::stl::Trace;
    /// let csv = "t,y,x\n0,1,2\n0.1,3,4\n";
    /// let tr = Trace::from_csv(csv, &["x".to_string(), "y".to_string()]).unwrap();
    /// assert_eq!(tr.data(), [2.0, 1.0, 4.0, 3.0]);
    /// ```
    ///
    /// # Errors
    /// [`TraceError::EmptyCsv`], [`TraceError::MissingColumn`],
    /// [`TraceError::DuplicateColumn`], [`TraceError::FieldCount`],
    /// [`TraceError::BadNumber`], [`TraceError::NoVariables`].
    pub fn from_csv(text: &str, variables: &[String]) -> Result<Trace, TraceError> {
        // A UTF-8 byte order mark (from spreadsheet exports) is not part of the first name.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (_, header_line) = lines.next().ok_or(TraceError::EmptyCsv)?;
        let header: Vec<&str> = header_line.split(',').map(str::trim).collect();
        // Column lookups through a map: linear, not quadratic, in the number of columns.
        let mut index = std::collections::HashMap::with_capacity(header.len());
        for (k, h) in header.iter().enumerate() {
            if index.insert(*h, k).is_some() {
                return Err(TraceError::DuplicateColumn {
                    name: h.escape_debug().to_string(),
                });
            }
        }
        let mut columns = Vec::with_capacity(variables.len());
        for v in variables {
            match index.get(v.as_str()) {
                Some(&k) => columns.push(k),
                None => {
                    return Err(TraceError::MissingColumn {
                        name: v.escape_debug().to_string(),
                        header: excerpt(header_line),
                    })
                }
            }
        }
        let mut data = Vec::new();
        for (line, l) in lines {
            let fields: Vec<&str> = l.split(',').map(str::trim).collect();
            if fields.len() != header.len() {
                return Err(TraceError::FieldCount {
                    line,
                    expected: header.len(),
                    found: fields.len(),
                });
            }
            for (&k, v) in columns.iter().zip(variables) {
                let text = fields[k];
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => data.push(x),
                    _ => {
                        return Err(TraceError::BadNumber {
                            line,
                            column: v.escape_debug().to_string(),
                            text: excerpt(text),
                        })
                    }
                }
            }
        }
        Trace::new(variables.to_vec(), data)
    }

    /// Column names.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// Row-major samples: `data()[t * variables().len() + i]` is variable `i` at step `t`.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// Number of steps.
    pub fn len(&self) -> usize {
        if self.variables.is_empty() {
            0
        } else {
            self.data.len() / self.variables.len()
        }
    }

    /// True when there are no steps.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The state at step `t`.
    ///
    /// # Panics
    /// If `t >= self.len()`.
    pub fn row(&self, t: usize) -> &[f64] {
        let n = self.variables.len();
        &self.data[t * n..(t + 1) * n]
    }
}

/// At most 120 characters of `s` (then `...`), with invisible characters escaped, for
/// error messages: a 10 MB header line is not echoed whole.
fn excerpt(s: &str) -> String {
    const MAX: usize = 120;
    let mut out: String = s.chars().take(MAX).flat_map(char::escape_debug).collect();
    if s.chars().nth(MAX).is_some() {
        out.push_str("...");
    }
    out
}

//! Free-format MPS read and write.
//!
//! Sections: `NAME`, `OBJSENSE` (`MAX`/`MIN`, same or next line), `ROWS` (`N`/`L`/`G`/`E`;
//! the first `N` row is the objective, later ones are free rows), `COLUMNS` (with
//! `'MARKER' 'INTORG'`/`'INTEND'` blocks of integer columns), `RHS` (the objective's RHS
//! is minus the constant term), `RANGES`, `BOUNDS` (`UP LO FX FR MI PL BV LI UI`),
//! `QUADOBJ` (upper triangle of `P` in `1/2 x^T P x`; `QMATRIX` with both triangles is
//! also read), `ENDATA`. Values of magnitude >= 1e20 mean infinity (one rule with the
//! solver, [`super::model::INFINITE_BOUND`]; HiGHS's rule too). `OBJSENSE MAX` is kept as
//! [`ObjectiveSense::Maximize`], with the objective as written. Integer columns default to
//! `[0, inf)`; an `UP` bound below zero on a column with lower bound 0 makes the lower
//! bound `-inf` (the CPLEX convention).
//!
//! Errors carry the 1-based line number ([`MilpError::Mps`]).

use super::model::{is_inf, MilpError, MilpProblem, ObjectiveSense, VarKind};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Rows,
    Columns,
    Rhs,
    Ranges,
    Bounds,
    Quad { full: bool },
    Sense,
    End,
}

#[derive(Clone, Copy, PartialEq)]
enum RowType {
    Obj,
    Free,
    L,
    G,
    E,
}

struct Reader {
    p: MilpProblem,
    row_index: HashMap<String, (RowType, usize)>,
    row_types: Vec<RowType>,
    col_index: HashMap<String, usize>,
    objective_name: Option<String>,
    in_int: bool,
    /// Line of the open `INTORG` marker.
    int_line: usize,
    maximise: bool,
    ranges: Vec<Option<f64>>,
    rhs: Vec<Option<f64>>,
}

fn err(line: usize, message: impl Into<String>) -> MilpError {
    MilpError::Mps {
        line,
        message: message.into(),
    }
}

fn number(line: usize, s: &str) -> Result<f64, MilpError> {
    let v: f64 = s
        .parse()
        .map_err(|_| err(line, format!("'{s}' is not a number")))?;
    if v.is_nan() {
        return Err(err(line, "NaN value"));
    }
    Ok(if is_inf(v) {
        v.signum() * f64::INFINITY
    } else {
        v
    })
}

/// Parse free MPS text.
///
/// # Errors
/// [`MilpError::Mps`] with the line number of the first problem (unknown section, row or
/// column, bad number, missing field), or [`MilpError::InvalidModel`] if the result does
/// not validate.
///
/// ```
/// let text = "NAME t\nROWS\n N obj\n L c\nCOLUMNS\n x obj -1 c 1\nRHS\n rhs c 4\nENDATA\n";
/// let p = riskstl::milp::mps::read_mps(text).unwrap();
/// assert_eq!(p.vars.len(), 1);
/// assert_eq!(p.rows[0].upper, 4.0);
/// ```
pub fn read_mps(text: &str) -> Result<MilpProblem, MilpError> {
    let mut r = Reader {
        p: MilpProblem::default(),
        row_index: HashMap::new(),
        row_types: Vec::new(),
        col_index: HashMap::new(),
        objective_name: None,
        in_int: false,
        int_line: 0,
        maximise: false,
        ranges: Vec::new(),
        rhs: Vec::new(),
    };
    let mut section = Section::None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        if raw.trim().is_empty() || raw.starts_with('*') {
            continue;
        }
        let tokens: Vec<&str> = raw.split_whitespace().collect();
        if !raw.starts_with(char::is_whitespace) {
            section = r.header(line, &tokens, section)?;
            continue;
        }
        match section {
            Section::Rows => r.row_line(line, &tokens)?,
            Section::Columns => r.column_line(line, &tokens)?,
            Section::Rhs => r.rhs_line(line, &tokens, false)?,
            Section::Ranges => r.rhs_line(line, &tokens, true)?,
            Section::Bounds => r.bound_line(line, &tokens)?,
            Section::Quad { full } => r.quad_line(line, &tokens, full)?,
            Section::Sense => {
                r.maximise = sense(line, tokens[0])?;
            }
            Section::None | Section::End => {
                return Err(err(line, "data outside of a section"));
            }
        }
    }
    if section != Section::End {
        return Err(err(text.lines().count(), "missing ENDATA"));
    }
    r.finish()
}

fn sense(line: usize, s: &str) -> Result<bool, MilpError> {
    match s.to_ascii_uppercase().as_str() {
        "MAX" | "MAXIMIZE" | "MAXIMISE" => Ok(true),
        "MIN" | "MINIMIZE" | "MINIMISE" => Ok(false),
        other => Err(err(line, format!("unknown objective sense '{other}'"))),
    }
}

impl Reader {
    fn header(&mut self, line: usize, t: &[&str], cur: Section) -> Result<Section, MilpError> {
        if cur == Section::End {
            return Err(err(line, "text after ENDATA"));
        }
        Ok(match t[0].to_ascii_uppercase().as_str() {
            "NAME" => {
                self.p.name = t.get(1..).map(|s| s.join(" ")).unwrap_or_default();
                Section::None
            }
            "OBJSENSE" => match t.get(1) {
                Some(s) => {
                    self.maximise = sense(line, s)?;
                    Section::None
                }
                None => Section::Sense,
            },
            "ROWS" => Section::Rows,
            "COLUMNS" => Section::Columns,
            "RHS" => Section::Rhs,
            "RANGES" => Section::Ranges,
            "BOUNDS" => Section::Bounds,
            "QUADOBJ" => Section::Quad { full: false },
            "QMATRIX" => Section::Quad { full: true },
            "ENDATA" => Section::End,
            other => return Err(err(line, format!("unknown section '{other}'"))),
        })
    }

    fn row_line(&mut self, line: usize, t: &[&str]) -> Result<(), MilpError> {
        let [kind, name] = t else {
            return Err(err(line, "a ROWS line needs a type and a name"));
        };
        let ty = match kind.to_ascii_uppercase().as_str() {
            "N" if self.objective_name.is_none() => {
                self.objective_name = Some(name.to_string());
                self.row_index.insert(name.to_string(), (RowType::Obj, 0));
                return Ok(());
            }
            "N" => RowType::Free,
            "L" => RowType::L,
            "G" => RowType::G,
            "E" => RowType::E,
            other => return Err(err(line, format!("unknown row type '{other}'"))),
        };
        if self.row_index.contains_key(*name) {
            return Err(err(line, format!("duplicate row '{name}'")));
        }
        let idx = self.p.rows.len();
        self.p
            .add_row(*name, Vec::new(), f64::NEG_INFINITY, f64::INFINITY);
        self.row_types.push(ty);
        self.ranges.push(None);
        self.rhs.push(None);
        self.row_index.insert(name.to_string(), (ty, idx));
        Ok(())
    }

    fn row(&self, line: usize, name: &str) -> Result<(RowType, usize), MilpError> {
        self.row_index
            .get(name)
            .copied()
            .ok_or_else(|| err(line, format!("unknown row '{name}'")))
    }

    fn col(&self, line: usize, name: &str) -> Result<usize, MilpError> {
        self.col_index
            .get(name)
            .copied()
            .ok_or_else(|| err(line, format!("unknown column '{name}'")))
    }

    fn column_line(&mut self, line: usize, t: &[&str]) -> Result<(), MilpError> {
        if t.len() >= 3 && t[1].trim_matches('\'').eq_ignore_ascii_case("MARKER") {
            match t[2].trim_matches('\'').to_ascii_uppercase().as_str() {
                "INTORG" => {
                    self.in_int = true;
                    self.int_line = line;
                }
                "INTEND" => self.in_int = false,
                other => return Err(err(line, format!("unknown marker '{other}'"))),
            }
            return Ok(());
        }
        if t.len() != 3 && t.len() != 5 {
            return Err(err(
                line,
                "a COLUMNS line needs: column row value [row value]",
            ));
        }
        let name = t[0];
        let j = match self.col_index.get(name) {
            Some(&j) => {
                if j + 1 != self.p.vars.len() {
                    return Err(err(line, format!("column '{name}' is not contiguous")));
                }
                j
            }
            None => {
                let (kind, upper) = if self.in_int {
                    (VarKind::Integer, f64::INFINITY)
                } else {
                    (VarKind::Continuous, f64::INFINITY)
                };
                let j = self.p.add_var(name, kind, 0.0, upper);
                self.col_index.insert(name.to_string(), j);
                j
            }
        };
        for pair in t[1..].chunks(2) {
            let v = number(line, pair[1])?;
            if !v.is_finite() {
                return Err(err(line, "infinite coefficient"));
            }
            match self.row(line, pair[0])? {
                (RowType::Obj, _) => self.p.objective.push((j, v)),
                (_, r) => self.p.rows[r].coeffs.push((j, v)),
            }
        }
        Ok(())
    }

    fn rhs_line(&mut self, line: usize, t: &[&str], range: bool) -> Result<(), MilpError> {
        // optional set name: an odd token count means it is present
        let pairs = if t.len() % 2 == 1 { &t[1..] } else { t };
        if pairs.is_empty() {
            return Err(err(line, "expected row value pairs"));
        }
        for pair in pairs.chunks(2) {
            let v = number(line, pair[1])?;
            match self.row(line, pair[0])? {
                (RowType::Obj, _) if !range => self.p.objective_offset = -v,
                (RowType::Obj, _) => return Err(err(line, "RANGES on the objective")),
                (_, r) if range => self.ranges[r] = Some(v),
                (_, r) => self.rhs[r] = Some(v),
            }
        }
        Ok(())
    }

    fn bound_line(&mut self, line: usize, t: &[&str]) -> Result<(), MilpError> {
        let kind = t[0].to_ascii_uppercase();
        let needs_value = !matches!(kind.as_str(), "FR" | "MI" | "PL" | "BV");
        // with or without a bound-set name
        let (col, val) = match (t.len(), needs_value) {
            (4, _) => (t[2], Some(t[3])),
            (3, true) => (t[1], Some(t[2])),
            (3, false) => (t[2], None),
            (2, false) => (t[1], None),
            _ => return Err(err(line, "malformed BOUNDS line")),
        };
        let j = self.col(line, col)?;
        let value = match val {
            Some(s) => Some(number(line, s)?),
            None => None,
        };
        let need = || value.ok_or_else(|| err(line, format!("{kind} bound needs a value")));
        let v = &mut self.p.vars[j];
        match kind.as_str() {
            "UP" | "UI" => {
                let u = need()?;
                if u < 0.0 && v.lower == 0.0 {
                    v.lower = f64::NEG_INFINITY;
                }
                v.upper = u;
            }
            "LO" | "LI" => v.lower = need()?,
            "FX" => {
                let x = need()?;
                v.lower = x;
                v.upper = x;
            }
            "FR" => {
                v.lower = f64::NEG_INFINITY;
                v.upper = f64::INFINITY;
            }
            "MI" => v.lower = f64::NEG_INFINITY,
            "PL" => v.upper = f64::INFINITY,
            "BV" => {
                v.kind = VarKind::Binary;
                v.lower = 0.0;
                v.upper = 1.0;
            }
            other => return Err(err(line, format!("unknown bound type '{other}'"))),
        }
        if matches!(kind.as_str(), "UI" | "LI") && v.kind == VarKind::Continuous {
            v.kind = VarKind::Integer;
        }
        Ok(())
    }

    fn quad_line(&mut self, line: usize, t: &[&str], full: bool) -> Result<(), MilpError> {
        let [a, b, v] = t else {
            return Err(err(line, "a QUADOBJ line needs: column column value"));
        };
        let (i, j) = (self.col(line, a)?, self.col(line, b)?);
        let v = number(line, v)?;
        if full && i > j {
            return Ok(());
        }
        self.p.quadratic.push((i.min(j), i.max(j), v));
        Ok(())
    }

    fn finish(mut self) -> Result<MilpProblem, MilpError> {
        if self.in_int {
            return Err(err(
                self.int_line,
                "'MARKER' 'INTORG' is never closed by 'MARKER' 'INTEND'",
            ));
        }
        for (r, row) in self.p.rows.iter_mut().enumerate() {
            let rhs = self.rhs[r].unwrap_or(0.0);
            let (lo, hi) = match self.row_types[r] {
                RowType::L => (f64::NEG_INFINITY, rhs),
                RowType::G => (rhs, f64::INFINITY),
                RowType::E => (rhs, rhs),
                RowType::Free | RowType::Obj => (f64::NEG_INFINITY, f64::INFINITY),
            };
            let (lo, hi) = match (self.ranges[r], self.row_types[r]) {
                (None, _) => (lo, hi),
                (Some(q), RowType::L) => (rhs - q.abs(), hi),
                (Some(q), RowType::G) => (lo, rhs + q.abs()),
                (Some(q), RowType::E) if q >= 0.0 => (rhs, rhs + q),
                (Some(q), RowType::E) => (rhs + q, rhs),
                (Some(_), _) => (lo, hi),
            };
            row.lower = lo;
            row.upper = hi;
        }
        if self.maximise {
            self.p.sense = ObjectiveSense::Maximize;
        }
        self.p.validate()?;
        Ok(self.p)
    }
}

/// Names usable in MPS: non-empty, no whitespace, unique; otherwise `{prefix}{index}`.
fn mps_names<'a>(names: impl Iterator<Item = &'a str>, prefix: &str) -> Vec<String> {
    let names: Vec<&str> = names.collect();
    let mut seen = HashSet::new();
    let ok = names.iter().all(|n| {
        !n.is_empty() && !n.contains(char::is_whitespace) && !n.starts_with('*') && seen.insert(*n)
    });
    if ok && !seen.contains("obj") {
        names.iter().map(|s| s.to_string()).collect()
    } else {
        (0..names.len()).map(|i| format!("{prefix}{i}")).collect()
    }
}

fn num(v: f64) -> String {
    if is_inf(v) && v > 0.0 {
        "1e30".into()
    } else if is_inf(v) {
        "-1e30".into()
    } else {
        format!("{v:?}")
    }
}

/// Write `p` as free MPS (`OBJSENSE MAX` for a maximisation; the quadratic part as
/// `QUADOBJ`).
///
/// Names with whitespace, duplicates or the name `obj` are replaced by `C0, C1, ...` /
/// `R0, R1, ...` for the whole problem.
pub fn write_mps(p: &MilpProblem) -> String {
    let cols = mps_names(p.vars.iter().map(|v| v.name.as_str()), "C");
    let rows = mps_names(p.rows.iter().map(|r| r.name.as_str()), "R");
    let mut s = String::new();
    let name = if p.name.is_empty() {
        "riskstl"
    } else {
        &p.name
    };
    let _ = writeln!(s, "NAME {}", name.replace(char::is_whitespace, "_"));
    if p.sense == ObjectiveSense::Maximize {
        s.push_str("OBJSENSE\n    MAX\n");
    }
    s.push_str("ROWS\n N obj\n");
    for (r, row) in p.rows.iter().enumerate() {
        let ty = match (!is_inf(row.lower), !is_inf(row.upper)) {
            _ if row.lower == row.upper => "E",
            (_, true) => "L",
            (true, false) => "G",
            (false, false) => "N",
        };
        let _ = writeln!(s, " {ty} {}", rows[r]);
    }
    // column-major coefficients
    let mut by_col: Vec<Vec<(usize, f64)>> = vec![Vec::new(); p.vars.len()];
    for (r, row) in p.rows.iter().enumerate() {
        for &(j, a) in &row.coeffs {
            by_col[j].push((r, a));
        }
    }
    let mut obj = vec![0.0; p.vars.len()];
    for &(j, c) in &p.objective {
        obj[j] += c;
    }
    s.push_str("COLUMNS\n");
    let mut in_int = false;
    for (j, v) in p.vars.iter().enumerate() {
        let int = v.kind != VarKind::Continuous;
        if int != in_int {
            let m = if int { "INTORG" } else { "INTEND" };
            let _ = writeln!(s, " MARKER 'MARKER' '{m}'");
            in_int = int;
        }
        let _ = writeln!(s, " {} obj {}", cols[j], num(obj[j]));
        for &(r, a) in &by_col[j] {
            let _ = writeln!(s, " {} {} {}", cols[j], rows[r], num(a));
        }
    }
    if in_int {
        s.push_str(" MARKER 'MARKER' 'INTEND'\n");
    }
    write_rhs_ranges(&mut s, p, &rows);
    write_bounds(&mut s, p, &cols);
    if !p.quadratic.is_empty() {
        s.push_str("QUADOBJ\n");
        for &(i, j, v) in &p.quadratic {
            let _ = writeln!(s, " {} {} {}", cols[i], cols[j], num(v));
        }
    }
    s.push_str("ENDATA\n");
    s
}

fn write_rhs_ranges(s: &mut String, p: &MilpProblem, rows: &[String]) {
    s.push_str("RHS\n");
    if p.objective_offset != 0.0 {
        let _ = writeln!(s, " rhs obj {}", num(-p.objective_offset));
    }
    let mut ranges = Vec::new();
    for (r, row) in p.rows.iter().enumerate() {
        let rhs = if !is_inf(row.upper) {
            row.upper
        } else if !is_inf(row.lower) {
            row.lower
        } else {
            continue;
        };
        if rhs != 0.0 {
            let _ = writeln!(s, " rhs {} {}", rows[r], num(rhs));
        }
        if !is_inf(row.lower) && !is_inf(row.upper) && row.lower != row.upper {
            ranges.push((r, row.upper - row.lower));
        }
    }
    if !ranges.is_empty() {
        s.push_str("RANGES\n");
        for (r, q) in ranges {
            let _ = writeln!(s, " rng {} {}", rows[r], num(q));
        }
    }
}

fn write_bounds(s: &mut String, p: &MilpProblem, cols: &[String]) {
    s.push_str("BOUNDS\n");
    for (j, v) in p.vars.iter().enumerate() {
        let c = &cols[j];
        if v.kind == VarKind::Binary && v.lower == 0.0 && v.upper == 1.0 {
            let _ = writeln!(s, " BV bnd {c}");
            continue;
        }
        let int = v.kind != VarKind::Continuous;
        if v.lower == v.upper {
            let _ = writeln!(s, " FX bnd {c} {}", num(v.lower));
            continue;
        }
        match (!is_inf(v.lower), !is_inf(v.upper)) {
            (false, false) => {
                let _ = writeln!(s, " FR bnd {c}");
            }
            (false, true) => {
                let _ = writeln!(s, " MI bnd {c}");
                let t = if int { "UI" } else { "UP" };
                let _ = writeln!(s, " {t} bnd {c} {}", num(v.upper));
            }
            (true, up) => {
                let t = if int { "LI" } else { "LO" };
                let _ = writeln!(s, " {t} bnd {c} {}", num(v.lower));
                if up {
                    let t = if int { "UI" } else { "UP" };
                    let _ = writeln!(s, " {t} bnd {c} {}", num(v.upper));
                } else {
                    let _ = writeln!(s, " PL bnd {c}");
                }
            }
        }
    }
}

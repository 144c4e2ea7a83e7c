//! Printer: `Display` for [`Formula`], in the syntax the parser reads, so that
//! `parse(print(f)) == f` for every formula the parser produces.
//!
//! `Display` writes variables positionally (`x[0]`, `x[1]`, ...) and interval endpoints in
//! steps (as if `dt = 1`); [`Formula::display_with`] writes variable names and endpoints
//! in time units. Predicates print in their normalised form `a^T x + b >= 0`; a non-empty
//! tightening margin prints as a suffix `margin[m0, m1, ...]` which the parser reads back.
//! Parentheses are added only where precedence requires them, so n-ary `&`/`|` chains
//! and nested groups survive the round trip. Not printed (and so not round-tripped):
//! `delta` and `origin` of predicates, which come from `let` definitions. Degenerate trees
//! the parser never builds print as their meaning: an empty `And` as `true`, an empty
//! `Or` as `false`, a one-child `And`/`Or` as the child, and `Not(Pred(p))` like
//! `NotPred(p)`.
//!
//! The printer recurses once per nesting level; parsed formulas are at most
//! [`super::ParseOptions::max_depth`] deep.

use super::ast::{Formula, Interval, Predicate};
use super::parse::KEYWORDS;
use std::fmt::{self, Write};

/// A formula printed with variable names and a sampling period, see
/// [`Formula::display_with`].
pub struct FormulaDisplay<'a> {
    formula: &'a Formula,
    names: &'a [String],
    dt: f64,
}

impl Formula {
    /// Print with variable `names` (index `i` prints as `names[i]` when that is a plain
    /// identifier, otherwise as `x[i]`) and interval endpoints multiplied by `dt`.
    ///
    /// ```
    /// use riskstl::stl::{parse, ParseOptions};
    /// let opts = ParseOptions { dt: 0.5, ..ParseOptions::default() };
    /// let spec = parse("G[0, 1.5] (2*a - b <= 1)", &opts).unwrap();
    /// let text = spec.formula.display_with(&spec.variables, spec.dt).to_string();
    /// assert_eq!(text, "G[0, 1.5] -2*a + b + 1 >= 0");
    /// assert_eq!(spec.formula.to_string(), "G[0, 3] -2*x[0] + x[1] + 1 >= 0");
    /// ```
    pub fn display_with<'a>(&'a self, names: &'a [String], dt: f64) -> FormulaDisplay<'a> {
        FormulaDisplay {
            formula: self,
            names,
            dt,
        }
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Printer {
            names: &[],
            dt: 1.0,
        }
        .formula(f, self, 0)
    }
}

impl fmt::Display for FormulaDisplay<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Printer {
            names: self.names,
            dt: self.dt,
        }
        .formula(f, self.formula, 0)
    }
}

/// Precedence level of the printed form (higher binds tighter).
fn level(f: &Formula) -> u8 {
    match f {
        Formula::Implies(..) => 1,
        Formula::Or(v) if v.len() >= 2 => 2,
        Formula::And(v) if v.len() >= 2 => 3,
        Formula::Or(v) | Formula::And(v) => v.first().map_or(6, level),
        Formula::Until(..) | Formula::Release(..) => 4,
        Formula::Not(_) | Formula::NotPred(_) | Formula::Eventually(..) | Formula::Always(..) => 5,
        Formula::True | Formula::False | Formula::Pred(_) => 6,
    }
}

struct Printer<'a> {
    names: &'a [String],
    dt: f64,
}

impl Printer<'_> {
    fn formula(&self, w: &mut dyn Write, f: &Formula, min: u8) -> fmt::Result {
        let paren = level(f) < min;
        if paren {
            w.write_char('(')?;
        }
        match f {
            Formula::True => w.write_str("true")?,
            Formula::False => w.write_str("false")?,
            Formula::Pred(p) => self.predicate(w, p)?,
            Formula::NotPred(p) => {
                w.write_str("!(")?;
                self.predicate(w, p)?;
                w.write_char(')')?;
            }
            Formula::Not(g) => {
                w.write_char('!')?;
                self.formula(w, g, 5)?;
            }
            Formula::And(v) | Formula::Or(v) if v.len() < 2 => match v.first() {
                Some(g) => self.formula(w, g, min)?,
                None => w.write_str(if matches!(f, Formula::And(_)) {
                    "true"
                } else {
                    "false"
                })?,
            },
            Formula::And(v) => self.chain(w, v, " & ", 4)?,
            Formula::Or(v) => self.chain(w, v, " | ", 3)?,
            Formula::Implies(a, b) => {
                self.formula(w, a, 2)?;
                w.write_str(" -> ")?;
                self.formula(w, b, 1)?;
            }
            Formula::Until(iv, a, b) | Formula::Release(iv, a, b) => {
                self.formula(w, a, 5)?;
                let op = if matches!(f, Formula::Until(..)) {
                    " U"
                } else {
                    " R"
                };
                w.write_str(op)?;
                self.interval(w, iv)?;
                w.write_char(' ')?;
                self.formula(w, b, 4)?;
            }
            Formula::Eventually(iv, g) | Formula::Always(iv, g) => {
                w.write_char(if matches!(f, Formula::Always(..)) {
                    'G'
                } else {
                    'F'
                })?;
                self.interval(w, iv)?;
                w.write_char(' ')?;
                self.formula(w, g, 5)?;
            }
        }
        if paren {
            w.write_char(')')?;
        }
        Ok(())
    }

    fn chain(&self, w: &mut dyn Write, v: &[Formula], sep: &str, min: u8) -> fmt::Result {
        for (k, g) in v.iter().enumerate() {
            if k > 0 {
                w.write_str(sep)?;
            }
            self.formula(w, g, min)?;
        }
        Ok(())
    }

    fn interval(&self, w: &mut dyn Write, iv: &Interval) -> fmt::Result {
        if self.dt == 1.0 {
            write!(w, "[{}, {}]", iv.a, iv.b)
        } else {
            let a = time(iv.a, self.dt);
            let b = time(iv.b, self.dt);
            write!(w, "[{a}, {b}]")
        }
    }

    fn variable(&self, w: &mut dyn Write, i: usize) -> fmt::Result {
        match self.names.get(i) {
            Some(n) if is_identifier(n) => w.write_str(n),
            _ => write!(w, "x[{i}]"),
        }
    }

    /// `c1*x1 - c2*x2 + b >= 0 [margin[..]]`
    fn predicate(&self, w: &mut dyn Write, p: &Predicate) -> fmt::Result {
        for (k, &(i, c)) in p.coeffs.iter().enumerate() {
            let mag = c.abs();
            match (k, c < 0.0) {
                (0, true) => w.write_char('-')?,
                (0, false) => {}
                (_, true) => w.write_str(" - ")?,
                (_, false) => w.write_str(" + ")?,
            }
            if mag != 1.0 {
                number(w, mag)?;
                w.write_char('*')?;
            }
            self.variable(w, i)?;
        }
        let b = p.constant;
        if p.coeffs.is_empty() {
            number(w, b)?;
        } else if b != 0.0 {
            w.write_str(if b < 0.0 { " - " } else { " + " })?;
            number(w, b.abs())?;
        }
        w.write_str(" >= 0")?;
        if !p.margin.is_empty() {
            w.write_str(" margin[")?;
            for (k, &m) in p.margin.iter().enumerate() {
                if k > 0 {
                    w.write_str(", ")?;
                }
                number(w, m)?;
            }
            w.write_char(']')?;
        }
        Ok(())
    }
}

/// `steps * dt` with the fewest decimals that the parser maps back to `steps` (so
/// `3 * 0.1` prints as `0.3`, not `0.30000000000000004`).
fn time(steps: usize, dt: f64) -> String {
    let v = steps as f64 * dt;
    let n = steps as f64;
    for d in 0..=15 {
        let text = format!("{v:.d$}");
        if let Ok(back) = text.parse::<f64>() {
            if (back / dt - n).abs() <= 1e-10 * n.max(1.0) {
                return text;
            }
        }
    }
    let mut text = String::new();
    let _ = number(&mut text, v);
    text
}

/// A finite number in the shortest form that reads back exactly.
fn number(w: &mut dyn Write, x: f64) -> fmt::Result {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(w, "{x:e}")
    } else {
        write!(w, "{x}")
    }
}

/// A number for messages: the shortest text that reads back exactly, in exponent form
/// outside `[1e-5, 1e16)` (so `1e300` is not 301 digits); `inf`, `-inf`, `NaN` as such.
///
/// ```
/// use riskstl::stl::print::short;
/// assert_eq!(short(1e300).to_string(), "1e300");
/// assert_eq!(short(0.1).to_string(), "0.1");
/// ```
pub fn short(x: f64) -> Short {
    Short(x)
}

/// See [`short`].
#[derive(Clone, Copy, Debug)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_finite() {
            number(f, self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// At most about `max` characters of `s`: a longer text keeps its first two thirds and
/// last third around `...` (names, tokens and serde messages in errors stay short however
/// long the input is, and a serde message keeps its trailing "at line L column C").
pub fn clip(s: &str, max: usize) -> String {
    let n = s.chars().count();
    if n <= max {
        return s.to_string();
    }
    let head: String = s.chars().take(max * 2 / 3).collect();
    let tail: String = s.chars().skip(n - max / 3).collect();
    format!("{head}...{tail}")
}

/// Whether `s` reads back as a variable name (an identifier that is not a keyword).
pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    let ok_start = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    ok_start && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') && !KEYWORDS.contains(&s)
}

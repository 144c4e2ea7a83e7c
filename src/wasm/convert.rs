//! Conversions at the JS boundary.
//!
//! **Values** cross with serde-wasm-bindgen in its JSON-compatible mode: a result is a
//! plain JS object with the field names and layout of the CLI's JSON files (maps as
//! objects, `None` as `null`), built directly from the Rust value. Unlike JSON text it
//! keeps `±Infinity` and `NaN` (a robustness of `true` is `Infinity`, not `null`). A
//! 64-bit seed beyond `2^53 − 1` is a decimal string in both forms ([`crate::sim::seed`]).
//!
//! **JSON text** is still accepted where a page passes an editor's content (a scenario or
//! options as a string): it is parsed with serde_json so that an error points at its line
//! and column in that text. Objects are read with serde-wasm-bindgen, and an error names
//! the path of the offending field (serde_path_to_error).
//!
//! **Arguments** are checked before any work: a string argument must be a JS string
//! ([`string_arg`]), an integer argument a finite whole number in range ([`index_arg`]);
//! anything else is a thrown `{ kind: "input", message, field }` naming the argument, never
//! a wrapped or truncated value.
//!
//! **Errors** are plain JS objects `{ kind, message, span?: { start, end, line, column },
//! field? }` ([`FacadeError`]). Spans are converted from the core's byte offsets to UTF-16
//! code-unit offsets (what `String.prototype.substring` and `textarea.setSelectionRange`
//! use), so formulas with non-ASCII operators (`∧`, `□`, `δ`) highlight correctly.

use serde::de::DeserializeOwned;
use serde::Serialize;
use wasm_bindgen::{JsCast, JsValue};

/// Where an error points in the source text (UTF-16 offsets, 1-based line and column).
#[derive(Clone, Debug, Serialize)]
pub struct ErrorSpan {
    /// First UTF-16 code unit.
    pub start: usize,
    /// One past the last UTF-16 code unit.
    pub end: usize,
    /// 1-based line.
    pub line: usize,
    /// 1-based column in characters.
    pub column: usize,
}

/// Every `kind` a [`FacadeError`] can have (the `RiskstlError["kind"]` union of the
/// typings lists exactly these; the e2e typings test checks both against thrown errors).
pub const ERROR_KINDS: &[&str] = &[
    "parse",
    "json",
    "scenario",
    "eval",
    "risk",
    "sim",
    "cancelled",
    "plot",
    "input",
];

/// The error object thrown to JS.
#[derive(Clone, Debug, Serialize)]
pub struct FacadeError {
    /// Which stage failed, one of [`ERROR_KINDS`].
    pub kind: &'static str,
    /// Human-readable message.
    pub message: String,
    /// Position in the source text, when the error has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span: Option<ErrorSpan>,
    /// Field path in the scenario (e.g. `agents[1].initial_state`) or the argument's
    /// name, when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

impl FacadeError {
    /// An error with only a kind (one of [`ERROR_KINDS`]) and a message.
    pub fn new(kind: &'static str, message: impl Into<String>) -> Self {
        debug_assert!(ERROR_KINDS.contains(&kind), "unlisted error kind {kind}");
        FacadeError {
            kind,
            message: message.into(),
            span: None,
            field: None,
        }
    }

    /// The same error naming a field path.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    /// As a JS value (a plain object); never fails.
    pub fn into_js(self) -> JsValue {
        match self.serialize(&serializer()) {
            Ok(v) => v,
            Err(_) => JsValue::from_str(&self.message),
        }
    }
}

impl From<FacadeError> for JsValue {
    fn from(e: FacadeError) -> JsValue {
        e.into_js()
    }
}

/// Converts a byte offset of `src` to a UTF-16 offset (offsets past the end or inside a
/// character are clamped to the enclosing character boundary).
pub fn utf16_offset(src: &str, byte: usize) -> usize {
    let mut units = 0;
    for (i, ch) in src.char_indices() {
        if i >= byte {
            return units;
        }
        units += ch.len_utf16();
    }
    units
}

/// 1-based (line, column in characters) of a byte offset.
pub fn line_column(src: &str, byte: usize) -> (usize, usize) {
    let mut line = 1;
    let mut column = 1;
    for (i, ch) in src.char_indices() {
        if i >= byte {
            break;
        }
        if ch == '\n' {
            line += 1;
            column = 1;
        } else {
            column += 1;
        }
    }
    (line, column)
}

/// An [`ErrorSpan`] from a byte range of `src`.
pub fn span_of(src: &str, start: usize, end: usize) -> ErrorSpan {
    let (line, column) = line_column(src, start);
    ErrorSpan {
        start: utf16_offset(src, start),
        end: utf16_offset(src, end.max(start)),
        line,
        column,
    }
}

/// The serializer of every result: plain objects for maps, `null` for `None`.
fn serializer() -> serde_wasm_bindgen::Serializer {
    serde_wasm_bindgen::Serializer::json_compatible()
}

/// Converts `value` to a JS value (same field names and layout as the CLI's JSON).
///
/// # Errors
/// A "json" [`FacadeError`] if conversion fails (it does not for our types).
pub fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    value
        .serialize(&serializer())
        .map_err(|e| FacadeError::new("json", format!("cannot convert the result: {e}")).into())
}

/// The string argument `name`.
///
/// # Errors
/// An "input" [`FacadeError`] naming `name` when `value` is not a JS string.
pub fn string_arg(value: &JsValue, name: &str) -> Result<String, FacadeError> {
    value.as_string().ok_or_else(|| {
        FacadeError::new(
            "input",
            format!("{name} must be a string, not {}", type_name(value)),
        )
        .with_field(name)
    })
}

/// The largest integer argument: exact in a JS number and in `usize` on every target.
const MAX_INDEX: f64 = if (usize::MAX as f64) < 9_007_199_254_740_991.0 {
    usize::MAX as f64
} else {
    9_007_199_254_740_991.0
};

/// The integer argument `name`, a finite whole number in `0..=max`.
///
/// # Errors
/// An "input" [`FacadeError`] naming `name` for anything else (`NaN`, `±Infinity`, `1.5`,
/// `-1`, `2**32` on wasm32, a string, an object).
pub fn index_arg(value: &JsValue, name: &str, max: usize) -> Result<usize, FacadeError> {
    let bad = |why: String| Err(FacadeError::new("input", why).with_field(name));
    let Some(v) = value.as_f64() else {
        return bad(format!(
            "{name} must be a whole number, not {}",
            type_name(value)
        ));
    };
    let limit = (max as f64).min(MAX_INDEX);
    if !v.is_finite() || v.fract() != 0.0 {
        return bad(format!("{name} = {v} is not a whole number"));
    }
    if v < 0.0 || v > limit {
        return bad(format!("{name} = {v} is out of range 0..={limit}"));
    }
    Ok(v as usize)
}

/// [`index_arg`] for an optional argument: `undefined` or `null` give `None`.
///
/// # Errors
/// As [`index_arg`].
pub fn optional_index_arg(
    value: &Option<JsValue>,
    name: &str,
    max: usize,
) -> Result<Option<usize>, FacadeError> {
    match value {
        None => Ok(None),
        Some(v) if v.is_undefined() || v.is_null() => Ok(None),
        Some(v) => index_arg(v, name, max).map(Some),
    }
}

/// `typeof value`, with `null` and arrays told apart, for messages.
fn type_name(value: &JsValue) -> String {
    if value.is_null() {
        return "null".into();
    }
    if value.is_array() {
        return "an array".into();
    }
    match value.js_typeof().as_string().as_deref() {
        Some("object") => "an object".into(),
        Some(t) => format!("a {t}"),
        None => "an unknown value".into(),
    }
}

/// Deserialises input a user writes (a scenario, parse options, a trace): JSON text when
/// it is a string (an error points at its line and column), else the object through
/// `JSON.stringify`, so that an unknown field is an error (serde-wasm-bindgen reads only
/// the fields a struct declares, so `deny_unknown_fields` could not fire). Either way an
/// error names the path of the offending field.
///
/// # Errors
/// An "input" [`FacadeError`] for `undefined`, functions, symbols, BigInts or cycles; a
/// "json" one with the serde message, its position and field path.
pub fn from_js<T: DeserializeOwned>(value: &JsValue, what: &str) -> Result<T, FacadeError> {
    let text = match value.as_string() {
        Some(text) => text,
        None => js_sys::JSON::stringify(value)
            .ok()
            .and_then(|s| s.as_string())
            .ok_or_else(|| {
                FacadeError::new(
                    "input",
                    format!(
                        "{what} must be an object or JSON text, not {}",
                        type_name(value)
                    ),
                )
                .with_field(what)
            })?,
    };
    let mut de = serde_json::Deserializer::from_str(&text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = crate::stl::print::clip(&e.path().to_string(), 200);
        let mut err = json_error(&text, e.inner(), what);
        if path != "." {
            err.message = format!(
                "{what}.{path}: {}",
                crate::stl::print::clip(&e.inner().to_string(), 300)
            );
            err = err.with_field(path);
        }
        err
    })?;
    // trailing characters after the value
    de.end().map_err(|e| json_error(&text, &e, what))?;
    Ok(value)
}

/// Deserialises a value this package produced and the page hands back (the runs of
/// `runMonteCarlo`), directly from the JS object: `±Infinity` survive (JSON text would
/// turn them into `null`), and no text is built (see the measurement in `super`).
///
/// # Errors
/// A "json" [`FacadeError`] naming the path of the offending field.
pub fn from_js_value<T: DeserializeOwned>(value: &JsValue, what: &str) -> Result<T, FacadeError> {
    let de = serde_wasm_bindgen::Deserializer::from(value.clone());
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = crate::stl::print::clip(&e.path().to_string(), 200);
        let inner = crate::stl::print::clip(&e.inner().to_string(), 300);
        FacadeError::new("json", format!("{what}.{path}: {inner}")).with_field(path)
    })
}

/// Like [`from_js`], with `null`/`undefined` giving `T::default()`.
///
/// # Errors
/// As [`from_js`].
pub fn from_js_or_default<T: DeserializeOwned + Default>(
    value: &JsValue,
    what: &str,
) -> Result<T, FacadeError> {
    if value.is_undefined() || value.is_null() {
        Ok(T::default())
    } else {
        from_js(value, what)
    }
}

fn json_error(text: &str, e: &serde_json::Error, what: &str) -> FacadeError {
    let e_text = crate::stl::print::clip(&e.to_string(), 300);
    let mut err = FacadeError::new("json", format!("{what}: {e_text}"));
    if e.line() > 0 {
        // serde_json reports a 1-based line and column (column in bytes of that line).
        let line_start: usize = text
            .split_inclusive('\n')
            .take(e.line() - 1)
            .map(str::len)
            .sum();
        let byte = (line_start + e.column().saturating_sub(1)).min(text.len());
        let start = floor_char_boundary(text, byte);
        let end = text[start..]
            .chars()
            .next()
            .map_or(start, |c| start + c.len_utf8());
        err.span = Some(span_of(text, start, end));
    }
    err
}

/// The largest char boundary `<= byte`.
pub fn floor_char_boundary(text: &str, byte: usize) -> usize {
    let mut b = byte.min(text.len());
    while b > 0 && !text.is_char_boundary(b) {
        b -= 1;
    }
    b
}

/// Whether plotters can measure text here: it lays out a `<span>` in `document.body` of
/// a `window` (the page's main thread), and panics without one (Node, a Worker).
pub fn has_dom() -> bool {
    js_sys::global()
        .dyn_into::<web_sys::Window>()
        .ok()
        .and_then(|w| w.document())
        .and_then(|d| d.body())
        .is_some()
}

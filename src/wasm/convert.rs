//! Conversions at the JS boundary: values cross as JSON (serde_json on the Rust side,
//! `JSON.parse` / `JSON.stringify` on the JS side), so a value the page receives has
//! exactly the layout of the CLI's JSON output, and errors become plain JS objects
//! `{ kind, message, span?: { start, end, line, column }, field?, rendered? }`.
//!
//! Spans are converted from the core's byte offsets to UTF-16 code-unit offsets (what
//! `String.prototype.substring` and `textarea.setSelectionRange` use), so formulas with
//! non-ASCII operators (`∧`, `□`, `δ`) highlight correctly.

use serde::de::DeserializeOwned;
use serde::Serialize;
use wasm_bindgen::JsValue;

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

/// The error object thrown to JS.
#[derive(Clone, Debug, Serialize)]
pub struct FacadeError {
    /// Which stage failed: "parse", "json", "scenario", "eval", "risk", "sim", "plot",
    /// "input".
    pub kind: String,
    /// Human-readable message.
    pub message: String,
    /// Position in the source text, when the error has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub span: Option<ErrorSpan>,
    /// Field path in the scenario (e.g. `agents[1].initial_state`), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// The source line with a caret under the span, when available.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rendered: Option<String>,
}

impl FacadeError {
    /// An error with only a kind and a message.
    pub fn new(kind: &str, message: impl Into<String>) -> Self {
        FacadeError {
            kind: kind.to_string(),
            message: message.into(),
            span: None,
            field: None,
            rendered: None,
        }
    }

    /// The same error naming a field path.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    /// As a JS value (a plain object); never fails.
    pub fn into_js(self) -> JsValue {
        match serde_json::to_string(&self)
            .ok()
            .and_then(|s| js_sys::JSON::parse(&s).ok())
        {
            Some(v) => v,
            None => JsValue::from_str(&self.message),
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

/// Serialises `value` to a JS value through JSON (same layout as the CLI output).
///
/// # Errors
/// A "json" [`FacadeError`] if serialisation fails (it does not for our types).
pub fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, JsValue> {
    let text = serde_json::to_string(value)
        .map_err(|e| FacadeError::new("json", format!("cannot serialise: {e}")))?;
    js_sys::JSON::parse(&text)
        .map_err(|_| FacadeError::new("json", "cannot convert the result to a JS value").into())
}

/// The JSON text of a JS value (`JSON.stringify`); strings are taken as JSON text
/// themselves, so an editor's content can be passed directly.
///
/// # Errors
/// An "input" [`FacadeError`] for `undefined`, functions, symbols, BigInts or cycles.
pub fn json_text(value: &JsValue, what: &str) -> Result<String, FacadeError> {
    if let Some(s) = value.as_string() {
        return Ok(s);
    }
    let text = js_sys::JSON::stringify(value)
        .ok()
        .and_then(|s| s.as_string())
        .ok_or_else(|| FacadeError::new("input", format!("{what} is not JSON-serialisable")))?;
    Ok(text)
}

/// Deserialises a JS value (object or JSON text) into `T`; a JSON/serde error points at
/// its position in the text (meaningful when the caller passed the editor's text).
///
/// # Errors
/// A "json" [`FacadeError`] with the serde message and its position.
pub fn from_js<T: DeserializeOwned>(value: &JsValue, what: &str) -> Result<T, FacadeError> {
    let text = json_text(value, what)?;
    serde_json::from_str(&text).map_err(|e| json_error(&text, &e, what))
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
    let mut err = FacadeError::new("json", format!("{what}: {e}"));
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

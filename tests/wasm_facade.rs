//! The wasm facade and core logic under wasm32, run in Node by wasm-bindgen-test-runner
//! (`scripts/test-web`). Values are worked out by hand; random and malformed inputs must
//! give an error object, never a panic (a panic would abort the test with `unreachable`).
//! Rendering (SVG) is not tested here: plotters measures text through the DOM, which
//! Node does not have; the browser test covers it.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use riskstl::wasm;
use serde_json::{json, Value};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

/// A JS value as serde_json (through JSON.stringify).
fn val(v: &JsValue) -> Value {
    let s = js_sys::JSON::stringify(v).unwrap().as_string().unwrap();
    serde_json::from_str(&s).unwrap()
}

fn js(v: &Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

/// `parse` and `robustness` with Rust arguments (the facade takes JS values).
fn parse(src: &str, options: Option<wasm::spec::ParseOptionsJs>) -> Result<JsValue, JsValue> {
    wasm::parse(src.into(), options)
}

fn robustness(
    src: &str,
    trace: JsValue,
    t: Option<usize>,
    options: Option<wasm::spec::ParseOptionsJs>,
) -> Result<JsValue, JsValue> {
    wasm::robustness(
        src.into(),
        trace,
        t.map(|t| JsValue::from(t as f64)),
        options,
    )
}

fn opts(dt: f64) -> Option<wasm::spec::ParseOptionsJs> {
    Some(js(&json!({ "dt": dt })).unchecked_into())
}

#[wasm_bindgen_test]
fn parse_reports_variables_horizon_and_predicates() {
    // len(x >= 1 & F[0,2] G[1,3] y <= 0) = max(0, 2 + 3) = 5 steps at dt = 1.
    let p = val(&parse("x >= 1 & F[0,2] G[1,3] y <= 0", opts(1.0)).unwrap());
    assert_eq!(p["variables"], json!(["x", "y"]));
    assert_eq!(p["horizon"], json!(5));
    assert_eq!(p["predicates"].as_array().unwrap().len(), 2);
    // Time bounds in seconds are divided by dt: F[0,1] at dt = 0.5 is 2 steps.
    let p = val(&parse("F[0,1] x >= 0", opts(0.5)).unwrap());
    assert_eq!(p["horizon"], json!(2));
}

#[wasm_bindgen_test]
fn parse_lists_definitions_with_their_delta() {
    let src = "let a [delta = 0.2] = x >= 1;\nlet b = y <= 2;\nG[0,1] (a & b)";
    let p = val(&parse(src, None).unwrap());
    assert_eq!(p["definitions"][0]["name"], "a");
    assert_eq!(p["definitions"][0]["delta"], json!(0.2));
    assert_eq!(p["definitions"][1]["delta"], Value::Null);
    let preds = p["predicates"].as_array().unwrap();
    assert_eq!(preds[0]["origin"], "a");
    assert_eq!(preds[0]["delta"], json!(0.2));
    assert_eq!(preds[1]["origin"], "b");
}

#[wasm_bindgen_test]
fn parse_error_has_kind_message_and_utf16_span() {
    // '@' is at byte 9 but UTF-16 offset 7: "x ≥ 1 ∧ " has two 3-byte characters.
    let src = "x ≥ 1 ∧ @";
    let e = val(&parse(src, None).unwrap_err());
    assert_eq!(e["kind"], "parse");
    assert!(!e["message"].as_str().unwrap().is_empty());
    assert_eq!(e["span"]["start"], json!(8));
    assert_eq!(e["span"]["line"], json!(1));
    assert_eq!(e["span"]["column"], json!(9));
    // On the second line.
    let e = val(&parse("x >= 1 &\n  @", None).unwrap_err());
    assert_eq!(e["span"]["line"], json!(2));
    assert_eq!(e["span"]["column"], json!(3));
    assert_eq!(e["span"]["start"], json!(11));
}

#[wasm_bindgen_test]
fn bad_parse_options_are_json_errors() {
    let e = val(&parse("x >= 0", Some(js(&json!({ "dtt": 1 })).unchecked_into())).unwrap_err());
    assert_eq!(e["kind"], "json");
    let e = parse(
        "x >= 0",
        Some(js(&json!({ "dt": "fast" })).unchecked_into()),
    )
    .unwrap_err();
    assert_eq!(val(&e)["kind"], "json");
}

#[wasm_bindgen_test]
fn robustness_by_hand() {
    // x - 1 = [2, 1, 3, 4]; G[0,2] at t = 0: min(2, 1, 3) = 1; at t = 1: min(1, 3, 4) = 1.
    let trace = js(&json!({ "variables": ["x"], "data": [3.0, 2.0, 4.0, 5.0] }));
    let r = val(&robustness("G[0,2] x >= 1", trace, None, opts(1.0)).unwrap());
    assert_eq!(r["satisfied"], json!(true));
    // (JSON.stringify writes 1.0 as 1: compare as f64.)
    assert_eq!(r["robustness"].as_f64(), Some(1.0));
    assert_eq!(r["signal"][0].as_f64(), Some(1.0));
    assert_eq!(r["signal"][1].as_f64(), Some(1.0));
    // Columns are matched by name: y first in the trace, x second.
    let trace = js(&json!({ "variables": ["y", "x"], "data": [10.0, 0.5, 10.0, 0.25] }));
    let r = val(&robustness("F[0,1] x >= 1", trace, Some(0), opts(1.0)).unwrap());
    assert_eq!(r["satisfied"], json!(false));
    assert_eq!(r["robustness"].as_f64(), Some(-0.5));
}

#[wasm_bindgen_test]
fn malformed_traces_are_errors() {
    let cases = [
        json!({ "variables": ["x"], "data": [] }),
        json!({ "variables": [], "data": [1.0] }),
        json!({ "variables": ["x", "y"], "data": [1.0, 2.0, 3.0] }),
        json!({ "variables": ["z"], "data": [1.0, 2.0, 3.0] }),
        json!({ "variables": ["x"], "data": [1.0, "a"] }),
        json!({ "variables": ["x"] }),
        json!(42),
        json!(null),
    ];
    for c in cases {
        let e = robustness("G[0,2] x >= 1", js(&c), Some(0), opts(1.0));
        assert!(e.is_err(), "{c} should be rejected");
    }
    // Past the end of the trace.
    let trace = js(&json!({ "variables": ["x"], "data": [3.0, 2.0, 4.0] }));
    let e = val(&robustness("G[0,2] x >= 1", trace, Some(5), opts(1.0)).unwrap_err());
    assert_eq!(e["kind"], "eval");
}

/// xorshift64*: a tiny deterministic generator for the fuzz tests.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

const TOKENS: &[&str] = &[
    "x",
    "y",
    "1",
    "-2.5",
    "1e308",
    "0",
    ">=",
    "<=",
    "<",
    ">",
    "&",
    "|",
    "!",
    "->",
    "(",
    ")",
    "[",
    "]",
    ",",
    ";",
    "G",
    "F",
    "U",
    "R",
    "let",
    "a",
    "=",
    "[delta = 0.1]",
    "true",
    "false",
    "*",
    "+",
    "-",
    "/",
    "□",
    "◇",
    "∧",
    "δ",
    "#",
    "\n",
    " ",
    "NaN",
    "inf",
    "[0,1]",
    "[2,1]",
    "[0,0.3]",
    "@",
    "é",
    "🙂",
];

#[wasm_bindgen_test]
fn random_token_strings_never_panic() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let trace = js(&json!({ "variables": ["x", "y"], "data": [0.0, 1.0, 2.0, 3.0, 4.0, 5.0] }));
    let mut ok = 0;
    for _ in 0..3000 {
        let n = 1 + rng.below(14);
        let src: String = (0..n)
            .map(|_| TOKENS[rng.below(TOKENS.len())])
            .collect::<Vec<_>>()
            .join(" ");
        match parse(&src, opts(1.0)) {
            Ok(_) => {
                ok += 1;
                let _ = robustness(&src, trace.clone(), Some(rng.below(4)), opts(1.0));
            }
            Err(e) => assert!(val(&e)["message"].is_string()),
        }
    }
    // A few random strings do parse (e.g. "x >= 1"); most do not.
    assert!(ok > 0 && ok < 3000, "{ok} parsed");
}

#[wasm_bindgen_test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    for depth in [200, 600, 5000] {
        let src = format!("{}x >= 0{}", "(".repeat(depth), ")".repeat(depth));
        let _ = parse(&src, None);
        let src = format!("{}x >= 0", "!".repeat(depth));
        let _ = parse(&src, None);
        let src = format!("{}x >= 0", "G[0,1] ".repeat(depth));
        let _ = parse(&src, None);
    }
    let e = val(&parse(
        &format!("{}x >= 0{}", "(".repeat(5000), ")".repeat(5000)),
        None,
    )
    .unwrap_err());
    assert_eq!(e["kind"], "parse");
}

//! Fuzz target for the wasm facade's argument conversion (issue 12), in Node under
//! wasm-bindgen-test (run by scripts/test-web with the other tests/wasm_*.rs).
//!
//! A seeded generator builds random JS values (numbers at the edges of the integer and
//! float ranges, strings made of formula tokens and random characters, arrays, objects,
//! traces with random shapes, `null`, `undefined`, booleans, Symbols) and passes them to
//! every exported function. The property: each call returns or throws a plain
//! `{ kind, message }` with `kind` one of `ERROR_KINDS` and a non-empty message; a trap
//! (`unreachable`, out-of-bounds access) fails the test; the `Experiment` stays usable
//! after every error. Closed-loop runs are only called with run counts that fail fast
//! (their planning is covered by tests/wasm_facade.rs).
//!
//! Executions: `RISKSTL_FUZZ_ITERS` at compile time (default 2000).
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use riskstl::wasm::convert::ERROR_KINDS;
use riskstl::wasm::{self, Experiment};
use serde_json::{json, Value};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const NUMBERS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    1.5,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    4_294_967_296.0,
    4_294_967_295.0,
    2_147_483_648.0,
    9_007_199_254_740_993.0,
    1e20,
    1e308,
    5e-324,
    3.0,
    100.0,
];

const WORDS: &[&str] = &[
    "x",
    "y",
    ">=",
    "<=",
    "G[0,1]",
    "F[0,2]",
    "&",
    "|",
    "!",
    "(",
    ")",
    "true",
    "false",
    "x[0]",
    "margin[0.1]",
    "let a = x >= 0; a",
    "1e999",
    "δ",
    "□",
    "\u{feff}",
    " ",
    "[",
    "]",
    "{",
    "}",
    "nominal",
    "tightened",
    "paper",
    "reach-avoid",
    "U[0,1]",
    "0",
    "-1",
];

fn js(v: &Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

fn text(r: &mut Rng) -> String {
    let n = r.below(8);
    let mut s = String::new();
    for _ in 0..n {
        if r.below(5) == 0 {
            s.push(char::from_u32(r.below(0x3000) as u32).unwrap_or('?'));
        } else {
            s.push_str(WORDS[r.below(WORDS.len())]);
            s.push(' ');
        }
    }
    s
}

fn json_value(r: &mut Rng, depth: usize) -> Value {
    match r.below(if depth > 2 { 4 } else { 7 }) {
        0 => Value::Null,
        1 => json!(NUMBERS[r.below(NUMBERS.len())]
            .is_finite()
            .then(|| NUMBERS[r.below(3)])),
        2 => json!(text(r)),
        3 => json!(r.below(2) == 0),
        4 => Value::Array((0..r.below(4)).map(|_| json_value(r, depth + 1)).collect()),
        5 => {
            let keys = ["variables", "data", "dt", "t", "x", "kind", "runs", "name"];
            let mut m = serde_json::Map::new();
            for _ in 0..r.below(4) {
                m.insert(keys[r.below(keys.len())].into(), json_value(r, depth + 1));
            }
            Value::Object(m)
        }
        _ => {
            // a trace of random shape
            let vars: Vec<String> = (0..r.below(3)).map(|i| ["x", "y", "x"][i].into()).collect();
            let data: Vec<f64> = (0..r.below(7)).map(|k| k as f64 - 2.0).collect();
            json!({ "variables": vars, "data": data })
        }
    }
}

/// A random JS value, including the kinds JSON cannot hold.
fn value(r: &mut Rng) -> JsValue {
    match r.below(8) {
        0 => JsValue::from_f64(NUMBERS[r.below(NUMBERS.len())]),
        1 | 2 => JsValue::from_str(&text(r)),
        3 => JsValue::NULL,
        4 => JsValue::UNDEFINED,
        5 => js_sys::Symbol::for_("s").into(),
        _ => js(&json_value(r, 0)),
    }
}

/// A thrown value must be `{ kind, message }` with a listed kind.
fn check(r: Result<JsValue, JsValue>) {
    if let Err(e) = r {
        let kind = js_sys::Reflect::get(&e, &"kind".into())
            .ok()
            .and_then(|k| k.as_string())
            .unwrap_or_else(|| panic!("thrown value without a kind: {e:?}"));
        assert!(ERROR_KINDS.contains(&kind.as_str()), "unlisted kind {kind}");
        let message = js_sys::Reflect::get(&e, &"message".into())
            .ok()
            .and_then(|m| m.as_string())
            .unwrap_or_default();
        assert!(!message.is_empty(), "empty message for kind {kind}");
    }
}

fn iterations() -> usize {
    option_env!("RISKSTL_FUZZ_ITERS")
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000)
}

#[wasm_bindgen_test]
fn fuzz_wasm_arguments() {
    let mut s: Value =
        serde_json::from_str(riskstl::scenario::preset_json("reach-avoid").unwrap()).unwrap();
    s["solver"]["node_limit"] = json!(5);
    let exp = Experiment::new(js(&s)).unwrap();
    let mut r = Rng(12);
    let iters = iterations();
    for _ in 0..iters {
        let (a, b, c) = (value(&mut r), value(&mut r), value(&mut r));
        match r.below(9) {
            0 => check(wasm::parse(a, Some(b.unchecked_into()))),
            1 => check(wasm::robustness(a, b, Some(c), None)),
            2 => check(wasm::preset(a)),
            3 => check(wasm::validate_scenario(a)),
            4 => check(Experiment::new(a).map(|_| JsValue::NULL)),
            5 => check(exp.tighten(a)),
            6 => {
                // only arguments that fail before planning (a run is slow)
                if a.as_f64().is_none_or(|x| !(0.0..=3.0).contains(&x)) {
                    check(exp.run_closed_loop(b, a));
                }
            }
            7 => {
                let (s, e) = (a.as_f64(), b.as_f64());
                let cheap = !matches!((s, e), (Some(s), Some(e)) if s.is_finite() && e.is_finite() && e > s && e - s < 1e6);
                if cheap {
                    check(exp.run_monte_carlo(c, a, b, None));
                }
            }
            _ => check(exp.aggregate(a, b)),
        }
        // still usable after whatever happened
        assert!(exp.summary().is_ok());
    }
    console_log!("fuzz wasm_arguments: {iters} execs clean");
}

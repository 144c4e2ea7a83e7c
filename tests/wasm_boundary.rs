//! The wasm boundary under hostile arguments (issue 12, items 6–9 and the wasm parts of
//! 23), in Node by wasm-bindgen-test-runner: every bad argument is a thrown
//! `{ kind, message, field }` naming it, never a trap (`unreachable`, `memory access out
//! of bounds`), a wrapped integer or a value taken as 0; the `Experiment` keeps working
//! after every error; infinite robustness keeps its sign.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use riskstl::wasm::{self, Experiment};
use serde_json::{json, Value};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::*;

fn js(v: &Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

fn get(v: &JsValue, key: &str) -> JsValue {
    js_sys::Reflect::get(v, &JsValue::from_str(key)).unwrap()
}

/// `(kind, field)` of a thrown error object.
fn kind_field(e: &JsValue) -> (String, Option<String>) {
    let kind = get(e, "kind")
        .as_string()
        .expect("an error object with a kind");
    assert!(get(e, "message").as_string().is_some_and(|m| !m.is_empty()));
    (kind, get(e, "field").as_string())
}

fn input_error(r: Result<JsValue, JsValue>, field: &str) {
    let e = r.expect_err("must be rejected");
    assert_eq!(
        kind_field(&e),
        ("input".into(), Some(field.into())),
        "{e:?}"
    );
}

fn num(x: f64) -> JsValue {
    JsValue::from_f64(x)
}

/// Values of the wrong type for a string argument.
fn not_strings() -> Vec<JsValue> {
    vec![
        num(5.0),
        js(&json!({})),
        js(&json!(["x >= 0"])),
        JsValue::NULL,
        JsValue::UNDEFINED,
        JsValue::TRUE,
        js_sys::Symbol::for_("s").into(),
    ]
}

/// Values that are not a whole number in range for an index argument.
fn not_indices() -> Vec<JsValue> {
    vec![
        num(-1.0),
        num(1.5),
        num(f64::NAN),
        num(f64::INFINITY),
        num(f64::NEG_INFINITY),
        num(4_294_967_296.0), // 2^32: would wrap to 0 on wasm32
        num(1e20),
        JsValue::from_str("1"),
        js(&json!({})),
        JsValue::NULL,
        JsValue::TRUE,
    ]
}

fn trace() -> JsValue {
    js(&json!({ "variables": ["x"], "data": [1.0, 2.0, 3.0] }))
}

/// reach-avoid with a tiny node limit: the boundary is tested, not the plans.
fn experiment() -> Experiment {
    let mut s: Value =
        serde_json::from_str(riskstl::scenario::preset_json("reach-avoid").unwrap()).unwrap();
    s["solver"]["node_limit"] = json!(5);
    Experiment::new(js(&s)).unwrap()
}

#[wasm_bindgen_test]
fn a_non_string_where_a_string_is_expected_is_an_input_error() {
    for v in not_strings() {
        input_error(wasm::parse(v.clone(), None), "src");
        input_error(wasm::robustness(v.clone(), trace(), None, None), "src");
        input_error(wasm::preset(v.clone()), "name");
        let exp = experiment();
        input_error(exp.run_closed_loop(v.clone(), num(0.0)), "kind");
        input_error(
            exp.run_monte_carlo(v.clone(), num(0.0), num(1.0), None),
            "kind",
        );
        input_error(exp.aggregate(v.clone(), js(&json!([]))), "kind");
    }
    // the right type still works
    assert!(wasm::parse("x >= 0".into(), None).is_ok());
}

#[wasm_bindgen_test]
fn every_integer_argument_is_a_whole_number_in_range() {
    let exp = experiment();
    for v in not_indices() {
        let r = wasm::robustness("x >= 0".into(), trace(), Some(v.clone()), None);
        // null means "omitted" for the optional t
        if !v.is_null() {
            input_error(r, "t");
        }
        input_error(exp.run_closed_loop("nominal".into(), v.clone()), "run");
        input_error(
            exp.run_monte_carlo("nominal".into(), v.clone(), num(1.0), None),
            "start",
        );
        input_error(
            exp.run_monte_carlo("nominal".into(), num(0.0), v.clone(), None),
            "end",
        );
        input_error(exp.tighten(v.clone()), "t0");
    }
    // in range: t = 2 is the last step of a 3-step trace; t0 = len φ - 1 = 14
    let r = wasm::robustness("x >= 0".into(), trace(), Some(num(2.0)), None).unwrap();
    assert_eq!(get(&r, "robustness").as_f64(), Some(3.0));
    assert!(exp.tighten(num(14.0)).is_ok());
}

#[wasm_bindgen_test]
fn former_traps_are_errors_and_the_experiment_stays_usable() {
    let exp = experiment();
    // svg() in Node: no DOM to measure text with (plotters would panic)
    let e = exp.svg(js(&json!([])), js(&json!([]))).unwrap_err();
    assert_eq!(kind_field(&e).0, "plot");
    // t0 = 1e9 would allocate margins for 10^9 steps
    input_error(exp.tighten(num(1e9)), "t0");
    input_error(exp.tighten(num(15.0)), "t0"); // len φ = 15 steps: 0..=14
                                               // 1e20 runs, and 4e9 runs (a valid wasm32 index) beyond the batch limit
    input_error(
        exp.run_monte_carlo("nominal".into(), num(0.0), num(1e20), None),
        "end",
    );
    input_error(
        exp.run_monte_carlo("nominal".into(), num(0.0), num(4e9), None),
        "end",
    );
    // still usable after every error: a run, then free() (drop) works
    let run = exp.run_closed_loop("nominal".into(), num(3.0)).unwrap();
    assert_eq!(get(&run, "run").as_f64(), Some(3.0));
    drop(exp);
}

#[wasm_bindgen_test]
fn infinite_robustness_keeps_its_sign() {
    for (src, want) in [
        ("x >= 0 | true", f64::INFINITY),
        ("x >= 0 & false", f64::NEG_INFINITY),
        ("true", f64::INFINITY),
        ("G[0,1] false", f64::NEG_INFINITY),
    ] {
        let r = wasm::robustness(src.into(), trace(), None, None).unwrap();
        assert_eq!(get(&r, "robustness").as_f64(), Some(want), "{src}");
        let signal: js_sys::Array = get(&r, "signal").unchecked_into();
        assert!(signal.length() >= 2, "{src}: one value per decidable step");
        assert!(signal.iter().all(|v| v.as_f64() == Some(want)), "{src}");
    }
}

#[wasm_bindgen_test]
fn formulas_without_variables_use_the_trace_length() {
    // `true` uses no variable; the trace still has 3 steps, so t = 2 is fine, t = 3 not
    let r = wasm::robustness("F[0,2] true".into(), trace(), Some(num(0.0)), None).unwrap();
    assert_eq!(get(&r, "satisfied").as_bool(), Some(true));
    let e = wasm::robustness("F[0,1] true".into(), trace(), Some(num(2.0)), None).unwrap_err();
    assert_eq!(kind_field(&e).0, "eval");
    // a trace with an extra column the formula does not use
    let t2 = js(&json!({ "variables": ["y", "x"], "data": [9.0, 1.0, 9.0, -1.0] }));
    let r = wasm::robustness("G[0,1] x >= 0".into(), t2, None, None).unwrap();
    assert_eq!(get(&r, "robustness").as_f64(), Some(-1.0));
}

#[wasm_bindgen_test]
fn bad_traces_are_input_errors() {
    let cases = [
        (
            json!({ "variables": ["x", "x"], "data": [1.0, 2.0] }),
            "trace.variables",
        ),
        (json!({ "variables": [], "data": [] }), "trace.variables"),
        (
            json!({ "variables": ["x", "y"], "data": [1.0, 2.0, 3.0] }),
            "trace.data",
        ),
        (
            json!({ "variables": ["y"], "data": [1.0] }),
            "trace.variables",
        ),
    ];
    for (t, field) in cases {
        input_error(wasm::robustness("x >= 0".into(), js(&t), None, None), field);
    }
    // a non-finite sample (possible in a JS array, unlike JSON text) names its place
    let t = js_sys::Object::new();
    js_sys::Reflect::set(&t, &"variables".into(), &js(&json!(["x"]))).unwrap();
    let data = js_sys::Array::of2(&num(1.0), &num(f64::NAN));
    js_sys::Reflect::set(&t, &"data".into(), &data).unwrap();
    let e = wasm::robustness("x >= 0".into(), t.into(), None, None).unwrap_err();
    assert_eq!(kind_field(&e), ("json".into(), Some("data[1]".into())));
    // an unknown field of a trace is an error, not ignored
    let t = js(&json!({ "variables": ["x"], "data": [1.0], "dat": [2.0] }));
    let e = wasm::robustness("x >= 0".into(), t, None, None).unwrap_err();
    assert_eq!(kind_field(&e).0, "json");
}

#[wasm_bindgen_test]
fn aggregate_rejects_runs_with_wrong_labels_or_lengths() {
    let exp = experiment();
    let run = exp.run_closed_loop("nominal".into(), num(0.0)).unwrap();
    let text = js_sys::JSON::stringify(&run).unwrap().as_string().unwrap();
    let good: Value = serde_json::from_str(&text).unwrap();
    assert!(exp
        .aggregate("nominal".into(), js(&json!([good.clone()])))
        .is_ok());
    let sim = |runs: Value| {
        let e = exp.aggregate("nominal".into(), js(&runs)).unwrap_err();
        kind_field(&e).0
    };
    let mut other = good.clone();
    other["controller"] = json!("tightened");
    assert_eq!(sim(json!([other])), "sim");
    let mut short = good.clone();
    short["violations"][0].as_array_mut().unwrap().pop();
    assert_eq!(sim(json!([short])), "sim");
    let mut steps = good.clone();
    steps["steps"].as_array_mut().unwrap().pop();
    assert_eq!(sim(json!([steps])), "sim");
    assert_eq!(sim(json!([good.clone(), good])), "sim");
    // results() checks both lists the same way
    let e = exp.results(js(&json!([])), js(&json!([text]))).unwrap_err();
    assert_eq!(kind_field(&e).0, "json");
}

#[wasm_bindgen_test]
fn object_errors_name_the_field_path() {
    let mut s: Value =
        serde_json::from_str(riskstl::scenario::preset_json("paper").unwrap()).unwrap();
    s["agents"][1]["initial_state"] = json!("origin");
    let e = match Experiment::new(js(&s)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    };
    let (kind, field) = kind_field(&e);
    assert_eq!(kind, "json");
    assert_eq!(field.as_deref(), Some("agents[1].initial_state"), "{e:?}");
}

#[wasm_bindgen_test]
fn large_seeds_cross_as_strings_and_come_back() {
    let mut s: Value =
        serde_json::from_str(riskstl::scenario::preset_json("reach-avoid").unwrap()).unwrap();
    s["solver"]["node_limit"] = json!(5);
    s["seed"] = json!("18446744073709551615");
    let exp = Experiment::new(js(&s)).unwrap();
    let scenario = exp.scenario().unwrap();
    assert_eq!(
        get(&scenario, "seed").as_string().as_deref(),
        Some("18446744073709551615")
    );
    let run = exp.run_closed_loop("nominal".into(), num(0.0)).unwrap();
    let seed = get(&run, "seed")
        .as_string()
        .expect("a 64-bit run seed is a string");
    assert_eq!(seed, riskstl::sim::run_seed(u64::MAX, 0).to_string());
    // and a small seed stays a number
    s["seed"] = json!(7);
    let exp = Experiment::new(js(&s)).unwrap();
    assert_eq!(get(&exp.scenario().unwrap(), "seed").as_f64(), Some(7.0));
}

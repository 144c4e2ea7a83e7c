//! Scenarios and closed-loop runs through the wasm facade in Node: presets validate,
//! scenario errors name their field (and point into the formula or JSON text), random
//! scenario mutations never panic; the Monte Carlo batch equals the single runs (same
//! seed, same numbers), the progress callback counts runs and can cancel between runs,
//! and aggregation counts what the runs say.
#![cfg(all(target_arch = "wasm32", feature = "wasm"))]

use riskstl::wasm::{self, Experiment};
use serde_json::{json, Value};
use std::cell::Cell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen_test::*;

fn val(v: &JsValue) -> Value {
    let s = js_sys::JSON::stringify(v).unwrap().as_string().unwrap();
    serde_json::from_str(&s).unwrap()
}

/// A run without its timings and without the `reused` flag of a step: a batch solves the
/// first control step (identical in every run) once and marks it reused in the others,
/// a single run solves it itself; the numbers are the same.
fn without_timings(mut v: Value) -> Value {
    match &mut v {
        Value::Object(m) => {
            m.remove("solve_ms");
            m.remove("reused");
            for x in m.values_mut() {
                *x = without_timings(x.take());
            }
        }
        Value::Array(a) => {
            for x in a.iter_mut() {
                *x = without_timings(x.take());
            }
        }
        _ => {}
    }
    v
}

fn js(v: &Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

fn preset(name: &str) -> Result<JsValue, JsValue> {
    wasm::preset(name.into())
}

/// The `Experiment` methods with Rust arguments (the facade takes JS values).
trait Calls {
    fn closed_loop(&self, kind: &str, run: usize) -> Result<JsValue, JsValue>;
    fn monte_carlo(
        &self,
        kind: &str,
        start: usize,
        end: usize,
        progress: Option<js_sys::Function>,
    ) -> Result<JsValue, JsValue>;
    fn report(&self, kind: &str, runs: JsValue) -> Result<JsValue, JsValue>;
    fn margins(&self, t0: usize) -> Result<JsValue, JsValue>;
}

fn num(n: usize) -> JsValue {
    JsValue::from(n as f64)
}

impl Calls for Experiment {
    fn closed_loop(&self, kind: &str, run: usize) -> Result<JsValue, JsValue> {
        self.run_closed_loop(kind.into(), num(run))
    }
    fn monte_carlo(
        &self,
        kind: &str,
        start: usize,
        end: usize,
        progress: Option<js_sys::Function>,
    ) -> Result<JsValue, JsValue> {
        self.run_monte_carlo(kind.into(), num(start), num(end), progress)
    }
    fn report(&self, kind: &str, runs: JsValue) -> Result<JsValue, JsValue> {
        self.aggregate(kind.into(), runs)
    }
    fn margins(&self, t0: usize) -> Result<JsValue, JsValue> {
        self.tighten(num(t0))
    }
}

/// xorshift64*: a tiny deterministic generator for the fuzz test.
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

/// The reach-avoid preset with a node limit instead of a wall-time limit (so results
/// depend only on the seed, not on how fast the machine is) and a short formula horizon
/// kept as is.
fn reach_avoid() -> Experiment {
    let mut s = val(&preset("reach-avoid").unwrap());
    s["solver"]["time_limit"] = json!(1e9);
    s["solver"]["node_limit"] = json!(100);
    Experiment::new(js(&s)).unwrap()
}

#[wasm_bindgen_test]
fn batch_equals_single_runs_and_progress_counts() {
    let exp = reach_avoid();
    let calls = Rc::new(Cell::new(Vec::<u32>::new()));
    let c = calls.clone();
    let cb = Closure::<dyn FnMut(u32) -> bool>::new(move |done: u32| {
        let mut v = c.take();
        v.push(done);
        c.set(v);
        true
    });
    let f: &js_sys::Function = cb.as_ref().unchecked_ref();
    let batch = val(&exp.monte_carlo("tightened", 1, 3, Some(f.clone())).unwrap());
    assert_eq!(calls.take(), vec![1, 2]);
    let runs = batch.as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (k, r) in runs.iter().enumerate() {
        assert_eq!(r["run"], json!(1 + k));
        let single = val(&exp.closed_loop("tightened", 1 + k).unwrap());
        assert_eq!(without_timings(r.clone()), without_timings(single));
    }
    // Aggregation counts what the runs say.
    let report = val(&exp
        .report(
            "tightened",
            js_sys::JSON::parse(&batch.to_string()).unwrap(),
        )
        .unwrap());
    let satisfied = runs
        .iter()
        .filter(|r| r["satisfied"] == json!(true))
        .count();
    assert_eq!(report["runs"], json!(2));
    assert_eq!(report["satisfied"], json!(satisfied));
}

#[wasm_bindgen_test]
fn progress_returning_false_cancels_between_runs() {
    let exp = reach_avoid();
    let cb = Closure::<dyn FnMut(u32) -> bool>::new(|done: u32| done < 1);
    let f: &js_sys::Function = cb.as_ref().unchecked_ref();
    let e = val(&exp
        .monte_carlo("nominal", 0, 5, Some(f.clone()))
        .unwrap_err());
    assert_eq!(e["kind"], "cancelled");
    assert!(e["message"].as_str().unwrap().contains('1'), "{e}");
    // A callback that throws stops the batch and its exception is re-thrown.
    let cb = Closure::<dyn FnMut(u32) -> Result<bool, JsValue>>::new(|_: u32| {
        Err(JsValue::from_str("boom"))
    });
    let f: &js_sys::Function = cb.as_ref().unchecked_ref();
    let e = exp
        .monte_carlo("nominal", 0, 5, Some(f.clone()))
        .unwrap_err();
    assert_eq!(e.as_string().as_deref(), Some("boom"));
}

#[wasm_bindgen_test]
fn same_seed_same_numbers_and_common_random_numbers() {
    let a = val(&reach_avoid().closed_loop("nominal", 4).unwrap());
    let b = val(&reach_avoid().closed_loop("nominal", 4).unwrap());
    assert_eq!(without_timings(a.clone()), without_timings(b));
    let other = val(&reach_avoid().closed_loop("nominal", 5).unwrap());
    assert_ne!(a["seed"], other["seed"]);
    // Both controllers of run 4 see the same disturbance sequence (same seed).
    let t = val(&reach_avoid().closed_loop("tightened", 4).unwrap());
    assert_eq!(a["seed"], t["seed"]);
}

#[wasm_bindgen_test]
fn tightening_margins_are_positive_and_grow_until_saturation() {
    let exp = reach_avoid();
    let t = val(&exp.margins(0).unwrap());
    let margins = t["margins"].as_array().unwrap();
    assert!(!margins.is_empty());
    assert!(margins.iter().all(|m| m["margin"].as_f64().unwrap() >= 0.0));
    // Same predicate: the margin never shrinks with the prediction step (covariances grow).
    let first = margins[0]["predicate"].clone();
    let mut last = -1.0;
    for m in margins.iter().filter(|m| m["predicate"] == first) {
        let v = m["margin"].as_f64().unwrap();
        assert!(v >= last - 1e-12, "{v} < {last}");
        last = v;
    }
}

#[wasm_bindgen_test]
fn presets_validate_and_unknown_names_are_errors() {
    let names = wasm::preset_names();
    assert!(names.len() >= 3 && names.iter().any(|n| n == "paper"));
    for name in &names {
        let s = preset(name).unwrap();
        let summary = val(&wasm::validate_scenario(s).unwrap());
        assert!(summary["horizon"].as_u64().unwrap() > 0);
    }
    // The paper preset: 16 predicates alpha1..alpha16 and len(phi) = 3 s / 0.2 s = 15 steps.
    let paper = val(&wasm::validate_scenario(preset("paper").unwrap()).unwrap());
    assert_eq!(paper["horizon"], json!(15));
    assert_eq!(paper["predicates"].as_array().unwrap().len(), 16);
    assert_eq!(paper["variables"].as_array().unwrap().len(), 8);
    assert_eq!(val(&preset("nope").unwrap_err())["kind"], "input");
}

#[wasm_bindgen_test]
fn scenario_errors_name_the_field_and_point_into_the_text() {
    let mut s = val(&preset("paper").unwrap());
    s["agents"][1]["initial_state"] = json!([1.0]);
    let e = val(&wasm::validate_scenario(js(&s)).unwrap_err());
    assert_eq!(e["kind"], "scenario");
    assert!(e["field"].as_str().unwrap().starts_with("agents[1]"), "{e}");

    // A formula error carries the span inside the formula text.
    let mut s = val(&preset("paper").unwrap());
    s["formula"] = json!("G[0,3] x1 >= 0 & @");
    let e = val(&wasm::validate_scenario(js(&s)).unwrap_err());
    assert_eq!(e["field"], "formula");
    assert_eq!(e["span"]["start"], json!(17));

    // Unknown variable (not a state of the agents).
    s["formula"] = json!("G[0,3] z >= 0");
    let e = val(&wasm::validate_scenario(js(&s)).unwrap_err());
    assert_eq!(e["field"], "formula");
    assert_eq!(e["span"]["start"], json!(7));

    // Unknown field in JSON text: the error points at its line.
    let text = "{\n  \"name\": \"x\",\n  \"bogus\": 1\n}";
    let e = val(&wasm::validate_scenario(JsValue::from_str(text)).unwrap_err());
    assert_eq!(e["kind"], "json");
    assert_eq!(e["span"]["line"], json!(3));
    // Not JSON at all.
    let e = val(&wasm::validate_scenario(JsValue::from_str("{ nope")).unwrap_err());
    assert_eq!(e["kind"], "json");
}

/// Random mutations of the paper preset: each gives a summary or an error, never a panic.
#[wasm_bindgen_test]
fn random_scenario_mutations_never_panic() {
    let base = val(&preset("paper").unwrap());
    let junk = [
        json!(null),
        json!(-1),
        json!(0),
        json!(1e308),
        json!(-1e308),
        json!(0.5),
        json!(2.5),
        json!("x"),
        json!([]),
        json!({}),
        json!([1.0]),
        json!([[1.0, 2.0]]),
        json!(true),
        json!(4294967296u64),
        json!([null, null]),
    ];
    let mut rng = Rng(12345);
    for _ in 0..400 {
        let mut s = base.clone();
        for _ in 0..1 + rng.below(3) {
            mutate(&mut s, &mut rng, &junk);
        }
        let _ = wasm::validate_scenario(js(&s));
    }
}

fn mutate(v: &mut Value, rng: &mut Rng, junk: &[Value]) {
    // Walk down a random path (at most 6 levels), then replace the value there.
    mutate_at(v, rng, junk, 6);
}

fn mutate_at(v: &mut Value, rng: &mut Rng, junk: &[Value], depth: usize) {
    let descend = depth > 0 && rng.below(4) != 0;
    match v {
        Value::Object(m) if descend && !m.is_empty() => {
            let k = m.keys().nth(rng.below(m.len())).cloned().unwrap();
            mutate_at(m.get_mut(&k).unwrap(), rng, junk, depth - 1);
        }
        Value::Array(a) if descend && !a.is_empty() => {
            let i = rng.below(a.len());
            mutate_at(&mut a[i], rng, junk, depth - 1);
        }
        _ => *v = junk[rng.below(junk.len())].clone(),
    }
}

#[wasm_bindgen_test]
fn experiment_rejects_bad_kinds_and_ranges() {
    let exp = Experiment::new(preset("reach-avoid").unwrap()).unwrap();
    assert_eq!(
        val(&exp.closed_loop("neither", 0).unwrap_err())["kind"],
        "input"
    );
    assert_eq!(
        val(&exp.monte_carlo("nominal", 3, 1, None).unwrap_err())["kind"],
        "input"
    );
    assert_eq!(
        val(&exp
            .report("nominal", js(&json!([{ "run": 0 }])))
            .unwrap_err())["kind"],
        "json"
    );
    assert_eq!(
        val(&exp.results(js(&json!(7)), JsValue::NULL).unwrap_err())["kind"],
        "json"
    );
    // Empty inputs are fine: zero runs.
    let r = val(&exp.results(JsValue::NULL, js(&json!([]))).unwrap());
    assert_eq!(r["nominal"]["runs"], json!(0));
}

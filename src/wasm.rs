//! WebAssembly facade (feature `wasm`): conversion only, no logic.
//!
//! The browser playground (`web/`) and any web developer importing the `riskstl` npm
//! package (`scripts/build-web` builds `web/pkg/`) call these functions. Every function
//! takes plain JS values (objects or JSON text), checks every argument, calls the core,
//! and returns the core's serde values as plain JS objects with the layout of the CLI's
//! JSON files (`results.json`). Errors are thrown as plain objects
//! `{ kind, message, span?: { start, end, line, column }, field? }` (see
//! [`convert::FacadeError`]); no input makes a function panic or trap.
//!
//! ## How values cross (serde-wasm-bindgen, and where JSON text stays)
//!
//! Results go out through serde-wasm-bindgen ([`convert::to_js`]); runs handed back by
//! the page come in the same way ([`convert::from_js_value`]). JSON text would lose
//! `±Infinity` (a robustness of `x >= 0 | true` is `Infinity`; JSON writes `null`, and a
//! run whose robustness is `null` could not be read back).
//!
//! Input a user writes (a scenario, parse options, a trace) is read as JSON text
//! ([`convert::from_js`]; an object is passed through `JSON.stringify`): serde-wasm-bindgen
//! looks up only the fields a struct declares, so `deny_unknown_fields` never fires and a
//! misspelt `"runz": 5` would be ignored; JSON text also gives errors a line and column
//! in the editor's text.
//!
//! Measured in Node (wasm-bindgen-test, release build, 200 runs of the paper preset,
//! 2.0 MB as JSON): out, serde-wasm-bindgen 101.8 ms vs serde_json + `JSON.parse`
//! 45.6 ms; back in, 74.0 ms vs `JSON.stringify` + serde_json 84.4 ms; a scenario in,
//! JSON 0.17 ms vs 0.35 ms. JSON would be faster for results by about 0.3 ms per run,
//! under 1% of simulating that run; the exact `±Infinity` are worth more.
//!
//! The exported surface:
//! - [`parse`]: STL text → variables, definitions, predicates, `len(φ)`, NNF.
//! - [`robustness`]: boolean and robustness semantics on a trace.
//! - [`preset_names`], [`preset`], [`validate_scenario`]: scenarios and the presets.
//! - [`Experiment`]: a validated scenario; tightening margins (Lemma 1), one closed-loop
//!   run, a batch of Monte Carlo runs with a progress callback and cancellation between
//!   runs, aggregation into the results JSON, and the SVG figure (main thread only:
//!   plotters measures text through the DOM).

pub mod convert;
pub mod experiment;
pub mod figures;
pub mod spec;
mod typings;

use wasm_bindgen::prelude::*;

pub use experiment::{preset, preset_names, validate_scenario, Experiment};
pub use spec::{parse, robustness};

/// Installs the panic hook (a panic, which would be a bug, is reported on the console).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

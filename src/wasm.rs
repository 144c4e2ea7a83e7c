//! WebAssembly facade (feature `wasm`): conversion only, no logic.
//!
//! The browser playground (`web/`) and any web developer importing the `riskstl` npm
//! package (`scripts/build-web` builds `web/pkg/`) call these functions. Every function
//! takes plain JS values (objects or JSON text), calls the core, and returns the core's
//! serde values converted through JSON, so results have exactly the layout of the CLI's
//! JSON files (`results.json`). Errors are thrown as plain objects
//! `{ kind, message, span?: { start, end, line, column }, field? }` (see
//! [`convert::FacadeError`]); no input makes a function panic.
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

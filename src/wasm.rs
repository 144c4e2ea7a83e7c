//! WebAssembly facade (feature `wasm`): conversion only, no logic.

use wasm_bindgen::prelude::*;

/// Installs the panic hook (panics are reported on the console).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

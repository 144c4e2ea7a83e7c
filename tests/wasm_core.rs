//! Core logic under wasm32, run in Node by wasm-bindgen-test-runner (scripts/test-web).
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::*;

#[wasm_bindgen_test]
fn smoke() {
    assert_eq!(riskstl::wasm::version(), env!("CARGO_PKG_VERSION"));
}

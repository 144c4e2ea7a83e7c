# shellcheck shell=bash
# Sourced by scripts/build-web and scripts/test-web: chooses how to build for
# wasm32-unknown-unknown (see ../shared/TOOLCHAIN.md) and exports the variables for it.
#   rustup route : rustup's toolchain has the wasm32 std installed -> plain cargo.
#   Debian route : /usr/bin/cargo + rustc-web (1.96) with -Zbuild-std from rust-web-src.
# After sourcing: WASM_CARGO (the cargo to run), WASM_BUILD_STD (extra cargo flags, maybe
# empty), WASM_TARGET_DIR, WASM_ROUTE ("rustup" or "debian"), and PATH includes ~/.cargo/bin
# (wasm-bindgen, wasm-bindgen-test-runner). WASM_ROUTE=debian forces the Debian route.

WASM_TARGET=wasm32-unknown-unknown
export WASM_TARGET
export PATH="$HOME/.cargo/bin:$PATH"
WASM_TARGET_DIR="${WASM_TARGET_DIR:-$(pwd)/target/wasm}"
export WASM_TARGET_DIR

wasm_rustup_has_target() {
  command -v rustc >/dev/null 2>&1 || return 1
  local sysroot
  sysroot="$(rustc --print sysroot 2>/dev/null)" || return 1
  [ -d "$sysroot/lib/rustlib/$WASM_TARGET/lib" ]
}

if [ "${WASM_ROUTE:-}" != debian ] && wasm_rustup_has_target; then
  WASM_ROUTE=rustup
  WASM_CARGO=cargo
  WASM_BUILD_STD=""
else
  WASM_ROUTE=debian
  WASM_CARGO=/usr/bin/cargo
  WASM_BUILD_STD="-Zbuild-std=std,panic_abort"
  export RUSTC=/usr/bin/rustc
  export RUSTC_BOOTSTRAP=1
  export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_LINKER=wasm-ld
  # Separate target dir: the Debian rustc must not invalidate the rustup build.
  WASM_TARGET_DIR="${WASM_TARGET_DIR%/}-debian"
fi
export WASM_ROUTE WASM_CARGO WASM_BUILD_STD

//! WebAssembly facade (SKELETON).

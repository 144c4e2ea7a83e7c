//! Free MPS read/write (SKELETON).

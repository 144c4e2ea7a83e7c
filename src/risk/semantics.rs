//! Definition 1 (SKELETON).

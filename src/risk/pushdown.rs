//! Theorem 1 push-down (SKELETON).

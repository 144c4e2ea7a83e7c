//! (SKELETON) to be implemented.

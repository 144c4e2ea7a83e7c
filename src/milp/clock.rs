//! A wall clock that works natively (`std::time::Instant`) and on wasm32
//! (`web_time::Instant`, backed by `performance.now()`).
//!
//! Only the branch and bound's time limit and its reported `time_ms` use it; no other
//! decision depends on time, so solves stay deterministic.

#[cfg(not(target_arch = "wasm32"))]
use std::time::Instant;
#[cfg(target_arch = "wasm32")]
use web_time::Instant;

/// A started stopwatch.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    start: Instant,
}

impl Clock {
    /// Start now.
    pub fn start() -> Self {
        Clock {
            start: Instant::now(),
        }
    }

    /// Seconds since the start.
    pub fn seconds(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Milliseconds since the start.
    pub fn millis(&self) -> f64 {
        self.seconds() * 1000.0
    }
}

/// A wall-clock limit: `seconds` after the start of `clock`.
#[derive(Clone, Copy, Debug)]
pub struct Deadline {
    clock: Clock,
    seconds: f64,
}

impl Deadline {
    /// `seconds` after `clock` started (infinite: never).
    pub fn new(clock: Clock, seconds: f64) -> Self {
        Deadline { clock, seconds }
    }

    /// Whether the limit has passed.
    pub fn expired(&self) -> bool {
        self.clock.seconds() >= self.seconds
    }

    /// Seconds left (0 once expired).
    pub fn remaining(&self) -> f64 {
        (self.seconds - self.clock.seconds()).max(0.0)
    }
}

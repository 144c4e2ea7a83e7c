//! Robustness throughput of the linear-time evaluator (issue 2 benchmark).
//!
//! Formulas: `G[0,100](F[0,10] x >= 0 | y <= 1)` and the until formula
//! `x >= -1 U[0,50] y >= 1.2`, on traces of 1e4, 1e5 and 1e6 samples. The traces are
//! AR(1) signals `v_t = 0.95 v_{t-1} + 0.3 u_t` with `u_t` uniform in `[-2, 2)` from
//! splitmix64 (seed 1 for x, 2 for y), so `scripts/bench-rtamt.py` regenerates the same
//! floats bit for bit. Prints one line per case:
//! `riskstl formula=<k> n=<n> seconds=<best of reps> ns_per_sample=<..> rho0=<robustness
//! at t = 0>` (the time is for the whole robustness signal, as RTAMT's offline monitor
//! computes it).
//!
//! Run: `cargo bench --bench robustness` (release mode; a few seconds).

use riskstl::stl::{parse, robustness_signal, ParseOptions, Trace};
use std::time::Instant;

/// The benchmark formulas, in the riskstl syntax (the RTAMT script has the same list).
const FORMULAS: [&str; 2] = [
    "G[0,100] (F[0,10] x >= 0 | y <= 1)",
    "x >= -1 U[0,50] y >= 1.2",
];

/// splitmix64 stream.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [-2, 2).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / 9_007_199_254_740_992.0 * 4.0 - 2.0
    }
}

/// `v_t = 0.95 v_{t-1} + 0.3 u_t`, `v_{-1} = 0`.
fn ar1(seed: u64, n: usize) -> Vec<f64> {
    let mut rng = SplitMix(seed);
    let mut v = 0.0;
    (0..n)
        .map(|_| {
            v = 0.95 * v + 0.3 * rng.uniform();
            v
        })
        .collect()
}

fn trace(n: usize) -> Trace {
    let (x, y) = (ar1(1, n), ar1(2, n));
    let data = x.iter().zip(&y).flat_map(|(a, b)| [*a, *b]).collect();
    Trace::new(vec!["x".into(), "y".into()], data).expect("finite samples")
}

fn main() {
    let opts = ParseOptions {
        variables: Some(vec!["x".into(), "y".into()]),
        ..ParseOptions::default()
    };
    // `cargo bench` passes --bench; under `cargo test --all-targets` run a quick smoke test.
    let full = std::env::args().any(|a| a == "--bench");
    let sizes: &[usize] = if full {
        &[10_000, 100_000, 1_000_000]
    } else {
        &[10_000]
    };
    for &n in sizes {
        let tr = trace(n);
        for (k, src) in FORMULAS.iter().enumerate() {
            let f = parse(src, &opts).expect("benchmark formula parses").formula;
            let reps = match (full, n) {
                (false, _) => 1,
                (true, 1_000_000) => 5,
                _ => 20,
            };
            let mut best = f64::INFINITY;
            let mut rho0 = f64::NAN;
            for _ in 0..reps {
                let start = Instant::now();
                let sig = robustness_signal(&f, &tr).expect("trace long enough");
                best = best.min(start.elapsed().as_secs_f64());
                rho0 = sig[0];
            }
            let ns = best * 1e9 / n as f64;
            println!(
                "riskstl formula={k} n={n} seconds={best:.6e} ns_per_sample={ns:.1} rho0={rho0:?}"
            );
        }
    }
}

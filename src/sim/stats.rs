//! Statistics of Monte Carlo counts and timings.
//!
//! Wilson score interval for a binomial proportion `p̂ = k/n` at confidence 95%
//! (z = Φ⁻¹(0.975) = 1.959963984540054):
//! `(p̂ + z²/2n ± z √(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)`.
//! Quantiles: the median is the middle value (the mean of the two middle values for an
//! even count); p95 is the nearest-rank 95th percentile, the `⌈0.95 n⌉`-th smallest value.

use serde::{Deserialize, Serialize};

/// `Φ⁻¹(0.975)`.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The 95% Wilson score interval `[lower, upper]` of `successes` out of `trials`
/// (`[0, 1]` when `trials` is 0).
///
/// ```
/// let [lo, hi] = riskstl::sim::wilson(0, 10);
/// assert_eq!(lo, 0.0);
/// assert!((hi - 0.2775).abs() < 1e-4);
/// ```
pub fn wilson(successes: usize, trials: usize) -> [f64; 2] {
    if trials == 0 {
        return [0.0, 1.0];
    }
    let n = trials as f64;
    let p = successes.min(trials) as f64 / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // at k = 0 (k = n) the lower (upper) end is exactly 0 (1); avoid rounding residue
    let lo = if successes == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if successes >= trials {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [lo, hi]
}

/// Median, 95th percentile (nearest rank), maximum and mean of a sample.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// Median (0 for an empty sample).
    pub median: f64,
    /// Nearest-rank 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
    /// Arithmetic mean.
    pub mean: f64,
}

impl Summary {
    /// Summarise `values` (non-finite values are ignored).
    ///
    /// ```
    /// let s = riskstl::sim::Summary::of(&[4.0, 1.0, 3.0, 2.0]);
    /// assert_eq!((s.median, s.p95, s.max, s.mean), (2.5, 4.0, 4.0, 2.5));
    /// ```
    pub fn of(values: &[f64]) -> Summary {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            return Summary::default();
        }
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        };
        // nearest rank: ceil(0.95 n) computed in integers
        let rank = (95 * n).div_ceil(100).max(1);
        Summary {
            count: n,
            median,
            p95: v[rank - 1],
            max: v[n - 1],
            mean: v.iter().sum::<f64>() / n as f64,
        }
    }
}

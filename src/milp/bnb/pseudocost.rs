//! Pseudo-costs: the average objective gain per unit of rounding, per integer variable
//! and direction, learned from the children solved so far.
//!
//! A candidate with fractional part `f` is scored by the product rule
//! `max(f * pc_down, eps) * max((1 - f) * pc_up, eps)`; an unknown pseudo-cost is the
//! average of the known ones (1 when none is known), which makes the rule most-fractional
//! at the start of the search.

/// Pseudo-cost statistics, indexed by integer-variable position.
#[derive(Clone, Debug)]
pub struct PseudoCosts {
    down_sum: Vec<f64>,
    down_n: Vec<u32>,
    up_sum: Vec<f64>,
    up_n: Vec<u32>,
}

impl PseudoCosts {
    /// No observations for `n` integer variables.
    pub fn new(n: usize) -> Self {
        PseudoCosts {
            down_sum: vec![0.0; n],
            down_n: vec![0; n],
            up_sum: vec![0.0; n],
            up_n: vec![0; n],
        }
    }

    /// Record that rounding position `i` `up` (or down) by `dist` raised the bound by
    /// `gain`.
    pub fn record(&mut self, i: usize, up: bool, dist: f64, gain: f64) {
        if !(dist > 1e-9 && gain.is_finite()) {
            return;
        }
        let per_unit = gain.max(0.0) / dist;
        if up {
            self.up_sum[i] += per_unit;
            self.up_n[i] += 1;
        } else {
            self.down_sum[i] += per_unit;
            self.down_n[i] += 1;
        }
    }

    /// Observations of position `i` (the smaller of the two directions).
    pub fn reliability(&self, i: usize) -> u32 {
        self.down_n[i].min(self.up_n[i])
    }

    fn averages(&self) -> (f64, f64) {
        let avg = |s: &[f64], n: &[u32]| {
            let (ts, tn) = s
                .iter()
                .zip(n)
                .filter(|(_, &k)| k > 0)
                .fold((0.0, 0u32), |(a, b), (&x, &k)| (a + x, b + k));
            if tn > 0 {
                ts / f64::from(tn)
            } else {
                1.0
            }
        };
        (
            avg(&self.down_sum, &self.down_n),
            avg(&self.up_sum, &self.up_n),
        )
    }

    /// Estimated (down, up) gains of position `i` at fractional part `f`.
    pub fn estimate(&self, i: usize, f: f64) -> (f64, f64) {
        let (ad, au) = self.averages();
        self.estimate_with(i, f, ad, au)
    }

    fn estimate_with(&self, i: usize, f: f64, ad: f64, au: f64) -> (f64, f64) {
        let d = if self.down_n[i] > 0 {
            self.down_sum[i] / f64::from(self.down_n[i])
        } else {
            ad
        };
        let u = if self.up_n[i] > 0 {
            self.up_sum[i] / f64::from(self.up_n[i])
        } else {
            au
        };
        (f * d, (1.0 - f) * u)
    }
}

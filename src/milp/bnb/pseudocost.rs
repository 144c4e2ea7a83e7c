//! Pseudo-costs: the average objective gain per unit of rounding, per integer variable
//! and direction, learned from the children solved so far.
//!
//! A candidate with fractional part `f` is scored by the product rule
//! `max(f * pc_down, eps) * max((1 - f) * pc_up, eps)`; an unknown pseudo-cost is the
//! average of the known ones (1 when none is known), which makes the rule most-fractional
//! at the start of the search.
//!
//! [`Inferences`] keeps, in the same way, the average number of integer bounds that
//! propagation tightened after each branching (the inference history of SCIP's
//! inference branching, Achterberg 2007, section 5.3): on a problem without objective
//! every gain is zero, and the branching ranks by inferences instead.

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

/// Inference statistics, indexed by integer-variable position: integer bounds that
/// propagation tightened after branching down or up on the variable.
#[derive(Clone, Debug)]
pub struct Inferences {
    sum: Vec<[f64; 2]>,
    n: Vec<[u32; 2]>,
    /// Sums over all positions, per direction.
    total: [f64; 2],
    total_n: [u32; 2],
}

impl Inferences {
    /// No observations for `n` integer variables.
    pub fn new(n: usize) -> Self {
        Inferences {
            sum: vec![[0.0; 2]; n],
            n: vec![[0; 2]; n],
            total: [0.0; 2],
            total_n: [0; 2],
        }
    }

    /// Record that branching position `i` `up` (or down) tightened `count` bounds.
    pub fn record(&mut self, i: usize, up: bool, count: usize) {
        let d = usize::from(up);
        self.sum[i][d] += count as f64;
        self.n[i][d] += 1;
        self.total[d] += count as f64;
        self.total_n[d] += 1;
    }

    /// Average (down, up) inferences of position `i`; a direction never observed takes
    /// the average over all positions of that direction (1 when none is known).
    pub fn estimate(&self, i: usize) -> (f64, f64) {
        let side = |d: usize| {
            if self.n[i][d] > 0 {
                return self.sum[i][d] / f64::from(self.n[i][d]);
            }
            if self.total_n[d] > 0 {
                self.total[d] / f64::from(self.total_n[d])
            } else {
                1.0
            }
        };
        (side(0), side(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inference_averages_per_direction_with_the_mean_for_the_unseen() {
        let mut inf = Inferences::new(3);
        // Nothing seen: 1 each way.
        assert_eq!(inf.estimate(0), (1.0, 1.0));
        inf.record(0, false, 4);
        inf.record(0, false, 2);
        inf.record(1, true, 9);
        inf.record(2, true, 0);
        // Position 0: down (4 + 2) / 2 = 3; up unseen there, the mean over all up
        // observations (9 + 0) / 2 = 4.5.
        assert_eq!(inf.estimate(0), (3.0, 4.5));
        // Position 1: down unseen, the mean of all downs 3; up 9.
        assert_eq!(inf.estimate(1), (3.0, 9.0));
        // Position 2: a zero count is an observation, not "unseen".
        assert_eq!(inf.estimate(2), (3.0, 0.0));
    }
}

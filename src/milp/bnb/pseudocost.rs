//! Pseudo-costs: the average objective gain per unit of rounding, per integer variable
//! and direction, learned from the children solved so far.
//!
//! A candidate with fractional part `f` is scored by the product rule
//! `max(f * pc_down, eps) * max((1 - f) * pc_up, eps)`; an unknown pseudo-cost is the
//! average of the known ones (1 when none is known), which makes the rule most-fractional
//! at the start of the search.
//!
//! A [`BranchingMemory`] carries the learned per-unit gains from one solve to the next
//! of a sequence of similar problems (the steps of a receding-horizon loop): a variable
//! the new solve has not observed yet is scored by the gain remembered for the variable
//! of the same key (module docs of `bnb.rs`) instead of the average. A remembered gain
//! is not an observation: the variable counts as unreliable until it has `reliability`
//! observations of its own, and `strong.rs` strong-branches only the best ranked of such
//! candidates per node.
//!
//! [`Inferences`] keeps, in the same way, the average number of integer bounds that
//! propagation tightened after each branching (the inference history of SCIP's
//! inference branching, Achterberg 2007, section 5.3): on a problem without objective
//! every gain is zero, and the branching ranks by inferences instead.

use super::memory::BranchingMemory;

/// Pseudo-cost statistics, indexed by integer-variable position.
#[derive(Clone, Debug)]
pub struct PseudoCosts {
    /// Remembered per-unit (down, up) gains (NaN: none), used where a direction has no
    /// observation yet.
    prior: Vec<[f64; 2]>,
    down_sum: Vec<f64>,
    down_n: Vec<u32>,
    up_sum: Vec<f64>,
    up_n: Vec<u32>,
}

impl PseudoCosts {
    /// No observations for `n` integer variables.
    pub fn new(n: usize) -> Self {
        PseudoCosts {
            prior: vec![[f64::NAN; 2]; n],
            down_sum: vec![0.0; n],
            down_n: vec![0; n],
            up_sum: vec![0.0; n],
            up_n: vec![0; n],
        }
    }

    /// Take the remembered gains of the variables whose key is in `memory`.
    pub(super) fn recall(&mut self, memory: &BranchingMemory, keys: &[String]) {
        for (k, key) in keys.iter().enumerate() {
            if let (Some(g), Some(p)) = (memory.get(key), self.prior.get_mut(k)) {
                *p = g;
            }
        }
    }

    /// Replace `memory` by this solve's per-unit gains: a direction's own average, else
    /// the gain it was given, for every variable with either (the variables of earlier
    /// problems that this one no longer has are dropped, so the memory is never larger
    /// than one problem; a solve that ends before the search, in presolve, leaves the
    /// memory as it was).
    pub(super) fn remember(&self, memory: &mut BranchingMemory, keys: &[String]) {
        memory.gains.clear();
        for (k, key) in keys.iter().enumerate() {
            let g = self.known(k);
            if g.iter().any(|v| v.is_finite()) {
                memory.gains.insert(key.clone(), g);
            }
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

    /// Whether position `i` has remembered gains in both directions.
    pub fn remembered(&self, i: usize) -> bool {
        self.prior[i].iter().all(|g| g.is_finite())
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

    /// [`PseudoCosts::estimate`] of each `(position, fractional part)`, with the
    /// averages over all positions computed once (they cost a pass over every position:
    /// 3.3% of the instructions of narrow-passage-t20-l1 when computed per candidate).
    pub fn estimates(&self, candidates: &[(usize, f64)]) -> Vec<(f64, f64)> {
        let (ad, au) = self.averages();
        candidates
            .iter()
            .map(|&(i, f)| self.estimate_with(i, f, ad, au))
            .collect()
    }

    fn estimate_with(&self, i: usize, f: f64, ad: f64, au: f64) -> (f64, f64) {
        let or_avg = |g: f64, avg: f64| if g.is_finite() { g } else { avg };
        let [d, u] = self.known(i);
        (f * or_avg(d, ad), (1.0 - f) * or_avg(u, au))
    }

    /// Per-unit (down, up) gains of position `i`: each direction's own average, else
    /// its remembered gain, else NaN.
    fn known(&self, i: usize) -> [f64; 2] {
        let side = |sum: &[f64], n: &[u32], d: usize| {
            if n[i] > 0 {
                sum[i] / f64::from(n[i])
            } else {
                self.prior[i][d]
            }
        };
        [
            side(&self.down_sum, &self.down_n, 0),
            side(&self.up_sum, &self.up_n, 1),
        ]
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
    fn memory_ranks_the_unobserved_and_keeps_the_own_averages() {
        let keys: Vec<String> = ["a", "b", "c"].iter().map(|k| k.to_string()).collect();
        let mut first = PseudoCosts::new(3);
        // a: down gains 2 and 4 per unit (over distances 0.5 and 1: 1/0.5, 4/1), up none.
        first.record(0, false, 0.5, 1.0);
        first.record(0, false, 1.0, 4.0);
        // b: up 6 per unit.
        first.record(1, true, 0.5, 3.0);
        let mut memory = BranchingMemory::new();
        memory.gains.insert("stale".into(), [1.0, 1.0]);
        first.remember(&mut memory, &keys);
        // c had nothing and the stale key is gone.
        assert_eq!(memory.len(), 2);
        assert_eq!(memory.get("a").map(|g| g[0]), Some(3.0));
        assert!(memory.get("a").is_some_and(|g| g[1].is_nan()));
        assert_eq!(memory.get("b").map(|g| g[1]), Some(6.0));
        assert_eq!(memory.get("stale"), None);

        // The next solve: a is ranked by its remembered down gain 3 (f = 0.5: 1.5), its
        // unseen up side and c by the averages of this solve's own observations.
        let mut next = PseudoCosts::new(3);
        next.recall(&memory, &keys);
        next.record(2, true, 1.0, 10.0);
        next.record(2, false, 1.0, 8.0);
        assert_eq!(next.estimate(0, 0.5), (1.5, 5.0));
        // b: down unseen -> average down 8; up remembered 6 -> (0.25 * 8, 0.75 * 6).
        assert_eq!(next.estimate(1, 0.25), (2.0, 4.5));
        // A remembered gain is not an observation.
        assert_eq!(next.reliability(0), 0);
        // Own observations win over the memory, and pass it on where there are none.
        next.record(0, false, 1.0, 1.0);
        assert_eq!(next.estimate(0, 0.5), (0.5, 5.0));
        next.remember(&mut memory, &keys);
        assert_eq!(memory.get("a").map(|g| g[0]), Some(1.0));
        assert_eq!(memory.get("b").map(|g| g[1]), Some(6.0));
        assert_eq!(memory.get("c"), Some([8.0, 10.0]));
    }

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

//! Wilson intervals and sample summaries against values worked out by hand.
use riskstl::sim::{wilson, Summary, Z95};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn wilson_zero_successes_has_closed_form_upper_end() {
    // k = 0: centre = half, upper = z²/(n + z²)
    for n in [1usize, 10, 100] {
        let z2 = Z95 * Z95;
        let [lo, hi] = wilson(0, n);
        assert_eq!(lo, 0.0);
        assert!(close(hi, z2 / (n as f64 + z2)), "n = {n}: {hi}");
    }
    // the textbook value for 0/10
    assert!((wilson(0, 10)[1] - 0.2775).abs() < 5e-5);
}

#[test]
fn wilson_all_successes_has_closed_form_lower_end() {
    let z2 = Z95 * Z95;
    for n in [1usize, 7, 100] {
        let [lo, hi] = wilson(n, n);
        assert!(close(lo, n as f64 / (n as f64 + z2)), "n = {n}: {lo}");
        assert_eq!(hi, 1.0);
    }
}

#[test]
fn wilson_half_is_symmetric_with_hand_computed_width() {
    // p = 1/2, n = 100: half width = z sqrt(1/400 + z²/40000) / (1 + z²/100)
    let z2 = Z95 * Z95;
    let half = Z95 * (0.0025 + z2 / 40_000.0).sqrt() / (1.0 + z2 / 100.0);
    let [lo, hi] = wilson(50, 100);
    assert!(close(lo, 0.5 - half) && close(hi, 0.5 + half));
    assert!((lo - 0.4038).abs() < 1e-4);
}

#[test]
fn wilson_mirrors_under_complement() {
    for (k, n) in [(16usize, 100usize), (3, 20), (84, 100)] {
        let [lo, hi] = wilson(k, n);
        let [lo2, hi2] = wilson(n - k, n);
        assert!(close(lo, 1.0 - hi2) && close(hi, 1.0 - lo2));
        let p = k as f64 / n as f64;
        assert!(lo < p && p < hi);
    }
}

#[test]
fn wilson_of_no_trials_is_uninformative() {
    assert_eq!(wilson(0, 0), [0.0, 1.0]);
}

#[test]
fn summary_by_hand() {
    let s = Summary::of(&[5.0, 1.0, 3.0]);
    assert_eq!(
        (s.count, s.median, s.p95, s.max, s.mean),
        (3, 3.0, 5.0, 5.0, 3.0)
    );
    // 1..=20: median (10 + 11)/2, nearest-rank p95 = ceil(19) = 19th value = 19
    let v: Vec<f64> = (1..=20).map(f64::from).collect();
    let s = Summary::of(&v);
    assert_eq!((s.median, s.p95, s.max, s.mean), (10.5, 19.0, 20.0, 10.5));
    // 1..=100: p95 is the 95th value
    let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
    assert_eq!(Summary::of(&v).p95, 95.0);
    // non-finite values are ignored, empty gives zeros
    let s = Summary::of(&[f64::NAN, 2.0, f64::INFINITY]);
    assert_eq!((s.count, s.median), (1, 2.0));
    assert_eq!(Summary::of(&[]), Summary::default());
}

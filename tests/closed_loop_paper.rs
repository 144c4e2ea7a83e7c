//! The paper preset, `--runs 100 --seed 1` (issue 11): no agent of either controller
//! leaves the ±5 m position box (a velocity jump out of the box is recovered by braking,
//! not coasted on a stale plan), and the counts keep the paper's pattern.

use riskstl::scenario::preset;
use riskstl::sim::run_experiment;

#[test]
#[ignore = "long: 2 × 100 closed-loop runs (about a minute in the test profile)"]
fn paper_preset_100_runs_seed_1_stays_in_the_box_with_the_papers_pattern() {
    let mut s = preset("paper").expect("preset");
    s.seed = 1;
    let prepared = s.prepare().expect("prepares");
    let p = &prepared.problem;
    let r = run_experiment(p, 100, &mut |_| true).expect("runs");
    // The position box of every agent, as given in the preset: [-5, 5] m.
    for pos in &prepared.positions {
        for &i in pos {
            assert_eq!(p.system.state_bounds()[i], (-5.0, 5.0));
        }
    }
    for run in r.nominal_runs.iter().chain(&r.tightened_runs) {
        for (k, x) in run.fine_states.iter().enumerate() {
            for pos in &prepared.positions {
                for &i in pos {
                    assert!(
                        x[i].abs() <= 5.0,
                        "{} run {} model step {k}: {} = {}",
                        run.controller.as_str(),
                        run.run,
                        p.system.variables()[i],
                        x[i]
                    );
                }
            }
        }
    }
    assert_eq!((r.nominal.runs, r.tightened.runs), (100, 100));
    assert!(r.nominal.satisfied <= 60, "nominal {}", r.nominal.satisfied);
    assert!(
        r.tightened.satisfied >= 95,
        "tightened {}",
        r.tightened.satisfied
    );
    for name in ["avoid1", "avoid2"] {
        let v = &r.tightened.violation_rate[name];
        assert_eq!(v.delta, 0.1);
        assert!(v.rate <= v.delta, "{name}: worst per-step rate {}", v.rate);
    }
}

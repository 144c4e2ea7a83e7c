//! Our branch and bound against a second solver's optimum (HiGHS 1.16, recorded in
//! tests/fixtures/mps/README.md) on the synthetic STL-like avoid/reach MILP.

mod milp_support;

use milp_support::synthetic::avoid_reach;
use riskstl::milp::mps::{read_mps, write_mps};
use riskstl::milp::{BnbSettings, BranchAndBound, MilpSolver, SolveStatus};

const FIXTURE: &str = "tests/fixtures/mps/avoid_reach_1x16.mps";
/// HiGHS 1.16.0, mip_rel_gap = 0.
const HIGHS_OPTIMUM: f64 = 21.416_666_666_666_67;

#[test]
fn generator_writes_the_fixture() {
    let text = std::fs::read_to_string(FIXTURE).unwrap();
    assert_eq!(write_mps(&avoid_reach(1, 16)), text);
}

#[test]
fn avoid_reach_matches_highs() {
    let p = read_mps(&std::fs::read_to_string(FIXTURE).unwrap()).unwrap();
    let s = BranchAndBound::new(BnbSettings {
        rel_gap: 1e-7,
        ..BnbSettings::default()
    })
    .solve(&p, None)
    .unwrap();
    assert_eq!(s.status, SolveStatus::Optimal);
    let z = s.objective.unwrap();
    assert!(
        (z - HIGHS_OPTIMUM).abs() <= 1e-5,
        "ours {z}, HiGHS {HIGHS_OPTIMUM}"
    );
    assert!(p.max_violation(s.x.as_ref().unwrap()) <= 1e-5);
    assert!(s.best_bound <= z && s.best_bound >= HIGHS_OPTIMUM - 1e-4);
}

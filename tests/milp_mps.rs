//! MPS reading (hand-written file), writing and round trips, and error lines.

mod milp_support;

use milp_support::synthetic::avoid_reach;
use riskstl::milp::mps::{read_mps, write_mps};
use riskstl::milp::{
    BranchAndBound, MilpError, MilpProblem, MilpSolver, ObjectiveSense, SolveStatus, VarKind,
};

fn fixture() -> MilpProblem {
    let text = std::fs::read_to_string("tests/fixtures/mps/small.mps").unwrap();
    read_mps(&text).unwrap()
}

#[test]
fn hand_written_file_reads_as_written() {
    let p = fixture();
    assert_eq!(p.name, "SMALL");
    assert_eq!(p.vars.len(), 3);
    assert_eq!(p.vars[0].kind, VarKind::Continuous);
    assert_eq!((p.vars[0].lower, p.vars[0].upper), (0.0, 10.0));
    assert_eq!(p.vars[1].kind, VarKind::Integer);
    assert_eq!((p.vars[1].lower, p.vars[1].upper), (0.0, 3.0));
    assert_eq!(p.vars[2].kind, VarKind::Binary);
    // rows: cap <= 4, cov in [1, 6] (G with range 5), link = 0.5
    assert_eq!((p.rows[0].lower, p.rows[0].upper), (f64::NEG_INFINITY, 4.0));
    assert_eq!((p.rows[1].lower, p.rows[1].upper), (1.0, 6.0));
    assert_eq!((p.rows[2].lower, p.rows[2].upper), (0.5, 0.5));
    // kept as written: max 3x + 2y + 4z + 1 (RHS on obj = -1 -> offset +1)
    assert_eq!(p.sense, ObjectiveSense::Maximize);
    assert_eq!(p.objective, vec![(0, 3.0), (1, 2.0), (2, 4.0)]);
    assert_eq!(p.objective_offset, 1.0);
}

#[test]
fn hand_written_file_solves_to_hand_optimum() {
    // see the comment block in the fixture: max = 8.5 + 1 = 9.5 at (1.5, 0, 1)
    let s = BranchAndBound::default().solve(&fixture(), None).unwrap();
    assert_eq!(s.status, SolveStatus::Optimal);
    assert!((s.objective.unwrap() - 9.5).abs() < 1e-6);
    let x = s.x.unwrap();
    assert!((x[0] - 1.5).abs() < 1e-6 && x[1].abs() < 1e-9 && (x[2] - 1.0).abs() < 1e-9);
}

fn sorted(mut p: MilpProblem) -> MilpProblem {
    for r in &mut p.rows {
        r.coeffs.sort_by_key(|c| c.0);
    }
    p.objective.retain(|c| c.1 != 0.0);
    p.objective.sort_by_key(|c| c.0);
    p
}

#[test]
fn round_trip_fixture_and_synthetic() {
    let mut q = avoid_reach(1, 6);
    q.quadratic = vec![(0, 0, 2.0), (3, 5, -0.5)];
    q.objective_offset = 2.5;
    q.add_var("gen", VarKind::Integer, -3.0, f64::INFINITY);
    q.add_var(
        "free",
        VarKind::Continuous,
        f64::NEG_INFINITY,
        f64::INFINITY,
    );
    q.add_row("ranged", vec![(0, 1.0), (1, -2.0)], -1.0, 3.0);
    for p in [fixture(), q] {
        let text = write_mps(&p);
        let back = read_mps(&text).unwrap();
        assert_eq!(sorted(back), sorted(p.clone()), "{text}");
    }
}

#[test]
fn bad_files_name_the_line() {
    let cases = [
        (
            "NAME x\nROWS\n N obj\n L c\nCOLUMNS\n x obj 1 c abc\nRHS\nENDATA\n",
            6,
        ),
        ("NAME x\nROWS\n N obj\nCOLUMNS\n x nope 1\nENDATA\n", 5),
        ("NAME x\nROWS\n Q obj\nENDATA\n", 3),
        (
            "NAME x\nROWS\n N obj\nCOLUMNS\n x obj 1\nBOUNDS\n UP bnd y 3\nENDATA\n",
            7,
        ),
        ("NAME x\nFOO\nENDATA\n", 2),
    ];
    for (text, line) in cases {
        match read_mps(text) {
            Err(MilpError::Mps { line: l, .. }) => assert_eq!(l, line, "{text}"),
            other => panic!("expected an MPS error for {text:?}, got {other:?}"),
        }
    }
    assert!(read_mps("NAME x\nROWS\n N obj\n").is_err());
    assert!(read_mps("").is_err());
}

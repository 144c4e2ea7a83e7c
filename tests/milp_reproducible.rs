//! Cross-platform reproducibility pins of the branch and bound: FNV-1a hashes of the
//! solve statistics and solution bits of the paper's MPC step problems (scenario preset
//! `paper`, steps 0–3, both controllers, 200-node limit, no binding time limit), each
//! solved alone and in sequence with a branching memory.
//!
//! Not correctness checks (tests/milp_engines.rs and tests/milp_bruteforce.rs check the
//! optima): the same file runs natively and under wasm-bindgen-test in Node, and the
//! browser must reproduce the native search exactly (same pivots, same tree). It caught
//! `f64::max(-0.0, 0.0)`, whose sign differs between x86-64 and wasm32, steering the
//! node order. A deliberate change of the search must update the pin.

use riskstl::milp::{BnbSettings, BranchAndBound, BranchingMemory, MilpSolution, MilpSolver};
use riskstl::mpc::ControllerKind;
use riskstl::scenario::preset;
use riskstl::sim::step_problem;

fn fnv(h: &mut u64, bytes: impl IntoIterator<Item = u8>) {
    for b in bytes {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x100000001b3);
    }
}

#[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
#[cfg_attr(not(target_arch = "wasm32"), test)]
fn paper_step_solves_are_pinned() {
    let prepared = preset("paper").unwrap().prepare().unwrap();
    let solver = BranchAndBound::new(BnbSettings {
        node_limit: 200,
        time_limit: 1e9,
        ..BnbSettings::default()
    });
    let mut h = 0xcbf29ce484222325u64;
    // The same steps solved in sequence with one branching memory per controller, as
    // the closed loop does.
    let mut h_memory = 0xcbf29ce484222325u64;
    for kind in [ControllerKind::Nominal, ControllerKind::Tightened] {
        let mut memory = BranchingMemory::new();
        for t in 0..4 {
            let m = step_problem(&prepared.problem, kind, t).unwrap();
            hash_solution(&mut h, solver.solve(&m.problem, None).unwrap());
            let s = solver
                .solve_remembering(&m.problem, None, &mut memory)
                .unwrap();
            hash_solution(&mut h_memory, s);
        }
    }
    // Re-pinned for the Markowitz basis LU and the FEAS_TOL rule (issue 10), the
    // encoder's FEAS_TOL big-M room (issue 11), which change the step problems, and the
    // root feasibility pump and propagation rounding (issue 10), which change the search,
    // and the warm starts that drop, replay or add eta updates instead of
    // refactorising and the back-off of node roundings (issue 10), which change the
    // pivots and the search.
    // and the closed loop's branching memory (issue 10), which changes the trajectory
    // that steps 1-3 start from, and the remembered root basis (issue 10), which changes
    // the pivots of the remembering solves and that trajectory, and probing's hull in
    // the presolve of problems with an objective (issue 10), which fixes binaries and
    // changes the big-M coefficients the search starts from on steps where it applies,
    // and the Forrest–Tomlin update and hypersparse solves from 400 rows (issue 10),
    // which change the pivots of the first steps (409 rows), and the backtracking of the
    // pump's propagation rounding (issue 10), which changes the roundings the pump
    // tries where a plain one meets a conflict, and reliability branching leaving out
    // the unreliable candidates past the strong-branching budget (issue 10), which
    // changes the branchings.
    assert_eq!(h, 7958265814322328889);
    assert_eq!(h_memory, 8872889507429741782);
}

fn hash_solution(h: &mut u64, s: MilpSolution) {
    let counts = [
        s.nodes,
        s.lp_count,
        s.simplex_iterations,
        s.clarabel_fallbacks,
    ];
    fnv(h, counts.iter().flat_map(|c| (*c as u64).to_le_bytes()));
    fnv(h, s.objective.unwrap_or(f64::NAN).to_bits().to_le_bytes());
    for x in s.x.unwrap_or_default() {
        fnv(h, (x + 0.0).to_bits().to_le_bytes());
    }
}

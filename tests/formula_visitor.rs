//! The one formula visitor of `stl` (issue 14): `fold`, `predicates`, `predicates_mut`
//! and what is built on them, checked by hand and on trees deeper than any recursion
//! would survive on a small (wasm) stack.
use riskstl::stl::{parse, Formula, Interval, ParseOptions, Predicate};

fn pred(i: usize) -> Predicate {
    Predicate {
        coeffs: vec![(i, 1.0)],
        constant: 0.0,
        margin: vec![],
        delta: None,
        origin: None,
    }
}

fn spec(text: &str) -> Formula {
    parse(text, &ParseOptions::default())
        .expect("parses")
        .formula
}

#[test]
fn fold_visits_children_left_to_right_before_their_parent() {
    // record the order in which nodes are finished: leaves of x, y, z, then the parents
    let f = spec("(x >= 0 | y >= 0) & G[0,2] z >= 0");
    let mut order = Vec::new();
    f.fold(|g: &Formula, kids: Vec<()>| {
        order.push(match g {
            Formula::Pred(p) => format!("p{}", p.coeffs[0].0),
            Formula::Or(_) => format!("or{}", kids.len()),
            Formula::And(_) => format!("and{}", kids.len()),
            Formula::Always(..) => "G".to_string(),
            other => format!("{other:?}"),
        });
    });
    assert_eq!(order, ["p0", "p1", "or2", "p2", "G", "and2"]);
}

#[test]
fn horizon_depth_size_and_state_formulas_by_hand() {
    // len: max(0, 2 + max(1 + 0, 0)) = 3 (G[0,2] over x U[0,1] y); nodes: 6
    let f = spec("x >= 0 & G[0,2] (x >= 1 U[0,1] y >= 0)");
    assert_eq!(f.horizon(), 3);
    assert_eq!(f.size(), 6);
    assert_eq!(f.depth(), 4);
    assert!(!f.is_state_formula());
    assert!(spec("x >= 0 | !(y >= 1 -> x <= 2)").is_state_formula());
    // len of an implication and a negation: the longer side
    assert_eq!(spec("F[0,4] x >= 0 -> !G[1,2] y >= 0").horizon(), 4);
}

#[test]
fn predicates_mut_sees_every_atom_once_with_its_sign() {
    let mut f = spec("x >= 0 & !(y >= 0) & F[0,1] (z >= 0 U[0,1] !(x <= 1))").nnf();
    let seen: Vec<(usize, bool)> = f
        .predicates_mut()
        .into_iter()
        .map(|(p, neg)| {
            p.margin = vec![1.0];
            (p.coeffs[0].0, neg)
        })
        .collect();
    assert_eq!(seen, [(0, false), (1, true), (2, false), (0, true)]);
    assert!(f.predicates().iter().all(|(p, _)| p.margin == [1.0]));
    let read: Vec<(usize, bool)> = f
        .predicates()
        .iter()
        .map(|(p, n)| (p.coeffs[0].0, *n))
        .collect();
    assert_eq!(read, seen);
}

/// `G[0,1] G[0,1] … π` nested `n` deep.
fn deep(n: usize) -> Formula {
    let mut f = Formula::Pred(pred(0));
    for _ in 0..n {
        f = Formula::Always(Interval { a: 0, b: 1 }, Box::new(f));
    }
    f
}

#[test]
fn walks_of_a_very_deep_tree_do_not_recurse() {
    // run on a thread with a small stack: a recursive walk 20 000 levels deep would
    // overflow it (dropping the tree recurses too, so the tree is leaked)
    let n = 20_000;
    let worker = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || {
            let f: &'static mut Formula = Box::leak(Box::new(deep(n)));
            let facts = (f.horizon(), f.depth(), f.size(), f.is_state_formula());
            f.for_each_predicate_mut(|p| p.margin = vec![0.5]);
            (
                facts,
                f.predicates().len(),
                f.predicates()[0].0.margin.clone(),
            )
        })
        .expect("thread");
    let (facts, count, margin) = worker.join().expect("no stack overflow");
    assert_eq!(facts, (n, n + 1, n + 1, false));
    assert_eq!((count, margin), (1, vec![0.5]));
}

//! Forgiving observed past violations of the required state formulas.
use riskstl::mpc::relax_past;
use riskstl::stl::{Formula, Interval, Predicate};

fn pred(coeff: f64, constant: f64) -> Predicate {
    Predicate {
        coeffs: vec![(0, coeff)],
        constant,
        margin: vec![],
        delta: None,
        origin: None,
    }
}

fn vars() -> Vec<String> {
    vec!["x".to_string()]
}

#[test]
fn a_violated_past_step_of_an_always_is_forgiven_only_there() {
    // G[0,3] x >= 0 with x_0 = 1, x_1 = -1 observed: step 1 is violated
    let f = Formula::Always(
        Interval { a: 0, b: 3 },
        Box::new(Formula::Pred(pred(1.0, 0.0))),
    );
    let past = vec![vec![1.0], vec![-1.0]];
    let Some(Formula::Always(_, g)) = relax_past(&f, &past, &vars()) else {
        panic!("expected a relaxed always");
    };
    let Formula::Pred(p) = *g else {
        panic!("expected a predicate")
    };
    // value at step 1 = alpha(x_1) - margin(1) = -1 - (-2) = 1; other steps keep margin 0
    assert_eq!(p.margin_at(1), -2.0);
    assert_eq!(p.value(&[-1.0], 1), 1.0);
    assert_eq!(
        (p.margin_at(0), p.margin_at(2), p.margin_at(3)),
        (0.0, 0.0, 0.0)
    );
}

#[test]
fn existing_margins_are_kept_elsewhere_and_negated_predicates_flip_sign() {
    // G[0,2] !(x >= 0.5) with a tightening margin 0.1 everywhere; x_0 = 0.7 violates it
    let mut p = pred(1.0, -0.5);
    p.margin = vec![0.1];
    let f = Formula::Always(Interval { a: 0, b: 2 }, Box::new(Formula::NotPred(p)));
    let Some(Formula::Always(_, g)) = relax_past(&f, &[vec![0.7]], &vars()) else {
        panic!("expected a relaxed always");
    };
    let Formula::NotPred(q) = *g else {
        panic!("expected a negated predicate")
    };
    // alpha(0.7) = 0.2; margin(0) = 0.2 + 1 so alpha - margin = -1 < 0: !pi holds
    assert!((q.margin_at(0) - 1.2).abs() < 1e-15);
    assert_eq!((q.margin_at(1), q.margin_at(5)), (0.1, 0.1));
}

#[test]
fn nothing_violated_or_only_eventually_parts_gives_none() {
    let always = Formula::Always(
        Interval { a: 0, b: 3 },
        Box::new(Formula::Pred(pred(1.0, 0.0))),
    );
    assert!(relax_past(&always, &[vec![1.0], vec![2.0]], &vars()).is_none());
    // F[0,3] x >= 0 is not on the conjunctive skeleton's state formulas: never forgiven
    let ev = Formula::Eventually(
        Interval { a: 0, b: 3 },
        Box::new(Formula::Pred(pred(1.0, 0.0))),
    );
    assert!(relax_past(&ev, &[vec![-1.0], vec![-2.0]], &vars()).is_none());
    // future steps of an always are not touched even if the window reaches them
    let f = Formula::And(vec![
        Formula::Always(
            Interval { a: 2, b: 3 },
            Box::new(Formula::Pred(pred(1.0, 0.0))),
        ),
        ev,
    ]);
    assert!(relax_past(&f, &[vec![-1.0], vec![-2.0]], &vars()).is_none());
}

//! Definition 1 (STL risk semantics) against a brute-force evaluation written straight
//! from the definition's min/max formulas, and Theorem 1 (push-down) against Definition 1
//! on random formulas and random atom risks.

mod risk_support;
use risk_support::Variates;
use riskstl::risk::pushdown::{push_down, AtomTree};
use riskstl::risk::semantics::{risk_of_violation, risk_with, Polarity};
use riskstl::risk::{RiskError, RiskMeasure};
use riskstl::stl::{Formula, Interval, Predicate, Trace};

const STEPS: usize = 40;

fn pred(id: usize) -> Predicate {
    // Distinct predicates over two variables; `constant` doubles as the id.
    Predicate {
        coeffs: vec![(0, 1.0), (1, 0.5 * id as f64 - 0.5)],
        constant: id as f64,
        margin: vec![],
        delta: None,
        origin: None,
    }
}

fn iv(v: &mut Variates) -> Interval {
    let a = v.index(3);
    Interval {
        a,
        b: a + v.index(3),
    }
}

fn random_formula(v: &mut Variates, depth: usize) -> Formula {
    let leaf = depth == 0 || v.uniform() < 0.25;
    if leaf {
        return match v.index(10) {
            0 => Formula::True,
            1 => Formula::False,
            k if k < 6 => Formula::Pred(pred(v.index(3))),
            _ => Formula::NotPred(pred(v.index(3))),
        };
    }
    let d = depth - 1;
    let kind = v.index(6);
    let i = iv(v);
    let l = Box::new(random_formula(v, d));
    let r = Box::new(random_formula(v, d));
    match kind {
        0 => Formula::And(vec![*l, *r, random_formula(v, d)]),
        1 => Formula::Or(vec![*l, *r]),
        2 => Formula::Until(i, l, r),
        3 => Formula::Release(i, l, r),
        4 => Formula::Eventually(i, l),
        _ => Formula::Always(i, r),
    }
}

/// Definition 1 verbatim, by plain recursion.
fn brute(f: &Formula, t: usize, atom: &dyn Fn(&Predicate, usize, Polarity) -> f64) -> f64 {
    let r = |g: &Formula, s: usize| brute(g, s, atom);
    let maxf = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::NEG_INFINITY, f64::max);
    let minf = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::INFINITY, f64::min);
    match f {
        Formula::True => f64::NEG_INFINITY,
        Formula::False => f64::INFINITY,
        Formula::Pred(p) => atom(p, t, Polarity::Positive),
        Formula::NotPred(p) => atom(p, t, Polarity::Negative),
        Formula::And(cs) => maxf(&mut cs.iter().map(|c| r(c, t))),
        Formula::Or(cs) => minf(&mut cs.iter().map(|c| r(c, t))),
        Formula::Until(i, l, rr) => minf(
            &mut (i.a..=i.b).map(|k| r(rr, t + k).max(maxf(&mut (0..=k).map(|j| r(l, t + j))))),
        ),
        Formula::Release(i, l, rr) => maxf(
            &mut (i.a..=i.b).map(|k| r(rr, t + k).min(minf(&mut (0..=k).map(|j| r(l, t + j))))),
        ),
        // F = ⊤ U, G = ⊥ R.
        Formula::Eventually(i, g) => brute(
            &Formula::Until(*i, Box::new(Formula::True), g.clone()),
            t,
            atom,
        ),
        Formula::Always(i, g) => brute(
            &Formula::Release(*i, Box::new(Formula::False), g.clone()),
            t,
            atom,
        ),
        Formula::Not(_) | Formula::Implies(..) => unreachable!(),
    }
}

fn table(v: &mut Variates) -> Vec<f64> {
    (0..3 * STEPS * 2).map(|_| v.normal()).collect()
}

fn lookup(tab: &[f64], p: &Predicate, step: usize, pol: Polarity) -> f64 {
    let id = p.constant as usize;
    tab[(id * STEPS + step) * 2 + usize::from(pol == Polarity::Negative)]
}

#[test]
fn definition_1_matches_brute_force_on_random_formulas() {
    let mut v = Variates::new(21);
    for case in 0..300 {
        let f = random_formula(&mut v, 3);
        let tab = table(&mut v);
        let t = v.index(3);
        let want = brute(&f, t, &|p, s, pol| lookup(&tab, p, s, pol));
        let got = risk_with(&f, t, |p, s, pol| Ok(lookup(&tab, p, s, pol))).unwrap();
        assert_eq!(got.value, want, "case {case}: {f:?}");
        match &got.atom {
            Some(a) => assert_eq!(lookup(&tab, &a.predicate, a.step, a.polarity), want),
            None => assert!(want.is_infinite(), "finite value without an atom"),
        }
    }
}

#[test]
fn theorem_1_tree_agrees_with_definition_1() {
    let mut v = Variates::new(33);
    let mut checked = 0;
    for _ in 0..300 {
        let f = random_formula(&mut v, 3);
        let tab = table(&mut v);
        let r = risk_with(&f, 0, |p, s, pol| Ok(lookup(&tab, p, s, pol))).unwrap();
        for delta in [-0.7, 0.0, 0.4, r.value] {
            if !delta.is_finite() {
                continue;
            }
            let tree = push_down(&f, delta, 0).unwrap();
            let holds = tree
                .holds(&mut |a| Ok(lookup(&tab, &a.predicate, a.step, a.polarity)))
                .unwrap();
            assert_eq!(holds, r.value <= delta, "{f:?} δ={delta}: R = {}", r.value);
            checked += 1;
        }
    }
    assert!(checked > 600);
}

#[test]
fn push_down_shapes_and_simplification() {
    let (p, q) = (Formula::Pred(pred(0)), Formula::NotPred(pred(1)));
    // p U[1,2] ¬q → (¬q@1 ∧ p@0 ∧ p@1) ∨ (¬q@2 ∧ p@0 ∧ p@1 ∧ p@2).
    let f = Formula::Until(
        Interval { a: 1, b: 2 },
        Box::new(p.clone()),
        Box::new(q.clone()),
    );
    let AtomTree::Or(cs) = push_down(&f, 0.1, 0).unwrap() else {
        panic!()
    };
    let steps: Vec<Vec<(usize, Polarity)>> = cs
        .iter()
        .map(|c| c.atoms().iter().map(|a| (a.step, a.polarity)).collect())
        .collect();
    use Polarity::{Negative as N, Positive as P};
    assert_eq!(
        steps,
        vec![
            vec![(1, N), (0, P), (1, P)],
            vec![(2, N), (0, P), (1, P), (2, P)]
        ]
    );
    // ⊤ and ⊥ vanish: G[0,3] (p ∨ ⊥) ∧ ⊤ is a conjunction of 4 atoms.
    let g = Formula::And(vec![
        Formula::Always(
            Interval { a: 0, b: 3 },
            Box::new(Formula::Or(vec![p.clone(), Formula::False])),
        ),
        Formula::True,
    ]);
    let tree = push_down(&g, 0.1, 0).unwrap();
    assert!(matches!(&tree, AtomTree::And(cs) if cs.len() == 4));
    assert_eq!(tree.size(), 5);
    assert_eq!(
        push_down(&Formula::Or(vec![p.clone(), Formula::True]), 0.1, 0).unwrap(),
        AtomTree::True
    );
    assert_eq!(
        push_down(&Formula::And(vec![q, Formula::False]), 0.1, 0).unwrap(),
        AtomTree::False
    );
    // Per-predicate bounds.
    let mut own = pred(2);
    own.delta = Some(0.5);
    let tree = push_down(&Formula::And(vec![p, Formula::Pred(own)]), 0.1, 0).unwrap();
    let deltas: Vec<f64> = tree.atoms().iter().map(|a| a.delta).collect();
    assert_eq!(deltas, vec![0.1, 0.5]);
}

fn random_runs(v: &mut Variates, n: usize, steps: usize) -> Vec<Trace> {
    (0..n)
        .map(|_| {
            let data = (0..2 * steps).map(|_| v.normal()).collect();
            Trace::new(vec!["x".into(), "y".into()], data).expect("finite rows")
        })
        .collect()
}

#[test]
fn sample_semantics_matches_brute_force() {
    let mut v = Variates::new(44);
    for case in 0..60 {
        let f = random_formula(&mut v, 2);
        let runs = random_runs(&mut v, 7, 16);
        let m = [
            RiskMeasure::Cvar { delta: 0.3 },
            RiskMeasure::Var { delta: 0.2 },
            RiskMeasure::Expectation,
            RiskMeasure::Evar { delta: 0.5 },
        ][case % 4];
        let atom = |p: &Predicate, s: usize, pol: Polarity| {
            let xs: Vec<f64> = runs
                .iter()
                .map(|r| pol.sign() * p.alpha(r.row(s)))
                .collect();
            m.from_samples(&xs).unwrap()
        };
        let want = brute(&f, 1, &atom);
        let got = risk_of_violation(&f, &runs, &m, 1).unwrap();
        assert_eq!(got.value, want, "case {case}: {f:?}");
    }
}

#[test]
fn semantics_errors() {
    let mut v = Variates::new(1);
    let runs = random_runs(&mut v, 3, 4);
    let g = Formula::Always(Interval { a: 0, b: 5 }, Box::new(Formula::Pred(pred(0))));
    let m = RiskMeasure::Cvar { delta: 0.1 };
    assert!(matches!(
        risk_of_violation(&g, &runs, &m, 0),
        Err(RiskError::Invalid(_))
    ));
    assert!(risk_of_violation(&g, &[], &m, 0).is_err());
    let bad = RiskMeasure::Cvar { delta: 2.0 };
    assert!(matches!(
        risk_of_violation(&Formula::True, &runs, &bad, 0),
        Err(RiskError::Delta(_))
    ));
    let not = Formula::Not(Box::new(Formula::Pred(pred(0))));
    assert!(risk_of_violation(&not, &runs, &m, 0).is_err());
    assert!(push_down(&not, 0.1, 0).is_err());
    let wide = Formula::Pred(Predicate {
        coeffs: vec![(5, 1.0)],
        ..pred(0)
    });
    assert!(risk_of_violation(&wide, &runs, &m, 0).is_err());
    let rev = Formula::Eventually(Interval { a: 2, b: 1 }, Box::new(Formula::Pred(pred(0))));
    assert!(risk_of_violation(&rev, &runs, &m, 0).is_err());
    assert!(push_down(&rev, 0.1, 0).is_err());
    let top = risk_of_violation(&Formula::True, &runs, &m, 0).unwrap();
    assert_eq!((top.value, top.atom), (f64::NEG_INFINITY, None));
    let bot = risk_of_violation(&Formula::False, &runs, &m, 0).unwrap();
    assert_eq!(bot.value, f64::INFINITY);
    // Huge nested temporal expansion hits the node budget instead of exhausting memory.
    let mut big = Formula::Pred(pred(0));
    for _ in 0..6 {
        big = Formula::Until(
            Interval { a: 0, b: 30 },
            Box::new(big.clone()),
            Box::new(big),
        );
    }
    assert!(push_down(&big, 0.1, 0).is_err());
}

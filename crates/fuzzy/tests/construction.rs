//! Construction errors, the no-rule-fired fallback, and a multi-input system.

use biped_fuzzy::{
    Allowed, AndOperator, Defuzzifier, Engine, FuzzyError, FuzzySet, Implication, InferenceConfig,
    LinguisticVariable, MAX_OUTPUT_SETS, Membership, Rule,
};

fn tri(name: &str, a: f64, b: f64, c: f64) -> FuzzySet {
    FuzzySet::new(name, Membership::Triangle { a, b, c }).unwrap()
}

fn unit_output() -> LinguisticVariable {
    LinguisticVariable::new("y", 0.0, 1.0, vec![tri("lo", 0.0, 0.0, 1.0), tri("hi", 0.0, 1.0, 1.0)]).unwrap()
}

fn narrow_input() -> LinguisticVariable {
    // Two sets covering only [0, 2]: anything outside fires no rule.
    LinguisticVariable::new("x", 0.0, 2.0, vec![tri("a", 0.0, 0.5, 1.0), tri("b", 1.0, 1.5, 2.0)]).unwrap()
}

#[test]
fn unordered_breakpoints() {
    let err = FuzzySet::new("NS", Membership::Triangle { a: -0.4, b: -0.6, c: -0.2 }).unwrap_err();
    assert_eq!(
        err,
        FuzzyError::InvalidBreakpoint {
            set: "NS".into(),
            param: "b",
            value: -0.6,
            allowed: Allowed::AtLeast { param: "a", value: -0.4 },
        }
    );
    assert_eq!(
        err.to_string(),
        "fuzzy set `NS`: parameter `b` = -0.6 is not allowed; expected a number >= `a` (= -0.4)"
    );

    let err = FuzzySet::new("T", Membership::Trapezoid { a: 0.0, b: 1.0, c: 3.0, d: 2.0 }).unwrap_err();
    assert_eq!(
        err,
        FuzzyError::InvalidBreakpoint {
            set: "T".into(),
            param: "d",
            value: 2.0,
            allowed: Allowed::AtLeast { param: "c", value: 3.0 },
        }
    );
    for m in [Membership::SShape { a: 1.0, b: 0.5 }, Membership::ZShape { a: 1.0, b: 1.0 }] {
        assert!(matches!(
            FuzzySet::new("S", m),
            Err(FuzzyError::InvalidBreakpoint {
                param: "b",
                allowed: Allowed::GreaterThan { param: "a", value: 1.0 },
                ..
            })
        ));
    }
    // A point-triangle / point-trapezoid has no width.
    assert!(matches!(
        FuzzySet::new("P", Membership::Triangle { a: 0.3, b: 0.3, c: 0.3 }),
        Err(FuzzyError::InvalidBreakpoint {
            param: "c",
            allowed: Allowed::GreaterThan { param: "a", .. },
            ..
        })
    ));
    assert!(matches!(
        FuzzySet::new("P", Membership::Trapezoid { a: 2.0, b: 2.0, c: 2.0, d: 2.0 }),
        Err(FuzzyError::InvalidBreakpoint { param: "d", .. })
    ));
    // Shoulders are fine.
    assert!(FuzzySet::new("L", Membership::Triangle { a: 0.0, b: 0.0, c: 0.2 }).is_ok());
    assert!(FuzzySet::new("R", Membership::Trapezoid { a: 0.0, b: 0.5, c: 1.0, d: 1.0 }).is_ok());
}

#[test]
fn non_finite_breakpoints() {
    for (m, param, value) in [
        (Membership::Triangle { a: f64::NAN, b: 0.0, c: 1.0 }, "a", f64::NAN),
        (Membership::Triangle { a: 0.0, b: 0.5, c: f64::INFINITY }, "c", f64::INFINITY),
        (Membership::Trapezoid { a: 0.0, b: f64::NEG_INFINITY, c: 1.0, d: 2.0 }, "b", f64::NEG_INFINITY),
        (Membership::SShape { a: 0.0, b: f64::INFINITY }, "b", f64::INFINITY),
    ] {
        match FuzzySet::new("X", m) {
            Err(FuzzyError::InvalidBreakpoint { set, param: p, value: v, allowed: Allowed::Finite }) => {
                assert_eq!(set, "X");
                assert_eq!(p, param);
                assert!(v == value || (v.is_nan() && value.is_nan()));
            }
            other => panic!("{m:?}: {other:?}"),
        }
    }
}

#[test]
fn variable_errors() {
    let sets = || vec![tri("a", 0.0, 0.5, 1.0)];
    for (lo, hi) in [(1.0, 1.0), (2.0, 1.0), (f64::NEG_INFINITY, 1.0), (0.0, f64::NAN)] {
        assert!(matches!(
            LinguisticVariable::new("v", lo, hi, sets()),
            Err(FuzzyError::InvalidUniverse { .. })
        ));
    }
    assert_eq!(
        LinguisticVariable::new("v", 0.0, 1.0, vec![]),
        Err(FuzzyError::NoSets { variable: "v".into() })
    );
    assert_eq!(
        LinguisticVariable::new("v", 0.0, 1.0, vec![tri("a", 0.0, 0.5, 1.0), tri("a", 0.0, 0.2, 1.0)]),
        Err(FuzzyError::DuplicateSet { variable: "v".into(), set: "a".into() })
    );
    assert_eq!(
        narrow_input().index_of("zz"),
        Err(FuzzyError::UnknownSet { variable: "x".into(), set: "zz".into() })
    );
    // from_memberships propagates the set errors.
    assert!(matches!(
        LinguisticVariable::from_memberships("v", 0.0, 1.0, [("bad", Membership::ZShape { a: 1.0, b: 0.0 })]),
        Err(FuzzyError::InvalidBreakpoint { .. })
    ));
}

#[test]
fn engine_errors() {
    let cfg = InferenceConfig::mamdani(0.0);
    let ok_rules = vec![Rule::siso(0, 0)];
    // Output set entirely outside the output universe (touching it at one point is not enough).
    let out =
        LinguisticVariable::new("y", 0.0, 1.0, vec![tri("lo", 0.0, 0.0, 1.0), tri("far", 1.0, 2.0, 3.0)])
            .unwrap();
    assert_eq!(
        Engine::new([narrow_input()], out, ok_rules.clone(), cfg).unwrap_err(),
        FuzzyError::SetOutsideUniverse { variable: "y".into(), set: "far".into(), lo: 0.0, hi: 1.0 }
    );
    // Too many output sets for the stack buffers.
    let many = (0..=MAX_OUTPUT_SETS).map(|i| tri(&format!("o{i}"), 0.0, 0.5, 1.0)).collect();
    let out = LinguisticVariable::new("y", 0.0, 1.0, many).unwrap();
    assert_eq!(
        Engine::new([narrow_input()], out, ok_rules.clone(), cfg).unwrap_err(),
        FuzzyError::TooManyOutputSets {
            variable: "y".into(),
            count: MAX_OUTPUT_SETS + 1,
            max: MAX_OUTPUT_SETS
        }
    );
    assert_eq!(Engine::new([narrow_input()], unit_output(), vec![], cfg).unwrap_err(), FuzzyError::NoRules);
    assert_eq!(
        Engine::new([narrow_input()], unit_output(), vec![Rule::siso(0, 0), Rule::new([None], 1)], cfg)
            .unwrap_err(),
        FuzzyError::EmptyAntecedent { rule: 1 }
    );
    assert_eq!(
        Engine::new([narrow_input()], unit_output(), vec![Rule::siso(2, 0)], cfg).unwrap_err(),
        FuzzyError::SetIndexOutOfRange { rule: 0, variable: "x".into(), index: 2, count: 2 }
    );
    assert_eq!(
        Engine::new([narrow_input()], unit_output(), vec![Rule::siso(0, 7)], cfg).unwrap_err(),
        FuzzyError::SetIndexOutOfRange { rule: 0, variable: "y".into(), index: 7, count: 2 }
    );
    assert!(matches!(
        Engine::new([narrow_input()], unit_output(), ok_rules.clone(), InferenceConfig::mamdani(f64::NAN)),
        Err(FuzzyError::InvalidParameter { param: "fallback", allowed: Allowed::Finite, .. })
    ));
    assert!(matches!(
        Engine::siso(narrow_input(), unit_output(), &[("a", "nope")], cfg),
        Err(FuzzyError::UnknownSet { .. })
    ));
    let e = Engine::new([narrow_input()], unit_output(), ok_rules, cfg).unwrap();
    assert!(matches!(
        e.with_config(InferenceConfig::mamdani(f64::INFINITY)),
        Err(FuzzyError::InvalidParameter { param: "fallback", .. })
    ));
}

#[test]
fn no_rule_fired_gives_the_fallback() {
    for imp in [Implication::Min, Implication::Product] {
        let cfg = InferenceConfig { implication: imp, ..InferenceConfig::mamdani(-7.5) };
        let e = Engine::siso(narrow_input(), unit_output(), &[("a", "lo"), ("b", "hi")], cfg).unwrap();
        // Outside every input set, on the boundary between them (both μ = 0 at 1.0), NaN, ±∞.
        for x in [-1.0, 1.0, 2.0, 3.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let agg = e.infer([x]);
            assert!(!agg.fired(), "x = {x}");
            assert_eq!(agg.area(), 0.0);
            assert_eq!(agg.height(), 0.0);
            assert_eq!(agg.centroid(), None);
            assert_eq!(agg.bisector(), None);
            assert_eq!(agg.mean_of_maximum(), None);
            let mut pieces = 0;
            agg.for_each_piece(|_| pieces += 1);
            assert_eq!(pieces, 0);
            for d in [Defuzzifier::Centroid, Defuzzifier::Bisector, Defuzzifier::MeanOfMaximum] {
                assert_eq!(e.eval_with([x], d), -7.5, "x = {x}, {d:?}");
            }
        }
        // Inside: a real value in the universe.
        let v = e.eval_scalar(0.5);
        assert!(v.is_finite() && (0.0..=1.0).contains(&v));
        // Tiny strengths still give a valid (finite) answer.
        let v = e.eval_scalar(1e-300);
        assert!(v.is_finite() && (0.0..=1.0).contains(&v), "{v}");
    }
}

#[test]
fn aggregate_mu_and_pieces_agree() {
    let e = Engine::siso(
        narrow_input(),
        unit_output(),
        &[("a", "lo"), ("b", "hi")],
        InferenceConfig::mamdani(0.0),
    )
    .unwrap();
    let agg = e.infer([0.8]); // a fires at (1 − 0.8)/0.5 = 0.4
    assert!((agg.strengths()[0] - 0.4).abs() < 1e-15 && agg.strengths()[1] == 0.0);
    let mut last_x1 = 0.0;
    agg.for_each_piece(|p| {
        assert_eq!(p.x0, last_x1, "pieces must tile the universe");
        last_x1 = p.x1;
        assert_eq!(p.mu0, agg.mu(p.x0));
        assert!((p.mu1 - agg.mu(p.x1)).abs() < 1e-15);
    });
    assert_eq!(last_x1, 1.0);
    assert_eq!(agg.mu(-0.1), 0.0);
    assert_eq!(agg.mu(1.1), 0.0);
    assert_eq!(agg.mu(f64::NAN), 0.0);
    // min(0.4, 1 − y): 0.4 on [0, 0.6], then 1 − y down to 0 at 1.
    assert!((agg.area() - (0.24 + 0.08)).abs() < 1e-12);
    assert!((agg.height() - 0.4).abs() < 1e-12);
    assert!((agg.mean_of_maximum().unwrap() - 0.3).abs() < 1e-12);
}

/// Two inputs, min AND: IF e is neg AND de is neg THEN u is big, etc.
#[test]
fn two_input_system() {
    let term = |name: &str| {
        LinguisticVariable::from_memberships(
            name,
            -1.0,
            1.0,
            [
                ("neg", Membership::ZShape { a: -1.0, b: 1.0 }),
                ("pos", Membership::SShape { a: -1.0, b: 1.0 }),
            ],
        )
        .unwrap()
    };
    let inputs = [term("e"), term("de")];
    let output = LinguisticVariable::from_memberships(
        "u",
        0.0,
        2.0,
        [
            ("small", Membership::Triangle { a: 0.0, b: 0.0, c: 1.0 }),
            ("mid", Membership::Triangle { a: 0.0, b: 1.0, c: 2.0 }),
            ("big", Membership::Triangle { a: 1.0, b: 2.0, c: 2.0 }),
        ],
    )
    .unwrap();
    let rules = vec![
        Rule::by_name(&inputs, &output, [Some("neg"), Some("neg")], "small").unwrap(),
        Rule::by_name(&inputs, &output, [Some("pos"), Some("pos")], "big").unwrap(),
        Rule::by_name(&inputs, &output, [Some("neg"), Some("pos")], "mid").unwrap(),
        Rule::by_name(&inputs, &output, [Some("pos"), Some("neg")], "mid").unwrap(),
    ];
    assert!(Rule::by_name(&inputs, &output, [Some("zero"), None], "mid").is_err());
    for and in [AndOperator::Min, AndOperator::Product] {
        let cfg = InferenceConfig { and, ..InferenceConfig::mamdani(0.0) };
        let e = Engine::new(inputs.clone(), output.clone(), rules.clone(), cfg).unwrap();
        // x = (0.5, −0.5): μ_neg = (0.25, 0.75), μ_pos = (0.75, 0.25).
        let w = e.infer([0.5, -0.5]);
        let (nn, pp, np, pn) = match and {
            AndOperator::Min => (0.25, 0.25, 0.25, 0.75),
            AndOperator::Product => (0.1875, 0.1875, 0.0625, 0.5625),
        };
        // Output order: small (neg∧neg), mid (max of the mixed rules), big (pos∧pos).
        assert_eq!(w.strengths(), &[nn, f64::max(np, pn), pp]);
        // Symmetric strengths of small/big about the centre: the centroid is 1.
        assert!((e.eval([0.5, -0.5]) - 1.0).abs() < 1e-12);
        // Corner: only "big" fires fully.
        assert!((e.eval([1.0, 1.0]) - (2.0 - 1.0 / 3.0)).abs() < 1e-12);
    }
}

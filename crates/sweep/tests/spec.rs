//! Spec parsing, value ranges, case order, ids and shards.

use biped_sweep::{Case, Combine, Shard, SweepError, SweepSpec, Values, canonical_params, case_id};
use serde_json::{Value, json};

fn numbers(values: &Values) -> Vec<f64> {
    values.expand().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

fn spec(combine: &str, axes: &str) -> SweepSpec {
    SweepSpec::from_ron(&format!("(base: \"b.ron\", combine: {combine}, axes: [{axes}])")).unwrap()
}

#[test]
fn parses_the_documented_example() {
    let spec = SweepSpec::from_ron(
        r#"(
            base: "../scenarios/paper-fuzzy.ron",
            combine: product,
            axes: [
                (path: "uncertainty.scale", name: "scale", values: linspace(0.0, 1.0, 11)),
                (path: "controller.ssp.sliding_mode.eta_rule.fuzzy.phi", values: list([0.1, 0.5, 1.0])),
                (path: "settings.control_dt", values: logspace(-4.0, -2.0, 3)),
                (path: "disturbances[0].force[0]", values: list([0, 10, 20])),
                (path: "mode", values: list(["a", true, {"fuzzy": {"phi": 1.0}}])),
            ],
        )"#,
    )
    .unwrap();
    assert_eq!(spec.base, "../scenarios/paper-fuzzy.ron");
    assert_eq!(spec.combine, Combine::Product);
    assert_eq!(spec.param_columns()[..2], ["scale", "controller.ssp.sliding_mode.eta_rule.fuzzy.phi"]);
    assert_eq!(spec.axes[3].values, Values::List(vec![json!(0), json!(10), json!(20)]));
    assert_eq!(
        spec.axes[4].values,
        Values::List(vec![json!("a"), json!(true), json!({"fuzzy": {"phi": 1.0}})])
    );
    assert_eq!(spec.cases().unwrap().len(), 11 * 3 * 3 * 3 * 3);
}

#[test]
fn parse_errors_give_the_position() {
    let e = SweepSpec::from_ron("(base: \"b\",\n axes: [], bogus: 1)").unwrap_err();
    assert!(matches!(e, SweepError::Parse { line: 2, .. }), "{e}");
    assert!(e.to_string().contains("bogus"), "{e}");
}

#[test]
fn linspace_and_logspace_are_exact_at_the_ends_with_the_right_count() {
    let v = numbers(&Values::Linspace(0.0, 1.0, 11));
    assert_eq!(v.len(), 11);
    assert_eq!((v[0], v[10]), (0.0, 1.0));
    assert_eq!(v[3], 0.3, "one correctly rounded division, not 3 * 0.1");
    let v = numbers(&Values::Linspace(-0.7, 2.9, 7));
    assert_eq!((v.len(), v[0], v[6]), (7, -0.7, 2.9));
    assert!(v.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(numbers(&Values::Linspace(3.5, 9.0, 1)), [3.5]);

    assert_eq!(numbers(&Values::Logspace(-4.0, -2.0, 3)), [1e-4, 1e-3, 1e-2]);
    let v = numbers(&Values::Logspace(0.0, 3.0, 7));
    assert_eq!((v.len(), v[0], v[2], v[6]), (7, 1.0, 10.0, 1000.0));
    assert_eq!(numbers(&Values::Logspace(-1.0, 5.0, 1)), [0.1]);
}

#[test]
fn bad_values_are_errors_naming_the_axis_value_and_rule() {
    let e = spec("product", "(path: \"a\", values: list([1])), (path: \"b\", values: linspace(0.0, 1.0, 0))")
        .cases()
        .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SweepError::Invalid { ref field, .. } if field == "axes[1].values"), "{msg}");
    assert!(msg.contains("linspace(0.0, 1.0, 0)") && msg.contains("at least 1"), "{msg}");
    assert!(Values::Logspace(0.0, 1.0, 0).expand().is_err());
    assert!(Values::List(vec![]).expand().is_err());
    assert!(Values::Linspace(0.0, f64::INFINITY, 2).expand().is_err());
    assert!(Values::Logspace(0.0, 400.0, 2).expand().unwrap_err().to_string().contains("finite"));
    for axes in [
        "",
        "(path: \"a\", values: list([1])), (path: \"a\", values: list([2]))",
        "(path: \"a\", name: \"x\", values: list([1])), (path: \"b\", name: \"x\", values: list([2]))",
        "(path: \"a..b\", values: list([1]))",
    ] {
        assert!(spec("product", axes).cases().is_err(), "{axes}");
    }
}

#[test]
fn product_varies_the_last_axis_fastest_and_zip_pairs() {
    let axes = r#"(path: "a", values: list([1, 2])), (path: "b", values: list(["x", "y", "z"]))"#;
    let pairs = |cases: Vec<Case>| -> Vec<(Value, Value)> {
        cases
            .iter()
            .enumerate()
            .map(|(i, c)| {
                assert_eq!(c.index, i);
                assert_eq!(c.params[0].0, "a");
                (c.params[0].1.clone(), c.params[1].1.clone())
            })
            .collect()
    };
    let expected: Vec<(Value, Value)> = [(1, "x"), (1, "y"), (1, "z"), (2, "x"), (2, "y"), (2, "z")]
        .into_iter()
        .map(|(a, b)| (json!(a), json!(b)))
        .collect();
    assert_eq!(pairs(spec("product", axes).cases().unwrap()), expected);

    let zip = r#"(path: "a", values: linspace(1.0, 3.0, 3)), (path: "b", values: list(["x", "y", "z"]))"#;
    let expected: Vec<(Value, Value)> =
        [(1.0, "x"), (2.0, "y"), (3.0, "z")].into_iter().map(|(a, b)| (json!(a), json!(b))).collect();
    assert_eq!(pairs(spec("zip", zip).cases().unwrap()), expected);

    let e = spec("zip", axes).cases().unwrap_err();
    assert!(matches!(e, SweepError::Invalid { ref field, .. } if field == "axes[1].values"), "{e}");
    assert!(e.to_string().contains("zip") && e.to_string().contains("2 values"), "{e}");
}

#[test]
fn ids_are_fnv1a_of_the_canonical_parameters() {
    let params = vec![("a.b".to_string(), json!(1)), ("c".to_string(), json!("x"))];
    assert_eq!(canonical_params(&params), r#"[["a.b",1],["c","x"]]"#);
    // FNV-1a 64 of that string (offset 0xcbf29ce484222325, prime 0x100000001b3).
    assert_eq!(case_id(&params), "2c33a4f8329d2db0");
    assert_eq!(case_id(&[("gain".into(), json!(0.5))]), "9203e6ff05e31569");
    assert_eq!(case_id(&[]), case_id(&[]));
    // Object keys are sorted, so the order a document was written in does not matter.
    let a: Value = serde_json::from_str(r#"{"y": 1, "x": {"q": 2, "p": 3}}"#).unwrap();
    let b: Value = serde_json::from_str(r#"{"x": {"p": 3, "q": 2}, "y": 1}"#).unwrap();
    assert_eq!(case_id(&[("d".into(), a)]), case_id(&[("d".into(), b)]));
    assert_ne!(case_id(&params), case_id(&[("a.b".into(), json!(2)), ("c".into(), json!("x"))]));
    assert_ne!(case_id(&[("a".into(), json!(1))]), case_id(&[("b".into(), json!(1))]));

    let cases = spec("product", r#"(path: "a", values: linspace(0.0, 1.0, 5))"#).cases().unwrap();
    assert_eq!(cases, spec("product", r#"(path: "a", values: linspace(0.0, 1.0, 5))"#).cases().unwrap());
    assert!(cases.iter().all(|c| c.id.len() == 16 && c.id == case_id(&c.params)));
}

#[test]
fn duplicate_cases_are_rejected() {
    let e = spec("product", r#"(path: "a", values: list([1, 2, 1]))"#).cases().unwrap_err();
    assert!(matches!(e, SweepError::DuplicateCase { first: 0, second: 2, .. }), "{e}");
    let zip = r#"(path: "a", values: list([1, 1])), (path: "b", values: list([5, 5]))"#;
    assert!(matches!(spec("zip", zip).cases(), Err(SweepError::DuplicateCase { .. })));
}

#[test]
fn shards_partition_the_cases() {
    let cases = spec("product", r#"(path: "a", values: linspace(0.0, 1.0, 13))"#).cases().unwrap();
    for n in 1..=5 {
        let mut seen = vec![0; cases.len()];
        for i in 0..n {
            let shard: Shard = format!("{i}/{n}").parse().unwrap();
            assert_eq!(shard, Shard { index: i, count: n });
            assert_eq!(shard.to_string(), format!("{i}/{n}"));
            cases.iter().filter(|c| shard.contains(c.index)).for_each(|c| seen[c.index] += 1);
        }
        assert!(seen.iter().all(|&k| k == 1), "N = {n}: {seen:?}");
    }
    for bad in ["3/3", "0/0", "1", "a/2", "-1/2", "1/2/3", ""] {
        let e = bad.parse::<Shard>().unwrap_err();
        assert!(e.to_string().contains(&format!("`{bad}`")), "{e}");
    }
}

#[test]
fn sweeps_beyond_the_case_limit_are_refused_before_expanding() {
    let started = std::time::Instant::now();
    for spec in [
        r#"(base: "b", axes: [(path: "a", values: linspace(0.0, 1.0, 10000000000))])"#,
        r#"(base: "b", axes: [(path: "a", values: logspace(0.0, 1.0, 100000000000))])"#,
        r#"(base: "b", axes: [(path: "a", values: linspace(0.0, 1.0, 100000)),
                                (path: "c", values: linspace(0.0, 1.0, 100000))])"#,
    ] {
        let err = biped_sweep::SweepSpec::from_ron(spec).unwrap().cases().unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("exceed the limit of 1000000 cases") && msg.contains("MAX_CASES"), "{msg}");
    }
    assert!(started.elapsed().as_secs_f64() < 2.0, "refused without allocating");
    // one more than the limit is refused, the product of the lengths counts
    let over = r#"(base: "b", axes: [(path: "a", values: linspace(0.0, 1.0, 1000001))])"#;
    assert!(biped_sweep::SweepSpec::from_ron(over).unwrap().cases().is_err());
    let ok = r#"(base: "b", axes: [(path: "a", values: linspace(0.0, 1.0, 100)), (path: "c", values: linspace(0.0, 1.0, 100))])"#;
    assert_eq!(biped_sweep::SweepSpec::from_ron(ok).unwrap().cases().unwrap().len(), 10_000);
}

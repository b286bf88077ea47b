//! Setting case values in a document through its JSON form.

use biped_sweep::{Case, SweepError, apply};
use proptest::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Doc {
    settings: Settings,
    disturbances: Vec<Push>,
    rule: Rule,
    label: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Settings {
    control_dt: f64,
    steps: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Push {
    at: f64,
    force: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Rule {
    Constant(f64),
    Fuzzy { phi: f64, gain: f64 },
}

fn doc() -> Doc {
    Doc {
        settings: Settings { control_dt: 1e-3, steps: 4 },
        disturbances: vec![Push { at: 0.5, force: [0.0, 0.0] }, Push { at: 1.5, force: [1.0, 2.0] }],
        rule: Rule::Fuzzy { phi: 0.1, gain: 2.0 },
        label: "base".into(),
    }
}

fn case(params: &[(&str, Value)]) -> Case {
    Case::new(0, params.iter().map(|(p, v)| (p.to_string(), v.clone())).collect())
}

#[test]
fn sets_nested_fields_elements_and_enum_variant_fields() {
    let base = doc();
    let c = case(&[
        ("settings.control_dt", json!(1e-4)),
        ("settings.steps", json!(7)),
        ("disturbances[1].force[0]", json!(20)),
        ("rule.fuzzy.phi", json!(0.5)),
        ("label", json!("swept")),
    ]);
    let mut expected = doc();
    expected.settings = Settings { control_dt: 1e-4, steps: 7 };
    expected.disturbances[1].force[0] = 20.0;
    expected.rule = Rule::Fuzzy { phi: 0.5, gain: 2.0 };
    expected.label = "swept".into();
    assert_eq!(apply(&base, &c).unwrap(), expected);
    assert_eq!(base, doc(), "the base is not changed");

    // A whole sub-document, here switching the enum variant.
    let c =
        case(&[("rule", json!({"constant": 3.0})), ("disturbances[0]", json!({"at": 9.0, "force": [1, 1]}))]);
    let swept = apply(&base, &c).unwrap();
    assert_eq!(swept.rule, Rule::Constant(3.0));
    assert_eq!(swept.disturbances[0], Push { at: 9.0, force: [1.0, 1.0] });
}

#[test]
fn a_wrong_path_is_an_error_naming_the_segment() {
    let base = doc();
    let segment = |path: &str| match apply(&base, &case(&[(path, json!(1))])) {
        Err(SweepError::Path { path: p, segment, reason }) => {
            assert_eq!(p, path);
            (segment, reason)
        }
        other => panic!("{path}: {other:?}"),
    };
    let (seg, reason) = segment("settings.control_td");
    assert_eq!(seg, "control_td");
    assert!(reason.contains("`settings`") && reason.contains("control_dt, steps"), "{reason}");
    assert_eq!(segment("disturbances[2].at").0, "[2]");
    assert!(segment("disturbances[2].at").1.contains("2 elements"));
    assert_eq!(segment("rule.constant").0, "constant", "variant names are keys");
    assert_eq!(segment("label.x").0, "x");
    assert_eq!(segment("settings[0]").0, "[0]");
    assert_eq!(segment("settings..steps").0, "");
    let msg = apply(&base, &case(&[("settings.control_td", json!(1))])).unwrap_err().to_string();
    assert!(msg.starts_with("path `settings.control_td`: segment `control_td`"), "{msg}");
}

#[test]
fn a_type_mismatch_is_an_error_naming_the_paths() {
    let base = doc();
    for (path, value) in
        [("settings.control_dt", json!("fast")), ("settings.steps", json!(0.5)), ("label", json!(1))]
    {
        let e = apply(&base, &case(&[(path, value)])).unwrap_err();
        assert!(matches!(e, SweepError::Mismatch { ref paths, .. } if paths == &[path]), "{e}");
        assert!(e.to_string().contains(path), "{e}");
    }
}

proptest! {
    #[test]
    fn a_set_float_reads_back_bit_exactly(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL
        | proptest::num::f64::ZERO, i in 0usize..2, j in 0usize..2) {
        let c = case(&[(&format!("disturbances[{i}].force[{j}]"), json!(x))]);
        let swept = apply(&doc(), &c).unwrap();
        prop_assert_eq!(swept.disturbances[i].force[j].to_bits(), x.to_bits());
        let mut expected = doc();
        expected.disturbances[i].force[j] = x;
        prop_assert_eq!(swept, expected);
    }
}

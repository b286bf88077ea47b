//! Serde round trips (only with the `serde` feature); deserialisation
//! validates like the constructors.

#![cfg(feature = "serde")]

use biped_fuzzy::{
    FuzzySet, InferenceConfig, LinguisticVariable, Membership, PaperEtaParams, paper_eta_regulator,
};

#[test]
fn round_trips() {
    let e = paper_eta_regulator(PaperEtaParams::default()).unwrap();
    let json = serde_json::to_string(&e.inputs()[0]).unwrap();
    let back: LinguisticVariable = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, &e.inputs()[0]);
    let json = serde_json::to_string(e.config()).unwrap();
    assert_eq!(serde_json::from_str::<InferenceConfig>(&json).unwrap(), *e.config());
    let p = PaperEtaParams::default();
    assert_eq!(serde_json::from_str::<PaperEtaParams>(&serde_json::to_string(&p).unwrap()).unwrap(), p);
    let m = Membership::Trapezoid { a: 0.0, b: 1.0, c: 2.0, d: 3.0 };
    assert_eq!(serde_json::to_string(&m).unwrap(), r#"{"trapezoid":{"a":0.0,"b":1.0,"c":2.0,"d":3.0}}"#);
}

#[test]
fn deserialisation_validates() {
    let bad = r#"{"name":"NS","membership":{"triangle":{"a":0.0,"b":-1.0,"c":1.0}}}"#;
    let err = serde_json::from_str::<FuzzySet>(bad).unwrap_err().to_string();
    assert!(err.contains("fuzzy set `NS`: parameter `b` = -1"), "{err}");
    let bad =
        r#"{"name":"v","lo":1.0,"hi":0.0,"sets":[{"name":"a","membership":{"s_shape":{"a":0.0,"b":1.0}}}]}"#;
    assert!(serde_json::from_str::<LinguisticVariable>(bad).is_err());
}

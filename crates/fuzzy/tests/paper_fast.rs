//! The closed-form paper regulator equals the general exact engine: on a
//! dense sweep, for the default and for uneven membership centres, and at
//! NaN (fallback).
use biped_fuzzy::{PaperEtaParams, PaperRegulator, paper_eta_regulator};

fn agree(params: PaperEtaParams) {
    let engine = paper_eta_regulator(params).unwrap();
    let fast = PaperRegulator::new(params).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..=40_000 {
        let s = -2.0 * params.phi + 4.0 * params.phi * f64::from(i) / 40_000.0;
        worst = worst.max((engine.eval_scalar(s) - fast.eval(s)).abs());
    }
    for s in params.input_centres.map(|c| c * params.phi) {
        worst = worst.max((engine.eval_scalar(s) - fast.eval(s)).abs());
    }
    assert!(worst < 1e-12, "closed form differs by {worst:e}");
    assert_eq!(fast.eval(f64::NAN), params.fallback);
}

#[test]
fn closed_form_matches_the_engine() {
    agree(PaperEtaParams::default());
    agree(PaperEtaParams { phi: 0.37, ..PaperEtaParams::default() });
    agree(PaperEtaParams {
        input_centres: [-1.3, -0.9, -0.55, -0.3, -0.1, 0.0, 0.08, 0.35, 0.5, 0.9, 1.2],
        output_centres: [0.0, 0.1, 0.35, 0.5, 0.8, 1.0],
        phi: 1.0,
        fallback: 0.25,
        symmetric_zero: false,
    });
    agree(PaperEtaParams { symmetric_zero: true, ..PaperEtaParams::default() });
    agree(PaperEtaParams {
        input_centres: [-1.3, -0.9, -0.55, -0.3, -0.1, 0.0, 0.08, 0.35, 0.5, 0.9, 1.2],
        output_centres: [0.1, 0.2, 0.35, 0.5, 0.8, 1.0],
        phi: 0.7,
        fallback: 0.25,
        symmetric_zero: true,
    });
    let mut bad = PaperEtaParams::default();
    bad.input_centres[3] = 5.0;
    assert!(PaperRegulator::new(bad).is_err());
}

/// With a full Z triangle the regulator is zero on the sliding surface, rises
/// monotonically with |s| and keeps the paper's saturated value.
#[test]
fn symmetric_zero_vanishes_at_the_surface() {
    let p = PaperEtaParams { symmetric_zero: true, ..PaperEtaParams::default() };
    let fast = PaperRegulator::new(p).unwrap();
    assert_eq!(fast.eval(0.0), 0.0);
    let paper = PaperRegulator::new(PaperEtaParams::default()).unwrap();
    assert!((paper.eval(0.0) - 0.2 / 3.0).abs() < 1e-12);
    assert_eq!(fast.eval(1.5), paper.eval(1.5));
    let mut last = 0.0;
    for i in 1..=100 {
        let v = fast.eval(f64::from(i) / 100.0);
        assert!(v >= last - 1e-15 && v > 0.0, "not increasing at {i}: {v} < {last}");
        assert!((v - fast.eval(-f64::from(i) / 100.0)).abs() < 1e-15);
        last = v;
    }
}

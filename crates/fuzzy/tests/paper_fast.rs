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
    });
    let mut bad = PaperEtaParams::default();
    bad.input_centres[3] = 5.0;
    assert!(PaperRegulator::new(bad).is_err());
}

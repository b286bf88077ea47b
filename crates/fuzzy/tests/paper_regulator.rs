//! The η regulator of the paper: hand-computed values, symmetry,
//! monotonicity, the other defuzzifiers, parameters, and a snapshot.

use std::fmt::Write as _;

use biped_fuzzy::{
    Allowed, Defuzzifier, Engine, FuzzyError, Implication, InferenceConfig, PaperEtaParams,
    paper_eta_regulator,
};

fn regulator() -> Engine<1> {
    paper_eta_regulator(PaperEtaParams::default()).unwrap()
}

fn with_implication(implication: Implication) -> Engine<1> {
    let e = regulator();
    let config = InferenceConfig { implication, ..*e.config() };
    e.with_config(config).unwrap()
}

#[track_caller]
fn close(got: f64, want: f64) {
    assert!((got - want).abs() <= 1e-12, "got {got}, want {want}");
}

#[test]
fn structure_matches_the_paper() {
    let e = regulator();
    let names = |v: &biped_fuzzy::LinguisticVariable| {
        v.sets().iter().map(|s| s.name().to_owned()).collect::<Vec<_>>()
    };
    assert_eq!(names(&e.inputs()[0]), ["NBB", "NB", "NM", "NS", "NSS", "Z", "PSS", "PS", "PM", "PB", "PBB"]);
    assert_eq!(names(e.output()), ["Z", "PSS", "PS", "PM", "PB", "PBB"]);
    assert_eq!(e.rules().len(), 11);
    assert_eq!(e.output().universe(), (0.0, 1.0));
    assert_eq!(e.config().implication, Implication::Product);
    assert_eq!(e.config().defuzzifier, Defuzzifier::Centroid);
    // Input partition of unity on [-1, 1]: evenly spaced triangles with feet
    // at the neighbours' centres, shoulders at the ends.
    for k in -200..=200 {
        let s = f64::from(k) * 0.005;
        let sum: f64 = e.inputs()[0].fuzzify(s).iter().sum();
        close(sum, 1.0);
    }
}

/// s = 0: only Z fires (μ_Z(0) = 1; NSS and PSS have their feet at 0).
/// The output is the Z half-triangle on [0, 0.2], height 1 at 0:
/// centroid = 0.2 / 3 = 0.066667.
#[test]
fn hand_value_at_zero() {
    close(regulator().eval_scalar(0.0), 0.2 / 3.0);
}

/// |s| ≥ φ: only PBB fires (μ_PBB = 1, PB has its foot at 1). The output is the
/// PBB half-triangle on [0.8, 1], height 1 at 1: centroid = 1 − 0.2/3 = 0.933333.
#[test]
fn hand_value_at_and_beyond_one() {
    let e = regulator();
    for s in [1.0, 1.2, 5.0, 1e9, f64::INFINITY] {
        close(e.eval_scalar(s), 1.0 - 0.2 / 3.0);
        close(e.eval_scalar(-s), 1.0 - 0.2 / 3.0);
    }
}

/// s = 0.1 (half-way between Z and PSS): μ_Z = μ_PSS = 0.5 (same for -0.1
/// with NSS, which also concludes PSS).
///
/// Product implication: 0.5·Z(y) = 0.5 − 2.5y on [0, 0.2] and 0.5·PSS(y) =
/// 2.5y on [0, 0.2], 1 − 2.5y on [0.2, 0.4]. They cross at y = 0.1 (μ = 0.25),
/// so the aggregate is 0.5 → 0.25 on [0, .1], 0.25 → 0.5 on [.1, .2],
/// 0.5 → 0 on [.2, .4].
///   area   = 0.0375 + 0.0375 + 0.05 = 0.125
///   moment = h/6·(m0(2x0+x1) + m1(x0+2x1)) summed
///          = 0.1/6·(0.5·0.1 + 0.25·0.2) + 0.1/6·(0.25·0.4 + 0.5·0.5) + 0.2/6·(0.5·0.8)
///          = (0.01 + 0.035 + 0.08)/6 = 0.125/6
///   centroid = 1/6 = 0.166667.
#[test]
fn hand_value_between_two_sets_product() {
    let e = regulator();
    close(e.eval_scalar(0.1), 1.0 / 6.0);
    close(e.eval_scalar(-0.1), 1.0 / 6.0);
    let agg = e.infer([0.1]);
    close(agg.area(), 0.125);
    let w = agg.strengths();
    close(w[0], 0.5);
    close(w[1], 0.5);
    assert!(w[2..].iter().all(|&v| v == 0.0));
    // Bisector: half area 0.0625, reached on [0.1, 0.2] where μ = 0.25 + 2.5u:
    // 0.0375 + 0.25u + 1.25u² = 0.0625 → u = 0.1(√3 − 1) → y = 0.1·√3.
    close(agg.bisector().unwrap(), 0.1 * 3f64.sqrt());
    // Mean of maximum: the maximum 0.5 is reached at y = 0 and y = 0.2 only.
    close(agg.mean_of_maximum().unwrap(), 0.1);
}

/// Same input with min implication: min(0.5, Z) is 0.5 on [0, 0.1] then
/// falls to 0 at 0.2; min(0.5, PSS) rises to 0.5 at 0.1, is 0.5 up to 0.3, then
/// falls to 0 at 0.4. The max is 0.5 on [0, 0.3], then falls to 0 at 0.4.
///   area   = 0.15 + 0.025 = 0.175
///   moment = 0.5·0.3²/2 + 0.1/6·(0.5·(0.6 + 0.4)) = 0.0225 + 0.1/12 = 37/1200
///   centroid = 37/210 = 0.176190; mean of maximum = 0.15 (plateau [0, 0.3]).
#[test]
fn hand_value_between_two_sets_min() {
    let e = with_implication(Implication::Min);
    close(e.eval_scalar(0.1), 37.0 / 210.0);
    close(e.infer([0.1]).area(), 0.175);
    close(e.eval_with([0.1], Defuzzifier::MeanOfMaximum), 0.15);
    // Half area 0.0875 lies on the plateau: 0.5·y = 0.0875 → y = 0.175.
    close(e.eval_with([0.1], Defuzzifier::Bisector), 0.175);
}

/// s = ±0.5: PS and PM (or NS and NM) fire at 0.5 each; the aggregate is
/// symmetric about 0.5, so centroid = bisector = mean of maximum = 0.5
/// (the maximum 0.25·2 = 0.5 is reached at 0.4 and 0.6).
#[test]
fn hand_value_at_half() {
    let e = regulator();
    for s in [0.5, -0.5] {
        close(e.eval_scalar(s), 0.5);
        close(e.eval_with([s], Defuzzifier::Bisector), 0.5);
        close(e.eval_with([s], Defuzzifier::MeanOfMaximum), 0.5);
    }
}

/// On a set centre k·0.2 (k = 1 … 4) one full triangle fires: η = k·0.2.
#[test]
fn set_centres_map_to_output_centres() {
    let e = regulator();
    for k in 1..=4 {
        let c = f64::from(k) * 0.2;
        close(e.eval_scalar(c), c);
        close(e.eval_scalar(-c), c);
    }
}

#[test]
fn bisector_and_mean_of_maximum_at_the_ends() {
    let e = regulator();
    // Z half-triangle μ = 1 − 5y: ∫_0^y = y − 2.5y² = 0.05 → y = 0.2(1 − 1/√2).
    let b0 = 0.2 * (1.0 - 0.5_f64.sqrt());
    close(e.eval_with([0.0], Defuzzifier::Bisector), b0);
    close(e.eval_with([0.0], Defuzzifier::MeanOfMaximum), 0.0);
    close(e.eval_with([1.0], Defuzzifier::Bisector), 1.0 - b0);
    close(e.eval_with([1.0], Defuzzifier::MeanOfMaximum), 1.0);
    // Every defuzzifier stays in the universe and is even in s.
    for k in -300..=300 {
        let s = f64::from(k) * 0.005;
        for d in [Defuzzifier::Centroid, Defuzzifier::Bisector, Defuzzifier::MeanOfMaximum] {
            let v = e.eval_with([s], d);
            assert!((0.0..=1.0).contains(&v), "{d:?} at {s}: {v}");
            assert_eq!(v, e.eval_with([-s], d), "{d:?} not even at {s}");
        }
    }
}

#[test]
fn symmetric_in_s() {
    for imp in [Implication::Product, Implication::Min] {
        let e = with_implication(imp);
        for k in 0..=30_000 {
            let s = f64::from(k) * 1e-4 - 1.5;
            assert_eq!(e.eval_scalar(s), e.eval_scalar(-s), "{imp:?}: η(−s) ≠ η(s) at s = {s}");
        }
    }
}

#[test]
fn non_decreasing_in_abs_s() {
    for imp in [Implication::Product, Implication::Min] {
        let e = with_implication(imp);
        let mut prev = e.eval_scalar(0.0);
        for k in 1..=15_000 {
            let s = f64::from(k) * 1e-4;
            let eta = e.eval_scalar(s);
            assert!(eta >= prev - 1e-12, "{imp:?}: η decreases at s = {s}: {prev} → {eta}");
            prev = eta;
        }
        // And it actually spans the range between the two end values.
        close(e.eval_scalar(0.0), 0.2 / 3.0);
        close(prev, 1.0 - 0.2 / 3.0);
    }
}

#[test]
fn phi_scales_the_input() {
    let unit = regulator();
    let phi = 0.05;
    let scaled = paper_eta_regulator(PaperEtaParams { phi, ..PaperEtaParams::default() }).unwrap();
    for k in -150..=150 {
        let s_over_phi = f64::from(k) * 0.01;
        let a = unit.eval_scalar(s_over_phi);
        let b = scaled.eval_scalar(s_over_phi * phi);
        assert!((a - b).abs() < 1e-12, "at s/φ = {s_over_phi}: {a} vs {b}");
    }
}

#[test]
fn evenly_spaced_params() {
    let even = PaperEtaParams::evenly_spaced(0.2);
    for (a, b) in even.input_centres.iter().zip(PaperEtaParams::default().input_centres) {
        close(*a, b);
    }
    assert_eq!(even.output_centres, PaperEtaParams::default().output_centres);
    let wide = paper_eta_regulator(PaperEtaParams::evenly_spaced(0.4)).unwrap();
    close(wide.eval_scalar(0.2), 1.0 / 6.0);
    close(wide.eval_scalar(2.0), 1.0 - 0.2 / 3.0);
}

#[test]
fn nan_input_gives_the_fallback() {
    let e = regulator();
    assert_eq!(e.eval_scalar(f64::NAN), 0.0);
    assert!(!e.infer([f64::NAN]).fired());
    let e = paper_eta_regulator(PaperEtaParams { fallback: 0.25, ..PaperEtaParams::default() }).unwrap();
    for d in [Defuzzifier::Centroid, Defuzzifier::Bisector, Defuzzifier::MeanOfMaximum] {
        assert_eq!(e.eval_with([f64::NAN], d), 0.25);
    }
}

#[test]
fn bad_params_are_rejected() {
    let err = paper_eta_regulator(PaperEtaParams { phi: 0.0, ..PaperEtaParams::default() }).unwrap_err();
    assert_eq!(
        err,
        FuzzyError::InvalidParameter { param: "phi", index: None, value: 0.0, allowed: Allowed::Positive }
    );
    let mut p = PaperEtaParams::default();
    p.input_centres[3] = p.input_centres[2];
    let err = paper_eta_regulator(p).unwrap_err();
    assert_eq!(
        err,
        FuzzyError::InvalidParameter {
            param: "input_centres",
            index: Some(3),
            value: -0.6,
            allowed: Allowed::GreaterThan { param: "the previous centre", value: -0.6 }
        }
    );
    assert_eq!(
        err.to_string(),
        "parameter `input_centres`[3] = -0.6 is not allowed; expected a number > `the previous centre` (= -0.6)"
    );
    let mut p = PaperEtaParams::default();
    p.output_centres[5] = f64::NAN;
    assert!(matches!(
        paper_eta_regulator(p),
        Err(FuzzyError::InvalidParameter {
            param: "output_centres",
            index: Some(5),
            allowed: Allowed::Finite,
            ..
        })
    ));
    assert!(matches!(
        paper_eta_regulator(PaperEtaParams { fallback: f64::INFINITY, ..PaperEtaParams::default() }),
        Err(FuzzyError::InvalidParameter { param: "fallback", .. })
    ));
}

#[test]
fn snapshot_eta_table() {
    let e = regulator();
    let mut table = String::from("  s/phi       eta\n");
    for k in -15..=15 {
        let s = f64::from(k) / 10.0;
        writeln!(table, "{s:>7.1}  {:.6}", e.eval_scalar(s)).unwrap();
    }
    insta::assert_snapshot!("paper_eta_table", table);
}

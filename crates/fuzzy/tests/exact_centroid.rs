//! The exact (piecewise-linear) centroid, bisector and area against a
//! dense-grid numerical integral of the aggregate recomputed by definition.

use crate::common::{grid, reference_mu, reference_strengths};
use biped_fuzzy::{
    AndOperator, Defuzzifier, Engine, FuzzySet, Implication, InferenceConfig, LinguisticVariable, Membership,
    PaperEtaParams, Rule, paper_eta_regulator,
};
use proptest::prelude::*;

const GRID_CELLS: usize = 200_000;

fn paper(implication: Implication) -> Engine<1> {
    let e = paper_eta_regulator(PaperEtaParams::default()).unwrap();
    let config = InferenceConfig { implication, ..*e.config() };
    e.with_config(config).unwrap()
}

/// Compares the engine with the grid at `x`; `tol` is absolute on the output axis.
fn check_against_grid<const N: usize>(
    engine: &Engine<N>,
    x: [f64; N],
    tol: f64,
) -> Result<(), TestCaseError> {
    let w = reference_strengths(engine, x);
    let agg = engine.infer(x);
    for (a, b) in agg.strengths().iter().zip(&w) {
        prop_assert!((a - b).abs() <= 1e-15, "strengths {:?} vs reference {:?}", agg.strengths(), w);
    }
    let (lo, hi) = engine.output().universe();
    // The exact pieces reproduce the definition pointwise.
    let mut pieces = 0;
    agg.for_each_piece(|p| {
        pieces += 1;
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let y = p.x0 + t * (p.x1 - p.x0);
            let on_piece = p.mu0 + t * (p.mu1 - p.mu0);
            let want = reference_mu(engine, &w, y);
            assert!((on_piece - want).abs() <= 1e-12, "piece {p:?} at {y}: {on_piece} vs {want}");
        }
    });
    match grid(|y| reference_mu(engine, &w, y), lo, hi, GRID_CELLS) {
        None => {
            prop_assert!(agg.centroid().is_none() || agg.area() < 1e-12);
            prop_assert_eq!(engine.eval(x), engine.config().fallback);
        }
        Some(g) => {
            let area = agg.area();
            prop_assert!(pieces > 0);
            prop_assert!((area - g.area).abs() <= 1e-7 * (hi - lo), "area {area} vs grid {}", g.area);
            let c = agg.centroid().expect("positive area");
            prop_assert!((c - g.centroid).abs() <= tol, "centroid {c} vs grid {} at {x:?}", g.centroid);
            prop_assert_eq!(engine.eval_with(x, Defuzzifier::Centroid), c);
            let b = agg.bisector().expect("positive area");
            prop_assert!(
                (b - g.bisector).abs() <= 10.0 * tol,
                "bisector {b} vs grid {} at {x:?}",
                g.bisector
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn paper_regulator_product_matches_grid(s in -1.6_f64..1.6) {
        check_against_grid(&paper(Implication::Product), [s], 1e-6)?;
    }

    #[test]
    fn paper_regulator_min_matches_grid(s in -1.6_f64..1.6) {
        check_against_grid(&paper(Implication::Min), [s], 1e-6)?;
    }
}

/// A random membership function with breakpoints in `[lo, hi]`, gaps ≥ 0.05
/// between distinct breakpoints, shoulders included.
fn membership(lo: f64, hi: f64) -> impl Strategy<Value = Membership> {
    let p = move || lo..hi;
    (0..6_u8, p(), p(), p(), p()).prop_map(move |(kind, a, b, c, d)| {
        let mut v = [a, b, c, d];
        v.sort_by(f64::total_cmp);
        for i in 1..4 {
            v[i] = v[i].max(v[i - 1] + 0.05);
        }
        let [a, b, c, d] = v;
        match kind {
            0 => Membership::Triangle { a, b, c },
            1 => Membership::Triangle { a, b: a, c },
            2 => Membership::Triangle { a, b: c, c },
            3 => Membership::Trapezoid { a, b, c, d },
            4 => Membership::SShape { a, b },
            _ => Membership::ZShape { a, b },
        }
    })
}

/// Up to `n` random sets with breakpoints in [-2, 12]; the output universe is
/// [0, 10], so output sets may stick out of it (or miss it: rejected).
fn variable(n: usize) -> impl Strategy<Value = Vec<Membership>> {
    proptest::collection::vec(membership(-2.0, 12.0), 1..=n)
}

#[derive(Debug, Clone)]
struct RandomSystem {
    inputs: [Vec<Membership>; 2],
    outputs: Vec<Membership>,
    rules: Vec<([Option<usize>; 2], usize)>,
    and: AndOperator,
    implication: Implication,
}

fn system() -> impl Strategy<Value = RandomSystem> {
    (
        variable(4),
        variable(4),
        variable(6),
        proptest::collection::vec((0..5_usize, 0..5_usize, 0..6_usize), 1..10),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(i0, i1, outputs, raw, and_min, imp_min)| {
            let rules = raw
                .into_iter()
                .map(|(a, b, c)| {
                    // Index == len means "don't care"; wrap the rest into range.
                    let pick = |k: usize, n: usize| if k == n { None } else { Some(k % n) };
                    ([pick(a, i0.len()), pick(b, i1.len())], c % outputs.len())
                })
                .filter(|(ante, _)| ante.iter().any(Option::is_some))
                .collect();
            RandomSystem {
                inputs: [i0, i1],
                outputs,
                rules,
                and: if and_min { AndOperator::Min } else { AndOperator::Product },
                implication: if imp_min { Implication::Min } else { Implication::Product },
            }
        })
}

fn build(sys: &RandomSystem) -> Option<Engine<2>> {
    let var = |name: &str, lo: f64, hi: f64, ms: &[Membership]| {
        let sets =
            ms.iter().enumerate().map(|(i, m)| FuzzySet::new(format!("{name}{i}"), *m).unwrap()).collect();
        LinguisticVariable::new(name, lo, hi, sets).unwrap()
    };
    let inputs = [var("a", -2.0, 12.0, &sys.inputs[0]), var("b", -2.0, 12.0, &sys.inputs[1])];
    let output = var("y", 0.0, 10.0, &sys.outputs);
    let rules = sys.rules.iter().map(|&(ante, c)| Rule::new(ante, c)).collect();
    let config = InferenceConfig {
        and: sys.and,
        implication: sys.implication,
        defuzzifier: Defuzzifier::Centroid,
        fallback: -1.0,
    };
    // Some random systems are legitimately rejected (output set outside the
    // universe, empty rule base): skip those.
    Engine::new(inputs, output, rules, config).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_systems_match_grid(sys in system(), x0 in -3.0_f64..13.0, x1 in -3.0_f64..13.0) {
        let Some(engine) = build(&sys) else { return Ok(()) };
        // Output universe is 10 wide: same relative accuracy as 1e-6 on [0, 1].
        check_against_grid(&engine, [x0, x1], 1e-5)?;
    }
}

#[test]
fn many_overlapping_output_sets_both_implications() {
    // Eight wide, heavily overlapping sets: many crossings per elementary interval.
    let outputs: Vec<FuzzySet> = (0..8)
        .map(|i| {
            let c = f64::from(i);
            FuzzySet::new(format!("o{i}"), Membership::Triangle { a: c - 3.0, b: c + 0.3, c: c + 4.0 })
                .unwrap()
        })
        .collect();
    let inputs: Vec<FuzzySet> = (0..8)
        .map(|i| {
            let c = f64::from(i);
            FuzzySet::new(format!("i{i}"), Membership::Trapezoid { a: c - 2.0, b: c - 0.5, c, d: c + 2.5 })
                .unwrap()
        })
        .collect();
    let input = LinguisticVariable::new("x", 0.0, 7.0, inputs).unwrap();
    let output = LinguisticVariable::new("y", 0.0, 7.0, outputs).unwrap();
    let rules: Vec<Rule<1>> = (0..8).map(|i| Rule::siso(i, (i * 3) % 8)).collect();
    for implication in [Implication::Min, Implication::Product] {
        let config = InferenceConfig { implication, ..InferenceConfig::mamdani(0.0) };
        let engine = Engine::new([input.clone()], output.clone(), rules.clone(), config).unwrap();
        for k in 0..=70 {
            let x = f64::from(k) * 0.1;
            check_against_grid(&engine, [x], 1e-6).unwrap();
        }
    }
}

//! The hot path (inference + every defuzzifier) performs no heap allocation.
//!
//! `assert_no_alloc` replaces the global allocator of this test binary and
//! aborts the process if the guarded closure allocates or frees.

use assert_no_alloc::assert_no_alloc;
use biped_fuzzy::{Defuzzifier, Implication, InferenceConfig, PaperEtaParams, paper_eta_regulator};

// `assert_no_alloc` checks in debug builds only (no allocator to install in release).
#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

#[test]
fn evaluation_does_not_allocate() {
    let product = paper_eta_regulator(PaperEtaParams::default()).unwrap();
    let min = product
        .clone()
        .with_config(InferenceConfig { implication: Implication::Min, ..*product.config() })
        .unwrap();
    let inputs: Vec<f64> =
        (-160..=160).map(|k| f64::from(k) * 0.01).chain([f64::NAN, f64::INFINITY]).collect();
    let mut checksum = 0.0;
    assert_no_alloc(|| {
        for e in [&product, &min] {
            for &s in &inputs {
                for d in [Defuzzifier::Centroid, Defuzzifier::Bisector, Defuzzifier::MeanOfMaximum] {
                    checksum += e.eval_with([s], d);
                }
                let agg = e.infer([s]);
                checksum += agg.area() + agg.height() + agg.mu(0.5);
                agg.for_each_piece(|p| checksum += p.area());
            }
        }
    });
    assert!(checksum.is_finite());
}

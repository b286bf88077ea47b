//! Timing of one evaluation of the paper's η regulator.

use std::hint::black_box;

use biped_fuzzy::{Implication, InferenceConfig, PaperEtaParams, PaperRegulator, paper_eta_regulator};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let engine = paper_eta_regulator(PaperEtaParams::default()).expect("default parameters are valid");
    let mut group = c.benchmark_group("paper_eta_regulator");
    // Between two sets (two rules fire) and on a set centre (one rule fires).
    group.bench_function("eval_centroid/s=0.37", |b| b.iter(|| engine.eval_scalar(black_box(0.37))));
    group.bench_function("eval_centroid/s=0.4", |b| b.iter(|| engine.eval_scalar(black_box(0.4))));
    let min_engine = engine
        .clone()
        .with_config(InferenceConfig { implication: Implication::Min, ..*engine.config() })
        .expect("valid config");
    group.bench_function("eval_centroid_min_implication/s=0.37", |b| {
        b.iter(|| min_engine.eval_scalar(black_box(0.37)))
    });
    let fast = PaperRegulator::new(PaperEtaParams::default()).expect("default parameters are valid");
    group.bench_function("closed_form/s=0.37", |b| b.iter(|| fast.eval(black_box(0.37))));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

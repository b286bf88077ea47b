//! Sweep throughput: 16 one-cycle fuzzy-SMC cases (the model-error sweep,
//! `fixtures/sweeps/uncertainty.ron`, cut to one cycle) through the real
//! sweep runner (CSV streamed to a temporary file), with 1 and 2 jobs.
use biped_study::sweep::Sweep;
use biped_sweep::RunOptions;
use criterion::{Criterion, criterion_group, criterion_main};
use std::path::Path;

fn bench(c: &mut Criterion) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/sweeps/uncertainty.ron");
    let mut sweep = Sweep::load(&spec).unwrap();
    sweep.set_cycles(1).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench.csv");
    let mut group = c.benchmark_group("sweep_16_cases_1_cycle");
    group.sample_size(10);
    for jobs in [1, 2] {
        group.bench_function(format!("jobs_{jobs}"), |b| {
            b.iter(|| {
                let options = RunOptions { jobs, ..RunOptions::default() };
                biped_sweep::run(
                    &sweep.cases,
                    &Sweep::columns(),
                    &out,
                    &options,
                    |c| sweep.run_case(c),
                    |_| {},
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

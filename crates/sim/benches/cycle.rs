//! A full 3.5 s gait cycle at 1 kHz (forward gait, nominal robot), for the
//! fuzzy and the boundary-layer sliding modes, with the default of one RK4 step
//! per control period, evaluating the plan live and from a
//! `ReferenceTable`.
mod common;

use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let (robot, plan) = common::robot_and_plan();
    let mut group = c.benchmark_group("cycle_1khz");
    group.sample_size(20);
    for name in ["fuzzy", "smc-bl"] {
        let params = common::controller(name);
        let sim = common::simulation(&plan, &robot);
        group.bench_function(name, |b| {
            b.iter(|| {
                let (ssp, dsp) = common::controllers(&params);
                sim.run(ssp, dsp, |_| {})
            })
        });
        let table = biped_sim::ReferenceTable::new(&plan, 1e-3).unwrap();
        let tabulated = common::simulation(&plan, &robot).with_references(&table).unwrap();
        group.bench_function(format!("{name}_tabulated"), |b| {
            b.iter(|| {
                let (ssp, dsp) = common::controllers(&params);
                tabulated.run(ssp, dsp, |_| {})
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Planning cost: building a one-cycle plan (splines, pendulum, feasibility
//! check on a 10 ms grid) and evaluating the reference at a time (what a
//! controller does every control step).
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    c.bench_function("plan_one_cycle", |b| b.iter(|| GaitPlan::new(&robot, black_box(&p), 1).unwrap()));
    let plan = GaitPlan::new(&robot, &p, 3).unwrap();
    c.bench_function("reference_ssp", |b| b.iter(|| plan.reference(black_box(5.3)).unwrap()));
    c.bench_function("reference_dsp", |b| b.iter(|| plan.reference(black_box(3.8)).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);

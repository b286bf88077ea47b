//! Planning cost: building a one-cycle plan (splines, pendulum, feasibility
//! check on a 10 ms grid), evaluating the reference at a time (what a
//! controller does every control step), on a plain plan and on one with a
//! step change, and making a step change.
use biped_gait::{GaitParams, GaitPlan, StepChange};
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
    // a step change in the first single support: landing at 2.2 s instead
    // of 3.5 s, 0.1 m further, under 20 N (the plan is 1.3 s shorter)
    let h = p.hip_height;
    let change = StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 };
    c.bench_function("stepped_from", |b| {
        b.iter(|| plan.stepped_from(black_box(1.466), change, 20.0, h, [0.0, 0.0]).unwrap())
    });
    let stepped = plan.stepped_from(1.466, change, 20.0, h, [0.0, 0.0]).unwrap();
    c.bench_function("reference_stepped_swing", |b| b.iter(|| stepped.reference(black_box(1.9)).unwrap()));
    c.bench_function("reference_stepped_ssp", |b| {
        b.iter(|| stepped.reference(black_box(5.3 - 1.3)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! One closed-loop step (fuzzy SMC control + one RK4 plant step + contact
//! check + metrics) in the single and in the double support, on the
//! tabulated forward gait with the nominal robot. Measured with
//! `iter_custom`: runs are started outside the timing and stepped to the
//! phase first. `+layer`: the same with the push-response layer on
//! (`settings.replan`, no push, so no re-plan: the per-step cost of the
//! estimator, the hip Jacobian and the feedforward).
mod common;

use biped_sim::{ReferenceTable, Replanning, SimSettings, Simulation};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::{Duration, Instant};

fn bench(c: &mut Criterion) {
    let (robot, plan) = common::robot_and_plan();
    let table = ReferenceTable::new(&plan, 1e-3).unwrap();
    let params = common::controller("fuzzy");
    let plain = common::simulation(&plan, &robot).with_references(&table).unwrap();
    let layer = SimSettings { replan: Some(Replanning::default()), ..SimSettings::default() };
    let layered =
        Simulation::new(&plan, &robot, &robot, layer, vec![]).unwrap().with_references(&table).unwrap();
    let mut group = c.benchmark_group("closed_loop_step");
    // (phase, samples to skip first, steps available in the phase)
    let cases = [("dsp", 5usize, 690u64), ("ssp", 800, 2600)];
    for ((name, skip, room), (sim, suffix)) in
        cases.iter().flat_map(|c| [(c, (&plain, "")), (c, (&layered, "+layer"))])
    {
        let (skip, room) = (*skip, *room);
        group.bench_function(format!("{name}{suffix}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let (ssp, dsp) = common::controllers(&params);
                    let mut run = sim.start(ssp, dsp);
                    for _ in 0..skip {
                        run.step();
                    }
                    let m = left.min(room);
                    let t0 = Instant::now();
                    for _ in 0..m {
                        black_box(run.step());
                    }
                    total += t0.elapsed();
                    left -= m;
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

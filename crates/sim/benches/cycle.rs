//! A full 3.5 s gait cycle at 1 kHz (forward gait, nominal robot), for the
//! fuzzy and the boundary-layer sliding modes, with the default of one RK4 step
//! per control period, evaluating the plan live and from a
//! `ReferenceTable`.
use biped_control::{AnyController, ControllerParams};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use biped_sim::{SimSettings, Simulation};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    let mut group = c.benchmark_group("cycle_1khz");
    group.sample_size(20);
    for name in ["fuzzy", "smc-bl"] {
        let path = format!("{}/../../fixtures/control/{name}.ron", env!("CARGO_MANIFEST_DIR"));
        let params: ControllerParams = ron::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let sim = || {
            Simulation::new(
                &plan,
                &robot,
                &robot,
                AnyController::new(&params).unwrap(),
                AnyController::new(&params).unwrap(),
                SimSettings::default(),
                vec![],
            )
            .unwrap()
        };
        group.bench_function(name, |b| b.iter(|| sim().run(|_| {})));
        let table = biped_sim::ReferenceTable::new(&plan, 1e-3).unwrap();
        group.bench_function(format!("{name}_tabulated"), |b| {
            b.iter(|| sim().with_references(&table).unwrap().run(|_| {}))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! One control step of each controller (fixtures) in each phase of the
//! biped: SSP (6 coordinates, terms from the model) and DSP (5 reduced
//! coordinates, terms from the natural orthogonal complement). The model
//! evaluation is timed separately from the control law.
use biped_control::{
    Adaptive, AnyController, Controller, ControllerParams, DynamicsTerms, PerJoint, ScaleAdaptation,
    Setpoint, SharedScale, State,
};
use biped_core::Side;
use biped_model::{Robot, Vector7};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector6};
use std::hint::black_box;

fn load(name: &str) -> ControllerParams {
    let path = format!("{}/../../fixtures/control/{name}", env!("CARGO_MANIFEST_DIR"));
    ron::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn bench(c: &mut Criterion) {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let ssp = robot.ssp(Side::Left);
    let q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let qd = Vector6::new(0.3, -0.2, 0.5, -0.4, 0.7, 0.1);
    let terms6 = ssp.terms(&q, &qd);
    let x6 = State { q, qd };
    let r6 = Setpoint { q: q * 1.01, qd: qd * 0.9, qdd: Vector6::repeat(0.2) };
    let dsp = robot.dsp(Side::Left);
    let q7 = Vector7::from_column_slice(&[-0.1, 1.5, 0.3, 2.9, -0.4, 1.8, 0.05]);
    let psi = dsp.orthogonal_complement(&q7).unwrap();
    let bd = SVector::<f64, 5>::new(-0.2, 0.3, -0.2, 0.5, 0.1);
    let qd7 = psi * bd;
    let red = dsp.reduced(&q7, &qd7).unwrap();
    let terms5 = DynamicsTerms { mass: red.mass, coriolis: red.coriolis, gravity: red.gravity };
    let b = SVector::<f64, 5>::from_fn(|i, _| q7[biped_model::INDEPENDENT[i]]);
    let x5 = State { q: b, qd: bd };
    let r5 = Setpoint { q: b * 1.01, qd: bd * 0.9, qdd: SVector::repeat(0.2) };
    c.bench_function("model_terms_ssp", |bch| bch.iter(|| ssp.terms(black_box(&q), black_box(&qd))));
    c.bench_function("model_terms_dsp_reduced", |bch| {
        bch.iter(|| dsp.reduced(black_box(&q7), black_box(&qd7)))
    });
    for name in ["ctm", "smc", "smc-bl", "fuzzy", "slotine-li"] {
        let p = load(&format!("{name}.ron"));
        let mut c6 = AnyController::<6>::new(&p).unwrap();
        c.bench_function(&format!("step_{name}_ssp"), |bch| {
            bch.iter(|| c6.step(black_box(&terms6), black_box(&x6), black_box(&r6), 1e-3))
        });
        let mut c5 = AnyController::<5>::new(&p).unwrap();
        c.bench_function(&format!("step_{name}_dsp"), |bch| {
            bch.iter(|| c5.step(black_box(&terms5), black_box(&x5), black_box(&r5), 1e-3))
        });
    }
    // the scale-adaptation wrapper around the fuzzy SMC (one shared estimate);
    // a small γ keeps â inside its bounds over criterion's iterations
    let fuzzy = load("fuzzy.ron");
    let law = ScaleAdaptation { gain: 1e-6, initial: 1.0, min: 0.1, max: 10.0 };
    let scale = SharedScale::new(law.initial);
    let lambda = PerJoint::All(10.0);
    let mut a6 =
        Adaptive::new(AnyController::<6>::new(&fuzzy).unwrap(), &law, &lambda, scale.clone()).unwrap();
    c.bench_function("step_fuzzy_adaptive_ssp", |bch| {
        bch.iter(|| a6.step(black_box(&terms6), black_box(&x6), black_box(&r6), 1e-3))
    });
    let mut a5 = Adaptive::new(AnyController::<5>::new(&fuzzy).unwrap(), &law, &lambda, scale).unwrap();
    c.bench_function("step_fuzzy_adaptive_dsp", |bch| {
        bch.iter(|| a5.step(black_box(&terms5), black_box(&x5), black_box(&r5), 1e-3))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

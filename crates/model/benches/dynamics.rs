//! Hot paths of the model: SSP `M + Cq̇ + G`, SSP forward dynamics, DSP
//! constrained forward dynamics, DSP reduced matrices.
use biped_core::Side;
use biped_model::{Foot, Leg, Link, Robot, RobotParams, Vector7};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector6};
use std::hint::black_box;

fn robot() -> Robot {
    let link = |m: f64, l: f64, i: f64| Link { length: l, mass: m, inertia: i, com: l / 2.0 };
    let leg = Leg {
        thigh: link(1.0, 0.5, 0.021),
        shank: link(1.0, 0.5, 0.021),
        foot: Foot { heel: 0.05, toe: 0.15, mass: 0.2, inertia: 1e-3 },
    };
    Robot::new(RobotParams {
        gravity: 9.81,
        trunk: link(10.0, 0.5, 0.208),
        left: leg,
        right: leg,
        motors: None,
    })
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let r = robot();
    let ssp = r.ssp(Side::Left);
    let dsp = r.dsp(Side::Left);
    let q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let qd = Vector6::new(0.3, -0.2, 0.5, -0.4, 0.7, 0.1);
    let tau = Vector6::new(5.0, -3.0, 1.0, 0.5, 0.1, -2.0);
    c.bench_function("ssp_terms_m_c_g", |b| b.iter(|| ssp.terms(black_box(&q), black_box(&qd))));
    c.bench_function("ssp_mass_bias", |b| {
        b.iter(|| {
            let m = ssp.mass_matrix(black_box(&q));
            let h = ssp.bias(black_box(&q), black_box(&qd));
            (m, h)
        })
    });
    c.bench_function("ssp_forward_dynamics", |b| {
        b.iter(|| ssp.forward_dynamics(black_box(&q), black_box(&qd), black_box(&tau), &[]))
    });
    let q7 = Vector7::from_column_slice(&[-0.1, 1.5, 0.3, 2.9, -0.4, 1.8, 0.05]);
    // A velocity that satisfies the heel constraint.
    let psi = dsp.orthogonal_complement(&q7).unwrap();
    let qd7 = psi * SVector::<f64, 5>::new(-0.2, 0.3, -0.2, 0.5, 0.1);
    let u = SVector::<f64, 6>::new(5.0, -3.0, 1.0, 0.5, 0.1, -2.0);
    c.bench_function("dsp_constrained_dynamics", |b| {
        b.iter(|| dsp.constrained_dynamics(black_box(&q7), black_box(&qd7), black_box(&u), &[], None, 0.0))
    });
    c.bench_function("dsp_reduced", |b| b.iter(|| dsp.reduced(black_box(&q7), black_box(&qd7))));
}

criterion_group!(benches, bench);
criterion_main!(benches);

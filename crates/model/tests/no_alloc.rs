//! The hot paths of the model allocate nothing: SSP forward and inverse
//! dynamics, DSP constrained dynamics and the reduced model, points,
//! Jacobians and the ZMP (the global allocator aborts the test otherwise).
mod common;

use assert_no_alloc::assert_no_alloc;
use biped_core::Side;
use biped_model::{Landmark, PointForce, Vector5};
use nalgebra::{SVector, Vector2, Vector6};

// `assert_no_alloc` checks in debug builds only (no allocator to install in release).
#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

#[test]
fn hot_paths_do_not_allocate() {
    let robot = common::paper();
    let ssp = robot.ssp(Side::Left);
    let dsp = robot.dsp(Side::Right);
    let q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let qd = Vector6::new(0.3, -0.2, 0.5, -0.4, 0.7, 0.1);
    let tau = Vector6::new(5.0, -3.0, 1.0, 0.5, 0.1, -2.0);
    let q7 = biped_model::Vector7::from_column_slice(&[-0.1, 1.5, 0.3, 2.9, -0.4, 1.8, 0.05]);
    let psi = dsp.orthogonal_complement(&q7).unwrap();
    let qd7 = psi * Vector5::new(-0.2, 0.3, -0.2, 0.5, 0.1);
    let push = [PointForce { at: Landmark::Hip, force: Vector2::new(20.0, 0.0) }];
    let mut sum = 0.0;
    assert_no_alloc(|| {
        let qdd = ssp.forward_dynamics(&q, &qd, &tau, &push);
        sum += qdd.sum() + ssp.inverse_dynamics(&q, &qd, &qdd).sum();
        sum += ssp.zmp(&q, &qd, &qdd, 0.0) + ssp.ground_reaction(&q, &qd, &qdd, &push, 0.0).cop;
        sum += ssp.mass_matrix(&q).sum() + ssp.bias(&q, &qd).sum();
        sum += ssp.landmark_jacobian(Landmark::SwingAnkle, &q).sum()
            + ssp.landmark_jdot_qdot(Landmark::SwingAnkle, &q, &qd).sum();
        let acc = dsp.constrained_dynamics(&q7, &qd7, &SVector::<f64, 6>::repeat(1.0), &push, None, 0.0);
        sum += acc.qdd.sum() + acc.heel_force.sum();
        sum += dsp.ground_reactions(&q7, &qd7, &acc, &push, 0.0).cop;
        let red = dsp.reduced(&q7, &qd7).unwrap();
        sum += red.mass.sum() + red.bias(&Vector5::repeat(0.1)).sum();
        let u = dsp.split_torque(&red, &Vector5::repeat(1.0), &biped_model::TorqueSplit::default()).unwrap();
        sum += u.sum();
    });
    assert!(sum.is_finite());
}

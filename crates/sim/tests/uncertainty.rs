//! The real robot of an uncertainty: masses and inertias scaled per body,
//! geometry unchanged, so the mass matrix scales exactly when the error is
//! uniform and the kinematics do not change.
use biped_model::{Landmark, Robot, RobotParams};
use biped_sim::Uncertainty;
use nalgebra::Vector6;

#[test]
fn uniform_uncertainty_scales_the_dynamics_and_keeps_the_kinematics() {
    let p: RobotParams = ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap();
    let nominal = Robot::new(p).unwrap();
    let real = Robot::new(Uncertainty::uniform(1.0).apply(&p)).unwrap();
    assert!((real.params().total_mass() - 2.0 * p.total_mass()).abs() < 1e-12);
    let q = Vector6::new(1.4, 0.3, 2.9, -0.4, 1.8, 0.05);
    let side = biped_core::Side::Left;
    let (a, b) = (nominal.ssp(side), real.ssp(side));
    assert!((b.mass_matrix(&q) - a.mass_matrix(&q) * 2.0).abs().max() < 1e-12);
    assert!((b.gravity(&q) - a.gravity(&q) * 2.0).abs().max() < 1e-12);
    for lm in Landmark::POINTS {
        assert_eq!(a.landmark(lm, &q, 0.0), b.landmark(lm, &q, 0.0));
    }
    let only_trunk = Uncertainty { trunk: 0.5, ..Uncertainty::default() }.apply(&p);
    assert_eq!(only_trunk.trunk.mass, 15.0);
    assert_eq!(only_trunk.left, p.left);
}

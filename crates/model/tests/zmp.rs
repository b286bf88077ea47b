//! The ZMP by MODEL.md's formula equals the centre of pressure of the ground
//! reaction, in both phases: in the SSP against the stance-ankle torque and
//! the joint force of the independent Newton–Euler pass (`x_A + τ1 / F_z`),
//! in the DSP against the toe and heel forces of the constrained dynamics.
use crate::common;

use crate::common::{Rng, asymmetric, paper};
use biped_core::Side;
use biped_model::{Body, Landmark, PointForce, SupportPolygon, rnea};
use nalgebra::{Vector2, Vector6};

#[test]
fn ssp_zmp_equals_centre_of_pressure() {
    let mut rng = Rng::new(30);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let ssp = robot.ssp(side);
            for _ in 0..50 {
                let q = rng.ssp_q();
                let qd = rng.vec::<6>(-2.0, 2.0);
                let tau = rng.vec::<6>(-20.0, 20.0);
                let xs = rng.uniform(-1.0, 1.0);
                let qdd = ssp.forward_dynamics(&q, &qd, &tau, &[]);
                let zmp = ssp.zmp(&q, &qd, &qdd, xs);
                // momentum balance
                let r = ssp.ground_reaction(&q, &qd, &qdd, &[], xs);
                // independent: ankle torque and joint force from Newton–Euler
                let ne = rnea::ssp_inverse_dynamics(robot.params(), side, &q, &qd, &qdd);
                let foot_mass = robot.params().leg(side).foot.mass;
                let fz = ne.base_force.y + foot_mass * robot.params().gravity;
                let cop = xs + ne.tau[0] / fz;
                assert!((ne.tau - tau).abs().max() < 1e-9, "Newton–Euler reproduces τ");
                assert!((zmp - cop).abs() < 1e-9, "ZMP {zmp} vs CoP {cop}");
                assert!((r.cop - cop).abs() < 1e-9, "momentum CoP {} vs {cop}", r.cop);
                assert!((r.force.y - fz).abs() < 1e-9 && (r.force.x - ne.base_force.x).abs() < 1e-9);
                assert!((r.ankle_moment - tau[0]).abs() < 1e-9, "ground moment about the ankle is τ1");
                let of = ssp.at(&q, &qd).ground_reaction_of_torque(&tau, &qdd, &[], xs);
                assert!((of.cop - cop).abs() < 1e-9, "foot-balance CoP {} vs {cop}", of.cop);
            }
        }
    }
}

#[test]
fn ssp_static_zmp_is_the_com_projection() {
    let robot = asymmetric();
    let ssp = robot.ssp(Side::Left);
    let q = Vector6::new(1.5, 0.2, 3.0, -0.3, 1.7, 0.1);
    let z = Vector6::zeros();
    let zmp = ssp.zmp(&q, &z, &z, 0.3);
    assert!((zmp - ssp.com(&q, 0.3).x).abs() < 1e-14);
}

#[test]
fn ssp_reaction_with_a_push_balances_momentum() {
    let robot = paper();
    let ssp = robot.ssp(Side::Right);
    let q = Vector6::new(1.5, 0.2, 3.0, -0.3, 1.7, 0.1);
    let qd = Vector6::new(0.2, 0.1, -0.3, 0.2, 0.0, 0.1);
    let tau = Vector6::new(3.0, 1.0, -2.0, 0.5, 0.0, 4.0);
    let push = PointForce { at: Landmark::Hip, force: Vector2::new(20.0, 0.0) };
    let qdd = ssp.forward_dynamics(&q, &qd, &tau, &[push]);
    let r = ssp.ground_reaction(&q, &qd, &qdd, &[push], 0.0);
    // the ground moment about the ankle is still the ankle torque
    assert!((r.ankle_moment - tau[0]).abs() < 1e-9);
    // and from the foot's balance, with a push on the foot too (its moment
    // about the ankle then counts)
    let foot = PointForce { at: Landmark::StanceToe, force: Vector2::new(-15.0, 30.0) };
    for ext in [vec![push], vec![push, foot]] {
        let qdd = ssp.forward_dynamics(&q, &qd, &tau, &ext);
        let r = ssp.ground_reaction(&q, &qd, &qdd, &ext, 0.3);
        let of = ssp.at(&q, &qd).ground_reaction_of_torque(&tau, &qdd, &ext, 0.3);
        assert!((of.ankle_moment - r.ankle_moment).abs() < 1e-9, "{} vs {}", of.ankle_moment, r.ankle_moment);
        assert!((of.cop - r.cop).abs() < 1e-9 && (of.force - r.force).norm() < 1e-12);
        if ext.len() == 2 {
            assert!(
                (r.ankle_moment - tau[0]).abs() > 1.0,
                "a push on the foot moves the ground's moment off τ1"
            );
        }
    }
    let no_push = ssp.total_ground_force(&q, &qd, &qdd, &[]);
    assert!((no_push - r.force - push.force).norm() < 1e-12);
}

#[test]
fn dsp_zmp_equals_centre_of_pressure_of_toe_and_heel() {
    let mut rng = Rng::new(31);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let dsp = robot.dsp(side);
            for _ in 0..50 {
                let toe = rng.uniform(-1.0, 1.0);
                let q = common::dsp_q_on_ground(&mut rng, &robot, side, toe);
                assert!(dsp.heel(&q, toe).y.abs() < 1e-12);
                let qd = dsp.orthogonal_complement(&q).unwrap() * rng.vec::<5>(-1.0, 1.0);
                let u = rng.vec::<6>(-20.0, 20.0);
                let acc = dsp.constrained_dynamics(&q, &qd, &u, &[], None, toe);
                let zmp = dsp.zmp(&q, &qd, &acc.qdd, toe);
                let r = dsp.ground_reactions(&q, &qd, &acc, &[], toe);
                assert!((zmp - r.cop).abs() < 1e-9 * (1.0 + zmp.abs()), "ZMP {zmp} vs CoP {}", r.cop);
                // and the toe force is what Newton–Euler needs at the toe
                let ne = rnea::dsp_inverse_dynamics(robot.params(), side, &q, &qd, &acc.qdd);
                // (without the heel force in the pass, the toe takes the total)
                let a = dsp.constraint_jacobian(&q);
                let heel_gen = a.transpose() * acc.heel_force;
                assert!((ne.tau[0] - heel_gen[0]).abs() < 1e-8, "passive toe: Q_φ1 = (Aᵀλ)_φ1");
                assert!((ne.base_force - (r.toe + r.heel)).norm() < 1e-8);
            }
        }
    }
}

#[test]
fn support_polygons_and_margins() {
    let robot = paper();
    let ssp = robot.ssp(Side::Left);
    let sp = ssp.support_polygon(0.4);
    let SupportPolygon { lo, hi } = sp;
    assert!((lo - 0.35).abs() < 1e-15 && (hi - 0.55).abs() < 1e-15, "{sp:?}");
    assert!((sp.margin(0.45) - 0.1).abs() < 1e-15);
    assert!((sp.margin(0.6) + 0.05).abs() < 1e-15);
    let dsp = robot.dsp(Side::Left);
    let q = common::dsp_q_on_ground(&mut Rng::new(32), &robot, Side::Left, 0.0);
    assert!(q[0] < -1e-3, "rear heel up");
    let sp = dsp.support_polygon(&q, 0.0, 1e-6);
    assert_eq!(sp.lo, 0.0);
    assert!((sp.hi - dsp.heel(&q, 0.0).x).abs() < 1e-15);
    // front foot flat: its toe counts
    let mut q2 = q;
    q2[5] -= dsp.body_angle(Body::SwingFoot, &q);
    let sp2 = dsp.support_polygon(&q2, 0.0, 1e-6);
    assert!((sp2.hi - dsp.landmark(Landmark::SwingToe, &q2, 0.0).x).abs() < 1e-15);
    // overlapping feet (short steps): the front heel behind the rear toe
    let b1 = dsp.swing_leg().foot.heel;
    let target = biped_model::DspTarget {
        rear_foot_angle: -0.2,
        hip: Vector2::new(0.0, 0.9),
        front_ankle: Vector2::new(-0.05, 0.0) + biped_core::e(0.25) * b1,
        front_foot_angle: 0.25,
        trunk_angle: 1.5,
    };
    let q3 = dsp.inverse_kinematics(&target, 0.0, biped_model::KneeBend::Forward).unwrap();
    let sp3 = dsp.support_polygon(&q3, 0.0, 1e-6);
    assert!((sp3.lo + 0.05).abs() < 1e-12 && sp3.hi.abs() < 1e-15, "{sp3:?}");
}

/// The single support's predictor (`ChainState::predictor`, the mass
/// matrix factored once) gives `forward_dynamics` and
/// `ground_reaction_of_torque` bit for bit, for several torques at one
/// state, with and without pushes (one on the foot too).
#[test]
fn the_ssp_predictor_is_the_forward_dynamics_bit_for_bit() {
    let mut rng = Rng::new(32);
    let push = PointForce { at: Landmark::Hip, force: Vector2::new(20.0, -3.0) };
    let foot = PointForce { at: Landmark::StanceToe, force: Vector2::new(-15.0, 30.0) };
    let pushes = [vec![], vec![push], vec![push, foot]];
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let ssp = robot.ssp(side);
            for i in 0..30 {
                let (q, qd) = (rng.ssp_q(), rng.vec::<6>(-2.0, 2.0));
                let xs = rng.uniform(-1.0, 1.0);
                let st = ssp.at(&q, &qd);
                let ext = &pushes[i % 3];
                let p = st.predictor(ext, xs);
                for _ in 0..3 {
                    let tau = rng.vec::<6>(-20.0, 20.0);
                    let qdd = st.forward_dynamics(&tau, ext);
                    let of = st.ground_reaction_of_torque(&tau, &qdd, ext, xs);
                    let (r, pq) = p.reactions(&tau);
                    assert_eq!(p.accelerations(&tau), qdd);
                    assert_eq!(pq, qdd);
                    assert_eq!((r.force, r.ankle_moment, r.cop), (of.force, of.ankle_moment, of.cop));
                }
            }
        }
    }
}

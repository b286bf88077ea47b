//! Phase maps: the relabelling is an involution and moves no body; toe-off
//! preserves every point and velocity; heel strike's plastic impact leaves
//! `A q̇⁺ = 0`, never adds kinetic energy, and its impulse is the momentum
//! jump `M (q̇⁺ − q̇⁻) = Jᵀ Λ`.
use crate::common;

use crate::common::{Rng, asymmetric, paper};
use biped_core::{Side, wrap_near};
use biped_model::{
    Body, ImpactModel, Landmark, MotorLimits, Vector7, joint_torques, motor_torques, relabel, relabel_torque,
    relabel_velocity,
};
use nalgebra::{Vector2, Vector6};

fn swapped(lm: Landmark) -> Landmark {
    use Landmark::*;
    match lm {
        StanceToe => SwingToe,
        StanceHeel => SwingHeel,
        StanceAnkle => SwingAnkle,
        StanceKnee => SwingKnee,
        SwingToe => StanceToe,
        SwingHeel => StanceHeel,
        SwingAnkle => StanceAnkle,
        SwingKnee => StanceKnee,
        other => other,
    }
}

#[test]
fn relabel_is_an_involution() {
    let mut rng = Rng::new(40);
    for _ in 0..200 {
        let q = rng.ssp_q();
        let back = relabel(&relabel(&q));
        assert!((back - q).abs().max() < 1e-12, "{back} vs {q}");
        let v = rng.vec::<6>(-1.0, 1.0);
        assert!((relabel_velocity(&relabel_velocity(&v)) - v).abs().max() < 1e-15);
    }
}

/// The same physical motor torques in the other leg's labelling deliver the
/// same power on the same physical motion (`τ'·q̇' = τ·q̇`), and the map is
/// its own inverse.
#[test]
fn relabelled_torques_keep_the_power() {
    let mut rng = Rng::new(42);
    for _ in 0..200 {
        let (tau, v) = (rng.vec::<6>(-50.0, 50.0), rng.vec::<6>(-3.0, 3.0));
        let p = tau.dot(&v);
        let p2 = relabel_torque(&tau).dot(&relabel_velocity(&v));
        assert!((p - p2).abs() < 1e-12 * (1.0 + p.abs()), "{p} vs {p2}");
        assert!((relabel_torque(&relabel_torque(&tau)) - tau).abs().max() < 1e-13);
    }
}

/// The motors' torques deliver the coordinates' power on the motors' own
/// rates (ankle and knee rates are their coordinates', a hip's is its
/// thigh's rate against the trunk), the map round-trips, and after a
/// relabelling the same physical motors carry the same torques (the legs'
/// order reversed; a knee or an ankle turns the other way in the other
/// labelling, the hips do not).
#[test]
fn motor_torques_are_the_physical_motors() {
    let mut rng = Rng::new(43);
    for _ in 0..200 {
        let (tau, v) = (rng.vec::<6>(-50.0, 50.0), rng.vec::<6>(-3.0, 3.0));
        let m = motor_torques(&tau.into());
        // rates: stance ankle, knee; stance hip = rate of (α2 − α0) = −θ̇0;
        // swing hip = rate of (α3 − α0) = θ̇3 − θ̇0; swing knee, ankle
        let w = [v[0], v[1], -v[5], v[2] - v[5], v[3], v[4]];
        let p: f64 = m.iter().zip(&w).map(|(m, w)| m * w).sum();
        assert!((p - tau.dot(&v)).abs() < 1e-12 * (1.0 + p.abs()), "{p} vs {}", tau.dot(&v));
        assert!((Vector6::from(joint_torques(&m)) - tau).abs().max() < 1e-12);
        let r = motor_torques(&relabel_torque(&tau).into());
        for (a, b) in r.iter().zip(m.iter().rev()) {
            assert!((a.abs() - b.abs()).abs() < 1e-12, "{r:?} vs {m:?}");
        }
        assert!((r[2] - m[3]).abs() < 1e-12);
        assert!((r[3] - m[2]).abs() < 1e-12);
    }
}

/// Clipping saturates each motor on its own, leaves torques within the
/// limits bit for bit, and does not depend on the labelling: clipping in
/// either leg's labelling gives the same physical torques.
#[test]
fn motor_limits_clip_each_motor_in_either_labelling() {
    let limits = MotorLimits { ankle: 20.0, knee: 35.0, hip: 30.0 };
    let mut rng = Rng::new(44);
    let mut clipped = 0;
    for _ in 0..500 {
        let tau: [f64; 6] = rng.vec::<6>(-60.0, 60.0).into();
        let c = limits.clip(&tau);
        let (m, mc) = (motor_torques(&tau), motor_torques(&c));
        for i in 0..6 {
            let l = limits.per_motor()[i];
            assert!(mc[i].abs() <= l * (1.0 + 1e-15), "motor {i}: {} over {l}", mc[i]);
            if m[i].abs() <= l {
                assert!((mc[i] - m[i]).abs() < 1e-12, "motor {i} within its limit was changed");
            } else {
                assert!((mc[i].abs() - l).abs() < 1e-12 && mc[i] * m[i] > 0.0, "motor {i} not saturated");
                clipped += 1;
            }
        }
        let other = relabel_torque(&Vector6::from(limits.clip(&relabel_torque(&tau.into()).into())));
        assert!((other - Vector6::from(c)).abs().max() < 1e-12, "{other} vs {c:?}");
        // the trunk coordinate feels both hips: it may exceed a hip's limit
        let small: [f64; 6] = std::array::from_fn(|i| tau[i] * 0.1);
        if motor_torques(&small).iter().zip(limits.per_motor()).all(|(m, l)| m.abs() <= l) {
            assert_eq!(limits.clip(&small), small);
        }
    }
    assert!(clipped > 100, "the sample saturates motors ({clipped})");
    // both hips at +30 N m put 60 N m on the trunk coordinate, within the limits
    let both = joint_torques(&[0.0, 0.0, 30.0, 30.0, 0.0, 0.0]);
    assert_eq!(both[5], -60.0);
    assert_eq!(limits.clip(&both), both);
}

/// A DSP configuration on the ground with the front foot flat.
fn flat_front(rng: &mut Rng, robot: &biped_model::Robot, rear: Side, toe: f64) -> Vector7 {
    let dsp = robot.dsp(rear);
    let q = common::dsp_q_on_ground(rng, robot, rear, toe);
    let heel = dsp.heel(&q, toe);
    let target = biped_model::DspTarget {
        rear_foot_angle: q[0],
        hip: dsp.landmark(Landmark::Hip, &q, toe),
        front_ankle: heel + Vector2::new(dsp.swing_leg().foot.heel, 0.0),
        front_foot_angle: 0.0,
        trunk_angle: dsp.body_angle(Body::Trunk, &q),
    };
    dsp.inverse_kinematics(&target, toe, biped_model::KneeBend::Forward).unwrap()
}

#[test]
fn toe_off_preserves_every_point_and_velocity() {
    let mut rng = Rng::new(41);
    for robot in [paper(), asymmetric()] {
        for rear in [Side::Left, Side::Right] {
            let dsp = robot.dsp(rear);
            let new = robot.ssp(rear.other());
            for _ in 0..30 {
                let toe = rng.uniform(-1.0, 1.0);
                let q = flat_front(&mut rng, &robot, rear, toe);
                let qd = dsp.orthogonal_complement(&q).unwrap() * rng.vec::<5>(-1.0, 1.0);
                let out = dsp.toe_off(&q, &qd, toe).unwrap();
                let ankle = dsp.landmark(Landmark::SwingAnkle, &q, toe);
                assert!((out.origin - ankle.x).abs() < 1e-15);
                assert!(out.foot_angle_error.abs() < 1e-12 && out.ankle_height_error.abs() < 1e-12);
                // the landing leaves the front foot at rest and the heel fixed
                assert!(dsp.segment_angles(&out.dsp_qd)[5].abs() < 1e-12);
                assert!((dsp.constraint_jacobian(&q) * out.dsp_qd).norm() < 1e-12);
                let imp = out.impact.expect("the front foot was rotating");
                let ke_old = dsp.kinetic_energy(&q, &qd);
                let ke_new = new.kinetic_energy(&out.q, &out.qd);
                assert!(imp.energy_lost >= 0.0);
                assert!(
                    (ke_old - imp.energy_lost - ke_new).abs() < 1e-10 * (1.0 + ke_old),
                    "energy bookkeeping"
                );
                // every point is where it was and moves as it did, roles swapped
                let mut all: Vec<Landmark> = Landmark::POINTS.to_vec();
                all.push(Landmark::Com(Body::Trunk));
                for lm in all {
                    let before = dsp.landmark(lm, &q, toe);
                    let after = new.landmark(swapped(lm), &out.q, out.origin);
                    assert!((before - after).norm() < 1e-12, "{lm:?}: {before} vs {after}");
                    let v0 = dsp.landmark_velocity(lm, &q, &out.dsp_qd);
                    let v1 = new.landmark_velocity(swapped(lm), &out.q, &out.qd);
                    assert!((v0 - v1).norm() < 1e-12, "{lm:?} velocity: {v0} vs {v1}");
                }
                // trunk angle is physical, not relabelled away
                let t0 = dsp.body_angle(Body::Trunk, &q);
                let t1 = new.body_angle(Body::Trunk, &out.q);
                assert!(wrap_near(t1 - t0, 0.0).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn toe_off_at_rest_front_foot_has_no_impact() {
    let robot = asymmetric();
    let mut rng = Rng::new(42);
    let rear = Side::Right;
    let dsp = robot.dsp(rear);
    let q = flat_front(&mut rng, &robot, rear, 0.2);
    let qd = dsp.orthogonal_complement(&q).unwrap() * rng.vec::<5>(-1.0, 1.0);
    let landed = dsp.toe_off(&q, &qd, 0.2).unwrap().dsp_qd;
    // starting from the landed velocity, toe-off is a pure relabelling
    let out = dsp.toe_off(&q, &landed, 0.2).unwrap();
    assert!(out.impact.is_none_or(|i| i.energy_lost < 1e-12 && i.impulse.norm() < 1e-9), "{:?}", out.impact);
    let theta = Vector6::from_fn(|i, _| landed[i + 1]);
    assert!((out.qd - relabel_velocity(&theta)).abs().max() < 1e-9);
}

#[test]
fn heel_strike_impact_is_plastic_and_dissipative() {
    let mut rng = Rng::new(43);
    for robot in [paper(), asymmetric()] {
        for side in [Side::Left, Side::Right] {
            let ssp = robot.ssp(side);
            let dsp = robot.dsp(side);
            for model in [ImpactModel::HeelOnly, ImpactModel::HeelAndRearFoot, ImpactModel::Unilateral] {
                for _ in 0..20 {
                    let q = rng.ssp_q();
                    let qd = rng.vec::<6>(-1.5, 1.5);
                    let xs = rng.uniform(-1.0, 1.0);
                    let hs = ssp.heel_strike(dsp, &q, &qd, xs, model).unwrap();
                    // positions: the same robot, origin at the stance toe
                    for lm in Landmark::POINTS {
                        let a = ssp.landmark(lm, &q, xs);
                        let b = dsp.landmark(lm, &hs.q, hs.origin);
                        assert!((a - b).norm() < 1e-13, "{lm:?}");
                    }
                    let a = dsp.constraint_jacobian(&hs.q);
                    assert!((a * hs.qd).norm() < 1e-10, "A q̇⁺ = {}", a * hs.qd);
                    let qd7 = Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { qd[i - 1] });
                    let ke0 = dsp.kinetic_energy(&hs.q, &qd7);
                    let ke1 = dsp.kinetic_energy(&hs.q, &hs.qd);
                    assert!(ke1 <= ke0 + 1e-12, "kinetic energy rose: {ke0} → {ke1}");
                    assert!((ke0 - ke1 - hs.impact.energy_lost).abs() < 1e-10 * (1.0 + ke0));
                    if hs.impact.rear_foot_held {
                        assert_eq!(hs.qd[0], 0.0);
                    }
                    if model == ImpactModel::Unilateral {
                        assert!(hs.qd[0] <= 1e-12, "rear heel driven into the ground");
                    }
                    // momentum jump: M Δq̇ = Aᵀ Λ (+ a free moment on φ1 if the rear foot is held)
                    let m = dsp.mass_matrix(&hs.q);
                    let jump = m * (hs.qd - qd7) - a.transpose() * hs.impact.impulse;
                    for i in 1..7 {
                        assert!(jump[i].abs() < 1e-9, "{model:?}: momentum jump {jump}");
                    }
                    if !hs.impact.rear_foot_held {
                        assert!(jump[0].abs() < 1e-9);
                    }
                }
            }
        }
    }
}

#[test]
fn heel_strike_at_rest_heel_loses_nothing() {
    // A heel arriving with zero velocity: no impulse, no energy lost.
    let robot = paper();
    let ssp = robot.ssp(Side::Left);
    let dsp = robot.dsp(Side::Left);
    let q = Vector6::new(1.5, 0.3, 2.9, -0.4, 1.8, 0.05);
    // a velocity that leaves the swing heel at rest: null space of its Jacobian
    let j = ssp.landmark_jacobian(Landmark::SwingHeel, &q);
    let mut qd = Vector6::new(0.2, -0.1, 0.3, 0.0, 0.0, 0.4);
    let sub = nalgebra::Matrix2::new(j[(0, 3)], j[(0, 4)], j[(1, 3)], j[(1, 4)]);
    let rest = -(sub.try_inverse().unwrap() * (j * qd));
    qd[3] = rest[0];
    qd[4] = rest[1];
    assert!((j * qd).norm() < 1e-12);
    let hs = ssp.heel_strike(dsp, &q, &qd, 0.0, ImpactModel::HeelOnly).unwrap();
    assert!(hs.impact.impulse.norm() < 1e-10 && hs.impact.energy_lost < 1e-12);
    assert!(wrap_near(hs.q[0], 0.0) == 0.0);
}

/// A front foot that is not flat at toe-off: `KeepBody` turns only the foot
/// (every other body keeps its absolute angle, the body moves by the ankle
/// height error alone), `KeepJoints` turns the whole robot by the foot
/// angle.
#[test]
fn toe_off_projections_turn_the_foot_or_the_robot() {
    use biped_model::ToeOffProjection;
    let mut rng = Rng::new(44);
    let robot = paper();
    let rear = Side::Left;
    let dsp = robot.dsp(rear);
    let new = robot.ssp(rear.other());
    let bodies = &Body::ALL[1..]; // all but the new stance foot, which is put flat
    let old_of = |b: Body| match b {
        Body::StanceShank => Body::SwingShank,
        Body::StanceThigh => Body::SwingThigh,
        Body::SwingThigh => Body::StanceThigh,
        Body::SwingShank => Body::StanceShank,
        Body::SwingFoot => Body::StanceFoot,
        other => other,
    };
    for _ in 0..20 {
        let toe = 0.3;
        let mut q = flat_front(&mut rng, &robot, rear, toe);
        // tilt the front foot about its ankle by a small angle (heel off the ground a little)
        let tilt = rng.uniform(-0.03, 0.03);
        q[5] += tilt;
        let qd = Vector7::zeros();
        let keep = dsp.toe_off_with(&q, &qd, toe, ToeOffProjection::KeepBody).unwrap();
        let joints = dsp.toe_off_with(&q, &qd, toe, ToeOffProjection::KeepJoints).unwrap();
        assert!((keep.foot_angle_error - tilt).abs() < 1e-9);
        for &b in bodies {
            let before = dsp.body_angle(old_of(b), &q);
            // modulo π: a shank or thigh points the other way in the new chain
            let m = |x: f64| {
                let y = x.rem_euclid(std::f64::consts::PI);
                if y > std::f64::consts::FRAC_PI_2 { y - std::f64::consts::PI } else { y }
            };
            let k = m(new.body_angle(b, &keep.q) - before);
            let j = m(new.body_angle(b, &joints.q) - before);
            assert!(k.abs() < 1e-9, "{b:?}: keep_body turned it by {k}");
            assert!((j + tilt).abs() < 1e-9, "{b:?}: keep_joints turned it by {j}, tilt {tilt}");
        }
        // the hip moves only by the ankle's height error with keep_body
        let hip_before = dsp.landmark(Landmark::Hip, &q, toe);
        let hip_after = new.landmark(Landmark::Hip, &keep.q, keep.origin);
        assert!((hip_after - hip_before - Vector2::new(0.0, -keep.ankle_height_error)).norm() < 1e-9);
    }
}

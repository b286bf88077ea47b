//! Kinematics: landmarks equal MODEL.md's explicit point formulas, Jacobians
//! and `J̇q̇` equal finite differences, and closed-form IK round-trips with
//! forward kinematics over the reachable workspace (property tests).

use crate::common::{Rng, asymmetric, paper};
use biped_core::{Side, e};
use biped_model::{Body, DspTarget, IkTarget, KneeBend, Landmark, ModelError, SspTarget, Vector7};
use nalgebra::{Vector2, Vector6};
use proptest::prelude::*;

#[test]
fn ssp_landmarks_follow_model_md() {
    let robot = asymmetric();
    let mut rng = Rng::new(10);
    for side in [Side::Left, Side::Right] {
        let ssp = robot.ssp(side);
        let (st, sw, tr) = (robot.params().leg(side), robot.params().leg(side.other()), robot.params().trunk);
        for _ in 0..20 {
            let q = rng.ssp_q();
            let xs = rng.uniform(-1.0, 1.0);
            let a =
                [q[0], q[0] + q[1], q[0] + q[1] + q[2], q[0] + q[1] + q[2] + q[3], 0.0, q[0] + q[1] + q[5]];
            let a5 = a[3] + q[4];
            let ankle = Vector2::new(xs, 0.0);
            let k1 = ankle + e(a[0]) * st.shank.length;
            let hip = k1 + e(a[1]) * st.thigh.length;
            let k2 = hip + e(a[2]) * sw.thigh.length;
            let a2 = k2 + e(a[3]) * sw.shank.length;
            let expect = [
                (Landmark::StanceToe, ankle + Vector2::new(st.foot.toe, 0.0)),
                (Landmark::StanceHeel, ankle - Vector2::new(st.foot.heel, 0.0)),
                (Landmark::StanceAnkle, ankle),
                (Landmark::StanceKnee, k1),
                (Landmark::Hip, hip),
                (Landmark::SwingKnee, k2),
                (Landmark::SwingAnkle, a2),
                (Landmark::SwingHeel, a2 - e(a5) * sw.foot.heel),
                (Landmark::SwingToe, a2 + e(a5) * sw.foot.toe),
                (Landmark::TrunkTop, hip + e(a[5]) * tr.length),
                (Landmark::Com(Body::Trunk), hip + e(a[5]) * tr.com),
                (Landmark::Com(Body::StanceShank), k1 - e(a[0]) * st.shank.com),
                (Landmark::Com(Body::StanceThigh), hip - e(a[1]) * st.thigh.com),
                (Landmark::Com(Body::SwingThigh), hip + e(a[2]) * sw.thigh.com),
                (Landmark::Com(Body::SwingShank), k2 + e(a[3]) * sw.shank.com),
                (Landmark::Com(Body::SwingFoot), a2),
                (Landmark::Com(Body::StanceFoot), ankle),
            ];
            for (lm, p) in expect {
                let got = ssp.landmark(lm, &q, xs);
                assert!((got - p).norm() < 1e-14, "{lm:?}: {got} vs {p}");
            }
            assert!((ssp.body_angle(Body::SwingFoot, &q) - a5).abs() < 1e-14);
        }
    }
}

#[test]
fn dsp_landmarks_follow_model_md() {
    let robot = asymmetric();
    let mut rng = Rng::new(11);
    for side in [Side::Left, Side::Right] {
        let dsp = robot.dsp(side);
        let ssp = robot.ssp(side);
        let st = robot.params().leg(side);
        for _ in 0..20 {
            let q = rng.dsp_q();
            let toe = Vector2::new(rng.uniform(-1.0, 1.0), 0.0);
            let ankle = toe - e(q[0]) * st.foot.toe;
            assert!((dsp.landmark(Landmark::StanceAnkle, &q, toe.x) - ankle).norm() < 1e-14);
            assert!(
                (dsp.landmark(Landmark::StanceHeel, &q, toe.x) - (ankle - e(q[0]) * st.foot.heel)).norm()
                    < 1e-14
            );
            // With φ1 = 0 the DSP chain is the SSP chain shifted to the toe.
            let mut q0 = q;
            q0[0] = 0.0;
            let q6 = Vector6::from_fn(|i, _| q0[i + 1]);
            for lm in Landmark::POINTS {
                let a = dsp.landmark(lm, &q0, toe.x);
                let b = ssp.landmark(lm, &q6, toe.x - st.foot.toe);
                assert!((a - b).norm() < 1e-14, "{lm:?}");
            }
            let m7 = dsp.mass_matrix(&q0);
            let m6 = ssp.mass_matrix(&q6);
            assert!((m7.fixed_view::<6, 6>(1, 1) - m6).abs().max() < 1e-13);
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let robot = asymmetric();
    let mut rng = Rng::new(12);
    let mut lms: Vec<Landmark> = Landmark::POINTS.to_vec();
    lms.extend(Body::ALL.iter().map(|&b| Landmark::Com(b)));
    for _ in 0..10 {
        let q = rng.dsp_q();
        let qd = rng.vec::<7>(-2.0, 2.0);
        let dsp = robot.dsp(Side::Left);
        for &lm in &lms {
            let j = dsp.landmark_jacobian(lm, &q);
            let h = 1e-6;
            for c in 0..7 {
                let dq = Vector7::ith(c, h);
                let fd = (dsp.landmark(lm, &(q + dq), 0.0) - dsp.landmark(lm, &(q - dq), 0.0)) / (2.0 * h);
                assert!((fd - j.column(c)).norm() < 1e-8, "{lm:?} column {c}");
            }
            // J̇q̇ is d/dt (J q̇) along q̇ at fixed q̇
            let jd = (dsp.landmark_jacobian(lm, &(q + qd * h)) - dsp.landmark_jacobian(lm, &(q - qd * h)))
                / (2.0 * h);
            let fd = jd * qd;
            assert!((fd - dsp.landmark_jdot_qdot(lm, &q, &qd)).norm() < 1e-7, "{lm:?} J̇q̇");
            assert!((j * qd - dsp.landmark_velocity(lm, &q, &qd)).norm() < 1e-13);
        }
        // the cached state gives the same numbers
        let st = dsp.at(&q, &qd);
        for &lm in &lms {
            assert_eq!(st.landmark(lm, 0.3), dsp.landmark(lm, &q, 0.3));
            assert_eq!(st.landmark_jacobian(lm), dsp.landmark_jacobian(lm, &q));
            assert_eq!(st.landmark_jdot_qdot(lm), dsp.landmark_jdot_qdot(lm, &q, &qd));
            assert_eq!(st.landmark_velocity(lm), dsp.landmark_velocity(lm, &q, &qd));
        }
        assert_eq!(st.com(0.3), dsp.com(&q, 0.3));
        assert_eq!(st.com_jacobian(), dsp.com_jacobian(&q));
        let jd: nalgebra::Vector2<f64> = Body::ALL
            .iter()
            .map(|&b| dsp.landmark_jdot_qdot(Landmark::Com(b), &q, &qd) * dsp.body_info(b).mass)
            .sum::<nalgebra::Vector2<f64>>()
            / dsp.total_mass();
        assert!((st.com_jdot_qdot() - jd).norm() < 1e-13);
        // whole-body CoM Jacobian
        let jc = dsp.com_jacobian(&q);
        for c in 0..7 {
            let h = 1e-6;
            let dq = Vector7::ith(c, h);
            let fd = (dsp.com(&(q + dq), 0.0) - dsp.com(&(q - dq), 0.0)) / (2.0 * h);
            assert!((fd - jc.column(c)).norm() < 1e-8);
        }
    }
}

fn ssp_pose(robot: &biped_model::Robot, side: Side, q: &Vector6<f64>, xs: f64) -> SspTarget {
    let ssp = robot.ssp(side);
    SspTarget {
        hip: ssp.landmark(Landmark::Hip, q, xs),
        swing_ankle: ssp.landmark(Landmark::SwingAnkle, q, xs),
        swing_foot_angle: ssp.body_angle(Body::SwingFoot, q),
        trunk_angle: ssp.body_angle(Body::Trunk, q),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// FK → IK recovers the joint angles on the human-knee branch.
    #[test]
    fn ssp_ik_inverts_fk(
        t1 in 1.0f64..2.1, t2 in 0.02f64..1.5, t3 in 2.4f64..3.9, t4 in -1.5f64..-0.02,
        t5 in 1.0f64..2.2, t0 in -0.8f64..0.8, xs in -2.0f64..2.0, right in any::<bool>(),
    ) {
        let robot = asymmetric();
        let side = if right { Side::Right } else { Side::Left };
        let q = Vector6::new(t1, t2, t3, t4, t5, t0);
        let target = ssp_pose(&robot, side, &q, xs);
        let back = robot.ssp(side).inverse_kinematics(&target, xs, KneeBend::Forward).unwrap();
        prop_assert!((back - q).abs().max() < 1e-9, "{} vs {}", back, q);
        // the other branch reaches the same targets with the knees reflected
        let bird = robot.ssp(side).inverse_kinematics(&target, xs, KneeBend::Backward).unwrap();
        let again = ssp_pose(&robot, side, &bird, xs);
        prop_assert!((again.hip - target.hip).norm() < 1e-9);
        prop_assert!((again.swing_ankle - target.swing_ankle).norm() < 1e-9);
        prop_assert!(bird[1] <= 1e-12 && bird[3] >= -1e-12);
    }

    /// DSP FK → IK round trip, rear foot angle given.
    #[test]
    fn dsp_ik_inverts_fk(
        phi in -0.5f64..0.0, t1 in 1.0f64..2.1, t2 in 0.02f64..1.5, t3 in 2.4f64..3.9,
        t4 in -1.5f64..-0.02, t5 in 1.0f64..2.2, t0 in -0.8f64..0.8, toe in -2.0f64..2.0,
    ) {
        let robot = asymmetric();
        let dsp = robot.dsp(Side::Right);
        let q = Vector7::from_column_slice(&[phi, t1, t2, t3, t4, t5, t0]);
        let target = DspTarget {
            rear_foot_angle: phi,
            hip: dsp.landmark(Landmark::Hip, &q, toe),
            front_ankle: dsp.landmark(Landmark::SwingAnkle, &q, toe),
            front_foot_angle: dsp.body_angle(Body::SwingFoot, &q),
            trunk_angle: dsp.body_angle(Body::Trunk, &q),
        };
        let back = dsp.inverse_kinematics(&target, toe, KneeBend::Forward).unwrap();
        prop_assert!((back - q).abs().max() < 1e-9, "{} vs {}", back, q);
    }

    /// IK → FK: any reachable target is met exactly.
    #[test]
    fn ssp_fk_meets_ik_targets(
        hx in -0.3f64..0.3, hz in 0.3f64..0.97, ax in -0.5f64..0.5, az in 0.0f64..0.3,
        foot in -0.5f64..0.5, trunk in 1.2f64..1.9,
    ) {
        let robot = paper();
        let ssp = robot.ssp(Side::Left);
        let target = SspTarget {
            hip: Vector2::new(hx, hz),
            swing_ankle: Vector2::new(hx + ax, az),
            swing_foot_angle: foot,
            trunk_angle: trunk,
        };
        match ssp.inverse_kinematics(&target, 0.0, KneeBend::Forward) {
            Ok(q) => {
                let got = ssp_pose(&robot, Side::Left, &q, 0.0);
                prop_assert!((got.hip - target.hip).norm() < 1e-12);
                prop_assert!((got.swing_ankle - target.swing_ankle).norm() < 1e-12);
                prop_assert!(biped_core::wrap_near(got.swing_foot_angle - foot, 0.0).abs() < 1e-12);
                prop_assert!(biped_core::wrap_near(got.trunk_angle - trunk, 0.0).abs() < 1e-12);
                prop_assert!(q[1] >= 0.0 && q[3] <= 0.0, "knees forward: {}", q);
            }
            Err(u) => {
                // only legitimately out of reach
                let d = if u.target == IkTarget::StanceHip {
                    target.hip.norm()
                } else {
                    (target.swing_ankle - target.hip).norm()
                };
                prop_assert!(!(1e-9..=1.0).contains(&d), "{u}");
            }
        }
    }
}

#[test]
fn unreachable_target_says_which_and_by_how_much() {
    let robot = paper();
    let ssp = robot.ssp(Side::Left);
    let target = SspTarget {
        hip: Vector2::new(0.1, 1.2),
        swing_ankle: Vector2::new(0.2, 0.1),
        swing_foot_angle: 0.0,
        trunk_angle: 1.57,
    };
    let err = ssp.inverse_kinematics(&target, 0.0, KneeBend::Forward).unwrap_err();
    assert_eq!(err.target, IkTarget::StanceHip);
    let d = (0.1f64 * 0.1 + 1.2 * 1.2).sqrt();
    assert!((err.distance - d).abs() < 1e-15 && (err.excess() - (d - 1.0)).abs() < 1e-15);
    let msg = ModelError::from(err).to_string();
    assert!(msg.contains("hip") && msg.contains("too far"), "{msg}");

    let close = SspTarget { hip: Vector2::new(0.0, 0.9), swing_ankle: Vector2::new(0.0, 0.9), ..target };
    let err = ssp.inverse_kinematics(&close, 0.0, KneeBend::Forward).unwrap_err();
    assert_eq!(err.target, IkTarget::SwingAnkle);
    assert!(err.to_string().contains("too close"));
}

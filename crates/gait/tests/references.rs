//! Joint references: the IK reproduces every task (hip, feet, trunk), the
//! analytic `q̇_d`, `q̈_d` equal finite differences of `q_d`, the DSP
//! reference satisfies the heel constraint, the whole-body CoM of `q_d` is
//! the inverted pendulum's (Eq. 32), and the references pass through the
//! model's heel-strike and toe-off maps continuously, without impact.
use crate::common;

use biped_core::{Phase, wrap_near};
use biped_gait::{ComBoundary, GaitPlan, Joints};
use biped_model::{Body, ImpactModel, Landmark, relabel, relabel_velocity};
use nalgebra::Vector6;

fn interior_times(plan: &GaitPlan) -> Vec<f64> {
    let mut v = Vec::new();
    let n = 700;
    for i in 1..n {
        let t = plan.duration() * i as f64 / n as f64;
        let (k, _) = plan.phase_at(t);
        let local = t - k as f64 * plan.params().cycle;
        let near = |x: f64| (local - x).abs() < 2e-3;
        // away from the knots, where the jerk may jump (finite differences lose an order there)
        if !(near(0.0)
            || near(plan.params().double_support)
            || near(plan.params().t_max)
            || near(plan.params().cycle))
        {
            v.push(t);
        }
    }
    v
}

#[test]
fn ik_meets_every_task_and_the_heel_constraint() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let robot = plan.robot();
        for t in interior_times(&plan) {
            let r = plan.reference(t).unwrap();
            let (hip, ankle, foot, trunk) = match r.joints {
                Joints::Ssp { q, qd, .. } => {
                    let c = robot.ssp(r.stance);
                    assert!((c.landmark_velocity(Landmark::Hip, &q, &qd) - r.hip[1]).norm() < 1e-10);
                    (
                        c.landmark(Landmark::Hip, &q, r.origin),
                        c.landmark(Landmark::SwingAnkle, &q, r.origin),
                        c.body_angle(Body::SwingFoot, &q),
                        c.body_angle(Body::Trunk, &q),
                    )
                }
                Joints::Dsp { q, qd, .. } => {
                    let c = robot.dsp(r.stance);
                    // the front heel is where it struck and does not move
                    let heel = c.heel(&q, r.origin);
                    let struck = r.swing_foot.ankle[0]
                        - biped_core::e(r.swing_foot.angle[0]) * c.swing_leg().foot.heel;
                    assert!((heel - struck).norm() < 1e-12 && heel.y.abs() < 1e-12, "{name} t = {t}");
                    assert!((c.constraint_jacobian(&q) * qd).norm() < 1e-10, "{name} t = {t}: A q̇ ≠ 0");
                    assert_eq!(q[0], r.stance_foot.angle[0]);
                    (
                        c.landmark(Landmark::Hip, &q, r.origin),
                        c.landmark(Landmark::SwingAnkle, &q, r.origin),
                        c.body_angle(Body::SwingFoot, &q),
                        c.body_angle(Body::Trunk, &q),
                    )
                }
            };
            assert!((hip - r.hip[0]).norm() < 1e-12, "{name} t = {t}: hip");
            assert!((ankle - r.swing_foot.ankle[0]).norm() < 1e-12, "{name} t = {t}: ankle");
            assert!(wrap_near(foot - r.swing_foot.angle[0], 0.0).abs() < 1e-12);
            assert!(wrap_near(trunk - r.trunk[0], 0.0).abs() < 1e-12);
        }
    }
}

#[test]
fn analytic_rates_match_finite_differences() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 2);
        for t in interior_times(&plan) {
            let h = 1e-5;
            let [q0, v0, a0] = plan.reference(t).unwrap().as_dsp_coordinates();
            let [qm, vm, _] = plan.reference(t - h).unwrap().as_dsp_coordinates();
            let [qp, vp, _] = plan.reference(t + h).unwrap().as_dsp_coordinates();
            let fd_v = (qp - qm) / (2.0 * h);
            let fd_a = (vp - vm) / (2.0 * h);
            assert!(
                (fd_v - v0).abs().max() < 1e-6 * (1.0 + v0.abs().max()),
                "{name} t = {t}: q̇ {v0} vs {fd_v}"
            );
            assert!(
                (fd_a - a0).abs().max() < 1e-5 * (1.0 + a0.abs().max()),
                "{name} t = {t}: q̈ {a0} vs {fd_a}"
            );
            let _ = q0;
        }
    }
}

/// Whole-body CoM x, ẋ, ẍ of a joint motion.
fn com_motion<const N: usize>(
    c: &biped_model::Chain<N>,
    q: &nalgebra::SVector<f64, N>,
    qd: &nalgebra::SVector<f64, N>,
    qdd: &nalgebra::SVector<f64, N>,
    origin: f64,
) -> (f64, f64, f64) {
    let st = c.at(q, qd);
    let j = st.com_jacobian();
    (st.com(origin).x, (j * qd).x, (j * qdd + st.com_jdot_qdot()).x)
}

#[test]
fn whole_body_com_follows_the_pendulum() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let robot = plan.robot();
        for t in interior_times(&plan) {
            let r = plan.reference(t).unwrap();
            let (x, v, a) = match r.joints {
                Joints::Ssp { q, qd, qdd } => com_motion(robot.ssp(r.stance), &q, &qd, &qdd, r.origin),
                Joints::Dsp { q, qd, qdd } => com_motion(robot.dsp(r.stance), &q, &qd, &qdd, r.origin),
            };
            assert!((x - r.com[0]).abs() < 1e-12, "{name} t = {t}: CoM x {x} vs {}", r.com[0]);
            assert!((v - r.com[1]).abs() < 1e-10, "{name} t = {t}: CoM ẋ");
            assert!((a - r.com[2]).abs() < 1e-9, "{name} t = {t}: CoM ẍ");
        }
    }
}

#[test]
fn references_pass_through_the_phase_maps() {
    for (name, mut p) in common::fixtures() {
        // with the CoM smooth across cycles the references are C¹ through
        // heel strike as well; with the paper's per-cycle BVPs only C⁰
        for boundary in [ComBoundary::Ends, ComBoundary::EveryCycle] {
            p.com.boundary = boundary;
            let plan = common::plan(&p, 3);
            let robot = plan.robot();
            for (ts, after) in plan.switches() {
                let h = 1e-9;
                let before = plan.reference(ts - h).unwrap();
                let next = plan.reference(ts + h).unwrap();
                assert_eq!(next.phase, after);
                match (before.joints, next.joints) {
                    (Joints::Ssp { q, qd, .. }, Joints::Dsp { q: q7, qd: qd7, .. }) => {
                        assert_eq!(before.stance, next.stance, "the stance leg becomes the rear leg");
                        let hs = robot
                            .ssp(before.stance)
                            .heel_strike(
                                robot.dsp(before.stance),
                                &q,
                                &qd,
                                before.origin,
                                ImpactModel::Unilateral,
                            )
                            .unwrap();
                        assert!((hs.q - q7).abs().max() < 1e-6, "{name}: heel strike positions");
                        assert!((hs.origin - next.origin).abs() < 1e-12);
                        assert!(hs.impact.energy_lost < 1e-12, "{name}: the heel arrives at rest");
                        let jump = (hs.qd - qd7).abs().max();
                        if boundary == ComBoundary::Ends {
                            assert!(jump < 1e-6, "{name}: velocity jump {jump} at heel strike");
                        }
                    }
                    (Joints::Dsp { q, qd, .. }, Joints::Ssp { q: q6, qd: qd6, .. }) => {
                        assert_eq!(
                            before.stance.other(),
                            next.stance,
                            "the front leg becomes the stance leg"
                        );
                        let out = robot.dsp(before.stance).toe_off(&q, &qd, before.origin).unwrap();
                        assert!(out.foot_angle_error.abs() < 1e-9 && out.ankle_height_error.abs() < 1e-12);
                        assert!(
                            out.impact.is_none_or(|i| i.energy_lost < 1e-12),
                            "{name}: toe lands at rest"
                        );
                        assert!((out.q - q6).abs().max() < 1e-6, "{name}: toe-off positions");
                        assert!((out.qd - qd6).abs().max() < 1e-6, "{name}: toe-off velocities");
                        assert!((out.origin - next.origin).abs() < 1e-12);
                        let th = Vector6::from_fn(|i, _| q[i + 1]);
                        assert!((relabel(&th) - out.q).abs().max() < 1e-15);
                        let _ = relabel_velocity(&th);
                    }
                    _ => panic!("{name}: a switch at {ts} without a phase change"),
                }
                let _ = Phase::Ssp;
            }
        }
    }
}

//! Foot and hip trajectories: every break point of Eq. 3–6 is met to 1e-12,
//! the feet are at rest at lift-off and touch-down, the hip is periodic in
//! velocity and acceleration (Eq. 8) at constant height, everything is C²
//! (across knots, phase joins and cycles), pivoting feet roll on their toe
//! or heel without slip or penetration, and the swing foot neither moves
//! backwards, nor dips into the ground, nor over-rotates.
use crate::common;

use biped_core::Side;
use biped_gait::{Contact, GaitPlan, break_points};

#[test]
fn every_break_point_is_met_exactly() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        for k in 0..2 {
            for b in break_points(&plan, k) {
                assert!(
                    (b.planned - b.formula).abs() < 1e-12,
                    "{name} cycle {k}: {} ({}) at t = {}: {} vs {}",
                    b.quantity,
                    b.equation,
                    b.t,
                    b.planned,
                    b.formula
                );
            }
        }
    }
}

fn sides() -> [Side; 2] {
    [Side::Left, Side::Right]
}

#[test]
fn feet_rest_at_lift_off_and_touch_down_and_pivot_without_slip() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let robot = plan.robot();
        let n = (plan.duration() / 1e-3) as usize;
        for side in sides() {
            let foot = robot.params().leg(side).foot;
            let mut pivot: Option<(Contact, f64)> = None;
            for i in 0..=n {
                let t = i as f64 * 1e-3;
                let f = plan.foot(side, t);
                let (u, th) = (biped_core::e(f.angle[0]), f.angle[0]);
                match f.contact {
                    Contact::Toe | Contact::Heel => {
                        // the contact point is on the ground and does not move
                        let point = if f.contact == Contact::Toe {
                            f.ankle[0] + u * foot.toe
                        } else {
                            f.ankle[0] - u * foot.heel
                        };
                        assert!(point.y.abs() < 1e-14, "{name} {side} t = {t}: contact at z = {}", point.y);
                        match pivot {
                            Some((c, x)) if c == f.contact => {
                                assert!((point.x - x).abs() < 1e-14, "{name} {side} t = {t}: slip")
                            }
                            _ => pivot = Some((f.contact, point.x)),
                        }
                        // velocity of the contact point: v_ankle ± b ω e⊥
                        let arm = if f.contact == Contact::Toe { foot.toe } else { -foot.heel };
                        let v = f.ankle[1] + biped_core::e_perp(th) * (arm * f.angle[1]);
                        assert!(v.norm() < 1e-12, "{name} {side} t = {t}: contact moves at {v}");
                    }
                    Contact::Flat => {
                        assert!(f.ankle[0].y == 0.0 && f.ankle[1].norm() == 0.0 && f.angle == [0.0; 3]);
                        pivot = None;
                    }
                    Contact::Air => pivot = None,
                }
            }
        }
        // At rest at the paper's lift-off (k Tc) and touch-down ((k+1) Tc + Td) instants.
        for k in 0..2 {
            let side = if k % 2 == 0 { p.first_swing } else { p.first_swing.other() };
            for t in [k as f64 * p.cycle, (k + 1) as f64 * p.cycle + p.double_support] {
                let f = plan.foot(side, t);
                assert!(f.ankle[1].norm() < 1e-14 && f.angle[1].abs() < 1e-14, "{name} t = {t}");
            }
        }
    }
}

#[test]
fn hip_is_periodic_at_constant_height() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 4);
        for k in 0..3 {
            let a = plan.reference(k as f64 * p.cycle).unwrap();
            let b = plan.reference((k + 1) as f64 * p.cycle).unwrap();
            assert!((a.hip[1].x - b.hip[1].x).abs() < 1e-12, "{name}: Eq. 8 velocity");
            assert!((a.hip[2].x - b.hip[2].x).abs() < 1e-11, "{name}: Eq. 8 acceleration");
            assert!((b.hip[0].x - a.hip[0].x - p.step).abs() < 1e-12, "{name}: one step per cycle");
        }
        for i in 0..1000 {
            let r = plan.reference(i as f64 * plan.duration() / 1000.0).unwrap();
            assert_eq!(r.hip[0].y, p.hip_height);
            assert_eq!((r.hip[1].y, r.hip[2].y), (0.0, 0.0));
        }
    }
}

/// Value, velocity and acceleration continuous at `t` to the order of `h`.
fn continuous(plan: &GaitPlan, t: f64, what: &str) {
    let h = 1e-7;
    for side in sides() {
        let (a, b) = (plan.foot(side, t - h), plan.foot(side, t + h));
        for d in 0..3 {
            let tol = [1e-6, 1e-5, 1e-4][d];
            assert!((a.ankle[d] - b.ankle[d]).norm() < tol, "{what}: ankle derivative {d} jumps at {t}");
            assert!((a.angle[d] - b.angle[d]).abs() < tol, "{what}: angle derivative {d} jumps at {t}");
        }
    }
    let (a, b) = (plan.reference(t - h).unwrap(), plan.reference(t + h).unwrap());
    for d in 0..3 {
        assert!((a.hip[d] - b.hip[d]).norm() < [1e-6, 1e-5, 1e-4][d], "{what}: hip derivative {d} at {t}");
    }
}

#[test]
fn trajectories_are_c2_across_every_join() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        for k in 0..3 {
            let t0 = k as f64 * p.cycle;
            for t in [t0 + p.double_support, t0 + p.t_max, t0 + p.cycle - 1e-6, t0 + 0.5] {
                if t > 1e-6 && t < plan.duration() - 1e-6 {
                    continuous(&plan, t, name);
                }
            }
            if k > 0 {
                continuous(&plan, t0, name);
            }
        }
    }
}

#[test]
fn swing_foot_does_not_overshoot() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let s = biped_gait::summarize(&plan, 1e-3).unwrap();
        assert!(s.swing.min_ankle_velocity_x >= -1e-12, "{name}: backwards {}", s.swing.min_ankle_velocity_x);
        assert!(s.swing.min_clearance >= -1e-12, "{name}: sole below ground {}", s.swing.min_clearance);
        assert!(s.swing.max_ankle_height <= p.z_max + 1e-12);
        assert!(s.swing.min_angle >= p.lift_angle - 1e-12 && s.swing.max_angle <= p.strike_angle + 1e-12);
    }
}

#[test]
fn the_printed_table_walks_backwards_in_double_support_and_the_variant_does_not() {
    let paper = biped_gait::summarize(&common::plan(&common::paper_gait(), 3), 1e-3).unwrap();
    assert!((paper.hip_dsp_advance - (0.15 - 0.15 - 0.11)).abs() < 1e-12);
    assert!(!paper.hip_monotone && paper.hip_velocity[0] < -0.1);
    let fwd = biped_gait::summarize(&common::plan(&common::forward_gait(), 3), 1e-3).unwrap();
    assert!(fwd.hip_monotone && fwd.hip_dsp_advance > 0.0);
    assert!(fwd.ssp.min_margin > 0.0 && fwd.dsp.min_margin > 0.0, "forward variant keeps the ZMP inside");
}

#[test]
fn feet_arrive_at_the_floor_at_the_landing_speeds() {
    let mut p = common::forward_gait();
    let (heel_speed, toe_rate) = (0.02, 0.4);
    p.landing = biped_gait::Landing { heel_speed, toe_rate };
    let plan = common::plan(&p, 3);
    let foot = |side| plan.robot().params().leg(side).foot;
    for k in 0..2 {
        let side = if k % 2 == 0 { p.first_swing } else { p.first_swing.other() };
        let heel = foot(side).heel;
        // heel strike at (k+1) Tc: the heel, just before, moves down at heel_speed
        let strike = (k + 1) as f64 * p.cycle;
        let f = plan.foot(side, strike - 1e-9);
        assert_eq!(f.contact, Contact::Air);
        let v_heel = f.ankle[1] - biped_core::e_perp(f.angle[0]) * (heel * f.angle[1]);
        assert!((v_heel.y + heel_speed).abs() < 1e-6, "cycle {k}: heel at {} m/s", v_heel.y);
        let h = f.ankle[0] - biped_core::e(f.angle[0]) * heel;
        assert!(h.y.abs() < 1e-9, "cycle {k}: heel {} m above the floor", h.y);
        // foot flat at (k+1) Tc + Td: the foot angle reaches 0 at toe_rate
        let flat = strike + p.double_support;
        let f = plan.foot(side, flat - 1e-9);
        assert_eq!(f.contact, Contact::Heel);
        assert!((f.angle[1] + toe_rate).abs() < 1e-6, "cycle {k}: foot comes flat at {} rad/s", f.angle[1]);
        assert!(f.angle[0] > 0.0 && f.angle[0] < 1e-8, "cycle {k}: {}", f.angle[0]);
    }
    // a negative speed is refused by name
    let mut bad = common::forward_gait();
    bad.landing.toe_rate = -0.1;
    let e = biped_core::Validate::validate(&bad).unwrap_err();
    assert!(e.to_string().contains("landing.toe_rate"), "{e}");
}

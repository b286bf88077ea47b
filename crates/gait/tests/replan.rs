//! Force-aware CoM re-planning (`GaitPlan::replanned`): the reference is
//! C² at the re-planning instant, the re-planned CoM obeys the pendulum with
//! the force, the feet and hip are kept, and the desired centre of pressure
//! returns to the plan's after the transition.

use crate::common;

use biped_gait::{GaitError, GaitPlan, Joints, Reference};

const PUSH: f64 = 20.0;

fn forward(cycles: usize) -> GaitPlan {
    common::plan(&common::forward_gait(), cycles)
}

fn joints(r: &Reference) -> [Vec<f64>; 3] {
    match r.joints {
        Joints::Ssp { q, qd, qdd } => {
            [q.as_slice().to_vec(), qd.as_slice().to_vec(), qdd.as_slice().to_vec()]
        }
        Joints::Dsp { q, qd, qdd } => {
            [q.as_slice().to_vec(), qd.as_slice().to_vec(), qdd.as_slice().to_vec()]
        }
    }
}

#[test]
fn the_reference_is_c2_at_the_replanning_instant_and_unchanged_before() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    for t in [0.35, 0.7, 1.3, 2.5, 3.6] {
        let new = plan.replanned(t, PUSH, h, 0.6).unwrap();
        let (a, b) = (plan.reference(t).unwrap(), new.reference(t).unwrap());
        let (ja, jb) = (joints(&a), joints(&b));
        for d in 0..3 {
            for (x, y) in ja[d].iter().zip(&jb[d]) {
                assert!((x - y).abs() < 1e-9 * (1.0 + x.abs()), "t = {t}, derivative {d}: {x} vs {y}");
            }
        }
        for i in 0..3 {
            assert!((a.com[i] - b.com[i]).abs() < 1e-9, "t = {t}: com[{i}] {} vs {}", a.com[i], b.com[i]);
        }
        // before t nothing changed, bit for bit
        let early = plan.reference(t - 0.05).unwrap();
        assert_eq!(early, new.reference(t - 0.05).unwrap(), "t = {t}");
        // after t the feet and the hip are the plan's; the CoM is not
        let late = t + 0.3;
        let (a, b) = (plan.reference(late).unwrap(), new.reference(late).unwrap());
        assert_eq!((a.hip, a.swing_foot, a.stance_foot), (b.hip, b.swing_foot, b.stance_foot));
        assert!(b.com[0] < a.com[0] - 1e-3, "t = {t}: the CoM moves back against a forward push");
        assert_eq!(new.planned_force(late), PUSH);
        assert_eq!(new.planned_force(t - 1e-6), 0.0);
    }
}

#[test]
fn the_replanned_com_obeys_the_pendulum_with_the_force() {
    // ẍ = ω² (x − (p − δ)), with p the desired CoP the plan reports
    let plan = forward(2);
    let h = plan.params().hip_height;
    let new = plan.replanned(0.7, PUSH, h, 0.6).unwrap();
    let w2 = plan.robot().params().gravity / plan.com_height();
    let delta = new.zmp_shift(PUSH, h);
    let m: f64 = plan.robot().ssp(biped_core::Side::Left).total_mass();
    assert!((delta - PUSH * h / (m * plan.robot().params().gravity)).abs() < 1e-15);
    for i in 0..600 {
        let t = 0.7 + i as f64 * 0.01;
        let [x, _, xdd] = new.com(t);
        let p = new.zmp(t);
        assert!((xdd - w2 * (x - (p - delta))).abs() < 1e-9, "t = {t}: {xdd} vs {}", w2 * (x - p + delta));
    }
    // after the transition the desired CoP is the plan's again, and the
    // CoM is the plan's moved back by δ once the transient has decayed
    for t in [1.4, 2.0, 3.0, 4.0, 6.0] {
        assert!((new.zmp(t) - plan.zmp(t)).abs() < 1e-12, "t = {t}");
    }
    let end = plan.duration();
    assert!((new.com(end)[0] - (plan.com(end)[0] - delta)).abs() < 1e-12);
    let r = &new.replans()[0];
    assert_eq!((r.start(), r.force(), r.height(), r.transition()), (0.7, PUSH, h, 0.6));
    assert!((r.shift() - delta).abs() < 1e-15);
}

#[test]
fn replanning_again_composes_and_zero_force_returns_to_the_plan() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let once = plan.replanned(0.7, PUSH, h, 0.6).unwrap();
    let twice = once.replanned(1.5, 1.5 * PUSH, h, 0.6).unwrap();
    assert_eq!(twice.replans().len(), 2);
    assert_eq!(twice.planned_force(1.2), PUSH);
    assert_eq!(twice.planned_force(1.6), 1.5 * PUSH);
    let (a, b) = (once.reference(1.5).unwrap(), twice.reference(1.5).unwrap());
    for d in 0..3 {
        for (x, y) in joints(&a)[d].iter().zip(&joints(&b)[d]) {
            assert!((x - y).abs() < 1e-9 * (1.0 + x.abs()), "derivative {d}: {x} vs {y}");
        }
    }
    // the push ends: planning for zero force brings the CoM back to the plan
    let back = once.replanned(2.0, 0.0, h, 0.6).unwrap();
    let end = plan.duration();
    assert!((back.com(end)[0] - plan.com(end)[0]).abs() < 1e-12);
    for t in [3.0, 5.0] {
        assert!((back.zmp(t) - plan.zmp(t)).abs() < 1e-12);
    }
    // a re-plan before an existing one replaces it
    let earlier = twice.replanned(1.0, PUSH, h, 0.6).unwrap();
    assert_eq!(earlier.replans().len(), 2);
    assert_eq!(earlier.planned_force(1.6), PUSH);
}

#[test]
fn bad_requests_are_refused_by_name() {
    let plan = forward(1);
    let h = plan.params().hip_height;
    assert_eq!(common::field(plan.replanned(0.7, f64::NAN, h, 0.6).unwrap_err()), "force");
    assert_eq!(common::field(plan.replanned(0.7, PUSH, -1.0, 0.6).unwrap_err()), "height");
    assert_eq!(common::field(plan.replanned(0.7, PUSH, h, 0.0).unwrap_err()), "transition");
    assert_eq!(common::field(plan.replanned(-1.0, PUSH, h, 0.6).unwrap_err()), "t");
    let end = plan.duration();
    assert!(matches!(plan.replanned(end - 1e-3, PUSH, h, 0.6), Err(GaitError::Infeasible { .. })));
    // a force the trunk cannot lean against (its CoM would have to be
    // further behind the hip than the trunk is long) is a typed error
    assert!(matches!(plan.replanned(0.7, 2.0 * PUSH, h, 0.6), Err(GaitError::TrunkOutOfReach { .. })));
}

#[test]
fn the_plateau_exceeds_the_shift_and_falls_toward_it_as_the_transition_grows() {
    // capturing the pendulum needs the CoP ahead of the plan by about δ
    // over a time ~1/ω: a short transition needs a higher plateau
    let plan = forward(2);
    let h = plan.params().hip_height;
    let mut last = f64::INFINITY;
    for tau in [0.3, 0.45, 0.6, 0.9, 1.2, 2.0] {
        let new = plan.replanned(0.7, PUSH, h, tau).unwrap();
        let r = &new.replans()[0];
        assert!(
            r.plateau() > r.shift() && r.plateau() < last,
            "τ = {tau}: plateau {} after {last}",
            r.plateau()
        );
        last = r.plateau();
        // the desired CoP starts Δ ahead of the plan's (the push, unknown before)
        assert!((new.zmp(0.7) - plan.zmp(0.7) - r.shift()).abs() < 1e-12);
    }
}

#[test]
fn the_support_aware_replan_picks_the_transition_with_the_largest_margin() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let best = plan.replanned_in_support(0.7, PUSH, h, 2.0).unwrap();
    let b = best.replans().last().unwrap();
    for f in biped_gait::TRANSITION_FRACTIONS {
        let p = plan.replanned(0.7, PUSH, h, 2.0 * f).unwrap();
        assert!(b.margin() >= p.replans().last().unwrap().margin(), "fraction {f}");
    }
    // 20 N at the start of the single support fits the foot in the model; 30 N does not
    assert!(b.margin() > 0.0, "margin {}", b.margin());
    let big = plan.replanned_in_support(0.7, 1.5 * PUSH, h, 2.0).unwrap();
    assert!(big.replans().last().unwrap().margin() < 0.0);
}

/// From a CoM `offset` off the plan's (capture-point feedback): the
/// re-planned CoM starts at the plan's plus the offset, position and
/// velocity, and obeys the pendulum with the force from there; the feet and
/// hip are kept; a zero offset is [`GaitPlan::replanned`] bit for bit; a
/// non-finite offset is refused by name.
#[test]
fn a_replan_from_an_offset_starts_at_the_offset_state() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let w = plan.pendulum().unwrap().omega();
    for (t, offset) in [(0.8, [0.01, 0.02]), (1.6, [-0.005, 0.03]), (3.7, [0.004, -0.01])] {
        let new = plan.replanned_from(t, PUSH, h, 1.0, offset).unwrap();
        let (a, b) = (plan.com(t), new.com(t));
        assert!((b[0] - a[0] - offset[0]).abs() < 1e-9, "t = {t}: x {} vs {}", b[0], a[0]);
        assert!((b[1] - a[1] - offset[1]).abs() < 1e-9, "t = {t}: ẋ {} vs {}", b[1], a[1]);
        let delta = plan.zmp_shift(PUSH, h);
        for k in 1..50 {
            let s = t + 0.02 * k as f64;
            let [x, _, xdd] = new.com(s);
            let drive = new.zmp(s) - delta;
            assert!((xdd - w * w * (x - drive)).abs() < 1e-7, "t = {t}, s = {s}");
        }
        let late = t + 0.3;
        let (ra, rb) = (plan.reference(late).unwrap(), new.reference(late).unwrap());
        assert_eq!((ra.hip, ra.swing_foot, ra.stance_foot), (rb.hip, rb.swing_foot, rb.stance_foot));
        let zero = plan.replanned_from(t, PUSH, h, 1.0, [0.0, 0.0]).unwrap();
        assert_eq!(zero.com(late), plan.replanned(t, PUSH, h, 1.0).unwrap().com(late));
    }
    let err = plan.replanned_from(0.8, PUSH, h, 1.0, [f64::NAN, 0.0]).unwrap_err();
    assert!(matches!(err, GaitError::InvalidParameter(ref p) if p.field == "offset[0]"), "{err:?}");
}

/// `ComReplan::cop_margin` skips only the brief jumps of the centre of
/// pressure (`MAX_COP_RATE` for less than `JUMP_SPAN`): a re-plan 30 ms
/// before the walk's end has a CoP sweeping back from its plateau at
/// thousands of m/s for longer than that, and those samples are measured
/// (the margin is the least over the 10 ms samples after the rise, every
/// one of them on the slope or the plateau). With no sample to measure
/// (15 ms before the end) the re-plan is refused, not given an infinite
/// margin.
#[test]
fn a_sustained_fast_cop_is_measured_and_an_empty_window_refused() {
    let plan = forward(1);
    let h = plan.params().hip_height;
    let end = plan.duration();
    let t = end - 0.03;
    let p = plan.replanned(t, PUSH, h, 2.0).unwrap();
    let r = p.replans().last().unwrap();
    let eps = biped_gait::RISE.min(0.25 * (end - t));
    let samples: Vec<f64> = (1..=3).map(|i| t + 0.01 * f64::from(i)).filter(|&s| s >= t + eps).collect();
    assert!(samples.len() >= 2, "{samples:?}");
    // the CoP sweeps: faster than MAX_COP_RATE half a jump span either side
    let fast = |s: f64| p.zmp_rate(s).abs() > biped_gait::MAX_COP_RATE;
    assert!(samples.iter().skip(1).all(|&s| fast(s - 0.5 * biped_gait::JUMP_SPAN) && fast(s)), "{samples:?}");
    let least = samples
        .iter()
        .map(|&s| {
            let rf = p.reference(s).unwrap();
            p.support(&rf).margin(rf.zmp)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(r.cop_margin().is_finite() && r.cop_margin() < -1.0, "{}", r.cop_margin());
    assert_eq!(r.cop_margin(), least);
    let e = plan.replanned(end - 0.015, PUSH, h, 2.0).unwrap_err();
    assert!(matches!(&e, GaitError::Infeasible { what, .. } if what.contains("to measure")), "{e:?}");
}

/// `ComReplan::min_normal` is the least vertical ground force of the
/// planned motion over the margin's samples (every 10 ms from the re-plan
/// to `MARGIN_AFTER` past its transition), as a fraction of the weight:
/// the same from the second formulation, the total ground force from the
/// momentum rate (`Chain::total_ground_force`), and the plan's own
/// `multibody_zmp_and_normal`, whose ZMP is `multibody_zmp` bit for bit.
/// A walking plan's vertical force stays near the weight (within ±50 %),
/// so its margin is finite.
#[test]
fn a_replan_records_the_least_vertical_force_it_plans() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let robot = plan.robot();
    let weight =
        robot.ssp(biped_core::Side::Left).total_mass() * robot.ssp(biped_core::Side::Left).gravity_constant();
    for (t, force) in [(0.7, PUSH), (1.3, -10.0), (3.6, 1.5 * PUSH)] {
        let new = plan.replanned(t, force, h, 0.8).unwrap();
        let r = new.replans().last().unwrap();
        let horizon = t + r.transition() + biped_gait::MARGIN_AFTER;
        let mut least = f64::INFINITY;
        let mut s = t;
        let mut i = 0;
        while s <= horizon {
            let x = new.reference(s).unwrap();
            let fz = match x.joints {
                Joints::Ssp { q, qd, qdd } => robot.ssp(x.stance).total_ground_force(&q, &qd, &qdd, &[]).y,
                Joints::Dsp { q, qd, qdd } => robot.dsp(x.stance).total_ground_force(&q, &qd, &qdd, &[]).y,
            };
            let (zmp, normal) = new.multibody_zmp_and_normal(&x);
            assert!((normal - fz).abs() < 1e-9 * weight, "t = {t}, s = {s}: {normal} vs {fz}");
            assert_eq!(zmp.to_bits(), new.multibody_zmp(&x).to_bits());
            least = least.min(fz / weight);
            i += 1;
            s = t + f64::from(i) * 0.01;
        }
        assert!((r.min_normal() - least).abs() < 1e-9, "t = {t}: {} vs {least}", r.min_normal());
        assert!(r.min_normal() > 0.5 && r.min_normal() < 1.5, "t = {t}: {}", r.min_normal());
        assert!(r.margin().is_finite(), "t = {t}");
    }
}

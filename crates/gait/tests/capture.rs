//! Capturability of the pushed pendulum (`biped_gait::capture`): the
//! unpushed plan's capture point is viable with at least its ZMP's margin,
//! a push moves the viable interval by its ZMP shift, and the supports of
//! a moved heel strike are those of the stepped plan itself.

use crate::common;

use biped_gait::{GaitError, GaitPlan, StepChange, SupportSpan};

fn forward(cycles: usize) -> GaitPlan {
    common::plan(&common::forward_gait(), cycles)
}

fn assert_spans_eq(a: &[SupportSpan], b: &[SupportSpan], tol: f64) {
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    for (x, y) in a.iter().zip(b) {
        for (p, q) in [(x.start, y.start), (x.end, y.end), (x.lo, y.lo), (x.hi, y.hi)] {
            assert!((p - q).abs() < tol, "{x:?} vs {y:?}");
        }
    }
}

#[test]
fn the_supports_are_one_span_per_phase_and_hold_the_plans_zmp() {
    let plan = forward(2);
    let all = plan.support_spans().unwrap();
    // one per phase, then the walk's stop (two spans)
    assert_eq!(all.len(), 3 + plan.switches().len());
    let spans = &all[..all.len() - 2];
    assert_eq!(spans[0].start, 0.0);
    assert_eq!(spans.last().unwrap().end, plan.duration());
    for w in all.windows(2) {
        assert_eq!(w[0].end, w[1].start);
    }
    // the support at every 10 ms sample is its span's (away from the
    // switches, where a pivoting foot is still or already flat)
    let mut t = 0.005;
    while t < plan.duration() {
        let r = plan.reference(t).unwrap();
        let poly = plan.support(&r);
        let s = spans.iter().find(|s| t >= s.start && t < s.end).unwrap();
        assert!((poly.lo - s.lo).abs() < 1e-9 && (poly.hi - s.hi).abs() < 1e-9, "{t}: {poly:?} {s:?}");
        t += 0.01;
    }
}

/// The walk's stop after its last heel strike: that double support's
/// polygon (the rear toe to the front heel) for the plan's double-support
/// time, then both feet flat from the rear heel to the front toe, held for
/// ever. Against a second formulation: a plan one cycle longer has that
/// double support after the same heel strike, and in its next single
/// support the front foot flat; the rear foot is the last single
/// support's.
#[test]
fn the_walk_ends_with_its_stop_on_both_feet() {
    let (two, three) = (forward(2), forward(3));
    let (a, b) = (two.support_spans().unwrap(), three.support_spans().unwrap());
    let (n, td, end) = (a.len(), two.params().double_support, two.duration());
    let (dsp, stand, last) = (a[n - 2], a[n - 1], a[n - 3]);
    assert_eq!((dsp.start, dsp.end, stand.start, stand.end), (end, end + td, end + td, end + td));
    // the longer plan's spans over the same times: its double support, its
    // next stance foot
    let at = |s: f64| *b.iter().find(|x| s >= x.start && s < x.end).unwrap();
    let (next_dsp, next_ssp) = (at(end + 0.5 * td), at(end + td + 0.1));
    assert!(
        (dsp.lo - next_dsp.lo).abs() < 1e-9 && (dsp.hi - next_dsp.hi).abs() < 1e-9,
        "{dsp:?} {next_dsp:?}"
    );
    assert!((stand.lo - last.lo).abs() < 1e-12, "{stand:?} {last:?}");
    assert!((stand.hi - next_ssp.hi).abs() < 1e-9, "{stand:?} {next_ssp:?}");
    // the unpushed walk can stop: its capture point at the end is inside
    let h = two.params().hip_height;
    assert!(two.capture_region(end, 0.0, h, None).unwrap().margin() > 0.01);
}

#[test]
fn the_unpushed_plans_capture_point_is_viable_by_at_least_its_zmps_margin() {
    // ξ(t) is the discounted mean of the ZMP ahead and [L, U] that of the
    // support bounds, so ξ is as far inside as the ZMP is at worst (up to
    // the plan's end condition, whose effect decays as e^{−ω (T − t)})
    let plan = forward(2);
    let h = plan.params().hip_height;
    let zmp_margin = (0..=(plan.duration() / 0.005) as usize)
        .map(|i| {
            let t = i as f64 * 0.005;
            plan.support(&plan.reference(t).unwrap()).margin(plan.zmp(t))
        })
        .fold(f64::INFINITY, f64::min);
    assert!(zmp_margin > 0.02, "{zmp_margin}");
    let mut t = 0.0;
    while t < plan.duration() - 1.0 {
        let m = plan.capture_region(t, 0.0, h, None).unwrap().margin();
        assert!(m >= zmp_margin - 1e-3, "t = {t}: {m} < {zmp_margin}");
        t += 0.01;
    }
}

#[test]
fn a_push_moves_the_viable_interval_back_by_its_zmp_shift() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    for t in [0.2, 0.7, 1.3, 2.8] {
        let free = plan.capture_region(t, 0.0, h, None).unwrap();
        for f in [-10.0, 20.0, 30.0] {
            let pushed = plan.capture_region(t, f, h, None).unwrap();
            let d = plan.zmp_shift(f, h);
            assert_eq!(pushed.dcm, free.dcm);
            assert!((free.hi - pushed.hi - d).abs() < 1e-12 && (free.lo - pushed.lo - d).abs() < 1e-12);
        }
    }
    // 20 N from 1.3 s is just out in place; 30 N is out by more
    let m = |f: f64| plan.capture_region(1.3, f, h, None).unwrap().margin();
    assert!(m(10.0) > 0.0 && m(20.0) < 0.0 && m(30.0) < m(20.0));
}

#[test]
fn an_unchanged_step_gives_the_plans_supports() {
    let plan = forward(2);
    let same = plan.stepped_spans(1.466, StepChange { landing: 3.5, shift: 0.0, clearance: 0.0 }).unwrap();
    assert_spans_eq(&same, &plan.support_spans().unwrap(), 1e-12);
}

#[test]
fn a_moved_heel_strike_gives_the_stepped_plans_supports() {
    // the schedule built from the plan's supports against the supports of
    // the re-planned walk itself (GaitPlan::stepped_from), for an earlier
    // longer step, an earlier shorter one and a later one
    let plan = forward(2);
    let h = plan.params().hip_height;
    for (t, change) in [
        (1.466, StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 }),
        (1.466, StepChange { landing: 2.6, shift: -0.05, clearance: 0.0 }),
        (1.466, StepChange { landing: 3.9, shift: -0.05, clearance: 0.0 }),
        // the walk's last step: its stop moves with it
        (4.966, StepChange { landing: 5.7, shift: 0.1, clearance: 0.0 }),
        (4.966, StepChange { landing: 7.4, shift: -0.05, clearance: 0.0 }),
    ] {
        let stepped = plan.stepped_from(t, change, 0.0, h, [0.0, 0.0]).unwrap();
        assert_spans_eq(&plan.stepped_spans(t, change).unwrap(), &stepped.support_spans().unwrap(), 1e-9);
    }
    // from the first double support the next heel strike is moved
    let change = StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 };
    assert_eq!(plan.stepped_spans(0.2, change).unwrap(), plan.stepped_spans(1.466, change).unwrap());
}

#[test]
fn a_longer_step_captures_a_forward_push_the_plan_cannot() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let in_place = plan.capture_region(2.0, 20.0, h, None).unwrap();
    let step = |shift: f64| StepChange { landing: 2.2, shift, clearance: 0.0 };
    let stepped = |shift: f64| plan.capture_region(2.0, 20.0, h, Some(step(shift))).unwrap();
    assert!(in_place.margin() < 0.0 && stepped(0.2).margin() > 0.0);
    // further forward raises both bounds
    assert!(stepped(0.2).hi > stepped(0.1).hi && stepped(0.2).lo > stepped(0.1).lo);
}

#[test]
fn a_step_that_cannot_be_changed_is_refused_by_name() {
    let plan = forward(2);
    // past the walk's end: no heel strike after it (the last single
    // support's is the walk's end, whose stop follows it)
    let change = StepChange { landing: plan.duration() + 0.2, shift: 0.0, clearance: 0.0 };
    let e = plan.stepped_spans(plan.duration() + 0.1, change).unwrap_err();
    assert!(matches!(e, GaitError::Infeasible { .. }), "{e:?}");
    // a landing before the swing's lift-off (0.7 s) or after the latest
    let early = StepChange { landing: 0.6, shift: 0.0, clearance: 0.0 };
    assert_eq!(common::field(plan.stepped_spans(0.2, early).unwrap_err()), "landing");
    let never = StepChange { landing: 50.0, shift: 0.0, clearance: 0.0 };
    assert_eq!(common::field(plan.stepped_spans(1.0, never).unwrap_err()), "landing");
    let far = StepChange { landing: 2.0, shift: 5.0, clearance: 0.0 };
    assert_eq!(common::field(plan.stepped_spans(1.0, far).unwrap_err()), "shift");
    let h = plan.params().hip_height;
    assert_eq!(common::field(plan.capture_region(1.0, f64::NAN, h, None).unwrap_err()), "force");
}

#[test]
fn the_legs_reach_bounds_a_step_and_the_limit_is_the_best_step_within_it() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    // 1 m legs, the hip at 0.9 m: each ankle up to √(1 − 0.81) from below the hip
    assert!((plan.step_reach() - 2.0 * 0.19f64.sqrt()).abs() < 1e-12);
    let (change, region) = plan.capture_limit(1.3, 30.0, h, 0.15, 12, 21).unwrap().unwrap();
    // within reach of the stance ankle (0: the first single support's)
    let spans = plan.support_spans().unwrap();
    let landing_ankle = spans[3].lo + 0.05 + change.shift;
    assert!(landing_ankle.abs() <= plan.step_reach() + 1e-12, "{change:?}");
    assert!(change.landing >= 1.45 - 1e-12 && change.landing <= 3.5, "{change:?}");
    // it is the step change of its grid the bound likes best: as
    // `capture_region` with that change, and no better than the best
    assert_eq!(plan.capture_region(1.3, 30.0, h, Some(change)).unwrap(), region);
    assert!(region.margin() > plan.capture_region(1.3, 30.0, h, None).unwrap().margin());
    let grid = biped_gait::StepChange { landing: 1.45, shift: 0.25, clearance: 0.0 };
    assert!(region.margin() >= plan.capture_region(1.3, 30.0, h, Some(grid)).unwrap().margin() - 1e-12);
    // landing at once is allowed (that candidate is skipped, not an error)
    assert!(plan.capture_limit(1.3, 30.0, h, 0.0, 12, 21).unwrap().is_some());
    // a later earliest landing can only do worse
    let later = plan.capture_limit(1.3, 30.0, h, 0.6, 12, 21).unwrap().unwrap().1;
    assert!(later.margin() < region.margin());
    // the last single support's step too: the walk's stop comes after it
    let late = plan.duration() - 0.5;
    let (last, region) = plan.capture_limit(late, 30.0, h, 0.15, 12, 21).unwrap().unwrap();
    assert!(last.landing >= late + 0.15 - 1e-12 && last.landing <= plan.duration() + 1e-12, "{last:?}");
    assert!(region.margin() > plan.capture_region(late, 30.0, h, None).unwrap().margin(), "{region:?}");
}

#[test]
fn in_a_double_support_the_limit_lifts_the_rear_foot_at_once() {
    // from 0.2 s the rear foot lifts at 0.2 s and the front one stands
    // alone: the supports are the double support to 0.2 s, the next single
    // support's foot from then to the landing, and the moved rest
    let plan = forward(2);
    let h = plan.params().hip_height;
    let (change, region) = plan.capture_limit(0.2, 20.0, h, 0.15, 12, 21).unwrap().unwrap();
    let spans = plan.support_spans().unwrap();
    let (dt, dx) = (change.landing - spans[2].start, change.shift);
    let mut by_hand = vec![
        SupportSpan { end: 0.2, ..spans[0] },
        SupportSpan { start: 0.2, end: change.landing, ..spans[1] },
        // the rear toe (0.15) to the moved heel
        SupportSpan {
            start: change.landing,
            end: spans[2].end + dt,
            lo: spans[2].hi.min(spans[2].lo + dx),
            hi: spans[2].hi.max(spans[2].lo + dx),
        },
    ];
    by_hand.extend(spans[3..].iter().map(|s| SupportSpan {
        start: s.start + dt,
        end: s.end + dt,
        lo: s.lo + dx,
        hi: s.hi + dx,
    }));
    let omega = plan.pendulum().unwrap().omega();
    let [lo, hi] = biped_gait::capture::viable_dcm(&by_hand, omega, plan.zmp_shift(20.0, h), 0.2);
    assert!((region.lo - lo).abs() < 1e-12 && (region.hi - hi).abs() < 1e-12, "{region:?} vs [{lo}, {hi}]");
    // lifting at once does better than the same step lifted at the
    // planned toe-off (0.7 s): the front foot flat is a larger support
    // than the double support's 50 mm
    assert!(change.landing > 0.7, "{change:?}");
    let w = plan.capture_region(0.2, 20.0, h, Some(change)).unwrap();
    assert!(region.margin() > w.margin(), "{region:?} vs {w:?}");
}

#[test]
fn bad_limit_settings_are_refused_by_name() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    assert_eq!(common::field(plan.capture_limit(1.0, 10.0, h, -1.0, 12, 21).unwrap_err()), "earliest");
    assert_eq!(common::field(plan.capture_limit(1.0, 10.0, h, 0.1, 1, 21).unwrap_err()), "landings");
    assert_eq!(common::field(plan.capture_limit(1.0, 10.0, h, 0.1, 12, 100_000).unwrap_err()), "shifts");
    assert_eq!(common::field(plan.capture_limit(-1.0, 10.0, h, 0.1, 12, 21).unwrap_err()), "t");
}

/// `capture_region_within`: with margin 0 it is `capture_region`; with a
/// margin it is the viable interval of the supports shrunk by hand
/// (`viable_dcm`), a narrow span shrinking to its middle; a margin out of
/// range is refused by name.
#[test]
fn a_margin_shrinks_every_support_before_the_viable_interval_is_found() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let change = StepChange { landing: 2.0, shift: 0.1, clearance: 0.0 };
    let omega = plan.pendulum().unwrap().omega();
    for step in [None, Some(change)] {
        let plain = plan.capture_region(1.3, 20.0, h, step).unwrap();
        assert_eq!(plan.capture_region_within(1.3, 20.0, h, step, 0.0).unwrap(), plain);
        let m = 0.03;
        let spans = match step {
            Some(c) => plan.stepped_spans(1.3, c).unwrap(),
            None => plan.support_spans().unwrap(),
        };
        // the plan's first double support is 50 mm long: it shrinks to its middle
        assert!(spans.iter().any(|s| s.hi - s.lo < 2.0 * m), "{spans:?}");
        let shrunk: Vec<SupportSpan> = spans
            .iter()
            .map(|s| {
                let mid = 0.5 * (s.lo + s.hi);
                if s.hi - s.lo < 2.0 * m {
                    SupportSpan { lo: mid, hi: mid, ..*s }
                } else {
                    SupportSpan { lo: s.lo + m, hi: s.hi - m, ..*s }
                }
            })
            .collect();
        let [lo, hi] = biped_gait::capture::viable_dcm(&shrunk, omega, plan.zmp_shift(20.0, h), 1.3);
        let within = plan.capture_region_within(1.3, 20.0, h, step, m).unwrap();
        assert_eq!((within.dcm, within.lo, within.hi), (plain.dcm, lo, hi));
        // a single support's bounds move by the margin and more (the later supports shrink too)
        assert!(within.lo > plain.lo && within.hi < plain.hi, "{within:?} vs {plain:?}");
    }
    let e = plan.capture_region_within(1.3, 20.0, h, None, -0.01).unwrap_err();
    assert_eq!(common::field(e), "margin");
}

#[test]
fn a_hurried_lift_off_gives_the_lifted_plans_supports() {
    // the schedule built from the plan's supports against the supports of
    // the re-planned walk itself (GaitPlan::lifted_from)
    let plan = forward(2);
    let h = plan.params().hip_height;
    for (t, lift, change) in [
        (0.2, 0.3, StepChange { landing: 1.2, shift: 0.1, clearance: 0.0 }),
        (0.05, 0.6, StepChange { landing: 3.0, shift: -0.05, clearance: 0.0 }),
        // the last step's double support: its stop moves with it
        (3.6, 3.7, StepChange { landing: 4.5, shift: 0.15, clearance: 0.0 }),
    ] {
        let style = biped_gait::StepStyle::default();
        let lifted = plan.lifted_from(t, lift, change, 0.0, h, [0.0, 0.0], style).unwrap();
        assert_spans_eq(&plan.lifted_spans(t, lift, change).unwrap(), &lifted.support_spans().unwrap(), 1e-9);
    }
    // lifted at its start, the spans are the bound's that lift at once
    let change = StepChange { landing: 1.2, shift: 0.1, clearance: 0.0 };
    let spans = plan.lifted_spans(0.2, 0.2, change).unwrap();
    assert!(spans.iter().any(|s| s.start == 0.2 && s.end == 1.2), "{spans:?}");
    // in a single support nothing is lifted
    assert!(matches!(plan.lifted_spans(1.0, 1.0, change).unwrap_err(), GaitError::Infeasible { .. }));
}

/// On flat feet (`flat_support_spans`, `capture_region_flat`): every
/// double support's polygon runs from the rear heel to the front toe, the
/// soles laid flat from the rear toe and the front heel (0.35 m on the
/// paper's feet, whose soles overlap by 50 mm at the heel strike, against
/// the plan's 50 mm), the single supports and the stop unchanged. The
/// viable interval only widens, so whatever the plan's supports capture in
/// place the flat feet capture too; −10 N from 0.1 s, which the plan's
/// 50 mm double support cannot take in place, they can.
#[test]
fn flat_feet_in_the_double_supports_widen_them_to_the_front_toe_and_capture_more() {
    let plan = forward(2);
    let (plain, flat) = (plan.support_spans().unwrap(), plan.flat_support_spans().unwrap());
    assert_eq!(plain.len(), flat.len());
    let p = *common::robot().params();
    let sole = p.left.foot.heel + p.left.foot.toe;
    let mut doubles = 0;
    for (i, (a, b)) in plain.iter().zip(&flat).enumerate() {
        assert_eq!((a.start, a.end), (b.start, b.end));
        let mid = 0.5 * (a.start + a.end);
        let double = i + 2 < plain.len() && plan.phase_at(mid).1 == biped_core::Phase::Dsp;
        if double {
            doubles += 1;
            // the plan's polygon: the front heel to the rear toe, 50 mm
            let (front_heel, rear_toe) = (a.lo, a.hi);
            assert!((rear_toe - front_heel - 0.05).abs() < 1e-9, "{a:?}");
            assert!(
                (b.lo - (rear_toe - sole)).abs() < 1e-9 && (b.hi - (front_heel + sole)).abs() < 1e-9,
                "{b:?}"
            );
            assert!((b.hi - b.lo - 0.35).abs() < 1e-9, "{b:?}");
        } else if i + 2 == plain.len() {
            // the stop's double support stands on the final stand's feet
            assert_eq!((b.lo, b.hi), (plain[i + 1].lo, plain[i + 1].hi), "{b:?}");
        } else {
            assert_eq!(a, b);
        }
    }
    assert_eq!(doubles, 2, "a double support a cycle");
    let h = plan.params().hip_height;
    for force in [-15.0, -10.0, -5.0, 5.0, 10.0, 20.0, 30.0] {
        for onset in [0.1, 0.6, 2.6, 3.6, 5.1] {
            let (a, b) = (
                plan.capture_region(onset, force, h, None).unwrap(),
                plan.capture_region_flat(onset, force, h).unwrap(),
            );
            assert_eq!(a.dcm, b.dcm);
            assert!(b.lo <= a.lo + 1e-12 && b.hi >= a.hi - 1e-12, "{force} N from {onset} s: {a:?} {b:?}");
        }
    }
    let (a, b) =
        (plan.capture_region(0.1, -10.0, h, None).unwrap(), plan.capture_region_flat(0.1, -10.0, h).unwrap());
    assert!(a.margin() < 0.0 && b.margin() > 0.0, "{a:?} {b:?}");
    assert!(matches!(plan.capture_region_flat(0.1, 1e9, h), Err(GaitError::InvalidParameter(_))));
}

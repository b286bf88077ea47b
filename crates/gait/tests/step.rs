//! Step changes (`GaitPlan::stepped_from`): the swing lands earlier and
//! further (or later and shorter), the reference stays C² at the change, the landing comes when
//! and where the change says, the later steps are the old ones translated,
//! and the re-planned CoM obeys the pendulum on its own driving ZMP.

use crate::common;

use biped_core::Phase;
use biped_gait::{Contact, GaitError, GaitPlan, Joints, Reference, StepChange, StepStyle, SwingPath};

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

const T: f64 = 1.466;
const CHANGE: StepChange = StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 };
const LATER: StepChange = StepChange { landing: 3.9, shift: -0.05, clearance: 0.0 };

/// Both swing paths.
const PATHS: [SwingPath; 2] = [SwingPath::Shifted, SwingPath::Retargeted];

fn stepped(plan: &GaitPlan, t: f64, change: StepChange, swing: SwingPath) -> GaitPlan {
    let style = StepStyle { swing, ..StepStyle::default() };
    plan.stepped_from_with(t, change, 0.0, plan.params().hip_height, [0.0, 0.0], style).unwrap()
}

#[test]
fn the_reference_is_c2_at_the_change_and_unchanged_before() {
    for path in PATHS {
        c2_at_the_change(path);
    }
}

fn c2_at_the_change(path: SwingPath) {
    let plan = forward(2);
    let new = stepped(&plan, T, CHANGE, path);
    for t in [0.3, 1.0, T - 0.01, T] {
        let (a, b) = (joints(&plan.reference(t).unwrap()), joints(&new.reference(t).unwrap()));
        for d in 0..3 {
            for (x, y) in a[d].iter().zip(&b[d]) {
                assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()), "t = {t}, derivative {d}: {x} vs {y}");
            }
        }
    }
    // and it moves on smoothly: the rates are the derivatives of the positions
    for t in [T + 0.01, 1.8, 2.1, 2.3, 3.0] {
        let e = 1e-5;
        let (m, c, p) =
            (new.reference(t - e).unwrap(), new.reference(t).unwrap(), new.reference(t + e).unwrap());
        let (jm, jc, jp) = (joints(&m), joints(&c), joints(&p));
        for i in 0..jc[0].len() {
            let v = (jp[0][i] - jm[0][i]) / (2.0 * e);
            let a = (jp[1][i] - jm[1][i]) / (2.0 * e);
            assert!((v - jc[1][i]).abs() < 1e-4 * (1.0 + v.abs()), "t = {t}, q̇[{i}]: {v} vs {}", jc[1][i]);
            assert!((a - jc[2][i]).abs() < 1e-2 * (1.0 + a.abs()), "t = {t}, q̈[{i}]: {a} vs {}", jc[2][i]);
        }
    }
}

#[test]
fn the_swing_lands_when_and_where_the_change_says() {
    let plan = forward(2);
    let planned = plan.landing_after(T).unwrap();
    assert_eq!(planned, 3.5);
    // earlier and further, and later and shorter, on either path
    for (change, path) in [CHANGE, LATER].into_iter().flat_map(|c| PATHS.map(|p| (c, p))) {
        let new = stepped(&plan, T, change, path);
        assert!((new.duration() - (plan.duration() - (planned - change.landing))).abs() < 1e-12);
        assert!(
            new.switches().iter().any(|&(t, p)| p == Phase::Dsp && (t - change.landing).abs() < 1e-9),
            "{:?}",
            new.switches()
        );
        let (before, after) =
            (new.reference(change.landing - 1e-6).unwrap(), new.reference(change.landing).unwrap());
        assert_eq!((before.phase, after.phase), (Phase::Ssp, Phase::Dsp));
        // the heel lands `shift` further than the old plan's, which has it at its heel strike
        let old = plan.reference(planned).unwrap();
        assert_eq!(after.swing_foot.contact, Contact::Heel);
        let (x_new, x_old) = (after.swing_foot.ankle[0].x, old.swing_foot.ankle[0].x);
        assert!((x_new - x_old - change.shift).abs() < 1e-9, "{x_new} vs {x_old}");
        assert!((after.swing_foot.ankle[0].y - old.swing_foot.ankle[0].y).abs() < 1e-9);
        // and with the same heel speed: the clock's rate is the plan's at the landing
        let (vn, vo) = (after.swing_foot.ankle[1], old.swing_foot.ankle[1]);
        assert!((vn - vo).norm() < 1e-6, "{vn} vs {vo}");
        let rec = new.step_changes();
        assert_eq!(rec.len(), 1);
        assert_eq!((rec[0].at, rec[0].planned_landing, rec[0].change), (T, planned, change));
    }
}

#[test]
fn a_later_landing_slows_the_swing_and_keeps_it_monotone() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let planned = plan.landing_after(T).unwrap();
    let latest = biped_gait::latest_landing(T, planned);
    // the slowest clock the limit allows: the swing's ankle still moves
    // forward all the way, only slower than planned
    let new = plan
        .stepped_from(T, StepChange { landing: latest, shift: 0.0, clearance: 0.0 }, 0.0, h, [0.0; 2])
        .unwrap();
    let mut last = new.reference(T).unwrap().swing_foot.ankle[0].x;
    let n = 200;
    for i in 1..=n {
        let t = T + (latest - T) * i as f64 / n as f64;
        let x = new.reference(t).unwrap().swing_foot.ankle[0].x;
        assert!(x >= last - 1e-12, "t = {t}: the ankle went back from {last} to {x}");
        last = x;
    }
    // halfway the clock runs at MIN_STEP_RATE of the plan's: the swing's
    // speed there is that fraction of the old plan's at the same place
    let mid = 0.5 * (T + latest);
    let (a, b) = (new.reference(mid - 1e-6).unwrap(), new.reference(mid + 1e-6).unwrap());
    let v_new = (b.swing_foot.ankle[0].x - a.swing_foot.ankle[0].x) / 2e-6;
    let u = 0.5 * (T + latest) + (planned - latest) * 0.5;
    let (oa, ob) = (plan.reference(u - 1e-6).unwrap(), plan.reference(u + 1e-6).unwrap());
    let v_old = (ob.swing_foot.ankle[0].x - oa.swing_foot.ankle[0].x) / 2e-6;
    let rate = v_new / v_old;
    assert!((rate - biped_gait::MIN_STEP_RATE).abs() < 1e-4, "rate {rate}");
}

#[test]
fn the_later_steps_are_the_old_ones_translated() {
    let plan = forward(3);
    let h = plan.params().hip_height;
    let new = plan.stepped_from(T, CHANGE, 0.0, h, [0.0, 0.0]).unwrap();
    let gain = 3.5 - CHANGE.landing;
    // from the end of the next swing (old 7.0 s) on: feet exactly, the hip
    // (which follows the re-planned CoM) within a millimetre
    for s_old in [7.2, 8.0, 9.0, 10.0] {
        let (a, b) = (plan.reference(s_old).unwrap(), new.reference(s_old - gain).unwrap());
        assert_eq!((a.phase, a.stance), (b.phase, b.stance), "{s_old}");
        for (fa, fb) in [(a.swing_foot, b.swing_foot), (a.stance_foot, b.stance_foot)] {
            assert!((fb.ankle[0].x - fa.ankle[0].x - CHANGE.shift).abs() < 1e-12, "{s_old}");
            assert!((fb.ankle[0].y - fa.ankle[0].y).abs() < 1e-12, "{s_old}");
            assert_eq!(fa.angle, fb.angle, "{s_old}");
        }
        let dh = b.hip[0].x - a.hip[0].x - CHANGE.shift;
        assert!(dh.abs() < 1e-3, "{s_old}: hip off by {dh} m");
    }
}

#[test]
fn the_replanned_com_obeys_the_pendulum_on_its_drive() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let lipm = plan.pendulum().unwrap();
    let w2 = lipm.omega() * lipm.omega();
    for force in [0.0, 20.0] {
        let new = plan.stepped_from(T, CHANGE, force, h, [0.002, 0.01]).unwrap();
        let shift = new.replans().last().unwrap().shift();
        assert!((shift - plan.zmp_shift(force, h)).abs() < 1e-15);
        for i in 1..400 {
            let t = T + 0.0137 * i as f64;
            if t >= new.duration() {
                break;
            }
            let [x, _, xdd] = new.com(t);
            let drive = new.zmp(t) - shift;
            assert!((xdd - w2 * (x - drive)).abs() < 1e-8, "force {force}, t = {t}");
        }
        // it starts from the offset state
        let (c0, c1) = (plan.com(T), new.com(T));
        assert!((c1[0] - c0[0] - 0.002).abs() < 1e-12 && (c1[1] - c0[1] - 0.01).abs() < 1e-9);
    }
}

#[test]
fn bad_changes_are_typed_errors() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    // in a double support: no swing to change
    assert!(matches!(plan.stepped_from(0.3, CHANGE, 0.0, h, [0.0; 2]), Err(GaitError::Infeasible { .. })));
    let late = StepChange { landing: biped_gait::latest_landing(T, 3.5) + 1e-3, ..CHANGE };
    assert_eq!(common::field(plan.stepped_from(T, late, 0.0, h, [0.0; 2]).unwrap_err()), "landing");
    let soon = StepChange { landing: T + 0.01, ..CHANGE };
    assert_eq!(common::field(plan.stepped_from(T, soon, 0.0, h, [0.0; 2]).unwrap_err()), "landing");
    let high = StepChange { clearance: 0.6, ..CHANGE };
    assert_eq!(common::field(plan.stepped_from(T, high, 0.0, h, [0.0; 2]).unwrap_err()), "clearance");
    let far = StepChange { shift: 5.0, ..CHANGE };
    assert_eq!(common::field(plan.stepped_from(T, far, 0.0, h, [0.0; 2]).unwrap_err()), "shift");
    assert_eq!(
        common::field(plan.stepped_from(T, CHANGE, 0.0, h, [f64::NAN, 0.0]).unwrap_err()),
        "offset[0]"
    );
    // a step the legs cannot reach is refused, not planned
    let reach = StepChange { shift: 0.9, ..CHANGE };
    assert!(plan.stepped_from(T, reach, 0.0, h, [0.0; 2]).is_err());
    // not in a single support
    let e = plan.stepped_from(0.3, CHANGE, 0.0, h, [0.0; 2]).unwrap_err();
    assert!(matches!(&e, GaitError::Infeasible { what, .. } if what.contains("single support")), "{e:?}");
}

/// The walk's last step is changed as any other (its stop is judged after
/// it: `GaitPlan::support_spans`, `events.end_capture` of `biped_sim`):
/// the walk ends at the changed landing, the swing heel there `shift`
/// further than the old plan's last heel strike and as high, the
/// reference C² at the change, the planned CoP the plateau to the end.
#[test]
fn the_walks_last_step_lands_when_and_where_the_change_says() {
    let plan = forward(2);
    let tc = plan.params().cycle;
    let (t, planned) = (T + tc, plan.duration());
    assert!(plan.in_last_swing(t) && plan.landing_after(t) == Some(planned));
    let old = plan.reference(planned).unwrap();
    for base in [CHANGE, LATER] {
        let change = StepChange { landing: base.landing + tc, ..base };
        for path in PATHS {
            let new = stepped(&plan, t, change, path);
            assert!((new.duration() - change.landing).abs() < 1e-12, "{}", new.duration());
            let end = new.reference(new.duration()).unwrap();
            let (x_new, x_old) = (end.swing_foot.ankle[0].x, old.swing_foot.ankle[0].x);
            assert!((x_new - x_old - change.shift).abs() < 1e-9, "{x_new} vs {x_old}");
            assert!((end.swing_foot.ankle[0].y - old.swing_foot.ankle[0].y).abs() < 1e-9);
            let (a, b) = (joints(&plan.reference(t).unwrap()), joints(&new.reference(t).unwrap()));
            for d in 0..3 {
                for (x, y) in a[d].iter().zip(&b[d]) {
                    assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()), "derivative {d}: {x} vs {y}");
                }
            }
            // the CoP is held from the rise to the landing
            let c = new.replans().last().unwrap().plateau();
            for s in [t + 0.06, 0.5 * (t + change.landing), change.landing] {
                assert!((new.zmp(s) - c).abs() < 1e-9, "{s}: {} vs {c}", new.zmp(s));
            }
        }
    }
}

/// `StepChange::clearance`: a step lengthened late in the swing, when the
/// ankle is low, is raised so that halfway to the landing it is the
/// clearance above its landing height; the landing itself (place, speed)
/// and the plan before the change are the unraised one's. A swing already
/// that high is not changed at all.
#[test]
fn a_low_swing_is_raised_to_its_clearance_and_lands_as_before() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let (t, landing) = (2.985, 3.5);
    let flat = StepChange { landing, shift: 0.2, clearance: 0.0 };
    let raised = StepChange { clearance: 0.05, ..flat };
    let (a, b) = (
        plan.stepped_from(t, flat, 0.0, h, [0.0; 2]).unwrap(),
        plan.stepped_from(t, raised, 0.0, h, [0.0; 2]).unwrap(),
    );
    let z = |p: &GaitPlan, s: f64| p.reference(s).unwrap().swing_foot.ankle[0].y;
    // (the landing is the planned time: the plan's clock is unchanged)
    let mid = 0.5 * (t + landing);
    assert!(z(&a, mid) - z(&a, landing) < 0.05, "the test needs a low swing");
    assert!((z(&b, mid) - z(&b, landing) - 0.05).abs() < 1e-12, "{} vs {}", z(&b, mid), z(&b, landing));
    for s in [t - 0.1, t, landing, landing + 0.3] {
        let (ra, rb) = (a.reference(s).unwrap(), b.reference(s).unwrap());
        for d in 0..3 {
            let (fa, fb) = (ra.swing_foot.ankle[d], rb.swing_foot.ankle[d]);
            assert!((fa - fb).norm() < 1e-9, "t = {s}, derivative {d}: {fa} vs {fb}");
        }
    }
    // in between, the raise is C²: the rates are the derivatives of the path
    for s in [t + 0.05, mid, landing - 0.05] {
        let e = 1e-5;
        let (m, c, p) = (b.reference(s - e).unwrap(), b.reference(s).unwrap(), b.reference(s + e).unwrap());
        let v = (p.swing_foot.ankle[0].y - m.swing_foot.ankle[0].y) / (2.0 * e);
        let acc = (p.swing_foot.ankle[1].y - m.swing_foot.ankle[1].y) / (2.0 * e);
        assert!((v - c.swing_foot.ankle[1].y).abs() < 1e-6, "t = {s}: {v} vs {}", c.swing_foot.ankle[1].y);
        assert!(
            (acc - c.swing_foot.ankle[2].y).abs() < 1e-4,
            "t = {s}: {acc} vs {}",
            c.swing_foot.ankle[2].y
        );
    }
    // early in the swing the ankle is higher than that: nothing changes
    let high = plan.stepped_from(T, StepChange { clearance: 0.01, ..CHANGE }, 0.0, h, [0.0; 2]).unwrap();
    let same = plan.stepped_from(T, CHANGE, 0.0, h, [0.0; 2]).unwrap();
    for s in [T + 0.2, 2.0, CHANGE.landing - 0.01] {
        assert_eq!(z(&high, s).to_bits(), z(&same, s).to_bits(), "t = {s}");
    }
}

/// `StepCop::Balanced` shares the capture with the new footholds: under
/// 20 N from 2.8 s, for the step the pendulum's bound finds best (0.25 m
/// further, landing 0.16 s later), the plan's own CoP after the landing
/// leaves the plateau past the stance toe, the balanced one keeps the
/// planned CoP 40 mm inside the support.
#[test]
fn a_balanced_step_keeps_the_planned_cop_inside_where_the_plans_own_cannot() {
    use biped_gait::StepCop;
    let plan = forward(2);
    let h = plan.params().hip_height;
    let change = StepChange { landing: 2.96, shift: 0.25, clearance: 0.0 };
    let margin = |cop: StepCop, force: f64| {
        let style = StepStyle { cop, ..StepStyle::default() };
        let p = plan.stepped_from_with(2.8, change, force, h, [0.0, 0.0], style).unwrap();
        p.replans().last().unwrap().cop_margin()
    };
    let (own, balanced) = (margin(StepCop::Plan, 20.0), margin(StepCop::Balanced, 20.0));
    assert!(own < 0.0 && balanced > 0.04, "{own} {balanced}");
    // the pendulum's bound says this step captures the push
    assert!(plan.capture_region(2.8, 20.0, h, Some(change)).unwrap().margin() > 0.0);
    // `stepped_from` is the plan's own
    let p = plan.stepped_from(2.8, change, 20.0, h, [0.0, 0.0]).unwrap();
    assert_eq!(p.replans().last().unwrap().cop_margin(), own);
}

/// The quintic with `[x, ẋ, ẍ]` `a` at `t0` and `b` at `t1`, at `t`: the
/// closed-form Hermite basis (an independent formulation of the
/// re-targeted path).
fn hermite5(t0: f64, a: [f64; 3], t1: f64, b: [f64; 3], t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3, s4, s5) = (s * s, s * s * s, s.powi(4), s.powi(5));
    let h00 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    let h10 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    let h20 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5;
    let h01 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    let h11 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    let h21 = 0.5 * s3 - s4 + 0.5 * s5;
    h00 * a[0] + h * h10 * a[1] + h * h * h20 * a[2] + h01 * b[0] + h * h11 * b[1] + h * h * h21 * b[2]
}

/// `SwingPath::Retargeted`: between the change and the landing the swing
/// ankle's x is the quintic from its state at the change to the moved heel
/// strike's, in the plan's time, whatever the clock does in between.
#[test]
fn the_retargeted_ankle_is_the_quintic_to_the_moved_landing() {
    let plan = forward(2);
    let new = stepped(&plan, T, CHANGE, SwingPath::Retargeted);
    let x3 = |r: &Reference| [r.swing_foot.ankle[0].x, r.swing_foot.ankle[1].x, r.swing_foot.ankle[2].x];
    let start = x3(&plan.reference(T).unwrap());
    let end = x3(&new.reference(CHANGE.landing).unwrap());
    for i in 1..20 {
        let t = T + (CHANGE.landing - T) * f64::from(i) / 20.0;
        let r = new.reference(t).unwrap();
        assert_eq!(r.swing_foot.contact, Contact::Air);
        let want = hermite5(T, start, CHANGE.landing, end, t);
        assert!(
            (r.swing_foot.ankle[0].x - want).abs() < 1e-12,
            "t = {t}: {} vs {want}",
            r.swing_foot.ankle[0].x
        );
    }
    // the height is the shifted path's: only x is re-targeted
    let shifted = stepped(&plan, T, CHANGE, SwingPath::Shifted);
    for t in [T + 0.1, 1.9, 2.15] {
        let (a, b) = (new.reference(t).unwrap(), shifted.reference(t).unwrap());
        assert_eq!(a.swing_foot.ankle[0].y.to_bits(), b.swing_foot.ankle[0].y.to_bits(), "t = {t}");
    }
}

/// A much shorter, early step (0.25 m back, landing 0.2 s after a change
/// early in the swing): the shifted path runs the plan's path forward
/// before its ramp takes it back, past the landing point by more than
/// 0.1 m; the re-targeted one stays within a millimetre of the straight way
/// from the ankle to the landing.
#[test]
fn a_retargeted_short_step_does_not_overshoot_its_landing() {
    let plan = forward(2);
    let t = 0.792;
    let change = StepChange { landing: t + 0.2, shift: -0.25, clearance: 0.0 };
    let start = plan.reference(t).unwrap().swing_foot.ankle[0].x;
    let beyond = |path: SwingPath| {
        let new = stepped(&plan, t, change, path);
        let end = new.reference(change.landing).unwrap().swing_foot.ankle[0].x;
        let (lo, hi) = (start.min(end), start.max(end));
        (1..200)
            .map(|i| new.reference(t + 0.2 * f64::from(i) / 200.0).unwrap().swing_foot.ankle[0].x)
            .map(|x| (lo - x).max(x - hi).max(0.0))
            .fold(0.0, f64::max)
    };
    let (shifted, retargeted) = (beyond(SwingPath::Shifted), beyond(SwingPath::Retargeted));
    assert!(shifted > 0.1, "shifted path {shifted} m beyond");
    assert!(retargeted < 1e-3, "re-targeted path {retargeted} m beyond");
}

/// `reanchored`: in a double support, the front foot stands `shift`
/// further from `t` on, the rear foot's next landing and every later step
/// move with it, the walk keeps its length, the CoM starts where the old
/// one is and obeys the pendulum on the moved drive, and the plan before
/// `t` is unchanged; outside a double support it is refused.
#[test]
fn a_reanchored_landing_moves_the_front_foot_and_the_rest_of_the_walk() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let t = 3.52; // just after the heel strike at 3.5
    let shift = -0.012;
    let new = plan.reanchored(t, shift, 0.0, h, 2.0, [0.0, 0.0]).unwrap();
    assert_eq!(new.duration(), plan.duration());
    assert_eq!(new.switches(), plan.switches());
    for s in [t, 3.8, 4.1] {
        let (a, b) = (plan.reference(s).unwrap(), new.reference(s).unwrap());
        assert_eq!(b.phase, Phase::Dsp);
        // the front foot, its heel pivot moved; the rear foot where it was
        assert!((b.swing_foot.ankle[0].x - a.swing_foot.ankle[0].x - shift).abs() < 1e-12, "t = {s}");
        assert_eq!(b.swing_foot.angle[0].to_bits(), a.swing_foot.angle[0].to_bits());
        assert!((b.stance_foot.ankle[0].x - a.stance_foot.ankle[0].x).abs() < 1e-12, "t = {s}");
    }
    // the next heel strike, and the flat feet at the end, are `shift` further
    let strike = plan.landing_after(5.0).unwrap();
    let (a, b) = (plan.reference(strike).unwrap(), new.reference(strike).unwrap());
    assert!((b.swing_foot.ankle[0].x - a.swing_foot.ankle[0].x - shift).abs() < 1e-9);
    let end = plan.duration();
    for side in [biped_core::Side::Left, biped_core::Side::Right] {
        let (a, b) = (plan.foot(side, end), new.foot(side, end));
        assert!((b.ankle[0].x - a.ankle[0].x - shift).abs() < 1e-9, "{side:?}");
    }
    // the CoM: continuous at t, then the pendulum on its own drive
    let (c0, c1) = (plan.com(t), new.com(t));
    assert!((c0[0] - c1[0]).abs() < 1e-12 && (c0[1] - c1[1]).abs() < 1e-9, "{c0:?} vs {c1:?}");
    let omega2 = plan.pendulum().unwrap().omega().powi(2);
    let drive = new.replans().last().unwrap();
    for s in [t + 0.1, 4.0, 5.0, 6.0] {
        let [x, _, a] = new.com(s);
        let p = new.zmp(s) - drive.shift();
        assert!((a - omega2 * (x - p)).abs() < 1e-6, "t = {s}: {a} vs {}", omega2 * (x - p));
    }
    // the desired ZMP moved with the supports: by shift/2 in this double support, by shift after it
    assert!((new.zmp(7.0 - 1e-3) - plan.zmp(7.0 - 1e-3) - shift).abs() < 1e-9);
    // unchanged before the heel strike
    for s in [1.0, 3.0, 3.499] {
        let (a, b) = (joints(&plan.reference(s).unwrap()), joints(&new.reference(s).unwrap()));
        assert_eq!(a, b, "t = {s}");
    }
    // recorded as a change landing at t
    let rec = new.step_changes().last().unwrap();
    assert_eq!((rec.at, rec.change.landing, rec.change.shift), (t, t, shift));
    // refused in a single support, and a shift out of range by name
    assert!(matches!(plan.reanchored(2.0, shift, 0.0, h, 2.0, [0.0; 2]), Err(GaitError::Infeasible { .. })));
    assert_eq!(common::field(plan.reanchored(t, 2.0, 0.0, h, 2.0, [0.0; 2]).unwrap_err()), "shift");
}

/// A change in the first double support: the rear foot lifts at 0.3 s
/// instead of 0.7 s and lands 0.1 m further at 1.2 s.
const IN_DSP: (f64, f64, StepChange) = (0.2, 0.3, StepChange { landing: 1.2, shift: 0.1, clearance: 0.0 });

#[test]
fn a_double_support_hurried_to_its_lift_off_switches_when_the_change_says() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let (t, lift, change) = IN_DSP;
    let (toe_off, planned) = (plan.toe_off_after(t).unwrap(), plan.landing_after(1.0).unwrap());
    assert_eq!((toe_off, planned), (0.7, 3.5));
    for path in PATHS {
        let style = StepStyle { swing: path, ..StepStyle::default() };
        let new = plan.lifted_from(t, lift, change, 0.0, h, [0.0, 0.0], style).unwrap();
        // unchanged before the change, C² at it
        for s in [0.0, 0.1, t] {
            let (a, b) = (joints(&plan.reference(s).unwrap()), joints(&new.reference(s).unwrap()));
            for d in 0..3 {
                for (x, y) in a[d].iter().zip(&b[d]) {
                    assert!(
                        (x - y).abs() < 1e-8 * (1.0 + x.abs()),
                        "{path:?} t = {s}, derivative {d}: {x} vs {y}"
                    );
                }
            }
        }
        // and smooth after it, through the hurried double support and the swing
        for s in [t + 0.01, 0.25, lift - 0.01, lift + 0.01, 0.6, 1.0, change.landing - 0.01] {
            let e = 1e-5;
            let (m, p) = (new.reference(s - e).unwrap(), new.reference(s + e).unwrap());
            let c = new.reference(s).unwrap();
            let (jm, jc, jp) = (joints(&m), joints(&c), joints(&p));
            for i in 0..jc[0].len() {
                let v = (jp[0][i] - jm[0][i]) / (2.0 * e);
                let a = (jp[1][i] - jm[1][i]) / (2.0 * e);
                assert!(
                    (v - jc[1][i]).abs() < 1e-4 * (1.0 + v.abs()),
                    "{path:?} t = {s}, q̇[{i}]: {v} vs {}",
                    jc[1][i]
                );
                assert!(
                    (a - jc[2][i]).abs() < 1e-2 * (1.0 + a.abs()),
                    "{path:?} t = {s}, q̈[{i}]: {a} vs {}",
                    jc[2][i]
                );
            }
        }
        // the toe-off at the hurried lift-off, the heel strike at the landing
        let sw = new.switches();
        assert!(sw.iter().any(|&(s, p)| p == Phase::Ssp && (s - lift).abs() < 1e-9), "{sw:?}");
        assert!(sw.iter().any(|&(s, p)| p == Phase::Dsp && (s - change.landing).abs() < 1e-9), "{sw:?}");
        assert_eq!(new.phase_at(lift - 1e-6).1, Phase::Dsp);
        assert_eq!(new.phase_at(lift + 1e-6).1, Phase::Ssp);
        assert!((new.duration() - (plan.duration() - (planned - change.landing))).abs() < 1e-12);
        // the heel lands `shift` further than the old plan's heel strike
        let (after, old) = (new.reference(change.landing).unwrap(), plan.reference(planned).unwrap());
        assert_eq!(after.swing_foot.contact, Contact::Heel);
        let (x_new, x_old) = (after.swing_foot.ankle[0].x, old.swing_foot.ankle[0].x);
        assert!((x_new - x_old - change.shift).abs() < 1e-9, "{x_new} vs {x_old}");
        // the front foot is flat at the lift-off, as at the planned toe-off
        let at_lift = new.reference(lift).unwrap();
        assert_eq!(at_lift.phase, Phase::Ssp);
        // recorded with its lift-off and the heel strike the plan had
        let rec = new.step_changes();
        assert_eq!((rec.len(), rec[0].at, rec[0].lift, rec[0].planned_landing), (1, t, Some(lift), planned));
        // the desired CoP: in the double support's polygon, a quarter of its
        // length inside (the push asks for more: here nothing, so it stays),
        // to the lift-off
        let poly = plan.support(&plan.reference(t).unwrap());
        let q = 0.25 * (poly.hi - poly.lo);
        for s in [t + 0.05, 0.27, lift - 1e-3] {
            let z = new.zmp(s);
            assert!(z >= poly.lo + q - 1e-9 && z <= poly.hi - q + 1e-9, "{s}: {z} in {poly:?}");
        }
        assert!(new.replans().last().unwrap().cop_margin() > 0.0);
    }
    // a forward push's CoP is held at the polygon's front quarter
    let pushed = plan.lifted_from(t, lift, change, 20.0, h, [0.0, 0.0], StepStyle::default()).unwrap();
    let poly = plan.support(&plan.reference(t).unwrap());
    let front = poly.hi - 0.25 * (poly.hi - poly.lo);
    assert!((pushed.zmp(0.27) - front).abs() < 1e-9, "{} vs {front}", pushed.zmp(0.27));
}

#[test]
fn a_lift_off_that_cannot_be_hurried_is_refused_by_name() {
    let plan = forward(2);
    let h = plan.params().hip_height;
    let (t, lift, change) = IN_DSP;
    let style = StepStyle::default();
    let field = |r: Result<GaitPlan, GaitError>| common::field(r.unwrap_err());
    // in a single support there is no double support to hurry
    let e = plan.lifted_from(1.0, 1.1, change, 0.0, h, [0.0; 2], style).unwrap_err();
    assert!(matches!(e, GaitError::Infeasible { .. }), "{e:?}");
    // a lift-off too soon, after the planned toe-off, or never
    for bad in [t, t + 0.5 * biped_gait::MIN_LIFT_TIME, 0.7, 0.9, f64::NAN] {
        assert_eq!(field(plan.lifted_from(t, bad, change, 0.0, h, [0.0; 2], style)), "lift", "{bad}");
    }
    // a landing before the hurried lift-off (plus MIN_STEP_TIME) or after the latest
    for landing in [lift, lift + 0.01, 20.0] {
        let c = StepChange { landing, ..change };
        assert_eq!(field(plan.lifted_from(t, lift, c, 0.0, h, [0.0; 2], style)), "landing", "{landing}");
    }
}

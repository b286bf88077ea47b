//! The push-response layer (`settings.replan`): a momentum observer
//! estimates the hip force, the CoM is re-planned on line for it and the
//! estimate is fed forward. It turns the paper's 20 N push at the start of
//! the first single support into a walk, and it stops working where the
//! in-place recovery does (late onsets, large forces): measured here.

use crate::common;

use biped_control::AnyController;
use biped_model::Landmark;
use biped_sim::{Disturbance, Metrics, Outcome, Replanning, Sample, SimSettings, Simulation};

fn push(force: f64, start: f64) -> Vec<Disturbance> {
    vec![Disturbance { at: Landmark::Hip, force: [force, 0.0], start, end: None }]
}

fn run(name: &str, replan: Option<Replanning>, pushes: Vec<Disturbance>) -> (Outcome, Metrics) {
    run_observed(name, replan, pushes, |_| {})
}

/// [`run`], `observe` seeing every sample.
fn run_observed(
    name: &str,
    replan: Option<Replanning>,
    pushes: Vec<Disturbance>,
    observe: impl FnMut(&Sample),
) -> (Outcome, Metrics) {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let settings = SimSettings { replan, ..SimSettings::default() };
    let sim = Simulation::new(&plan, &robot, &robot, settings, pushes).unwrap();
    let (ssp, dsp): (AnyController<6>, AnyController<5>) = common::controllers(name);
    sim.run(ssp, dsp, observe)
}

fn honest(m: &Metrics) {
    assert!(m.contact.max_penetration <= 1e-6, "penetration {}", m.contact.max_penetration);
    assert!(m.contact.max_friction <= 0.6, "friction {}", m.contact.max_friction);
}

#[test]
fn the_papers_20_n_push_is_walked_with_the_layer_and_tips_the_robot_without() {
    let layer = Some(Replanning::default());
    let (without, _) = run("fuzzy", None, push(20.0, 0.7));
    assert!(matches!(without, Outcome::Fell { .. }), "{without}");
    let (o, m) = run("fuzzy", layer, push(20.0, 0.7));
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    assert!(m.tracking.max() < 0.02, "max error {} rad", m.tracking.max());
    // the estimate the last re-plan used is the push within 1 %
    let last = m.replans.last().expect("re-planned");
    assert!(last.accepted);
    assert!((last.force - 20.0).abs() < 0.2, "estimated {} N", last.force);
    assert!(m.replans.iter().all(|r| r.t > 0.7 && r.t < 0.9), "{:?}", m.replans);
}

#[test]
fn without_a_push_the_layer_never_replans() {
    for name in ["ctm", "fuzzy"] {
        let (o0, m0) = run(name, None, vec![]);
        let mut largest = 0.0f64;
        let (o, m) = run_observed(name, Some(Replanning::default()), vec![], |s| {
            largest = largest.max(s.layer.unwrap().estimate[0].abs());
        });
        // the estimate stays near zero on the exact model (≈ 1e-4 N measured)
        assert!(largest < 1e-2, "{name}: largest |F̂x| {largest} N");
        assert_eq!((o0, o), (Outcome::Completed, Outcome::Completed), "{name}");
        assert!(m.replans.is_empty(), "{name}: {:?}", m.replans);
        // the feedforward of a near-zero estimate leaves the walk as it was
        let (e0, e) = (m0.tracking.max(), m.tracking.max());
        assert!((e - e0).abs() < 0.1 * e0, "{name}: max error {e0} → {e}");
        honest(&m);
    }
}

#[test]
fn ten_newtons_are_taken_early_in_the_single_support_and_not_late() {
    // where in-place recovery works: the centre of pressure has room ahead
    // of it early in the single support; near its end the plan's own ZMP is
    // at the toe, and the push moves it out before any estimate exists (a
    // step would be needed: not built)
    for start in [0.7, 1.0, 1.5] {
        let (o0, _) = run("fuzzy", None, push(10.0, start));
        let (o, m) = run("fuzzy", Some(Replanning::default()), push(10.0, start));
        assert!(matches!(o0, Outcome::Fell { .. }), "{start}: {o0}");
        assert_eq!(o, Outcome::Completed, "onset {start}: {o}");
        honest(&m);
    }
    let (late, _) = run("fuzzy", Some(Replanning::default()), push(10.0, 3.2));
    assert!(matches!(late, Outcome::Fell { .. }), "{late}");
}

#[test]
fn bad_settings_are_refused_by_name() {
    let bad = |r: Replanning| {
        let s = SimSettings { replan: Some(r), ..SimSettings::default() };
        biped_core::Validate::validate(&s).unwrap_err().field
    };
    let d = Replanning::default();
    assert_eq!(bad(Replanning { bandwidth: 2000.0, ..d }), "replan.bandwidth");
    assert_eq!(bad(Replanning { threshold: f64::NAN, ..d }), "replan.threshold");
    assert_eq!(bad(Replanning { transition: 0.0, ..d }), "replan.transition");
    assert_eq!(bad(Replanning { hold: -1.0, ..d }), "replan.hold");
}

/// Capture-point feedback with the default step adjustment.
fn with_step() -> biped_sim::Capture {
    biped_sim::Capture { step: Some(biped_sim::Stepping::default()), ..biped_sim::Capture::default() }
}

fn full_layer(capture: Option<biped_sim::Capture>) -> SimSettings {
    common::layer(Some(Replanning { capture, ..Replanning::default() }), true, true)
}

/// Capture-point feedback: without a push the measured capture point stays
/// within its threshold of the reference's on the exact model (no
/// re-plan); under a push every capture re-plan starts from an error beyond
/// the threshold.
#[test]
fn capture_point_feedback_replans_from_the_measured_com_only_when_it_is_off() {
    let capture = biped_sim::Capture::default();
    for name in ["fuzzy", "ctm"] {
        let (o, m) = common::simulate_with(name, 2, full_layer(Some(capture)), vec![], |_| {});
        assert_eq!(o, Outcome::Completed, "{name}");
        assert!(m.replans.is_empty(), "{name}: {:?}", m.replans);
    }
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(capture)), push(10.0, 0.2), |_| {});
    let captures: Vec<_> =
        m.replans.iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Capture).collect();
    assert!(!captures.is_empty(), "{o}: {:?}", m.replans);
    for r in &captures {
        assert!(r.capture.abs() > capture.threshold, "{r:?}");
    }
}

/// `capture.hurry`: a push the stance foot cannot capture in place
/// (20 N from 1.3 s) makes the plan's clock run faster, so the swing heel
/// lands long before the plan's heel strike at 3.5 s; without it, it does
/// not land before the robot falls.
#[test]
fn a_hurried_clock_lands_the_swing_foot_early() {
    let first_strike = |m: &Metrics| {
        m.contact.events.iter().find(|e| e.kind == biped_sim::EventKind::HeelStrike).map(|e| e.t)
    };
    let hurry = biped_sim::Capture { hurry: 3.0, ..biped_sim::Capture::default() };
    let (_, m) = common::simulate_with("fuzzy", 2, full_layer(Some(hurry)), push(20.0, 1.3), |_| {});
    let t = first_strike(&m).expect("a heel strike");
    assert!(t < 3.0, "heel strike at {t} s");
    let (o, m) = common::simulate_with(
        "fuzzy",
        2,
        full_layer(Some(biped_sim::Capture::default())),
        push(20.0, 1.3),
        |_| {},
    );
    assert!(matches!(o, Outcome::Fell { .. }), "{o}");
    assert!(first_strike(&m).is_none_or(|t| t > 3.0), "{:?}", first_strike(&m));
}

/// `capture.step`: the 20 N push from 1.3 s, which neither in-place
/// capture nor a hurried clock recovers (above), is walked with a step
/// change: the swing heel lands long before the plan's 3.5 s and further
/// ahead, the rest of the walk follows, and the contacts stay honest.
#[test]
fn a_step_change_walks_the_push_in_place_capture_cannot_take() {
    let step = with_step();
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(20.0, 1.3), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    let steps: Vec<_> = m.replans.iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Step).collect();
    let taken: Vec<_> = steps.iter().filter_map(|r| r.step).collect();
    assert_eq!(taken.len(), 1, "{steps:?}");
    let s = taken[0];
    assert!(s.landing < s.planned - 1.0 && s.shift > 0.05, "{s:?}");
    assert!(s.margin >= biped_sim::Stepping::default().min_margin, "{s:?}");
    // the robot's heel strike comes near the changed plan's, long before the old one
    let strike = m.contact.events.iter().find(|e| e.kind == biped_sim::EventKind::HeelStrike).unwrap();
    assert!((strike.t - s.landing).abs() < 0.1 && strike.t < 3.0, "{strike:?} vs {s:?}");
    // the walk ends earlier by what the change gained
    assert!((m.duration - (7.0 - (s.planned - s.landing))).abs() < 0.05, "{} s", m.duration);
}

/// Each step search counts, over its whole grid (the candidates it skips
/// once a cheaper change is found re-planned too), the candidates it
/// accepts, and the best full-model CoP margin among them
/// (`StepSearch::accepted`, `best_zmp`): a refused search accepts none, an
/// accepted one at least the step it takes, whose own full-model margin
/// no accepted candidate's best falls below. Under 20 N from 1.3 s every
/// step that captures by the pendulum plans a multibody CoP outside the
/// stance foot: none of them is a motion the whole body can follow, and
/// the guard is what lands the one taken (docs/robust.md, "What a step
/// cannot do").
#[test]
fn a_step_search_counts_the_steps_it_accepts_and_their_best_whole_body_margin() {
    let d = biped_sim::Stepping::default();
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(with_step())), push(20.0, 1.3), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    let searches: Vec<_> = m.replans.iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Step).collect();
    let grid = d.landings * d.shifts - 1;
    let mut taken = 0;
    for r in &searches {
        let s = r.search.expect("a step search records what it found");
        assert!(s.tried <= grid && s.accepted <= grid, "{s:?}");
        if r.accepted {
            taken += 1;
            // the grid has more steps that capture than the least change taken
            assert!(s.accepted > 1, "{r:?}");
            let own = r.margins.and_then(|mg| mg.zmp).unwrap_or(f64::NEG_INFINITY);
            let best = s.best_zmp.unwrap_or(f64::NEG_INFINITY);
            assert!(best >= own, "{best} below the step taken's {own}: {r:?}");
            assert!(best < 0.0, "a capturing step the whole body can follow: {r:?}");
        } else {
            assert!(s.accepted == 0 && s.best_zmp.is_none(), "{r:?}");
        }
    }
    assert_eq!(taken, 1, "{searches:?}");
}

/// `capture.step.min_normal`: a step whose planned motion needs less
/// vertical ground force than that (a fraction of the weight) is not
/// taken. The step that walks 20 N from 1.3 s (above) records the least
/// force its plan needs (`PlanMargins::normal`, that of the accepted
/// re-plan: negative, a plan that asks the ground to pull for a moment);
/// asked for more than that, the layer takes another step or none, and
/// every step it takes keeps the floor.
#[test]
fn a_step_whose_plan_needs_too_little_vertical_force_is_not_taken() {
    let taken = |m: &Metrics| -> Vec<(biped_sim::StepTaken, f64)> {
        m.replans.iter().filter(|r| r.accepted).filter_map(|r| Some((r.step?, r.margins?.normal))).collect()
    };
    let (_, m) = common::simulate_with("fuzzy", 2, full_layer(Some(with_step())), push(20.0, 1.3), |_| {});
    let first = taken(&m);
    assert_eq!(first.len(), 1, "{:?}", m.replans);
    let (step, normal) = first[0];
    // (this one asks the ground to pull, for a moment: the guard lands it)
    assert!(normal.is_finite() && normal < 1.0, "{normal}");
    let floor = (normal + 0.05).min(1.0);
    let stepping = biped_sim::Stepping { min_normal: Some(floor), ..biped_sim::Stepping::default() };
    let capture = biped_sim::Capture { step: Some(stepping), ..biped_sim::Capture::default() };
    let (_, m) = common::simulate_with("fuzzy", 2, full_layer(Some(capture)), push(20.0, 1.3), |_| {});
    let again = taken(&m);
    assert!(again.iter().all(|(s, n)| *n >= floor && *s != step), "{again:?} against {step:?}, {normal}");
    // the searches still ran
    assert!(m.replans.iter().any(|r| r.trigger == biped_sim::ReplanTrigger::Step), "{:?}", m.replans);
}

/// Every step search says what it found: an accepted one's step is its
/// best candidate and keeps the margin; a refused one's best candidate
/// falls short of it. 30 N from 0.7 s, beyond what a step of the grid
/// takes: the first search's best is the longest step within the legs'
/// reach at the earliest landing the clock allows, and the next longer one
/// is out of reach.
#[test]
fn a_step_search_records_its_best_candidate_and_the_candidates_out_of_reach() {
    let d = biped_sim::Stepping::default();
    let step = biped_sim::Capture { step: Some(d), ..biped_sim::Capture::default() };
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(30.0, 0.7), |_| {});
    assert!(matches!(o, Outcome::Fell { .. }), "{o}");
    let searches: Vec<_> = m.replans.iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Step).collect();
    assert!(!searches.is_empty());
    for r in &searches {
        let s = r.search.expect("a step search records what it found");
        assert!(s.out_of_reach <= s.tried && s.tried < 6 * 11, "{s:?}");
        match (r.accepted, s.best) {
            (true, Some(b)) => assert!(r.step == Some(b) && b.margin >= d.min_margin, "{r:?}"),
            (false, Some(b)) => {
                assert!(b.margin < d.min_margin && r.step.is_none(), "{r:?}");
                assert!(s.accepted == 0 && s.best_zmp.is_none(), "{r:?}");
            }
            (false, None) => assert_eq!(s.out_of_reach, s.tried, "{r:?}"),
            (true, None) => panic!("an accepted search without a candidate: {r:?}"),
        }
    }
    let first = searches[0];
    let s = first.search.unwrap();
    let b = s.best.unwrap();
    assert!(!first.accepted && s.tried == 6 * 11 - 1 && s.out_of_reach >= 1, "{first:?}");
    let longer = d.max_shift;
    assert!(b.shift > 0.0 && b.shift < longer, "{b:?}");
    // the earliest landing the clock allows: its rate is `max_rate`
    let rate = biped_gait::clock_peak_rate(first.t, b.planned, b.landing);
    assert!((rate - d.max_rate).abs() < 1e-6, "{rate} at {b:?}");
}

/// The walk's last step is changed as any other, and the walk's end is
/// judged by its stop (`events.end_capture`). Under 20 N from 0.2 s a
/// one-cycle walk once changed its only step to land at 0.90 s and was
/// called walked there with its capture point 0.78 m off, before the last
/// step was left unchanged for that reason; now the step is searched, and
/// the end is walked only if the pendulum can stop there.
#[test]
fn the_walks_last_step_is_changed_and_its_end_judged_by_its_stop() {
    let step = with_step();
    let stepped_after = |m: &Metrics, t: f64| m.replans.iter().any(|r| r.step.is_some() && r.t > t);
    // one cycle, 20 N from 0.2 s: the step is taken, and not called walked
    let (o, one) = common::simulate_with("fuzzy", 1, full_layer(Some(step)), push(20.0, 0.2), |_| {});
    assert!(stepped_after(&one, 0.0), "{:?}", one.replans);
    assert!(!o.walked(), "{o}");
    // two cycles, 20 N from 5.1 s: a step in the last single support
    // (4.2–7.0 s) walks, its end viable; without the step the robot falls
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(20.0, 5.1), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    assert!(stepped_after(&m, 4.2), "{:?}", m.replans);
    let end = m.end_capture.expect("a walk's end is judged");
    assert!(end.margin() >= 0.0 && m.duration < 7.0, "{end:?} {}", m.duration);
    let capture = biped_sim::Capture::default();
    let (o, _) = common::simulate_with("fuzzy", 2, full_layer(Some(capture)), push(20.0, 5.1), |_| {});
    assert!(!o.walked(), "{o}");
}

/// `capture.step.force_horizon`: 7.5 N from 3.1 s, 0.4 s before the
/// planned heel strike. The force re-plan plans the CoP outside the
/// support, and the capture-point error measured against it stays under
/// the step's threshold to the landing: without the horizon no step is
/// searched and the robot falls; with it (the default, 1 s) the step is
/// searched at that re-plan, taken, and the walk is walked, its end
/// viable and its contacts honest.
#[test]
fn late_in_a_swing_a_force_replan_outside_the_support_steps_at_once() {
    let step = with_step();
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(7.5, 3.1), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    let first =
        m.replans.iter().find(|r| r.trigger == biped_sim::ReplanTrigger::Step).expect("a step search");
    assert!(first.accepted && first.step.is_some() && first.t < 3.2, "{first:?}");
    assert!(m.end_capture.is_some_and(|e| e.margin() >= 0.0), "{:?}", m.end_capture);
    let never = biped_sim::Stepping { force_horizon: 0.0, ..biped_sim::Stepping::default() };
    let off = biped_sim::Capture { step: Some(never), ..biped_sim::Capture::default() };
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(off)), push(7.5, 3.1), |_| {});
    assert!(!o.walked(), "{o}");
    assert!(m.replans.iter().all(|r| r.trigger != biped_sim::ReplanTrigger::Step), "{:?}", m.replans);
}

/// A walk whose pendulum cannot stop at its end is not walked
/// (`events.end_capture`): −10 N from 6.1 s, the capture point 6 mm ahead
/// of what the feet can hold; `end_capture: false` calls the same run
/// walked and records the same measurement. The measurement against a
/// second formulation, the plan's own pendulum (`GaitPlan::capture_region`
/// at its end, the stop's supports from the plan's feet): an unpushed walk
/// ends where its plan does, within millimetres, and a push's ZMP shift
/// is the plan's for the hip's height.
#[test]
fn a_walk_whose_pendulum_cannot_stop_is_not_walked() {
    use biped_sim::FallReason;
    let step = with_step();
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(-10.0, 6.1), |_| {});
    let end = m.end_capture.expect("the end is measured");
    assert!(end.margin() < 0.0, "{end:?}");
    let Outcome::Fell { t, reason: FallReason::CannotStop { capture_point, viable } } = o else {
        panic!("{o}")
    };
    assert_eq!((capture_point, viable), (end.capture_point, end.viable));
    assert!((t - m.duration).abs() < 1e-9 && t > 6.9, "{t} {}", m.duration);
    let mut off = full_layer(Some(step));
    off.events.end_capture = false;
    let (o, m_off) = common::simulate_with("fuzzy", 2, off, push(-10.0, 6.1), |_| {});
    assert_eq!(o, Outcome::Completed);
    assert_eq!(m_off.end_capture, Some(end));
    // the plan's pendulum at its end
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let h = plan.params().hip_height;
    let (o, m) = common::simulate_with("fuzzy", 2, SimSettings::default(), vec![], |_| {});
    assert_eq!(o, Outcome::Completed);
    let (end, planned) =
        (m.end_capture.unwrap(), plan.capture_region(plan.duration(), 0.0, h, None).unwrap());
    assert!(end.shift == 0.0 && end.margin() > 0.02, "{end:?}");
    assert!((end.capture_point - planned.dcm).abs() < 5e-3, "{end:?} {planned:?}");
    assert!(
        (end.viable[0] - planned.lo).abs() < 5e-3 && (end.viable[1] - planned.hi).abs() < 5e-3,
        "{end:?} {planned:?}"
    );
    let d = plan.zmp_shift(-10.0, h);
    let pushed = m_off.end_capture.unwrap();
    assert!((pushed.shift / d - 1.0).abs() < 0.03, "{} vs {d}", pushed.shift);
}

/// With step adjustment on but no push the walk is the one without it,
/// bit for bit: no capture error reaches the step's threshold.
#[test]
fn without_a_push_step_adjustment_changes_nothing() {
    let step = with_step();
    let capture = biped_sim::Capture::default();
    let (o0, m0) = common::simulate_with("fuzzy", 2, full_layer(Some(capture)), vec![], |_| {});
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), vec![], |_| {});
    assert_eq!((o0, o), (Outcome::Completed, Outcome::Completed));
    assert!(m.replans.is_empty(), "{:?}", m.replans);
    assert_eq!(m0.tracking.max().to_bits(), m.tracking.max().to_bits());
}

#[test]
fn bad_step_settings_are_refused_by_name() {
    let bad = |st: biped_sim::Stepping| {
        let c = biped_sim::Capture { step: Some(st), ..biped_sim::Capture::default() };
        let s = full_layer(Some(c));
        biped_core::Validate::validate(&s).unwrap_err().field
    };
    let d = biped_sim::Stepping::default();
    assert_eq!(bad(biped_sim::Stepping { shifts: 0, ..d }), "replan.capture.step.shifts");
    assert_eq!(bad(biped_sim::Stepping { landings: 20, shifts: 11, ..d }), "replan.capture.step.shifts");
    assert_eq!(bad(biped_sim::Stepping { max_shift: 2.0, ..d }), "replan.capture.step.max_shift");
    assert_eq!(bad(biped_sim::Stepping { earliest: 0.0, ..d }), "replan.capture.step.earliest");
    assert_eq!(bad(biped_sim::Stepping { threshold: f64::NAN, ..d }), "replan.capture.step.threshold");
    assert_eq!(bad(biped_sim::Stepping { late: -0.1, ..d }), "replan.capture.step.late");
    assert_eq!(bad(biped_sim::Stepping { force_horizon: -1.0, ..d }), "replan.capture.step.force_horizon");
    assert_eq!(bad(biped_sim::Stepping { min_normal: Some(1.5), ..d }), "replan.capture.step.min_normal");
    assert_eq!(
        bad(biped_sim::Stepping { min_normal: Some(f64::NAN), ..d }),
        "replan.capture.step.min_normal"
    );
    assert_eq!(bad(biped_sim::Stepping { lift_after: f64::NAN, ..d }), "replan.capture.step.lift_after");
    assert_eq!(bad(biped_sim::Stepping { lift_after: 11.0, ..d }), "replan.capture.step.lift_after");
    assert_eq!(bad(biped_sim::Stepping { late_landings: 6, ..d }), "replan.capture.step.shifts");
    assert_eq!(bad(biped_sim::Stepping { lift: -0.1, ..d }), "replan.capture.step.lift");
    // a clearance beyond the gait's limit at the largest shift
    assert_eq!(bad(biped_sim::Stepping { lift: 2.5, ..d }), "replan.capture.step.lift");
}

/// `capture.step.lift`: 10 N from 2.8 s, late in the single support, is
/// taken by a step 0.2 m longer decided when the swing ankle is already
/// low. Along the plan's own path the robot, lagging the faster clock,
/// strikes its heel 95 ms early and 60 mm short of the changed plan's
/// landing, and the front toe then never comes down (the plan's double
/// support is for the planned heel); with the swing raised on its way it
/// lands where the plan does and walks.
#[test]
fn a_lengthened_step_is_raised_clear_of_the_floor() {
    let settings = |lift| {
        let step = biped_sim::Stepping { lift, ..biped_sim::Stepping::default() };
        full_layer(Some(biped_sim::Capture { step: Some(step), ..biped_sim::Capture::default() }))
    };
    let (o, m) = common::simulate_with(
        "fuzzy",
        2,
        settings(biped_sim::Stepping::default().lift),
        push(10.0, 2.8),
        |_| {},
    );
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    let taken: Vec<_> = m.replans.iter().filter_map(|r| r.step).collect();
    assert_eq!(taken.len(), 1, "{:?}", m.replans);
    assert!(taken[0].shift > 0.15, "{:?}", taken[0]);
    let (o, m) = common::simulate_with("fuzzy", 2, settings(0.0), push(10.0, 2.8), |_| {});
    assert!(matches!(o, Outcome::Fell { .. }), "{o}");
    let strike = m.contact.events.iter().find(|e| e.kind == biped_sim::EventKind::HeelStrike).unwrap();
    let planned = strike.planned_t.unwrap();
    assert!(strike.t < planned - 0.05, "{strike:?}");
}

/// What the pendulum allows (`Stepping::capture_bound`): the bound's best
/// step is the best of the grid's candidates, decided at the onset in a
/// single support and at the lift-off in a double support; 20 N from
/// 1.3 s, which only a step walks (above), is out in place and in with the
/// grid's best step; 30 N from the first double support is out even with
/// it, and the backward step of −10 N from 1.3 s is in.
#[test]
fn the_pendulums_bound_takes_the_best_step_of_the_grid() {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let h = plan.params().hip_height;
    let grid = biped_sim::Stepping::default();
    let bound = |f: f64, t: f64| grid.capture_bound(&plan, t, f, h).unwrap();
    let b = bound(20.0, 1.3);
    assert!(b.in_place.margin() < 0.0, "{b:?}");
    let (change, region) = b.step.unwrap();
    assert!(region.margin() > 0.0 && change.shift > 0.0 && change.landing < 3.5, "{b:?}");
    // no candidate of the grid is better (the earliest landing at the rate limit)
    let first = (1.3 + grid.earliest).max(biped_gait::earliest_landing(1.3, 3.5, grid.max_rate));
    assert!(change.landing >= first - 1e-12);
    for i in 0..grid.landings {
        let landing = first + (3.5 - first) * i as f64 / (grid.landings - 1) as f64;
        for j in 0..grid.shifts {
            let shift = grid.max_shift * (2.0 * j as f64 / (grid.shifts - 1) as f64 - 1.0);
            let c = biped_gait::StepChange { landing, shift, clearance: 0.0 };
            let r = plan.capture_region(1.3, 20.0, h, Some(c)).unwrap();
            assert!(r.margin() <= region.margin() + 1e-12, "{c:?}: {r:?} beats {b:?}");
        }
    }
    // from the first double support the step is the next swing's, decided at its lift-off
    let dsp = bound(30.0, 0.2);
    let (change, region) = dsp.step.unwrap();
    assert!(change.landing >= 0.7 + grid.earliest && region.margin() < 0.0, "{dsp:?}");
    let back = bound(-10.0, 1.3);
    assert!(back.step.unwrap().0.shift < 0.0 && back.step.unwrap().1.margin() > 0.0, "{back:?}");
    // the walk's last step too: its stop comes after it
    let last = bound(10.0, plan.duration() - 0.5);
    assert!(last.step.unwrap().1.margin() > last.in_place.margin(), "{last:?}");
}

/// `step.select`: 10 N backwards from 1.3 s. The support guard holds the
/// centre of pressure at its margin behind the heel as the capture point
/// runs away, so by `cop` every candidate's planned centre of pressure
/// starts at that margin and falls short of `min_margin` (the guard's):
/// every search is refused. By `viable` the measured capture point is
/// inside the viable interval of a changed step's supports, and a step is
/// taken, its margin (the capture point's) non-negative.
#[test]
fn a_viable_step_is_taken_where_the_planned_cop_refuses_every_candidate() {
    let searches = |select| {
        let d = biped_sim::Stepping { select, ..biped_sim::Stepping::default() };
        let step = biped_sim::Capture { step: Some(d), ..biped_sim::Capture::default() };
        let (_, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(-10.0, 1.3), |_| {});
        m.replans.into_iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Step).collect::<Vec<_>>()
    };
    let guard = biped_sim::SupportGuard::default().margin;
    let by_cop = searches(biped_sim::StepSelect::Cop);
    assert!(!by_cop.is_empty());
    for r in &by_cop {
        assert!(!r.accepted, "{r:?}");
        if let Some(b) = r.search.and_then(|s| s.best) {
            assert!(b.margin < guard + 1e-4, "{r:?}");
        }
    }
    // the first searches re-plan every candidate
    assert!(by_cop[0].search.is_some_and(|s| s.best.is_some() && s.out_of_reach == 0), "{:?}", by_cop[0]);
    let by_viable = searches(biped_sim::StepSelect::Viable);
    let taken: Vec<_> = by_viable.iter().filter_map(|r| r.step).collect();
    assert_eq!(taken.len(), 1, "{by_viable:?}");
    assert!(taken[0].margin >= 0.0 && taken[0].shift < 0.0, "{:?}", taken[0]);
}

/// `step.reanchor`: 10 N from 2.8 s, taken by a lengthened step whose heel
/// strikes early and short of the changed plan's landing. With a 2 mm
/// threshold the landing is re-anchored once, where the robot's heel is:
/// the plan's front heel is then the robot's, and every later landing
/// moves with it; the walk stays honest.
#[test]
fn a_landing_away_from_the_plans_heel_is_reanchored_where_the_robot_landed() {
    let step = biped_sim::Stepping { reanchor: Some(0.002), ..biped_sim::Stepping::default() };
    let capture = biped_sim::Capture { step: Some(step), ..biped_sim::Capture::default() };
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(capture)), push(10.0, 2.8), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
    let landings: Vec<_> =
        m.replans.iter().filter(|r| r.trigger == biped_sim::ReplanTrigger::Landing).collect();
    assert!(!landings.is_empty(), "{:?}", m.replans);
    for r in &landings {
        let shift = r.landed.expect("a landing re-plan says how far off the heel landed");
        assert!(r.accepted && shift.abs() > 0.002, "{r:?}");
    }
    // the first comes with the heel strike of the changed step, short of its landing
    let strike = m.contact.events.iter().find(|e| e.kind == biped_sim::EventKind::HeelStrike).unwrap();
    assert_eq!(landings[0].run_t, strike.t);
    assert!(landings[0].landed.unwrap() < 0.0, "{:?}", landings[0]);
    let d = biped_sim::Stepping::default();
    let bad = |s: biped_sim::Stepping| {
        let capture = biped_sim::Capture { step: Some(s), ..biped_sim::Capture::default() };
        let robot = common::robot();
        let plan = common::plan(&robot, 1);
        match Simulation::new(&plan, &robot, &robot, full_layer(Some(capture)), vec![]) {
            Err(e) => e.to_string(),
            Ok(_) => String::from("accepted"),
        }
    };
    assert!(bad(biped_sim::Stepping { reanchor: Some(-0.01), ..d }).contains("replan.capture.step.reanchor"));
}

/// Every accepted re-plan records the margins of the CoM re-plan it
/// installed (a second route to them: the plan re-planned again from the
/// record's instant and force), and a refused one records none. A force
/// re-plan is accepted with its planned CoP outside the support: with the
/// support guard and the contact-timed clock, 30 N from 1.3 s asks for a
/// CoP past the stance toe.
#[test]
fn an_accepted_replan_records_its_margins_even_outside_the_support() {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let (o, m) = run("fuzzy", Some(Replanning::default()), push(20.0, 0.7));
    assert_eq!(o, Outcome::Completed);
    let h = plan.params().hip_height;
    let mut base = plan.clone();
    for r in &m.replans {
        let mg = r.margins.expect("accepted re-plans of this run");
        assert!(r.accepted);
        let again = base.replanned_in_support(r.t, r.force, h, Replanning::default().transition).unwrap();
        let c = again.replans().last().unwrap();
        assert_eq!(
            (mg.zmp, mg.cop, mg.normal),
            (Some(c.margin()), c.cop_margin(), c.min_normal()),
            "t = {}",
            r.t
        );
        assert!(mg.cop > 0.0, "t = {}: {}", r.t, mg.cop);
        base = again;
    }
    let layer = common::layer(Some(Replanning::default()), true, true);
    let (_, m) = common::simulate_with("fuzzy", 2, layer, push(30.0, 1.3), |_| {});
    let force = m.replans.iter().find(|r| r.accepted).expect("a force re-plan");
    let mg = force.margins.unwrap();
    assert!(mg.cop < -0.05, "the planned CoP {} m inside", mg.cop);
    // with capture feedback and steps (20 N from 2.0 s): refused capture
    // re-plans have no margins, the accepted step its search's margin
    let step = with_step();
    let (_, m) = common::simulate_with("fuzzy", 2, full_layer(Some(step)), push(20.0, 2.0), |_| {});
    let refused = m.replans.iter().filter(|r| !r.accepted).count();
    assert!(refused > 0, "{:?}", m.replans);
    for r in &m.replans {
        assert_eq!(r.margins.is_some(), r.accepted, "{r:?}");
        if let (Some(st), Some(mg)) = (r.step, r.margins) {
            assert_eq!(st.margin, mg.cop, "{r:?}");
        }
    }
    assert!(m.replans.iter().any(|r| r.step.is_some()), "{:?}", m.replans);
}

/// A walk is walked only once its last step has landed
/// (`events.land_last`). Under 15 N from 6.1 s, which the layer cannot take
/// in the walk's last single support (its step is not changed), the robot
/// is falling with its swing foot in the air at the plan's end: without
/// the rule the run ends there, `completed`; with it the run goes on past
/// the plan's end and falls. A walk whose last heel strike is late (CTM,
/// one cycle, no push) completes with that heel strike, after the plan's
/// end; without the rule it ends before it, in the single support.
#[test]
fn a_walk_is_walked_only_once_its_last_step_has_landed() {
    use biped_core::Phase;
    use biped_sim::EventKind;
    let with = |mut s: SimSettings, land_last: bool| {
        s.events.land_last = land_last;
        s
    };
    // (the layer without its step adjustment, which now changes the last step too)
    let step = biped_sim::Capture::default();
    let mut last = None;
    let mut no_stop = full_layer(Some(step));
    no_stop.events.end_capture = false;
    let (o, _) = common::simulate_with("fuzzy", 2, with(no_stop, false), push(15.0, 6.1), |s| {
        last = Some((s.t, s.phase));
    });
    assert_eq!(o, Outcome::Completed, "{o}");
    let (t, phase) = last.unwrap();
    assert!(phase == Phase::Ssp && t < 7.0, "{t} {phase:?}");
    // (the stop at the walk's end, `events.end_capture`, does not call it
    // walked either: its capture point is far ahead of the stance foot)
    let (o, _) =
        common::simulate_with("fuzzy", 2, with(full_layer(Some(step)), false), push(15.0, 6.1), |_| {});
    assert!(matches!(o, Outcome::Fell { reason: biped_sim::FallReason::CannotStop { .. }, .. }), "{o}");
    let (o, _) =
        common::simulate_with("fuzzy", 2, with(full_layer(Some(step)), true), push(15.0, 6.1), |_| {});
    assert!(matches!(o, Outcome::Fell { t, .. } if t > 7.0), "{o}");
    // a late last heel strike: the walk ends with it
    let plain = SimSettings::default();
    assert!(plain.events.land_last);
    let strikes = |m: &Metrics| m.contact.events.iter().filter(|e| e.kind == EventKind::HeelStrike).count();
    let mut last = None;
    let (o, m) = common::simulate_with("ctm", 1, plain, vec![], |s| last = Some((s.t, s.phase)));
    assert_eq!(o, Outcome::Completed, "{o}");
    let strike = m.contact.events.iter().rfind(|e| e.kind == EventKind::HeelStrike).expect("a heel strike");
    assert!(strike.t > 3.5 && strike.planned_t == Some(3.5), "{strike:?}");
    assert!(last.unwrap().0 >= strike.t - 1e-3, "{last:?}");
    let mut last = None;
    let (o, m0) =
        common::simulate_with("ctm", 1, with(plain, false), vec![], |s| last = Some((s.t, s.phase)));
    assert_eq!(o, Outcome::Completed, "{o}");
    assert_eq!(strikes(&m0), 0);
    assert!(last.is_some_and(|(t, p)| p == Phase::Ssp && t < 3.5), "{last:?}");
    assert_eq!(strikes(&m), 1);
}

/// `capture.step.lift_after`: a step decided in a double support lifts the
/// rear foot early (`GaitPlan::lifted_from`). Under 10 N from 0.1 s the
/// layer takes one, lifting `lift_after` after its decision, once the
/// pendulum cannot capture the push in place; the robot does not carry the
/// hurried double support and falls before the lift-off (measured:
/// docs/robust.md, section 7, "In a double support"). A push the pendulum
/// captures in place (2.5 N) takes no such step, and without a push the
/// option changes nothing, bit for bit.
#[test]
fn a_double_support_step_lifts_the_rear_foot_early_and_the_robot_does_not_carry_it() {
    let lifting = |lift_after: f64| biped_sim::Capture {
        step: Some(biped_sim::Stepping { lift_after, ..biped_sim::Stepping::default() }),
        ..biped_sim::Capture::default()
    };
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(lifting(0.1))), push(10.0, 0.1), |_| {});
    let lifted: Vec<_> = m.replans.iter().filter(|r| r.step.is_some_and(|s| s.lift.is_some())).collect();
    assert_eq!(lifted.len(), 1, "{:?}", m.replans);
    let (r, step) = (lifted[0], lifted[0].step.unwrap());
    assert!(r.accepted && r.t > 0.1 && r.t < 0.7, "{r:?}");
    assert_eq!(step.lift, Some(r.t + 0.1));
    assert!(step.landing >= r.t + 0.1 + biped_gait::MIN_STEP_TIME && step.landing < step.planned, "{step:?}");
    let Outcome::Fell { t, .. } = o else { panic!("{o}") };
    assert!(t > r.t && t < r.t + 0.1, "fell at {t} s, lifted at {:?}", step.lift);
    // the same run without the option does not fall before the planned toe-off
    let (o0, _) = common::simulate_with("fuzzy", 2, full_layer(Some(lifting(0.0))), push(10.0, 0.1), |_| {});
    assert!(matches!(o0, Outcome::Fell { t, .. } if t > 0.7), "{o0}");
    // what the pendulum captures in place is left in place
    let (o, m) = common::simulate_with("fuzzy", 2, full_layer(Some(lifting(0.1))), push(2.5, 0.1), |_| {});
    assert_eq!(o, Outcome::Completed, "{o}");
    assert!(m.replans.iter().all(|r| r.step.is_none_or(|s| s.lift.is_none())), "{:?}", m.replans);
    // and without a push nothing changes
    let runs = [0.0, 0.1].map(|lift_after| {
        let mut v = Vec::new();
        let (o, _) = common::simulate_with("fuzzy", 1, full_layer(Some(lifting(lift_after))), vec![], |s| {
            v.push(s.torque)
        });
        (o, v)
    });
    assert_eq!(runs[0], runs[1]);
}

/// Why: the paper's double support cannot be hurried. Its front foot
/// carries ≈ 28 N on its heel at 0.2 s; the unpushed walk with the double
/// support's rest (0.5 s) done in 0.1 s (`GaitPlan::lifted_from`, no
/// shift, a late landing) pulls that heel off the floor within 10 ms
/// without the support guard, and within 20 ms with it (its torques kept
/// within the motors' limits, the heel unloaded: it lifts or slips); the
/// same change with the toe-off hurried by 10 ms is walked (with the
/// guard).
#[test]
fn a_hurried_double_support_is_more_than_the_front_heel_can_carry() {
    use biped_gait::{StepChange, StepStyle};
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let h = plan.params().hip_height;
    let change = StepChange { landing: 3.0, shift: 0.0, clearance: 0.0 };
    let walk = |lift: f64, guard: bool| {
        let p = plan.lifted_from(0.2, lift, change, 0.0, h, [0.0; 2], StepStyle::default()).unwrap();
        let (ssp, dsp) = common::controllers("fuzzy");
        Simulation::new(&p, &robot, &robot, common::layer(None, guard, true), vec![]).unwrap().run(
            ssp,
            dsp,
            |_| {},
        )
    };
    let (o, _) = walk(0.3, false);
    match o {
        Outcome::Fell { t, reason: biped_sim::FallReason::LiftOff { contact, .. } } => {
            assert!(t < 0.21 && contact == "front heel", "{o}");
        }
        _ => panic!("{o}"),
    }
    // with the guard, its torques within the motors' limits, the heel lets
    // go a few milliseconds later (unloaded: it lifts or slips)
    let (o, m) = walk(0.3, true);
    match o {
        Outcome::Fell {
            t,
            reason:
                biped_sim::FallReason::LiftOff { contact, .. } | biped_sim::FallReason::Slip { contact, .. },
        } => {
            assert!(t < 0.22 && contact == "front heel", "{o}");
        }
        _ => panic!("{o}"),
    }
    assert!(m.effort.motor_peak <= 100.0 * (1.0 + 1e-12), "{}", m.effort.motor_peak);
    let (o, m) = walk(0.69, true);
    assert_eq!(o, Outcome::Completed, "{o}");
    honest(&m);
}

/// With `lift_after` the capture bound of a double-support onset also
/// tries the lifted grid (`Stepping::capture_bound`): never worse than the
/// toe-off's grid, better where lifting early helps the pendulum (20 N
/// from 0.1 s), and the same in a single support.
#[test]
fn the_capture_bound_of_a_double_support_tries_the_lifted_grid() {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let h = plan.params().hip_height;
    let d = biped_sim::Stepping::default();
    let lifting = biped_sim::Stepping { lift_after: 0.05, ..d };
    let margin = |s: &biped_sim::Stepping, onset: f64, force: f64| {
        s.capture_bound(&plan, onset, force, h).unwrap().step.map_or(f64::NEG_INFINITY, |(_, r)| r.margin())
    };
    for (onset, force) in [(0.1, 20.0), (0.1, 10.0), (0.4, 15.0), (3.6, 12.5)] {
        assert!(margin(&lifting, onset, force) >= margin(&d, onset, force), "{onset} {force}");
    }
    assert!(margin(&lifting, 0.1, 20.0) > margin(&d, 0.1, 20.0) + 1e-3);
    // the lifted change lands after its lift-off, 0.15 s at the earliest
    let (change, _) = lifting.capture_bound(&plan, 0.1, 20.0, h).unwrap().step.unwrap();
    assert!(change.landing >= 0.15 + d.earliest - 1e-9, "{change:?}");
    assert_eq!(margin(&lifting, 1.6, 20.0), margin(&d, 1.6, 20.0));
}

/// A re-plan's record carries both clocks: `run_t`, the run's (the trace's,
/// the events' and the fall's), and `t`, the plan's, which the contact-timed
/// clock moves at an early contact. 10 N from 0.2 s lands the front toe
/// early, and the capture-point feedback re-plans before and after it: the
/// re-plans before that touchdown have the two equal, those after it have
/// the plan's clock ahead by the jump, and none is after the run's end.
#[test]
fn a_replans_record_has_the_runs_time_and_the_plans() {
    let capture = Some(biped_sim::Capture::default());
    let (o, m) = common::simulate_with("fuzzy", 1, full_layer(capture), push(10.0, 0.2), |_| {});
    let end = match o {
        Outcome::Fell { t, .. } => t,
        _ => m.duration,
    };
    let toe = m.contact.events.iter().find(|e| e.kind == biped_sim::EventKind::ToeTouchdown).unwrap();
    let planned = toe.planned_t.expect("the plan's toe touchdown");
    assert!(planned - toe.t > 0.05, "{toe:?}");
    let (before, after): (Vec<&biped_sim::ReplanRecord>, Vec<_>) =
        m.replans.iter().partition(|r| r.run_t < toe.t);
    assert!(!before.is_empty() && !after.is_empty(), "{:?}", m.replans);
    for r in &before {
        assert_eq!(r.t, r.run_t, "{r:?}");
    }
    for r in &after {
        assert!(r.t > r.run_t && r.run_t <= end, "{r:?} (end {end})");
    }
    // the jump is the same for every re-plan after it in this run
    let jumps: Vec<f64> = after.iter().map(|r| r.t - r.run_t).collect();
    assert!(jumps.iter().all(|j| (j - jumps[0]).abs() < 1e-9), "{jumps:?}");
    assert!(m.replans.windows(2).all(|w| w[0].run_t <= w[1].run_t), "{:?}", m.replans);
}

/// A robot a whole phase off the plan ends as such, not as a plan that
/// could not be evaluated: the boundary-layer SMC with the whole layer
/// under 10 N from 0.1 s steps early, and its swing heel and then its toe
/// land within a millisecond while the plan's swing (its clock moved by the
/// early toe touchdown before) is still in the air: the robot is in its
/// single support on the leg the plan still swings.
#[test]
fn a_robot_a_whole_phase_off_the_plan_falls_as_such() {
    let capture =
        biped_sim::Capture { step: Some(biped_sim::Stepping::default()), ..biped_sim::Capture::default() };
    let (o, m) = common::simulate_with("smc-bl", 2, full_layer(Some(capture)), push(10.0, 0.1), |_| {});
    let Outcome::Fell { t, reason } = o else { panic!("{o}") };
    assert_eq!(
        reason,
        biped_sim::FallReason::PhaseGap { robot: biped_core::Phase::Ssp, plan: biped_core::Phase::Ssp },
        "{o}"
    );
    assert!(reason.to_string().starts_with("a phase off the plan ("), "{reason}");
    // the last two contacts: a heel strike and, within a millisecond, the
    // front toe's touchdown, just before the fall
    let ev = &m.contact.events;
    let strike = ev.iter().rposition(|e| e.kind == biped_sim::EventKind::HeelStrike).expect("a heel strike");
    let toe =
        ev[strike..].iter().find(|e| e.kind == biped_sim::EventKind::ToeTouchdown).expect("a touchdown");
    assert!(toe.t - ev[strike].t < 1e-3 && t - toe.t < 2e-3, "{ev:?} (fell at {t})");
}

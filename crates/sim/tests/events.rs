//! The hybrid automaton on the shipped fixtures: with contacts located from
//! the robot's state (the default), the nominal runs walk two cycles with
//! no foot point below the floor beyond the tolerance, friction within μ,
//! every planned contact happening within a few tens of milliseconds of
//! its planned instant; the scheduled mode keeps the plan's instants.
use crate::common;

use crate::common::{samples, scheduled};
use biped_sim::{EventKind, Outcome, SimSettings, Simulation};

#[test]
fn nominal_runs_walk_without_sinking_or_slipping() {
    for name in ["ctm", "smc-bl", "fuzzy", "fuzzy-zero"] {
        let (o, m, s) = samples(name, 2, SimSettings::default());
        assert_eq!(o, Outcome::Completed, "{name}: {o}");
        let c = &m.contact;
        println!(
            "{name}: penetration {:.2e} m, friction {:.3}, timing {:.4} s",
            c.max_penetration, c.max_friction, c.max_timing_offset
        );
        assert!(c.max_penetration <= 1e-6, "{name}: {:e} m below the floor", c.max_penetration);
        assert!(c.max_friction <= 0.6, "{name}: friction {}", c.max_friction);
        // an unloading rear toe may leave its friction cone and slide, by
        // micrometres, before it lifts
        println!("{name}: toe slides {:.3} s, at most {:.2e} m", c.time_toe_slide, c.max_toe_slide);
        assert!(c.max_toe_slide < 1e-5, "{name}: the held toe slid {:e} m", c.max_toe_slide);
        // a toe touchdown per cycle, a heel strike between the cycles (the
        // plan ends at the last one), each within 0.1 s of the plan
        let count = |k| c.events.iter().filter(|e| e.kind == k).count();
        assert!((1..=2).contains(&count(EventKind::HeelStrike)), "{name}: {:?}", c.events);
        assert_eq!(count(EventKind::ToeTouchdown), 2, "{name}: {:?}", c.events);
        assert!(c.max_timing_offset < 0.1, "{name}: {}", c.max_timing_offset);
        for e in c.events.iter().filter(|e| matches!(e.kind, EventKind::HeelStrike | EventKind::ToeTouchdown))
        {
            assert!(e.planned_t.is_some(), "{name}: {e:?}");
        }
        // the periods with an event are marked in the samples
        assert!(s.iter().filter(|x| x.event.is_some()).count() >= 3);
        assert!(s.iter().all(|x| x.penetration <= 1e-6));
    }
}

#[test]
fn scheduled_switching_keeps_the_plans_instants() {
    let (o, m, _) = samples("ctm", 1, scheduled());
    assert_eq!(o, Outcome::Completed);
    for e in &m.contact.events {
        assert_eq!(e.planned_t, Some(e.t), "{e:?}");
    }
    assert_eq!(m.contact.max_timing_offset, 0.0);
}

#[test]
fn runs_with_events_are_repeatable_to_the_bit() {
    let a = samples("fuzzy", 1, SimSettings::default());
    let b = samples("fuzzy", 1, SimSettings::default());
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}

/// A stiff computed-torque tracker (K_p = 5e5, K_v = 750) brings the front
/// toe to rest on the floor at the plan's instant (the plan lands the foot
/// tangentially) without crossing it. With the touch tolerance the landing
/// happens there and the walk goes on; without it the robot waits on the
/// front heel while its rear foot unloads, and the rear toe would pull.
#[test]
fn a_toe_brought_to_rest_on_the_floor_has_landed() {
    let stiff = || {
        let p: biped_control::ControllerParams =
            ron::from_str("computed_torque((kp: 500000.0, kv: 750.0))").unwrap();
        (
            biped_control::AnyController::<6>::new(&p).unwrap(),
            biped_control::AnyController::<5>::new(&p).unwrap(),
        )
    };
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let run = |touch: f64| {
        let settings = SimSettings {
            events: biped_sim::EventSettings { touch, ..biped_sim::EventSettings::default() },
            ..SimSettings::default()
        };
        let (ssp, dsp) = stiff();
        Simulation::new(&plan, &robot, &robot, settings, vec![]).unwrap().run(ssp, dsp, |_| {})
    };
    let (o, m) = run(biped_sim::EventSettings::default().touch);
    assert_eq!(o, Outcome::Completed, "{o}");
    let touchdown = m.contact.events.iter().find(|e| e.kind == EventKind::ToeTouchdown).unwrap();
    // at the first sample at or after the plan's instant
    let planned = touchdown.planned_t.unwrap();
    assert!(touchdown.t >= planned - 1e-12 && touchdown.t - planned < 1e-3 + 1e-12, "{touchdown:?}");
    assert!(m.contact.max_penetration <= 1e-6);
    let (o, _) = run(0.0);
    match o {
        Outcome::Fell { reason: biped_sim::FallReason::LiftOff { .. }, t } => {
            assert!((t - planned).abs() < 2e-3, "{t}")
        }
        o => panic!("without the touch tolerance: {o}"),
    }
}

/// The forward gait with the feet arriving at the floor at a small speed.
fn landing_plan(robot: &biped_model::Robot, heel_speed: f64, toe_rate: f64) -> biped_gait::GaitPlan {
    let mut p: biped_gait::GaitParams =
        ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    p.landing = biped_gait::Landing { heel_speed, toe_rate };
    biped_gait::GaitPlan::new(robot, &p, 2).unwrap()
}

#[test]
fn feet_that_arrive_at_a_small_speed_touch_down_within_a_few_milliseconds_of_the_plan() {
    let robot = common::robot();
    // the paper's rest-to-rest landing leaves the toe touchdowns tens of ms off
    let (_, rest) = common::simulate_with("fuzzy", 2, SimSettings::default(), vec![], |_| {});
    assert!(rest.contact.max_timing_offset > 0.03, "{}", rest.contact.max_timing_offset);
    let plan = landing_plan(&robot, 0.01, 0.5);
    for name in ["ctm", "smc-bl", "fuzzy", "fuzzy-zero", "smc"] {
        let (ssp, dsp) = common::controllers(name);
        let (o, m) = Simulation::new(&plan, &robot, &robot, SimSettings::default(), vec![]).unwrap().run(
            ssp,
            dsp,
            |_| {},
        );
        assert_eq!(o, Outcome::Completed, "{name}: {o}");
        let c = &m.contact;
        let timed: Vec<_> = c.events.iter().filter(|e| e.planned_t.is_some()).collect();
        assert!(timed.len() >= 3, "{name}: {:?}", c.events);
        assert!(c.max_timing_offset < 5e-3, "{name}: {} s off: {:?}", c.max_timing_offset, c.events);
        assert!(c.max_penetration <= 1e-6, "{name}: {:e} m", c.max_penetration);
        assert!(c.max_friction <= 0.6, "{name}: {}", c.max_friction);
    }
    // zero speeds are the paper's plan, bit for bit
    let p0 = landing_plan(&robot, 0.0, 0.0);
    let p1 = common::plan(&robot, 2);
    for k in 0..700 {
        let t = k as f64 * 0.01;
        assert_eq!(p0.reference(t).unwrap(), p1.reference(t).unwrap(), "t = {t}");
    }
}

/// A gait whose rear foot stays flat through the double support
/// (`lift_angle: 0`): while the rear heel is held, the sample's friction is
/// the flat rear foot's, its tangential force over toe and heel's normal
/// forces, and under −5 N from 0.1 s with the push-response layer the rear
/// foot does not slip (it did while the toe's normal force alone was
/// counted: docs/simulation.md).
#[test]
fn a_flat_rear_foot_is_judged_as_one_foot() {
    let robot = common::robot();
    let mut p: biped_gait::GaitParams =
        ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    p.lift_angle = 0.0;
    let plan = biped_gait::GaitPlan::new(&robot, &p, 1).unwrap();
    let capture = biped_sim::Capture { step: Some(biped_sim::Stepping::default()), ..Default::default() };
    let layer = biped_sim::Replanning { capture: Some(capture), ..Default::default() };
    let settings = common::layer(Some(layer), true, true);
    let push = vec![biped_sim::Disturbance {
        at: biped_model::Landmark::Hip,
        force: [-5.0, 0.0],
        start: 0.1,
        end: None,
    }];
    let (ssp, dsp) = common::controllers("fuzzy");
    let mut flat = 0;
    let (o, _) = Simulation::new(&plan, &robot, &robot, settings, push).unwrap().run(ssp, dsp, |s| {
        let c = &s.contact;
        if c.rear_heel > 0.0 {
            flat += 1;
            let foot = (c.rear[0] / (c.rear[1] + c.rear_heel)).abs();
            let front = (c.front[0] / c.front[1]).abs();
            assert!((c.friction - foot.max(front)).abs() < 1e-15, "{c:?}");
            assert!(foot < (c.rear[0] / c.rear[1]).abs());
        }
    });
    assert!(flat > 100, "{flat} samples with the rear heel held");
    assert!(!matches!(o, Outcome::Fell { reason: biped_sim::FallReason::Slip { .. }, .. }), "{o}");
}

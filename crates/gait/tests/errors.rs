//! Invalid gait parameters and infeasible plans are typed errors that say
//! what and when; none panics.
use crate::common;

use biped_gait::{GaitError, GaitPlan};

fn plan_err(mutate: impl Fn(&mut biped_gait::GaitParams)) -> GaitError {
    let mut p = common::forward_gait();
    mutate(&mut p);
    GaitPlan::new(&common::robot(), &p, 2).expect_err("must be rejected")
}

#[test]
fn invalid_combinations_name_the_field() {
    let field = |e: GaitError| match e {
        GaitError::InvalidParameter(p) => p.field,
        other => panic!("expected a parameter error, got {other}"),
    };
    assert_eq!(field(plan_err(|p| p.double_support = 3.5)), "double_support");
    assert_eq!(field(plan_err(|p| p.double_support = 4.0)), "double_support");
    assert_eq!(field(plan_err(|p| p.t_max = 0.5)), "t_max");
    assert_eq!(field(plan_err(|p| p.t_max = 3.6)), "t_max");
    assert_eq!(field(plan_err(|p| p.lift_angle = 0.1)), "lift_angle");
    assert_eq!(field(plan_err(|p| p.strike_angle = -0.1)), "strike_angle");
    assert_eq!(field(plan_err(|p| p.cycle = f64::NAN)), "cycle");
    assert_eq!(field(plan_err(|p| p.com.height = Some(-1.0))), "com.height");
    let msg = plan_err(|p| p.t_max = 0.5).to_string();
    assert!(msg.contains("t_max") && msg.contains("0.5") && msg.contains("(0.7, 3.5)"), "{msg}");
    assert_eq!(GaitPlan::new(&common::robot(), &common::forward_gait(), 0).unwrap_err(), GaitError::NoCycles);
}

#[test]
fn unreachable_break_points_say_when_and_which() {
    match plan_err(|p| p.hip_height = 1.05) {
        GaitError::Unreachable { t, source } => {
            assert!((0.0..=7.0).contains(&t));
            assert!(source.distance > source.max, "{source}");
        }
        other => panic!("{other}"),
    }
    // a swing apex behind the lift-off point
    match plan_err(|p| p.x_max = 0.001) {
        GaitError::Infeasible { t, what } => {
            assert!((t - 1.9).abs() < 1e-12 || (t - 5.4).abs() < 1e-12 || t < 0.0, "{t}");
            assert!(what.contains("x_max"), "{what}");
        }
        other => panic!("{other}"),
    }
    match plan_err(|p| p.z_max = 0.01) {
        GaitError::Infeasible { what, .. } => assert!(what.contains("z_max")),
        other => panic!("{other}"),
    }
}

#[test]
fn a_trunk_that_cannot_place_the_com_is_reported() {
    let e = plan_err(|p| {
        p.com.boundary = biped_gait::ComBoundary::EveryCycle;
        p.com.offset = 0.5;
    });
    match e {
        GaitError::TrunkOutOfReach { t, required, reach } => {
            assert!(t >= 0.0 && required.abs() > reach && (reach - 0.25).abs() < 1e-12);
        }
        other => panic!("{other}"),
    }
}

#[test]
fn extreme_magnitudes_are_refused_by_their_bounds() {
    let field = |e: GaitError| match e {
        GaitError::InvalidParameter(p) => (p.field, p.allowed),
        other => panic!("expected a parameter error, got {other}"),
    };
    let (f, allowed) = field(plan_err(|p| p.cycle = 1e9));
    assert_eq!(f, "cycle");
    assert!(allowed.contains("[0.1, 60]"), "{allowed}");
    assert_eq!(field(plan_err(|p| p.step = 1e200)).0, "step");
    assert_eq!(field(plan_err(|p| p.hip_height = 1e300)).0, "hip_height");
    assert_eq!(field(plan_err(|p| p.z_max = f64::INFINITY)).0, "z_max");
    assert_eq!(field(plan_err(|p| p.com.height = Some(1e-300))).0, "com.height");
}

#[test]
fn unbounded_work_is_refused_before_it_starts() {
    let robot = common::robot();
    let gait = common::forward_gait();
    let limit = |e: GaitError| match e {
        GaitError::Limit(l) => l,
        other => panic!("expected a limit, got {other}"),
    };
    let l = limit(GaitPlan::new(&robot, &gait, 1_000_000).unwrap_err());
    assert_eq!((l.limit, l.name, l.requested), (1000, "biped_gait::MAX_CYCLES", 1e6));
    let mut tiny = gait;
    tiny.zmp_correction = biped_gait_zmp(1, 1e-9);
    let started = std::time::Instant::now();
    let l = limit(GaitPlan::new(&robot, &tiny, 2).unwrap_err());
    assert!(started.elapsed().as_secs_f64() < 1.0);
    assert_eq!(l.name, "biped_gait::MAX_ZMP_CORRECTION_SAMPLES");
    assert!(l.to_string().contains("zmp_correction.step"), "{l}");
    let plan = GaitPlan::new(&robot, &gait, 1).unwrap();
    let l = limit(biped_gait::summarize(&plan, 1e-12).unwrap_err());
    assert_eq!(l.name, "biped_gait::MAX_PLAN_SAMPLES");
    assert!(l.requested > 3e12, "{l}");
    for dt in [0.0, -0.005, f64::NAN, f64::INFINITY] {
        assert!(matches!(biped_gait::summarize(&plan, dt), Err(GaitError::SamplingStep(_))), "{dt}");
    }
}

fn biped_gait_zmp(iterations: usize, step: f64) -> biped_gait::ZmpCorrection {
    biped_gait::ZmpCorrection { iterations, step }
}

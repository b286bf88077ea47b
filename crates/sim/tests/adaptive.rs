//! Adaptation of one model scale in the closed loop: the real robot's
//! masses and inertias a uniform factor `a` off the controllers' model
//! makes the dynamics exactly `a·(M0, C0, G0)`, and the estimate â — one
//! handle shared by the SSP and DSP controllers, carried across every phase
//! switch — converges to `a` while the robot walks (the paper's fuzzy SMC in
//! `biped_control::Adaptive`, and the Slotine–Li controller). With a
//! non-uniform error one scale is not enough: the adapted fuzzy SMC falls,
//! and walks with the momentum observer outside the adaptation.

use crate::common;

use biped_control::{
    Adaptive, AnyController, Compensated, Controller, PerJoint, ScaleAdaptation, SharedScale,
};
use biped_model::Robot;
use biped_sim::{Metrics, Outcome, SimSettings, Simulation, Uncertainty};

/// The adaptation of the fixtures `fixtures/beyond/robust-{model,real}-heavy.ron`.
const LAW: ScaleAdaptation = ScaleAdaptation { gain: 10.0, initial: 1.0, min: 0.1, max: 10.0 };
const LAMBDA: f64 = 10.0;

fn real(u: Uncertainty) -> Robot {
    Robot::new(u.apply(common::robot().params())).unwrap()
}

/// A two-cycle walk of the forward gait, default settings, and the
/// estimate `scale` holds at the plan's end. (The run then waits for the
/// last heel strike, `events.land_last`, a few milliseconds; the impact's
/// jump of the velocities moves the estimate by about 1 % in the one
/// sample after it (a three- or four-cycle walk ends with the same
/// estimate after its last impact: it converges again after each of the
/// walk's heel strikes); the estimate the walk found is the one before.)
fn walk<S: Controller<6>, D: Controller<5>>(
    real: &Robot,
    ssp: S,
    dsp: D,
    scale: &SharedScale,
) -> (Outcome, Metrics, f64) {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let end = plan.duration();
    let mut found = scale.get();
    let (o, m) =
        Simulation::new(&plan, real, &robot, SimSettings::default(), vec![]).unwrap().run(ssp, dsp, |s| {
            if s.t < end - 1e-9 {
                found = scale.get();
            }
        });
    (o, m, found)
}

/// Controller fixture `name` in `Adaptive` (one shared estimate), in an
/// observer of bandwidth `k` if given (`Compensated(Adaptive(..))`, the
/// scenarios' order): outcome, metrics and the estimate at the plan's end.
fn adapted(name: &str, real: &Robot, k: Option<f64>) -> (Outcome, Metrics, f64) {
    let (ssp, dsp) = common::controllers(name);
    let scale = SharedScale::new(LAW.initial);
    let l = PerJoint::All(LAMBDA);
    let ssp = Adaptive::new(ssp, &LAW, &l, scale.clone()).unwrap();
    let dsp = Adaptive::new(dsp, &LAW, &l, scale.clone()).unwrap();
    match k {
        None => walk(real, ssp, dsp, &scale),
        Some(k) => walk(real, Compensated::new(ssp, k).unwrap(), Compensated::new(dsp, k).unwrap(), &scale),
    }
}

/// The target: two cycles, contacts from the robot, max tracking
/// error below 20 mrad, no penetration beyond 1e-6 m, friction within 0.6.
fn assert_walks(what: &str, o: &Outcome, m: &Metrics) {
    assert_eq!(*o, Outcome::Completed, "{what}");
    assert!(m.tracking.max() < 0.02, "{what}: max error {} rad", m.tracking.max());
    assert!(m.contact.max_penetration <= 1e-6, "{what}: penetration {}", m.contact.max_penetration);
    assert!(m.contact.max_friction <= 0.6, "{what}: friction {}", m.contact.max_friction);
}

/// [`assert_walks`] for `uncertainty: (all: error)`, and `â` within 1 % of
/// the true scale `1 + error`.
fn assert_walks_and_finds_the_scale(error: f64, o: &Outcome, m: &Metrics, a: f64) {
    println!("all = {error}: {o}, max error {:.2} mrad, â = {a:.5}", m.tracking.max() * 1e3);
    assert_walks(&format!("all = {error}"), o, m);
    let truth = 1.0 + error;
    assert!((a - truth).abs() < 0.01 * truth, "all = {error}: â = {a}, true {truth}");
}

#[test]
fn with_a_uniform_model_error_the_adapted_fuzzy_smc_walks_and_finds_the_scale() {
    for error in [-0.5, 1.0] {
        let r = real(Uncertainty::uniform(error));
        let (ssp, dsp): (AnyController<6>, AnyController<5>) = common::controllers("fuzzy");
        let (plain, ..) = walk(&r, ssp, dsp, &SharedScale::new(1.0));
        assert!(matches!(plain, Outcome::Fell { .. }), "all = {error}: {plain}");
        let (o, m, a) = adapted("fuzzy", &r, None);
        assert_walks_and_finds_the_scale(error, &o, &m, a);
    }
}

#[test]
fn the_slotine_li_controller_walks_with_the_model_or_the_robot_twice_as_heavy() {
    for error in [-0.5, 1.0] {
        let r = real(Uncertainty::uniform(error));
        let (ssp, mut dsp): (AnyController<6>, AnyController<5>) = common::controllers("slotine-li");
        dsp.share_scale(&ssp);
        let scale = ssp.scale().unwrap().clone();
        assert!(dsp.scale().unwrap().shares(&scale));
        let (o, m, a) = walk(&r, ssp, dsp, &scale);
        assert_walks_and_finds_the_scale(error, &o, &m, a);
    }
}

#[test]
fn with_a_heavier_trunk_or_heavier_legs_one_scale_is_not_enough() {
    for (what, u) in [
        ("trunk +100 %", Uncertainty { trunk: 1.0, ..Uncertainty::default() }),
        ("legs +100 %", Uncertainty { legs: 1.0, ..Uncertainty::default() }),
    ] {
        let r = real(u);
        let (alone, m, a) = adapted("fuzzy", &r, None);
        println!("{what}: adapted {alone} ({:.2} mrad, â = {a:.3})", m.tracking.max() * 1e3);
        assert!(matches!(alone, Outcome::Fell { .. }), "{what}: {alone}");
        let (o, m, a) = adapted("fuzzy", &r, Some(300.0));
        println!("{what}: + observer {o} ({:.2} mrad, â = {a:.3})", m.tracking.max() * 1e3);
        assert_walks(what, &o, &m);
    }
}

#[test]
fn the_observer_goes_outside_the_adaptation() {
    // Inside, the observer would see the momentum â M q̇ jump at every
    // change of â and take it for a disturbance: the robot falls at once.
    let r = real(Uncertainty { trunk: 1.0, ..Uncertainty::default() });
    let (ssp, dsp) = common::controllers("fuzzy");
    let scale = SharedScale::new(LAW.initial);
    let l = PerJoint::All(LAMBDA);
    let ssp = Adaptive::new(Compensated::new(ssp, 300.0).unwrap(), &LAW, &l, scale.clone()).unwrap();
    let dsp = Adaptive::new(Compensated::new(dsp, 300.0).unwrap(), &LAW, &l, scale.clone()).unwrap();
    let (o, ..) = walk(&r, ssp, dsp, &scale);
    assert!(matches!(o, Outcome::Fell { t, .. } if t < 0.1), "{o}");
}

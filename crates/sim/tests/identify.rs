//! A push on a wrong model: the layer's estimator with `identify:
//! force_and_scale` explains its momentum observer's residual by a hip
//! force on a robot whose masses and inertias are `a` times the model's
//! (`r ≈ b τ̄ + Jᵀ G`, `b = (1 − a)/a`, `G = F/a`). On a robot a uniform
//! factor off the model it finds the factor and the force, plans the
//! pendulum (the model's mass) for the same force per mass, and with the
//! adaptation of the controllers' scale walks where the estimator of a
//! force alone takes the model error for a push and falls (the fixtures
//! `fixtures/beyond/robust-push-{real,model}-heavy.ron`).

use crate::common;

use biped_control::{Adaptive, PerJoint, ScaleAdaptation, SharedScale};
use biped_model::{Landmark, Robot};
use biped_sim::{
    Disturbance, Identify, Metrics, Outcome, ReplanTrigger, Replanning, Sample, Simulation, Uncertainty,
};

/// The adaptation of the fixtures (γ, â(0), bounds) and its Λ.
const LAW: ScaleAdaptation = ScaleAdaptation { gain: 10.0, initial: 1.0, min: 0.1, max: 10.0 };
const LAMBDA: f64 = 10.0;

fn push(force: f64) -> Vec<Disturbance> {
    vec![Disturbance { at: Landmark::Hip, force: [force, 0.0], start: 0.7, end: None }]
}

/// The layer of `robust-push.ron` (re-planning, guard, contact-timed
/// clock) with the estimator explaining its residual by `identify`.
fn layer(identify: Identify) -> biped_sim::SimSettings {
    common::layer(Some(Replanning { identify, ..Replanning::default() }), true, true)
}

/// Two cycles of the fuzzy SMC with the scale adaptation on a robot
/// `1 + error` times the model, under `pushes`: the outcome, the metrics
/// and every sample.
fn walk(error: f64, identify: Identify, pushes: Vec<Disturbance>) -> (Outcome, Metrics, Vec<Sample>) {
    let model = common::robot();
    let real = Robot::new(Uncertainty::uniform(error).apply(model.params())).unwrap();
    let plan = common::plan(&model, 2);
    let (ssp, dsp) = common::controllers("fuzzy");
    let scale = SharedScale::new(LAW.initial);
    let l = PerJoint::All(LAMBDA);
    let ssp = Adaptive::new(ssp, &LAW, &l, scale.clone()).unwrap();
    let dsp = Adaptive::new(dsp, &LAW, &l, scale).unwrap();
    let mut samples = Vec::new();
    let sim = Simulation::new(&plan, &real, &model, layer(identify), pushes).unwrap();
    let (o, m) = sim.run(ssp, dsp, |s| samples.push(*s));
    (o, m, samples)
}

/// The target: two cycles, contacts from the robot, max tracking
/// error below 20 mrad, no penetration beyond 1e-6 m, friction within 0.6.
fn assert_walks(what: &str, o: &Outcome, m: &Metrics) {
    assert_eq!(*o, Outcome::Completed, "{what}");
    assert!(m.tracking.max() < 0.02, "{what}: max error {} rad", m.tracking.max());
    assert!(m.contact.max_penetration <= 1e-6, "{what}: penetration {}", m.contact.max_penetration);
    assert!(m.contact.max_friction <= 0.6, "{what}: friction {}", m.contact.max_friction);
}

/// The layer's estimates `(F̂_x, â)` of the samples from `from` on.
fn estimates(samples: &[Sample], from: f64) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
    samples.iter().filter(move |s| s.t >= from).map(|s| {
        let l = s.layer.expect("the layer's signals");
        (s.t, l.estimate[0], l.scale.expect("a scale estimate"))
    })
}

/// On the exact model without a push the scale estimate stays at 1 and the
/// force at 0: the layer never re-plans, and the run is the one with the
/// estimator of a force alone to within the estimator's round-off.
#[test]
fn on_the_exact_model_the_scale_is_one_and_nothing_is_re_planned() {
    let (o, m, samples) = walk(0.0, Identify::ForceAndScale, vec![]);
    assert_walks("exact model", &o, &m);
    assert!(m.replans.is_empty(), "{:?}", m.replans);
    for (t, f, a) in estimates(&samples, 0.0) {
        assert!((a - 1.0).abs() < 1e-3, "t = {t}: â = {a}");
        assert!(f.abs() < 0.5, "t = {t}: F̂ = {f}");
    }
    assert_eq!(m.layer_scale, samples.last().and_then(|s| s.layer.and_then(|l| l.scale)));
    let (o1, m1, _) = walk(0.0, Identify::Force, vec![]);
    assert_eq!(o1, Outcome::Completed);
    assert!(m1.layer_scale.is_none());
    let d = (m.tracking.max() - m1.tracking.max()).abs();
    assert!(d < 0.1 * m1.tracking.max(), "{} vs {}", m.tracking.max(), m1.tracking.max());
}

/// With the robot twice or half as heavy and no push, the scale is found
/// within 0.1 % once the observer has settled, and no force is taken for
/// it: nothing is re-planned and the robot walks. The estimator of a force
/// alone takes the model error for a push and the same run falls.
#[test]
fn a_uniform_mass_error_is_found_as_a_scale_not_as_a_force() {
    for error in [1.0, -0.5] {
        let truth = 1.0 + error;
        let (o, m, samples) = walk(error, Identify::ForceAndScale, vec![]);
        println!("all = {error}: {o}, â = {:?}, {} re-plans", m.layer_scale, m.replans.len());
        assert_walks(&format!("all = {error}"), &o, &m);
        assert!(m.replans.is_empty(), "all = {error}: {:?}", m.replans);
        for (t, f, a) in estimates(&samples, 0.05) {
            assert!((a - truth).abs() < 1e-3 * truth, "all = {error}, t = {t}: â = {a}");
            assert!(f.abs() < 0.5, "all = {error}, t = {t}: F̂ = {f}");
        }
        let (o, m, _) = walk(error, Identify::Force, vec![]);
        assert!(matches!(o, Outcome::Fell { .. }), "all = {error} with a force alone: {o}");
        assert!(
            m.replans.iter().any(|r| r.trigger == ReplanTrigger::Force && r.force.abs() > 3.0),
            "all = {error}: the model error taken for a force: {:?}",
            m.replans
        );
    }
}

/// A push on the robot `a` times the model's: the force is estimated within
/// 1 % and the scale within 0.1 %, the plan's pendulum (the model's mass)
/// is re-planned once, for the same force per mass `F/a` within 1 %, and the
/// robot walks: twice as heavy under the paper's 20 N, half as heavy under
/// 10 N (the paper's 20 N per the model's mass).
#[test]
fn a_push_on_a_wrong_model_is_planned_for_the_same_force_per_mass() {
    for (error, force) in [(1.0, 20.0), (-0.5, 10.0)] {
        let truth = 1.0 + error;
        let (o, m, samples) = walk(error, Identify::ForceAndScale, push(force));
        let what = format!("all = {error}, {force} N");
        println!("{what}: {o}, re-plans {:?}", m.replans.iter().map(|r| (r.t, r.force)).collect::<Vec<_>>());
        assert_walks(&what, &o, &m);
        let [r] = m.replans.as_slice() else { panic!("{what}: {:?}", m.replans) };
        assert!(r.accepted && r.trigger == ReplanTrigger::Force, "{what}: {r:?}");
        assert!((r.force - force / truth).abs() < 0.01 * force / truth, "{what}: planned for {} N", r.force);
        // from 50 ms after the onset to the end: every phase, every restart
        for (t, f, a) in estimates(&samples, 0.75) {
            assert!((f - force).abs() < 0.01 * force, "{what}, t = {t}: F̂ = {f}");
            assert!((a - truth).abs() < 1e-3 * truth, "{what}, t = {t}: â = {a}");
        }
    }
}

/// The same force per mass is the same plan: 20 N on the robot twice as
/// heavy is planned for what 10 N on the model is, within 1 %.
#[test]
fn twice_the_force_on_twice_the_mass_is_planned_as_the_force_on_the_model() {
    let (_, heavy, _) = walk(1.0, Identify::ForceAndScale, push(20.0));
    let (_, exact, _) = walk(0.0, Identify::ForceAndScale, push(10.0));
    let (a, b) = (heavy.replans[0].force, exact.replans[0].force);
    assert!((a - b).abs() < 0.01 * b, "{a} N vs {b} N");
}

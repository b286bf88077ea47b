//! The control laws on a plant whose answer is known (a two-link arm):
//! computed torque on the exact model gives exactly the designed error
//! dynamics; sliding mode reaches its surface in finite time and stays in
//! the boundary layer under a bounded matched disturbance; the Lyapunov
//! condition of Eq. 51 holds along a trajectory when `F` bounds the model
//! error; the fuzzy rule behaves as documented.

use crate::common::{Arm, reference, rk4};
use biped_control::{
    ComputedTorque, ComputedTorqueParams, ControlError, Controller, Dynamics, EtaRule, FuzzyScope,
    ModelBound, PerJoint, SlidingMode, SlidingModeParams, State, Switching,
};
use biped_fuzzy::PaperEtaParams;
use nalgebra::Vector2;

fn smc(switching: Switching, eta_rule: EtaRule, bound: ModelBound, eta: f64) -> SlidingModeParams {
    SlidingModeParams { lambda: PerJoint::All(4.0), eta: PerJoint::All(eta), bound, switching, eta_rule }
}

#[test]
fn computed_torque_on_the_exact_model_gives_the_designed_error_dynamics() {
    let arm = Arm::nominal();
    // K_p = 25, K_v = 10: critically damped at 5 rad/s, e(t) = (e0 + (ė0 + 5 e0) t) e^{−5t}
    let mut ctm =
        ComputedTorque::<2>::new(&ComputedTorqueParams { kp: PerJoint::All(25.0), kv: PerJoint::All(10.0) })
            .unwrap();
    let r0 = reference(0.0);
    let (e0, ed0) = (Vector2::new(0.2, -0.15), Vector2::new(-0.3, 0.5));
    let (mut q, mut v) = (r0.q + e0, r0.qd + ed0);
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for k in 0..3000 {
        let t = k as f64 * h;
        rk4(&arm, t, &mut q, &mut v, h, |t, q, qd| {
            ctm.control(&arm, &State { q: *q, qd: *qd }, &reference(t), h)
        });
        let t1 = t + h;
        let expect = (e0 + (ed0 + e0 * 5.0) * t1) * (-5.0 * t1).exp();
        worst = worst.max((q - reference(t1).q - expect).abs().max());
    }
    assert!(worst < 1e-9, "error deviates from the designed dynamics by {worst:e}");
}

#[test]
fn sliding_mode_reaches_and_stays_in_the_boundary_layer_under_a_bounded_disturbance() {
    let arm = Arm::nominal();
    let d_max = 2.0; // matched disturbance bound [N m]
    let (eta, phi) = (3.0, 0.2);
    let mut c = SlidingMode::<2>::new(&smc(
        Switching::Saturation { phi: PerJoint::All(phi) },
        EtaRule::Constant,
        ModelBound::Constant(PerJoint::All(d_max)),
        eta,
    ))
    .unwrap();
    let r0 = reference(0.0);
    let (mut q, mut v) = (r0.q + Vector2::new(0.5, -0.4), r0.qd);
    // digital control: 1 kHz sample and hold, 4 RK4 substeps
    let (dt, sub) = (1e-3, 4);
    let mut tau = c.control(&arm, &State { q, qd: v }, &r0, dt);
    let s0 = c.diagnostics().s;
    // reaching-time bound from V̇ ≤ −η Σ|s|, V = ½ sᵀMs: t ≤ sqrt(λmax · sᵀMs) / η
    let m = arm.terms(&q, &v).mass;
    // λmax(M) ≤ tr M, largest at q2 = 0: 0.4895 + 0.047 = 0.5365
    let lmax = 0.5365;
    assert!(m.trace() <= lmax);
    let t_reach = (lmax * (s0.transpose() * m * s0)[0]).sqrt() / eta;
    let mut reached = None;
    let mut worst_after: f64 = 0.0;
    for k in 0..6000 {
        let t = k as f64 * dt;
        for j in 0..sub {
            let ts = t + j as f64 * dt / sub as f64;
            let hold = tau;
            rk4(&arm, ts, &mut q, &mut v, dt / sub as f64, |ts, _, _| {
                hold + Vector2::new(d_max * (7.0 * ts).sin(), -d_max * (5.0 * ts).cos())
            });
        }
        tau = c.control(&arm, &State { q, qd: v }, &reference(t + dt), dt);
        let s = c.diagnostics().s.abs().max();
        if reached.is_none() && s <= phi {
            reached = Some(t + dt);
        }
        if reached.is_some() {
            worst_after = worst_after.max(s);
        }
    }
    let tr = reached.expect("the boundary layer is reached");
    assert!(tr <= t_reach, "reached at {tr} s, bound {t_reach} s");
    assert!(worst_after <= phi * 1.02, "left the layer: |s| = {worst_after} > φ = {phi}");
    // inside the layer the tracking error is small: |e| ≲ φ / (Λ²·t) … bounded by φ/Λ
    let e = (q - reference(6.0).q).abs().max();
    assert!(e < phi / 4.0, "tracking error {e}");
}

#[test]
fn lyapunov_condition_of_eq_51_holds_when_f_bounds_the_model_error() {
    let nominal = Arm::nominal();
    let plant = Arm::scaled(1.5); // 50 % heavier than the model
    let eta = 1.5;
    for rule in [EtaRule::Constant, fuzzy_rule(FuzzyScope::Eta)] {
        let mut c = SlidingMode::<2>::new(&smc(
            Switching::Saturation { phi: PerJoint::All(0.05) },
            rule.clone(),
            ModelBound::Relative(0.5),
            eta,
        ))
        .unwrap();
        let r0 = reference(0.0);
        let (mut q, mut v) = (r0.q + Vector2::new(0.6, -0.5), r0.qd + Vector2::new(1.0, 0.0));
        let h = 2e-4;
        let vfun = |q: &Vector2<f64>, s: &Vector2<f64>| {
            0.5 * (s.transpose() * plant.terms(q, &Vector2::zeros()).mass * s)[0]
        };
        let mut prev: Option<(f64, f64)> = None; // (V, −ηᵀ|s| bound) at the previous sample
        let mut checked = 0;
        for k in 0..4000 {
            let t = k as f64 * h;
            // continuous control (evaluated at every stage, the integral only once per step)
            let integral = *c.integral();
            let mut stage = c.clone();
            rk4(&plant, t, &mut q, &mut v, h, |ts, qs, vs| {
                stage.set_integral(integral);
                stage.control(&nominal, &State { q: *qs, qd: *vs }, &reference(ts), 0.0)
            });
            c.control(&nominal, &State { q, qd: v }, &reference(t + h), h);
            let d = c.diagnostics();
            // V̇ = Σ s_i (err_i − K_i sat(s_i/φ)), |err_i| ≤ F_i = K_i − η_i: outside the layer a
            // joint contributes ≤ −η_i|s_i|, inside at most |s_i| F_i.
            let outside = d.s.iter().any(|x| x.abs() > 0.05);
            let val = vfun(&q, &d.s);
            let bound: f64 = (0..2)
                .map(|i| {
                    let si = d.s[i].abs();
                    if si > 0.05 { -d.eta[i] * si } else { si * (d.gain[i] - d.eta[i]) }
                })
                .sum();
            if let (Some((v0, b0)), true) = (prev, outside) {
                let vdot = (val - v0) / h;
                assert!(vdot <= 0.5 * (b0 + bound) + 1e-3, "t = {t}: V̇ = {vdot} > bound {bound}");
                checked += 1;
            }
            prev = if outside { Some((val, bound)) } else { None };
        }
        assert!(checked > 100, "the trajectory spent time outside the layer ({checked} samples)");
    }
}

fn fuzzy_rule(scope: FuzzyScope) -> EtaRule {
    EtaRule::Fuzzy { phi: PerJoint::All(0.5), sets: PaperEtaParams::default(), normalize: true, scope }
}

#[test]
fn fuzzy_switching_gain_is_regulated_as_documented() {
    let arm = Arm::nominal();
    let f = 2.0;
    for scope in [FuzzyScope::Eta, FuzzyScope::Gain] {
        let mut c = SlidingMode::<2>::new(&smc(
            Switching::Sign,
            fuzzy_rule(scope),
            ModelBound::Constant(PerJoint::All(f)),
            3.0,
        ))
        .unwrap();
        // η̂ normalised: 1 outside the layer, 0.0714 (= 0.0667/0.9333) at s = 0
        assert!((c.fuzzy_eta(2.0).unwrap() - 1.0).abs() < 1e-12);
        assert!((c.fuzzy_eta(0.0).unwrap() - (0.2 / 3.0) / (1.0 - 0.2 / 3.0)).abs() < 1e-9);
        let mut last = -1.0;
        for i in 0..=200 {
            let e = c.fuzzy_eta(i as f64 * 0.01).unwrap();
            assert!(e >= last - 1e-12, "η̂ not non-decreasing in |s|");
            last = e;
        }
        // at the reference (s = 0 exactly) the gain is the residual one
        let r = reference(0.3);
        c.control(&arm, &State { q: r.q, qd: r.qd }, &r, 0.0);
        let d = c.diagnostics();
        assert_eq!(d.s, Vector2::zeros());
        let h0 = c.fuzzy_eta(0.0).unwrap();
        let expect = match scope {
            FuzzyScope::Eta => f + 3.0 * h0,
            FuzzyScope::Gain => (f + 3.0) * h0,
        };
        assert!((d.gain[0] - expect).abs() < 1e-12, "{scope:?}: K(0) = {} vs {expect}", d.gain[0]);
    }
}

#[test]
fn invalid_gains_are_rejected_and_reset_forgets() {
    let bad = |p: SlidingModeParams| SlidingMode::<2>::new(&p).unwrap_err();
    let base = smc(Switching::Sign, EtaRule::Constant, ModelBound::Relative(0.5), 1.0);
    assert!(matches!(
        bad(SlidingModeParams { lambda: PerJoint::All(-1.0), ..base.clone() }),
        ControlError::InvalidGain { .. }
    ));
    assert!(matches!(
        bad(SlidingModeParams { lambda: PerJoint::Each(vec![1.0, 2.0, 3.0]), ..base.clone() }),
        ControlError::WrongLength { len: 3, expected: 2, .. }
    ));
    assert!(matches!(
        bad(SlidingModeParams {
            switching: Switching::Saturation { phi: PerJoint::All(0.0) },
            ..base.clone()
        }),
        ControlError::InvalidGain { .. }
    ));
    assert!(matches!(
        bad(SlidingModeParams { bound: ModelBound::Relative(f64::NAN), ..base.clone() }),
        ControlError::InvalidGain { .. }
    ));
    let msg = bad(SlidingModeParams { eta: PerJoint::All(-2.0), ..base.clone() }).to_string();
    assert!(msg.contains("eta[0]") && msg.contains("-2"), "{msg}");
    assert!(
        ComputedTorque::<2>::new(&ComputedTorqueParams { kp: PerJoint::All(1.0), kv: PerJoint::All(0.0) })
            .is_err()
    );

    let arm = Arm::nominal();
    let mut c = SlidingMode::<2>::new(&base).unwrap();
    let r = reference(0.0);
    c.control(&arm, &State { q: r.q + Vector2::repeat(0.1), qd: r.qd }, &r, 0.01);
    assert!(c.integral().norm() > 0.0);
    let kept = *c.integral();
    c.on_switch(biped_control::IntegralPolicy::Carry);
    assert_eq!(*c.integral(), kept);
    c.on_switch(biped_control::IntegralPolicy::Reset);
    assert_eq!(*c.integral(), Vector2::zeros());
    c.set_integral(kept);
    c.reset();
    assert_eq!(*c.integral(), Vector2::zeros());
}

/// A user's regulator: `η̂ = min(|x|, 1)`, which vanishes on the surface.
#[derive(Debug)]
struct Ramp;

impl biped_fuzzy::Regulator for Ramp {
    fn eval(&self, x: f64) -> f64 {
        x.abs().min(1.0)
    }
}

#[test]
fn any_regulator_drives_the_fuzzy_rule() {
    use std::sync::Arc;
    let arm = Arm::nominal();
    let p = smc(Switching::Sign, fuzzy_rule(FuzzyScope::Eta), ModelBound::Constant(PerJoint::All(0.5)), 3.0);
    // the paper's system as a general Mamdani engine gives the closed form's torques
    let sets = PaperEtaParams { phi: 1.0, ..PaperEtaParams::default() };
    let engine = biped_fuzzy::paper_eta_regulator(sets).unwrap();
    let mut paper = SlidingMode::<2>::new(&p).unwrap();
    let mut general = SlidingMode::<2>::with_regulator(&p, Arc::new(engine)).unwrap();
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let r = reference(t);
        let x = State {
            q: r.q + Vector2::new(0.02 * (3.0 * t).sin(), -0.01),
            qd: r.qd + Vector2::new(0.05, 0.3 * t.cos()),
        };
        let (a, b) = (paper.control(&arm, &x, &r, 0.01), general.control(&arm, &x, &r, 0.01));
        assert!((a - b).abs().max() < 1e-9, "t = {t}: {a} vs {b}");
    }
    // a user's regulator: η̂(0) = 0, normalised by its saturated value 1
    let mut ramp = SlidingMode::<2>::with_regulator(&p, Arc::new(Ramp)).unwrap();
    assert_eq!(ramp.fuzzy_eta(0.0), Some(0.0));
    assert_eq!(ramp.fuzzy_eta(0.25), Some(0.25));
    let r = reference(0.3);
    ramp.control(&arm, &State { q: r.q, qd: r.qd }, &r, 0.0);
    assert_eq!(ramp.diagnostics().gain, Vector2::repeat(0.5), "only F is left on the surface");
    // a regulator needs the fuzzy rule
    let constant = smc(Switching::Sign, EtaRule::Constant, ModelBound::Constant(PerJoint::All(0.5)), 3.0);
    match SlidingMode::<2>::with_regulator(&constant, Arc::new(Ramp)) {
        Err(ControlError::InvalidGain { field, .. }) => assert_eq!(field, "eta_rule"),
        other => panic!("{other:?}"),
    }
}

/// Computed torque on the arm under a constant external torque `d`, with
/// or without observer feedforward: the largest error over the last second
/// of 3 s, sample-and-hold at 1 kHz.
fn ctm_under_a_constant_disturbance(bandwidth: Option<f64>) -> f64 {
    use biped_control::Compensated;
    let arm = Arm::nominal();
    let d = Vector2::new(1.5, -0.8);
    let ctm =
        ComputedTorque::<2>::new(&ComputedTorqueParams { kp: PerJoint::All(25.0), kv: PerJoint::All(10.0) })
            .unwrap();
    let mut c: Box<dyn Controller<2>> = match bandwidth {
        None => Box::new(ctm),
        Some(k) => Box::new(Compensated::new(ctm, k).unwrap()),
    };
    let r0 = reference(0.0);
    let (mut q, mut v) = (r0.q, r0.qd);
    let (dt, mut worst) = (1e-3, 0.0f64);
    for k in 0..3000 {
        let t = k as f64 * dt;
        let r = reference(t);
        let terms = biped_control::Dynamics::terms(&arm, &q, &v);
        let u = c.step(&terms, &State { q, qd: v }, &r, dt);
        if t >= 2.0 {
            worst = worst.max((q - r.q).abs().max());
        }
        rk4(&arm, t, &mut q, &mut v, dt, |_, _, _| u + d);
    }
    worst
}

#[test]
fn observer_feedforward_cancels_a_constant_external_torque() {
    let plain = ctm_under_a_constant_disturbance(None);
    let compensated = ctm_under_a_constant_disturbance(Some(50.0));
    // without it the error settles where K_p e balances d / M; with it the
    // estimate converges (time constant 20 ms) and the error vanishes
    assert!(plain > 0.01, "{plain}");
    assert!(compensated < 1e-3 * plain, "{compensated} against {plain}");
    // a bandwidth that is not positive is refused
    let ctm =
        ComputedTorque::<2>::new(&ComputedTorqueParams { kp: PerJoint::All(1.0), kv: PerJoint::All(1.0) })
            .unwrap();
    assert!(biped_control::Compensated::new(ctm, 0.0).is_err());
}

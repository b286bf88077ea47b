//! Adaptation of one model scale on a plant whose answer is known: the
//! two-link arm with every mass and inertia `a` times the model's, so that
//! its dynamics are exactly `a·(M0, C0, G0)`. The Slotine–Li estimate
//! converges to `a` and the error to zero on a persistently exciting
//! reference; `V = ½ sᵀ M s + (a − â)²/(2γ)` does not increase (up to the
//! sampling); the projection keeps `â` in its bounds; the estimate is one
//! handle shared by controllers of different sizes.

use crate::common::{Arm, reference, rk4};
use biped_control::{
    Adaptive, ComputedTorque, ComputedTorqueParams, ControlError, Controller, ControllerParams, Dynamics,
    PerJoint, ScaleAdaptation, SharedScale, SlotineLi, SlotineLiParams, State,
};
use biped_core::Validate;
use nalgebra::{SVector, Vector2};

fn params(gain: f64, eta: f64, min: f64, max: f64) -> SlotineLiParams {
    SlotineLiParams {
        lambda: PerJoint::All(5.0),
        damping: 5.0,
        eta: PerJoint::All(eta),
        phi: PerJoint::All(0.1),
        adaptation: ScaleAdaptation { gain, initial: 1.0, min, max },
    }
}

/// A run of the Slotine–Li controller on the arm scaled by `a` (the model
/// is the nominal arm), sample and hold at `dt` with 4 RK4 substeps, from an
/// initial error; `each(t, q, q̇, â)` sees every sample.
fn simulate(
    a: f64,
    p: &SlotineLiParams,
    dt: f64,
    seconds: f64,
    mut each: impl FnMut(f64, &Vector2<f64>, &Vector2<f64>, f64),
) -> (Vector2<f64>, f64) {
    let (model, plant) = (Arm::nominal(), Arm::scaled(a));
    let mut c = SlotineLi::<2>::adaptive(p).unwrap();
    let r0 = reference(0.0);
    let (mut q, mut v) = (r0.q + Vector2::new(0.2, -0.15), r0.qd);
    let mut worst_late = Vector2::zeros();
    let n = (seconds / dt).round() as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let tau = c.control(&model, &State { q, qd: v }, &reference(t), dt);
        each(t, &q, &v, c.scale().get());
        for j in 0..4 {
            rk4(&plant, t + j as f64 * dt / 4.0, &mut q, &mut v, dt / 4.0, |_, _, _| tau);
        }
        if t + dt > seconds - 2.0 {
            worst_late = worst_late.sup(&(q - reference(t + dt).q).abs());
        }
    }
    (worst_late, c.scale().get())
}

#[test]
fn the_estimate_converges_to_the_true_scale_and_the_error_to_zero() {
    // The error left after 30 s is the sampling's (sample and hold): it
    // shrinks with the period, tenfold from 1 ms to 0.1 ms.
    for a in [2.0, 0.5] {
        let mut late = Vec::new();
        for dt in [1e-3, 1e-4] {
            let (e, a_hat) = simulate(a, &params(2.0, 0.0, 0.1, 10.0), dt, 30.0, |_, _, _, _| {});
            println!("a = {a}, dt = {dt}: â = {a_hat:.6}, error over the last 2 s {e:?}");
            assert!((a_hat - a).abs() < 1e-3 * a, "a = {a}, dt = {dt}: â = {a_hat}");
            late.push(e.max());
        }
        assert!(late[0] < 2e-3 && late[1] < 2e-4, "a = {a}: {late:?}");
        assert!(late[0] / late[1] > 8.0, "a = {a}: the error does not shrink with the period: {late:?}");
    }
    // without adaptation (γ = 0) the same law keeps an error: the test can fail
    let (late, a_hat) = simulate(2.0, &params(0.0, 0.0, 0.1, 10.0), 1e-4, 30.0, |_, _, _, _| {});
    assert_eq!(a_hat, 1.0);
    assert!(late.max() > 1e-2, "{late:?}");
}

#[test]
fn the_lyapunov_function_does_not_increase() {
    // V = ½ sᵀ M s + (a − â)²/(2γ), with the plant's M = a M0; without
    // switching V̇ = −â k_D sᵀ M0 s ≤ 0 in continuous time. Sampled at 10 kHz:
    // every increase must be a sampling effect, far below the decrease.
    let (a, p) = (2.0, params(2.0, 0.0, 0.1, 10.0));
    let gamma = p.adaptation.gain;
    let plant = Arm::scaled(a);
    let mut v = Vec::new();
    simulate(a, &p, 1e-4, 5.0, |t, q, qd, a_hat| {
        let r = reference(t);
        let s = (qd - r.qd) + (q - r.q) * 5.0;
        let m = plant.terms(q, qd).mass;
        v.push(0.5 * (s.transpose() * m * s)[0] + (a - a_hat).powi(2) / (2.0 * gamma));
    });
    let rise: f64 = v.windows(2).map(|w| (w[1] - w[0]).max(0.0)).sum();
    let worst = v.windows(2).map(|w| w[1] - w[0]).fold(f64::MIN, f64::max);
    println!(
        "V: {:.4e} → {:.4e}, summed increase {rise:.3e}, largest step {worst:.3e}",
        v[0],
        v[v.len() - 1]
    );
    assert!(v[v.len() - 1] < 0.05 * v[0], "V {} → {}", v[0], v[v.len() - 1]);
    assert!(rise < 1e-3 * (v[0] - v[v.len() - 1]), "V rose by {rise:e} in total");
}

#[test]
fn the_projection_keeps_the_estimate_in_its_bounds() {
    // the true scale (2) lies above a_max: â saturates at a_max and never leaves [min, max]
    let p = params(50.0, 0.0, 0.8, 1.2);
    let mut seen = Vec::new();
    let (_, a_hat) = simulate(2.0, &p, 1e-3, 5.0, |_, _, _, a| seen.push(a));
    assert!(seen.iter().all(|a| (0.8..=1.2).contains(a)));
    assert_eq!(a_hat, 1.2);
    assert!(seen.iter().any(|a| *a < 1.0), "a transient toward min too (large γ): {:?}", &seen[..20]);
    // a single step with an enormous Yᵀs lands exactly on a bound: Yᵀs < 0
    // (â grows) for a velocity error alone, where Yᵀs ≈ −Λ ėᵀ M ė; Yᵀs > 0
    // (â shrinks) for a position error along gravity at rest
    let mut c = SlotineLi::<2>::adaptive(&params(1e4, 0.0, 0.5, 3.0)).unwrap();
    let arm = Arm::nominal();
    let r = reference(0.0);
    c.control(&arm, &State { q: r.q, qd: r.qd + Vector2::repeat(50.0) }, &r, 1.0);
    assert_eq!(c.scale().get(), 3.0);
    let rest = biped_control::Setpoint { qd: Vector2::zeros(), qdd: Vector2::zeros(), ..r };
    let e = arm.terms(&r.q, &Vector2::zeros()).gravity.map(|g| 0.01 * g.signum());
    let (q, qd) = (r.q + e, Vector2::zeros());
    let y = arm.terms(&q, &qd).gravity + arm.terms(&q, &qd).coriolis * (-e * 5.0);
    assert!(y.dot(&(e * 5.0)) > 0.0);
    c.control(&arm, &State { q, qd }, &rest, 1.0);
    assert_eq!(c.scale().get(), 0.5);
}

#[test]
fn one_estimate_is_shared_by_controllers_of_different_sizes_and_survives_a_reset() {
    let law = ScaleAdaptation { gain: 1.0, initial: 1.0, min: 0.1, max: 10.0 };
    let scale = SharedScale::new(law.initial);
    let ctm = ComputedTorqueParams { kp: PerJoint::All(25.0), kv: PerJoint::All(10.0) };
    let mut two =
        Adaptive::new(ComputedTorque::<2>::new(&ctm).unwrap(), &law, &PerJoint::All(5.0), scale.clone())
            .unwrap();
    let mut one =
        Adaptive::new(ComputedTorque::<1>::new(&ctm).unwrap(), &law, &PerJoint::All(5.0), scale.clone())
            .unwrap();
    assert!(two.scale().shares(one.scale()));
    let arm = Arm::nominal();
    let r = reference(0.3);
    // the arm falling behind under gravity: Yᵀs < 0, â grows
    two.control(&arm, &State { q: r.q, qd: r.qd - Vector2::repeat(0.5) }, &r, 1e-2);
    let a1 = scale.get();
    assert!(a1 > 1.0, "{a1}");
    assert_eq!(one.scale().get(), a1);
    // the one-coordinate controller uses and moves the same estimate
    let terms = biped_core::DynamicsTerms::<1> {
        mass: nalgebra::SMatrix::identity(),
        coriolis: nalgebra::SMatrix::zeros(),
        gravity: SVector::repeat(2.0),
    };
    let x = State { q: SVector::zeros(), qd: SVector::zeros() };
    let r1 = biped_control::Setpoint { q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros() };
    let tau = one.step(&terms, &x, &r1, 0.0); // dt = 0: no update, â·G
    assert!((tau[0] - 2.0 * a1).abs() < 1e-12, "{tau}");
    // a controller reset (the simulator's, at a phase switch) keeps â; the handle's reset restores it
    two.reset();
    one.on_phase_start();
    assert_eq!(scale.get(), a1);
    scale.reset();
    assert_eq!(two.scale().get(), 1.0);
}

#[test]
fn bad_adaptation_parameters_are_refused_by_name() {
    let check = |p: SlotineLiParams, field: &str| {
        let e = ControllerParams::SlotineLi(p.clone()).validate().unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(e.allowed.contains('[') || e.allowed.contains("min"), "{e}");
        match SlotineLi::<2>::adaptive(&p) {
            Err(ControlError::InvalidGain { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    };
    let ok = params(1.0, 0.5, 0.1, 10.0);
    assert!(ControllerParams::SlotineLi(ok.clone()).validate().is_ok());
    let with = |f: &dyn Fn(&mut SlotineLiParams)| {
        let mut p = ok.clone();
        f(&mut p);
        p
    };
    check(with(&|p| p.adaptation.gain = -1.0), "adaptation.gain");
    check(with(&|p| p.adaptation.min = 0.0), "adaptation.min");
    check(with(&|p| p.adaptation.max = 0.05), "adaptation.max");
    check(with(&|p| p.adaptation.initial = 20.0), "adaptation.initial");
    check(with(&|p| p.adaptation.gain = f64::NAN), "adaptation.gain");
    check(with(&|p| p.damping = 0.0), "damping");
    check(with(&|p| p.phi = PerJoint::All(0.0)), "phi[0]");
    // a handle whose value is outside the law's bounds
    let law = ScaleAdaptation { gain: 1.0, initial: 1.0, min: 0.1, max: 10.0 };
    let ctm = ComputedTorqueParams { kp: PerJoint::All(25.0), kv: PerJoint::All(10.0) };
    let e = Adaptive::new(
        ComputedTorque::<2>::new(&ctm).unwrap(),
        &law,
        &PerJoint::All(5.0),
        SharedScale::new(50.0),
    )
    .unwrap_err();
    assert!(matches!(e, ControlError::InvalidGain { ref field, .. } if field == "initial"), "{e}");
}

//! The support guard (`settings.guard`) and the contact-timed plan clock
//! (`events.retime`): the guarded torque's predicted contact forces meet
//! every condition, the correction is the metric's projection (checked
//! against a second, closed-form formulation), a guarded run without a
//! push is the run without the guard, and pushes whose onset tipped the
//! robot at once are walked.

use crate::common;

use biped_core::{Phase, Side};
use biped_gait::Joints;
use biped_model::{Landmark, PointForce};
use biped_sim::{Disturbance, GuardMetric, Outcome, Replanning, SimSettings, SupportGuard};
use nalgebra::{SMatrix, Vector6};

/// A deterministic stream in `[-1, 1)` (SplitMix64).
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

fn push(force: f64, start: f64) -> Vec<Disturbance> {
    vec![Disturbance { at: Landmark::Hip, force: [force, 0.0], start, end: None }]
}

/// The single-support conditions of `g` at `u` on the model, as the guard
/// states them (≤ 0 each): CoP bounds, friction, normal force.
fn ssp_conditions(
    st: &biped_model::ChainState<'_, 6>,
    g: &SupportGuard,
    u: &Vector6<f64>,
    ext: &[PointForce],
    (lo, hi): (f64, f64),
) -> [f64; 5] {
    let qdd = st.forward_dynamics(u, ext);
    let r = st.ground_reaction(&qdd, ext, 0.0);
    let (fx, fz) = (r.force.x, r.force.y);
    let weight = st.chain().total_mass() * st.chain().gravity_constant();
    [
        r.cop - (hi - g.margin),
        (lo + g.margin) - r.cop,
        fx.abs() - g.friction * fz,
        -fz,
        g.min_normal * weight - fz,
    ]
}

/// On planned single-support states with random rates and random torques
/// (and a random hip force the guard is told of), the guarded torque meets
/// every condition on the model; a torque that met them passes unchanged.
#[test]
fn the_guarded_torque_keeps_the_predicted_contact_inside_its_bounds() {
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let mut rng = Stream(7);
    let (mut acted, mut passed) = (0, 0);
    for metric in [GuardMetric::Gauss, GuardMetric::Torque, GuardMetric::Ankle, GuardMetric::Task] {
        let g = SupportGuard { metric, ..SupportGuard::default() };
        for k in 0..60 {
            let t = 0.75 + 2.7 * k as f64 / 60.0;
            let r = plan.reference(t).unwrap();
            let Joints::Ssp { q, qd, .. } = r.joints else { panic!("{t} s is in the single support") };
            let qd = qd + Vector6::from_fn(|_, _| 0.3 * rng.next());
            let m = robot.ssp(Side::Left);
            let st = m.at(&q, &qd);
            let mass = m.mass_matrix(&q);
            let sole = m.support_polygon(0.0);
            let ext =
                [PointForce { at: Landmark::Hip, force: nalgebra::Vector2::new(20.0 * rng.next(), 0.0) }];
            // around the torque that holds the planned motion, plus a kick
            let qdd = m.inverse_dynamics(&q, &qd, &Vector6::zeros());
            let tau = qdd + Vector6::from_fn(|_, _| 15.0 * rng.next());
            let out = g.ssp(&st, &mass, &tau, &ext, 0.0, sole, None);
            let before = ssp_conditions(&st, &g, &tau, &ext, (sole.lo, sole.hi));
            let after = ssp_conditions(&st, &g, &out.u, &ext, (sole.lo, sole.hi));
            let worst = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            if before.iter().all(|c| *c <= 0.0) {
                assert_eq!(out.u, tau, "{metric:?} {t}: a torque inside the bounds is changed");
                assert_eq!(out.change, 0.0);
                passed += 1;
            } else {
                assert!(worst <= 1e-9, "{metric:?} at {t} s: a condition is {worst} after the guard");
                assert!((out.change - (out.u - tau).norm()).abs() < 1e-12);
                acted += 1;
            }
        }
    }
    // the sample has both kinds
    assert!(acted > 20 && passed > 20, "acted {acted}, passed {passed}");
}

/// An independent formulation: where one condition alone is violated and
/// stays the only active one, the guard's torque is the closed-form
/// projection onto its half-space in the metric, `u − W⁻¹g (gᵀu − b)/(gᵀW⁻¹g)`,
/// with the condition's gradient `g` taken from the model by central
/// differences (W⁻¹ = M for `gauss`, I for `torque`, `M A⁻¹ M` for `task`
/// with `A = JᵀWJ` from the task positions' central differences: the CoM,
/// the swing ankle, the swing foot's and the trunk's angles).
#[test]
fn a_single_active_condition_gives_the_metrics_projection() {
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let m = robot.ssp(Side::Left);
    let sole = m.support_polygon(0.0);
    let mut checked = 0;
    for metric in [GuardMetric::Gauss, GuardMetric::Torque, GuardMetric::Task] {
        let g = SupportGuard { metric, ..SupportGuard::default() };
        for (k, t) in [1.0, 1.6, 2.2, 2.9].into_iter().enumerate() {
            let r = plan.reference(t).unwrap();
            let Joints::Ssp { q, qd, qdd } = r.joints else { panic!() };
            let st = m.at(&q, &qd);
            let mass = m.mass_matrix(&q);
            // the planned torque with the ankle pushed so that the CoP is past the toe
            let mut tau = m.inverse_dynamics(&q, &qd, &qdd);
            tau[0] += 40.0 + 2.0 * k as f64;
            let c = |u: &Vector6<f64>| ssp_conditions(&st, &g, u, &[], (sole.lo, sole.hi));
            let y0 = c(&tau);
            assert!(y0[0] > 0.0 && y0[1..].iter().all(|v| *v < 0.0), "{t}: {y0:?}");
            // the CoP condition as the guard states it (affine): M_a − (hi − m) F_z
            let affine = |u: &Vector6<f64>| {
                let a = st.forward_dynamics(u, &[]);
                let rr = st.ground_reaction(&a, &[], 0.0);
                rr.ankle_moment - (sole.hi - g.margin) * rr.force.y
            };
            let grad = Vector6::from_fn(|j, _| {
                let (mut p, mut n) = (tau, tau);
                p[j] += 0.5;
                n[j] -= 0.5;
                affine(&p) - affine(&n)
            });
            let w_inv = match metric {
                GuardMetric::Gauss => mass,
                GuardMetric::Task => mass * task_metric(m, &q).try_inverse().unwrap() * mass,
                _ => SMatrix::<f64, 6, 6>::identity(),
            };
            let step = w_inv * grad * (affine(&tau) / (grad.transpose() * w_inv * grad)[0]);
            let expected = tau - step;
            let out = g.ssp(&st, &mass, &tau, &[], 0.0, sole, None);
            let after = c(&out.u);
            assert!(after[1..].iter().all(|v| *v < 0.0), "{t}: another condition became active");
            let d = (out.u - expected).norm();
            assert!(d < 1e-8 * (1.0 + expected.norm()), "{metric:?} {t} s: {} against {}", out.u, expected);
            // the corrected CoP is on the margin
            assert!(after[0].abs() < 1e-9, "{t}: {after:?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 12);
}

/// The single support's task positions: the CoM (`x`, `z`), the swing
/// ankle (`x`, `z`), the swing foot's and the trunk's angles.
fn tasks(m: &biped_model::SspModel, q: &Vector6<f64>) -> Vector6<f64> {
    use biped_model::Body;
    let (c, a) = (m.com(q, 0.0), m.landmark(Landmark::SwingAnkle, q, 0.0));
    Vector6::new(c.x, c.y, a.x, a.y, m.body_angle(Body::SwingFoot, q), m.body_angle(Body::Trunk, q))
}

/// The Jacobian of [`tasks`], by central differences.
fn task_jacobian(m: &biped_model::SspModel, q: &Vector6<f64>) -> SMatrix<f64, 6, 6> {
    let h = 1e-6;
    SMatrix::<f64, 6, 6>::from_fn(|r, c| {
        let (mut p, mut n) = (*q, *q);
        p[c] += h;
        n[c] -= h;
        (tasks(m, &p)[r] - tasks(m, &n)[r]) / (2.0 * h)
    })
}

/// `A = JᵀWJ` of the `task` metric with `J` = [`task_jacobian`] and
/// `W` = diag(1, R, …, R), `R` = [`biped_sim::TASK_RATIO`].
fn task_metric(m: &biped_model::SspModel, q: &Vector6<f64>) -> SMatrix<f64, 6, 6> {
    let j = task_jacobian(m, q);
    let w = SMatrix::<f64, 6, 6>::from_diagonal(&Vector6::from_fn(|i, _| {
        if i == 0 { 1.0 } else { biped_sim::TASK_RATIO }
    }));
    j.transpose() * w * j
}

/// What the `task` metric is for: where the CoP must be moved in the
/// single support, its correction changes the swing ankle's and the
/// trunk's accelerations (`J Δq̈`, `Δq̈ = M⁻¹Δτ`) less than the `gauss`
/// one (on the plan at four instants, by a factor of about 2000: under
/// 1 %), and the CoM's horizontal acceleration carries the change (over
/// 100 times the others').
#[test]
fn the_task_metric_moves_the_com_and_keeps_the_swing_foot_and_the_trunk() {
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let m = robot.ssp(Side::Left);
    let sole = m.support_polygon(0.0);
    for t in [1.0, 1.6, 2.2, 2.9] {
        let r = plan.reference(t).unwrap();
        let Joints::Ssp { q, qd, qdd } = r.joints else { panic!() };
        let (st, mass) = (m.at(&q, &qd), m.mass_matrix(&q));
        let mut tau = m.inverse_dynamics(&q, &qd, &qdd);
        tau[0] += 40.0;
        let jac = task_jacobian(m, &q);
        let task_change = |metric| {
            let g = SupportGuard { metric, ..SupportGuard::default() };
            let out = g.ssp(&st, &mass, &tau, &[], 0.0, sole, None);
            assert!(out.change > 0.0, "{t}: the CoP is moved");
            jac * mass.try_inverse().unwrap() * (out.u - tau)
        };
        let (gauss, task) = (task_change(GuardMetric::Gauss), task_change(GuardMetric::Task));
        let rest = |d: &Vector6<f64>| d.rows(2, 4).norm();
        assert!(rest(&task) < 0.01 * rest(&gauss), "{t} s: feet and trunk {} against gauss {}", task, gauss);
        assert!(task[0].abs() > 100.0 * rest(&task), "{t} s: the CoM's x does not carry the change: {task}");
    }
}

/// With the motors' limits the guarded torque meets the contact's
/// conditions *and* keeps every motor ([`biped_model::motor_torques`])
/// within its limit, in every metric; a torque that met both passes bit
/// for bit; `motors: false` is the guard without limits. A second,
/// closed-form check: with the `torque` metric, a knee or an ankle alone
/// over its limit whose clipped torque meets the contact's conditions is
/// clipped (the Euclidean projection onto `|u_j| ≤ L`).
#[test]
fn the_guard_keeps_the_motors_within_their_limits() {
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let limits = biped_model::MotorLimits::uniform(40.0).per_motor();
    let motors = |u: &Vector6<f64>| biped_model::motor_torques(&(*u).into());
    let mut rng = Stream(9);
    let (mut acted, mut passed, mut motor_only) = (0, 0, 0);
    let m = robot.ssp(Side::Left);
    let sole = m.support_polygon(0.0);
    for metric in [GuardMetric::Gauss, GuardMetric::Torque, GuardMetric::Ankle, GuardMetric::Task] {
        let g = SupportGuard { metric, ..SupportGuard::default() };
        for k in 0..60 {
            let t = 0.75 + 2.7 * k as f64 / 60.0;
            let r = plan.reference(t).unwrap();
            let Joints::Ssp { q, qd, qdd } = r.joints else { panic!("{t} s is in the single support") };
            let st = m.at(&q, &qd);
            let mass = m.mass_matrix(&q);
            let tau = m.inverse_dynamics(&q, &qd, &qdd) + Vector6::from_fn(|_, _| 45.0 * rng.next());
            let out = g.ssp(&st, &mass, &tau, &[], 0.0, sole, Some(&limits));
            let before = ssp_conditions(&st, &g, &tau, &[], (sole.lo, sole.hi));
            let after = ssp_conditions(&st, &g, &out.u, &[], (sole.lo, sole.hi));
            let over = |u: &Vector6<f64>| {
                motors(u).iter().zip(&limits).map(|(m, l)| m.abs() - l).fold(f64::MIN, f64::max)
            };
            if before.iter().all(|c| *c <= 0.0) && over(&tau) <= 0.0 {
                assert_eq!(out.u, tau, "{metric:?} {t}: a torque inside every bound is changed");
                passed += 1;
                continue;
            }
            acted += 1;
            if before.iter().all(|c| *c <= 0.0) {
                motor_only += 1;
            }
            let worst = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            assert!(
                worst <= biped_sim::GUARD_TOLERANCE * (1.0 + 1e3),
                "{metric:?} at {t} s: a condition is {worst} after the guard"
            );
            // met as the guard meets its conditions: to GUARD_TOLERANCE × (1 + the
            // largest condition at the command, here < 1e3 N or N m)
            let tol = biped_sim::GUARD_TOLERANCE * (1.0 + 1e3);
            assert!(over(&out.u) <= tol, "{metric:?} at {t} s: a motor is {} over its limit", over(&out.u));
            // without the limits' rows: the guard of the conditions alone
            let free =
                SupportGuard { motors: false, ..g }.ssp(&st, &mass, &tau, &[], 0.0, sole, Some(&limits));
            assert_eq!(free, g.ssp(&st, &mass, &tau, &[], 0.0, sole, None));
        }
    }
    assert!(
        acted > 40 && passed > 5 && motor_only > 5,
        "acted {acted}, passed {passed}, motors only {motor_only}"
    );
    // the closed form: the torque metric clips a knee or an ankle alone
    let g = SupportGuard { metric: GuardMetric::Torque, ..SupportGuard::default() };
    let mut clipped = 0;
    for (k, t) in [1.0, 1.6, 2.2, 2.9].into_iter().enumerate() {
        let r = plan.reference(t).unwrap();
        let Joints::Ssp { q, qd, qdd } = r.joints else { panic!() };
        let st = m.at(&q, &qd);
        let mass = m.mass_matrix(&q);
        for j in [1, 3, 4] {
            let mut tau = m.inverse_dynamics(&q, &qd, &qdd);
            tau[j] += if k % 2 == 0 { 70.0 } else { -70.0 };
            let mut expected = tau;
            expected[j] = tau[j].clamp(-limits[1], limits[1]);
            if ssp_conditions(&st, &g, &expected, &[], (sole.lo, sole.hi)).iter().any(|c| *c > 0.0) {
                continue;
            }
            let out = g.ssp(&st, &mass, &tau, &[], 0.0, sole, Some(&limits));
            assert!((out.u - expected).norm() < 1e-9, "{t} s, torque {j}: {} against {}", out.u, expected);
            clipped += 1;
        }
    }
    assert!(clipped >= 6, "{clipped} closed-form cases");
}

/// On the plan's double-support states with random rates and torques, the
/// guarded torque keeps both contacts pressed, the pair's CoP `margin`
/// inside (at most 40 % of the support) and the friction of each in bounds.
#[test]
fn the_double_support_guard_keeps_both_contacts() {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let g = SupportGuard::default();
    let mut rng = Stream(11);
    let (mut acted, mut limited) = (0, 0);
    for k in 0..40 {
        let t = 3.52 + 0.66 * k as f64 / 40.0;
        let r = plan.reference(t).unwrap();
        assert_eq!(r.phase, Phase::Dsp);
        let Joints::Dsp { q, qd, .. } = r.joints else { panic!() };
        let m = robot.dsp(r.stance);
        let st = m.at(&q, &qd);
        let red = st.reduced().unwrap();
        let u = Vector6::from_fn(|_, _| 20.0 * rng.next());
        let out = g.dsp(&st, &red, &u, &[], r.origin, None);
        let check = |u: &Vector6<f64>| {
            let acc = st.constrained_dynamics(u, &[], None, r.origin);
            let rr = st.ground_reactions(&acc, &[], r.origin);
            let heel = st.landmark(Landmark::SwingHeel, r.origin).x;
            let (lo, hi) = (r.origin.min(heel), r.origin.max(heel));
            let mg = g.margin.min(0.4 * (hi - lo));
            let weight = st.chain().total_mass() * st.chain().gravity_constant();
            [
                (lo + mg) - rr.cop,
                rr.cop - (hi - mg),
                rr.toe.x.abs() - g.friction * rr.toe.y,
                rr.heel.x.abs() - g.friction * rr.heel.y,
                g.min_normal * weight - (rr.toe.y + rr.heel.y),
                -rr.toe.y,
                -rr.heel.y,
            ]
        };
        let before = check(&u);
        let after = check(&out.u);
        if before[..5].iter().any(|c| *c > 0.0) {
            acted += 1;
        }
        let worst = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        // the guard meets its conditions to GUARD_TOLERANCE × (1 + the largest
        // violation of the commanded torque, here < 1e3 N)
        assert!(before.iter().all(|v| v.abs() < 1e3), "{before:?}");
        assert!(worst <= biped_sim::GUARD_TOLERANCE * 1e3, "{t} s: {after:?} (before {before:?})");
        // with the motors' limits (the commands are up to 60 N m): the
        // conditions and every motor's limit
        let limits = biped_model::MotorLimits::uniform(25.0).per_motor();
        let big = u * 3.0;
        let out = g.dsp(&st, &red, &big, &[], r.origin, Some(&limits));
        let after = check(&out.u);
        let worst = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let m = biped_model::motor_torques(&out.u.into());
        let over = m.iter().zip(&limits).map(|(m, l)| m.abs() - l).fold(f64::MIN, f64::max);
        let tol = biped_sim::GUARD_TOLERANCE * (1.0 + 3e3);
        assert!(worst <= tol && over <= tol, "{t} s: {after:?}, motors {m:?}");
        if biped_model::motor_torques(&big.into()).iter().zip(&limits).any(|(m, l)| m.abs() > *l) {
            limited += 1;
        }
    }
    assert!(acted > 10 && limited > 10, "acted {acted}, limited {limited}");
}

fn settings(guard: bool, retime: bool, replan: bool) -> SimSettings {
    common::layer(replan.then(Replanning::default), guard, retime)
}

/// Without a push, on the exact model, the guard never acts for the
/// fuzzy SMC and the CTM and the contact-timed clock never moves the plan
/// (the early contacts are the foot's, not the body's): both walks are the
/// walks without them, bit for bit.
#[test]
fn without_a_push_the_guard_and_the_clock_change_nothing() {
    for name in ["fuzzy", "ctm"] {
        let (o0, m0) = common::simulate_with(name, 2, SimSettings::default(), vec![], |_| {});
        let mut largest = 0.0f64;
        let (o, m) = common::simulate_with(name, 2, settings(true, true, false), vec![], |s| {
            largest = largest.max(s.guard.expect("guard signal"));
        });
        assert_eq!((o0, o), (Outcome::Completed, Outcome::Completed), "{name}");
        assert_eq!(largest, 0.0, "{name}");
        let g = m.guard.expect("guard metrics");
        assert_eq!((g.time_active, g.max_change), (0.0, 0.0));
        assert_eq!(m.samples, m0.samples, "{name}");
        assert_eq!(m.tracking.max().to_bits(), m0.tracking.max().to_bits(), "{name}");
        assert_eq!(m.contact.events, m0.contact.events, "{name}");
    }
}

/// Pushes whose onset tipped the robot at once with re-planning alone: in
/// the first double support (5 N forward at 0.2 s: the 50 mm support) and
/// early in the single support backwards (−5 N at 0.7 s). With the guard
/// and the contact-timed clock the fuzzy SMC walks both, with contacts
/// checked; the first moves the plan's clock (the pushed robot lands its
/// front foot early, and the run ends that much sooner than the plan).
#[test]
fn onset_falls_become_walks_with_the_guard_and_the_clock() {
    let robot = common::robot();
    let plan = common::plan(&robot, 2);
    let plan_samples = (plan.duration() / SimSettings::default().control_dt).round() as usize;
    for (force, start) in [(5.0, 0.2), (-5.0, 0.7)] {
        let (o0, _) =
            common::simulate_with("fuzzy", 2, settings(false, false, true), push(force, start), |_| {});
        assert!(matches!(o0, Outcome::Fell { t, .. } if t < start + 0.01), "{force} N at {start} s: {o0}");
        let mut cop_margin = f64::INFINITY;
        let (o, m) = common::simulate_with("fuzzy", 2, settings(true, true, true), push(force, start), |s| {
            if s.phase == Phase::Ssp && s.guard.is_some_and(|c| c > 0.0) {
                cop_margin = cop_margin.min(s.contact.margin());
            }
        });
        assert_eq!(o, Outcome::Completed, "{force} N at {start} s: {o}");
        assert!(m.contact.max_penetration <= 1e-6 && m.contact.max_friction <= 0.6);
        let g = m.guard.unwrap();
        assert!(g.time_active > 0.0, "{force} N at {start} s: the guard never acted");
        // where it acted in the single support, the real CoP was inside
        assert!(cop_margin >= 0.0, "{force} N at {start} s: real CoP margin {cop_margin}");
        if start < 0.7 {
            assert!(m.samples < plan_samples, "{} samples of {plan_samples}", m.samples);
        }
    }
}

#[test]
fn bad_guard_settings_are_refused_by_name() {
    let bad = |g: SupportGuard| {
        let s = SimSettings { guard: Some(g), ..SimSettings::default() };
        biped_core::Validate::validate(&s).unwrap_err().field
    };
    let d = SupportGuard::default();
    assert_eq!(bad(SupportGuard { margin: -0.1, ..d }), "guard.margin");
    assert_eq!(bad(SupportGuard { friction: f64::NAN, ..d }), "guard.friction");
    assert_eq!(bad(SupportGuard { min_normal: 2.0, ..d }), "guard.min_normal");
    let capture = |c: biped_sim::Capture| {
        let s = SimSettings {
            replan: Some(Replanning { capture: Some(c), ..Replanning::default() }),
            ..SimSettings::default()
        };
        biped_core::Validate::validate(&s).unwrap_err().field
    };
    let c = biped_sim::Capture::default();
    assert_eq!(capture(biped_sim::Capture { hurry: 0.5, ..c }), "replan.capture.hurry");
    assert_eq!(capture(biped_sim::Capture { threshold: -1.0, ..c }), "replan.capture.threshold");
    // the contact-timed clock needs contacts from the robot
    let mut s = SimSettings { switching: biped_sim::Switching::Scheduled, ..SimSettings::default() };
    s.events.retime = true;
    assert_eq!(biped_core::Validate::validate(&s).unwrap_err().field, "events.retime");
}

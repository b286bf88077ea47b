//! The simulator's options and metrics on real runs of the shipped
//! fixtures: the adaptive integrator agrees with RK4, torque limits and the
//! control delay act as specified, noise is seeded and repeatable, the
//! contact policy `record` keeps a failing run going and counts the time,
//! the streamed metrics equal their recomputation from the samples, and the
//! chattering metrics separate `sgn` from the smooth sliding modes.
use crate::common;

use crate::common::scheduled;
use biped_control::{AnyController, ControllerParams};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::{Robot, relabel_torque};
use biped_sim::{ContactPolicy, Integrator, Metrics, Noise, Outcome, Sample, SimSettings, Simulation};

fn simulate(name: &str, settings: SimSettings) -> (Outcome, Metrics, Vec<Sample>) {
    common::samples(name, 1, settings)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn adaptive_integrator_agrees_with_rk4() {
    let adaptive = Integrator::Adaptive { rtol: 1e-10, atol: 1e-12, max_steps: 10_000 };
    let (o1, _, a) = simulate("fuzzy", scheduled());
    let (o2, _, b) = simulate("fuzzy", SimSettings { integrator: adaptive, ..scheduled() });
    assert_eq!((o1, o2), (Outcome::Completed, Outcome::Completed));
    let (la, lb) = (a.last().unwrap(), b.last().unwrap());
    let d = max_diff(la.state.q(), lb.state.q()).max(max_diff(la.state.qd(), lb.state.qd()));
    println!("RK4 vs Dormand-Prince (1e-10): final state differs by {d:.2e}");
    assert!(d < 1e-7, "final states differ by {d:e}");
}

#[test]
fn torque_limits_clip_and_the_delay_shifts_the_commands() {
    let limit = 8.0;
    let (_, m, samples) = simulate("fuzzy", SimSettings { torque_limit: Some([limit; 3]), ..scheduled() });
    let motors = |t: &[f64; 6]| biped_model::motor_torques(t);
    assert!(samples.iter().all(|s| motors(&s.torque).iter().all(|t| t.abs() <= limit * (1.0 + 1e-15))));
    let over = samples.iter().filter(|s| motors(&s.command).iter().any(|t| t.abs() > limit)).count();
    assert!(over > 0, "limit never reached");
    assert!((m.effort.time_at_limit - over as f64 * scheduled().control_dt).abs() < 1e-12);
    assert!((m.effort.motor_peak - limit).abs() < 1e-12, "{}", m.effort.motor_peak);
    for s in &samples {
        assert_eq!(s.torque, biped_model::MotorLimits::uniform(limit).clip(&s.command));
    }

    let d = 3;
    let (_, _, samples) = simulate("ctm", SimSettings { delay: d, ..scheduled() });
    let mut swapped = 0;
    for k in 0..samples.len() {
        let source = &samples[k.saturating_sub(d)];
        // a command computed before the legs swapped drives the same
        // physical motors, in the new labelling
        let expected = if source.stance == samples[k].stance {
            source.command
        } else {
            swapped += 1;
            relabel_torque(&source.command.into()).into()
        };
        assert_eq!(samples[k].torque, expected, "sample {k}");
    }
    assert_eq!(swapped, d, "one toe-off in the cycle");
}

#[test]
fn noise_is_seeded_repeatable_and_zero_noise_is_exact() {
    let noisy = |seed, sd| SimSettings {
        noise: Some(Noise { position: sd, velocity: 10.0 * sd, seed }),
        ..scheduled()
    };
    let bits = |v: &[Sample]| v.iter().flat_map(|s| s.command).map(f64::to_bits).collect::<Vec<_>>();
    let (_, _, a) = simulate("smc-bl", noisy(7, 1e-4));
    let (_, _, b) = simulate("smc-bl", noisy(7, 1e-4));
    let (_, _, c) = simulate("smc-bl", noisy(8, 1e-4));
    let (_, _, z) = simulate("smc-bl", noisy(7, 0.0));
    let (_, _, exact) = simulate("smc-bl", scheduled());
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    assert_eq!(bits(&z), bits(&exact));
}

#[test]
fn streamed_metrics_equal_their_recomputation_from_the_samples() {
    let (o, m, samples) = simulate("smc-bl", scheduled());
    assert_eq!(o, Outcome::Completed);
    assert_eq!(m.samples, samples.len());
    let dt = 1e-3;
    let min_margin = samples.iter().map(|s| s.contact.margin()).fold(f64::INFINITY, f64::min);
    let max_dev = samples.iter().map(|s| (s.contact.cop - s.zmp_plan).abs()).fold(0.0, f64::max);
    let min_normal = samples.iter().map(|s| s.contact.normal_min).fold(f64::INFINITY, f64::min);
    assert_eq!(m.zmp.min_margin, min_margin);
    assert_eq!(m.zmp.max_deviation, max_dev);
    assert_eq!(m.contact.min_normal, min_normal);
    // motor work from the samples: SSP rates are q̇[0..6], DSP rates q̇[1..7]
    let mut work = [0.0; 6];
    for s in &samples {
        let off = if s.phase == biped_core::Phase::Ssp { 0 } else { 1 };
        for i in 0..6 {
            work[i] += (s.torque[i] * s.state.qd()[i + off]).abs() * dt;
        }
    }
    assert!(max_diff(&work, &m.effort.work) < 1e-9, "{work:?} vs {:?}", m.effort.work);
    // one cycle: one toe-off (t = 0.7 s) and one heel strike (t = 3.5 s is the end)
    assert_eq!(m.contact.toe_offs, 1);
    assert!(m.contact.max_toe_off_foot_angle < 1e-3);
}

#[test]
fn record_policy_keeps_a_failing_run_and_the_metrics_separate_sgn_from_smooth_laws() {
    // at 1 kHz the sampled sgn law is unstable on the light foot coordinates
    // even with glued feet (it runs away in 12 ms); at 5 kHz it stays bounded
    let record = SimSettings { contact: ContactPolicy::Record, control_dt: 2e-4, ..scheduled() };
    let (strict, _, _) = simulate("smc-relative", SimSettings { contact: ContactPolicy::End, ..record });
    assert!(matches!(strict, Outcome::Fell { .. }), "sgn SMC lifts a foot off: {strict:?}");
    let (o, sgn, _) = simulate("smc-relative", record);
    assert_eq!(o, Outcome::Completed);
    assert!(sgn.contact.time_lift_off > 0.0);
    for name in ["smc-bl", "fuzzy"] {
        let (o, smooth, _) = simulate(name, record);
        assert_eq!(o, Outcome::Completed);
        let (a, b) = (sgn.chattering.hf_rms(), smooth.chattering.hf_rms());
        println!("{name}: high-frequency torque RMS sgn {a:.3} vs {b:.3} N m");
        println!(
            "{name}: switching rate sgn {:.0}/s vs {:.0}/s, TV ratio {:.1} vs {:.1}",
            sgn.chattering.max_switching_rate(),
            smooth.chattering.max_switching_rate(),
            sgn.chattering.max_tv_ratio(),
            smooth.chattering.max_tv_ratio()
        );
        assert!(a > 5.0 * b, "{name}: sgn {a} vs {b}");
        assert!(sgn.chattering.max_tv_ratio() > smooth.chattering.max_tv_ratio());
    }
}

#[test]
fn a_run_on_a_reference_table_is_bit_identical_to_a_live_run() {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    let c: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/fuzzy.ron")).unwrap();
    let table = biped_sim::ReferenceTable::new(&plan, 1e-3).unwrap();
    let sim = || Simulation::new(&plan, &robot, &robot, scheduled(), vec![]).unwrap();
    let ctl = || (AnyController::new(&c).unwrap(), AnyController::new(&c).unwrap());
    let (ssp, dsp) = ctl();
    let (o1, m1) = sim().run(ssp, dsp, |_| {});
    let (ssp, dsp) = ctl();
    let (o2, m2) = sim().with_references(&table).unwrap().run(ssp, dsp, |_| {});
    assert_eq!(format!("{o1:?} {m1:?}"), format!("{o2:?} {m2:?}"));
    // a table of another period is refused
    let other = biped_sim::ReferenceTable::new(&plan, 5e-4).unwrap();
    assert!(sim().with_references(&other).is_err());
}

#[test]
fn stepping_a_run_gives_the_samples_and_metrics_of_run_and_restarts_afresh() {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    let c: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/smc-bl.ron")).unwrap();
    let settings =
        SimSettings { noise: Some(Noise { position: 1e-4, velocity: 1e-3, seed: 3 }), ..scheduled() };
    let ctl = || (AnyController::new(&c).unwrap(), AnyController::new(&c).unwrap());
    let sim = Simulation::new(&plan, &robot, &robot, settings, vec![]).unwrap();
    let mut a = Vec::new();
    let (ssp, dsp) = ctl();
    let (oa, ma) = sim.run(ssp, dsp, |s| a.push(*s));
    let (ssp, dsp) = ctl();
    let mut run = sim.start(ssp, dsp);
    let mut b = Vec::new();
    while let Some(s) = run.step() {
        b.push(s);
    }
    assert_eq!(run.outcome(), Some(oa));
    let (ob, mb) = run.finish();
    assert_eq!(oa, ob);
    assert_eq!(format!("{ma:?}"), format!("{mb:?}"));
    assert_eq!(a, b);
}

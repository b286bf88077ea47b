//! One closed-loop step (fuzzy SMC control + one RK4 plant step + contact
//! check + metrics) in the single and in the double support, on the
//! tabulated forward gait with the nominal robot. Measured with
//! `iter_custom`: runs are started outside the timing and stepped to the
//! phase first, and only the steps the run spends in that phase are timed
//! (counted once per simulation beforehand, at most the room given per
//! phase: before 2026-12-23 the double-support rows also timed the first
//! ~60 steps of the single support that follows). `+layer`: the same with the push-response layer on
//! (`settings.replan`, no push, so no re-plan: the per-step cost of the
//! estimator, the hip Jacobian and the feedforward); `+guard`: the layer
//! with the support guard and the contact-timed clock (`settings.guard`,
//! `events.retime`; no push, so the guard only predicts and passes the
//! torque). `+layer+guard+fb`: that with the friction-balanced split of
//! the double support (`split: FrictionBalanced`, which predicts the
//! contact forces as the guard does). `+layer+scale`: the layer whose estimator identifies a mass
//! scale beside the force (`identify: force_and_scale`: the torque's lag
//! and a three-column least-squares fit per step). `support_guard/*`: the
//! guard alone on a planned state, with a
//! torque it passes (`pass`) and one whose CoP it must move (`act`).
mod common;

use biped_control::ControllerParams;
use biped_core::Side;
use biped_gait::Joints;
use biped_model::TorqueSplit;
use biped_sim::{Identify, ReferenceTable, Replanning, SimSettings, Simulation, SupportGuard};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector6;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn bench(c: &mut Criterion) {
    let (robot, plan) = common::robot_and_plan();
    let table = ReferenceTable::new(&plan, 1e-3).unwrap();
    let params = common::controller("fuzzy");
    let plain = common::simulation(&plan, &robot).with_references(&table).unwrap();
    let layer = SimSettings { replan: Some(Replanning::default()), ..SimSettings::default() };
    let layered =
        Simulation::new(&plan, &robot, &robot, layer, vec![]).unwrap().with_references(&table).unwrap();
    let scale = SimSettings {
        replan: Some(Replanning { identify: Identify::ForceAndScale, ..Replanning::default() }),
        ..SimSettings::default()
    };
    let scaled =
        Simulation::new(&plan, &robot, &robot, scale, vec![]).unwrap().with_references(&table).unwrap();
    let mut full = SimSettings {
        replan: Some(Replanning::default()),
        guard: Some(SupportGuard::default()),
        ..SimSettings::default()
    };
    full.events.retime = true;
    let guarded =
        Simulation::new(&plan, &robot, &robot, full, vec![]).unwrap().with_references(&table).unwrap();
    let balanced = SimSettings { split: TorqueSplit::FrictionBalanced, ..full };
    let balanced =
        Simulation::new(&plan, &robot, &robot, balanced, vec![]).unwrap().with_references(&table).unwrap();
    let mut group = c.benchmark_group("closed_loop_step");
    // (phase, samples to skip first, at most this many steps in the phase)
    let cases = [("dsp", 5usize, 690u64), ("ssp", 800, 2600)];
    for ((name, skip, room), (sim, suffix)) in cases.iter().flat_map(|c| {
        [
            (c, (&plain, "")),
            (c, (&layered, "+layer")),
            (c, (&scaled, "+layer+scale")),
            (c, (&guarded, "+layer+guard")),
            (c, (&balanced, "+layer+guard+fb")),
        ]
    }) {
        // the steps this simulation spends in the phase after the skip (with
        // the contact-timed clock the phase may end before the plan's)
        let room = phase_room(sim, &params, *skip, *room);
        let skip = *skip;
        group.bench_function(format!("{name}{suffix}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let (ssp, dsp) = common::controllers(&params);
                    let mut run = sim.start(ssp, dsp);
                    for _ in 0..skip {
                        run.step();
                    }
                    let m = left.min(room);
                    let t0 = Instant::now();
                    for _ in 0..m {
                        black_box(run.step());
                    }
                    total += t0.elapsed();
                    left -= m;
                }
                total
            })
        });
    }
    group.finish();
    guard(c);
}

/// How many of the `max` steps after the first `skip` stay in the phase
/// the run is in after the skip.
fn phase_room(sim: &Simulation<'_>, params: &ControllerParams, skip: usize, max: u64) -> u64 {
    let (ssp, dsp) = common::controllers(params);
    let mut run = sim.start(ssp, dsp);
    for _ in 0..skip {
        run.step();
    }
    let phase = run.step().expect("the run goes on after the skip").phase;
    let mut n = 1;
    while n < max && run.step().is_some_and(|s| s.phase == phase) {
        n += 1;
    }
    n
}

/// The support guard alone on planned states, with the robot's motor
/// limits: a torque it passes (one prediction), one it must correct
/// (gradient and projection) and, in the single support, one whose knee
/// is over its limit, alone (`motor_act`) or with the CoP (`both_act`).
fn guard(c: &mut Criterion) {
    let (robot, plan) = common::robot_and_plan();
    let g = SupportGuard::default();
    let mut group = c.benchmark_group("support_guard");
    let r = plan.reference(1.5).unwrap();
    let Joints::Ssp { q, qd, qdd } = r.joints else { panic!("1.5 s is in the single support") };
    let m = robot.ssp(Side::Left);
    let (st, mass, sole) = (m.at(&q, &qd), m.mass_matrix(&q), m.support_polygon(0.0));
    let tau = m.inverse_dynamics(&q, &qd, &qdd);
    let limits = robot.params().motors.map(|m| m.per_motor());
    let lim = limits.as_ref();
    assert!(lim.is_some(), "the shipped robot has motors");
    let mut push = tau;
    push[0] += 40.0;
    let mut knee = tau;
    knee[1] += 150.0;
    let mut both = push;
    both[1] += 150.0;
    for (name, u) in [("ssp_pass", tau), ("ssp_act", push), ("ssp_motor_act", knee), ("ssp_both_act", both)] {
        let acts = g.ssp(&st, &mass, &u, &[], 0.0, sole, lim).change > 0.0;
        assert_eq!(acts, name.ends_with("act"), "{name}");
        group.bench_function(name, |b| {
            b.iter(|| black_box(g.ssp(&st, &mass, black_box(&u), &[], 0.0, sole, lim)))
        });
    }
    let r = plan.reference(0.35).unwrap();
    let Joints::Dsp { q, qd, .. } = r.joints else { panic!("0.35 s is in the double support") };
    let m = robot.dsp(r.stance);
    let st = m.at(&q, &qd);
    let red = st.reduced().unwrap();
    let pass = Vector6::new(10.0, -5.0, 2.0, 5.0, 1.0, 5.0);
    let act = Vector6::new(40.0, -5.0, 2.0, 5.0, 1.0, 5.0);
    for (name, u) in [("dsp_pass", pass), ("dsp_act", act)] {
        let acts = g.dsp(&st, &red, &u, &[], r.origin, lim).change > 0.0;
        assert_eq!(acts, name.ends_with("act"), "{name}");
        group.bench_function(name, |b| {
            b.iter(|| black_box(g.dsp(&st, &red, black_box(&u), &[], r.origin, lim)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

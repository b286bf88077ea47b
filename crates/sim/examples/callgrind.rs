//! What the closed-loop benches run, for callgrind (docs/performance.md):
//! `ssp` / `dsp` the measured steps of `closed_loop_step/ssp` / `dsp`
//! (a second argument picks the bench row's settings: `plain`, the
//! default, `layer` for `+layer`, `guard` for `+layer+guard`, and
//! `guard-only` for that without the contact-timed clock; the steps stop
//! where the phase ends, as the bench's, and their count is printed to
//! stderr), `live` / `tab` one `cycle_1khz/fuzzy` / `fuzzy_tabulated`
//! run, each inside a `measured_*` function for `--toggle-collect`; `hash` prints
//! the outcome, a hash of every sample's torques and the events of a live
//! and a tabulated run (a bit-identity check before and after a change).
//!
//! ```sh
//! cargo build --release -p biped-sim --example callgrind
//! valgrind --tool=callgrind --dump-instr=no --collect-atstart=no \
//!   '--toggle-collect=callgrind::measured*' target/release/examples/callgrind dsp guard
//! ```
use biped_control::{AnyController, ControllerParams};
use biped_core::Phase;
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use biped_sim::{ReferenceTable, Replanning, SimSettings, Simulation, SupportGuard};
use std::hint::black_box;

#[inline(never)]
fn measured_steps<S: biped_control::Controller<6>, D: biped_control::Controller<5>>(
    run: &mut biped_sim::Run<'_, S, D>,
    m: usize,
    phase: Phase,
) -> usize {
    let mut n = 0;
    while n < m && black_box(run.step()).is_some_and(|s| s.phase == phase) {
        n += 1;
    }
    n
}

#[inline(never)]
fn measured_cycle(sim: &Simulation<'_>, params: &ControllerParams) {
    let (ssp, dsp): (AnyController<6>, AnyController<5>) =
        (AnyController::new(params).unwrap(), AnyController::new(params).unwrap());
    black_box(sim.run(ssp, dsp, |_| {}));
}

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "live".into());
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    let params: ControllerParams =
        ron::from_str(include_str!("../../../fixtures/control/fuzzy.ron")).unwrap();
    let table = ReferenceTable::new(&plan, 1e-3).unwrap();
    let live = Simulation::new(&plan, &robot, &robot, SimSettings::default(), vec![]).unwrap();
    let tab = live.clone().with_references(&table).unwrap();
    match mode.as_str() {
        "live" => measured_cycle(&live, &params),
        "tab" => measured_cycle(&tab, &params),
        "ssp" | "dsp" => {
            let (skip, m) = if mode == "ssp" { (800, 2000) } else { (5, 690) };
            let layer = Some(Replanning::default());
            let guard = Some(SupportGuard::default());
            let settings = match std::env::args().nth(2).as_deref().unwrap_or("plain") {
                "plain" => SimSettings::default(),
                "layer" => SimSettings { replan: layer, ..SimSettings::default() },
                "guard-only" => SimSettings { replan: layer, guard, ..SimSettings::default() },
                "guard" => {
                    let mut s = SimSettings { replan: layer, guard, ..SimSettings::default() };
                    s.events.retime = true;
                    s
                }
                v => panic!("settings {v}: plain, layer, guard or guard-only"),
            };
            let sim = Simulation::new(&plan, &robot, &robot, settings, vec![])
                .unwrap()
                .with_references(&table)
                .unwrap();
            let (ssp, dsp): (AnyController<6>, AnyController<5>) =
                (AnyController::new(&params).unwrap(), AnyController::new(&params).unwrap());
            let mut run = sim.start(ssp, dsp);
            for _ in 0..skip {
                run.step();
            }
            let phase = run.step().expect("the run goes on after the skip").phase;
            let n = measured_steps(&mut run, m, phase);
            eprintln!("{} steps measured in the {phase:?} after {} steps", n, skip + 1);
        }
        "hash" => {
            for sim in [&live, &tab] {
                let (ssp, dsp): (AnyController<6>, AnyController<5>) =
                    (AnyController::new(&params).unwrap(), AnyController::new(&params).unwrap());
                let mut h = 0u64;
                let (o, m) = sim.run(ssp, dsp, |s| {
                    for x in s.torque {
                        h = h.wrapping_mul(1099511628211).wrapping_add(x.to_bits());
                    }
                });
                println!("{o:?} {h:016x} {:?}", m.contact.events);
            }
        }
        _ => panic!("mode: ssp, dsp, live, tab or hash"),
    }
}

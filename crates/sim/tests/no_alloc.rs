//! A closed-loop step allocates nothing but at a contact event (the impact
//! maps use dynamic matrices, docs/ARCHITECTURE.md): every other sample of
//! a walk of the tabulated plan, through both phases, with and without the
//! push-response layer (no push: no re-plan, whose new plan allocates) and
//! the friction-balanced split. The global allocator aborts the test
//! otherwise. Runs are deterministic, so a first run finds the event
//! samples and a second steps every other one with allocation forbidden.
mod common;

use assert_no_alloc::assert_no_alloc;
use biped_model::TorqueSplit;
use biped_sim::{Outcome, ReferenceTable, Replanning, SimSettings, Simulation};

#[cfg(debug_assertions)]
#[global_allocator]
static ALLOCATOR: assert_no_alloc::AllocDisabler = assert_no_alloc::AllocDisabler;

/// Which samples of a first run of `sim` (fuzzy SMC) have a contact event.
fn event_samples(sim: &Simulation<'_>) -> Vec<bool> {
    let (ssp, dsp) = common::controllers("fuzzy");
    let mut events = Vec::new();
    let mut run = sim.start(ssp, dsp);
    while let Some(s) = run.step() {
        events.push(s.event.is_some());
    }
    events
}

#[test]
fn a_step_without_an_event_does_not_allocate() {
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let table = ReferenceTable::new(&plan, 1e-3).unwrap();
    let layered = SimSettings {
        replan: Some(Replanning::default()),
        split: TorqueSplit::FrictionBalanced,
        ..SimSettings::default()
    };
    for settings in [SimSettings::default(), layered] {
        let sim = Simulation::new(&plan, &robot, &robot, settings, vec![])
            .unwrap()
            .with_references(&table)
            .unwrap();
        let events = event_samples(&sim);
        let (ssp, dsp) = common::controllers("fuzzy");
        let mut run = sim.start(ssp, dsp);
        let mut quiet = 0;
        for &event in &events {
            if event {
                run.step();
            } else {
                assert_no_alloc(|| run.step());
                quiet += 1;
            }
        }
        assert_eq!(run.outcome(), None, "the plan's last sample is stepped, not past");
        assert!(run.step().is_none() && run.outcome() == Some(Outcome::Completed));
        assert!(quiet > 3400, "{quiet} of {}", events.len());
    }
}

/// The support guard allocates nothing either, where it passes the torque
/// and where it corrects it: a 5 N push from 0.2 s with the guard and the
/// contact-timed clock, no re-planning (a new plan allocates), every sample
/// without an event stepped with allocation forbidden until the run ends.
#[test]
fn the_guard_does_not_allocate() {
    use biped_model::Landmark;
    use biped_sim::{Disturbance, SupportGuard};
    let robot = common::robot();
    let plan = common::plan(&robot, 1);
    let table = ReferenceTable::new(&plan, 1e-3).unwrap();
    let mut settings = SimSettings { guard: Some(SupportGuard::default()), ..SimSettings::default() };
    settings.events.retime = true;
    let push = vec![Disturbance { at: Landmark::Hip, force: [5.0, 0.0], start: 0.2, end: None }];
    let sim =
        Simulation::new(&plan, &robot, &robot, settings, push).unwrap().with_references(&table).unwrap();
    let events = event_samples(&sim);
    let (ssp, dsp) = common::controllers("fuzzy");
    let mut run = sim.start(ssp, dsp);
    let (mut quiet, mut acted) = (0, 0);
    for &event in &events {
        let s = if event { run.step() } else { assert_no_alloc(|| run.step()) };
        if !event {
            quiet += 1;
            if s.and_then(|s| s.guard).is_some_and(|c| c > 0.0) {
                acted += 1;
            }
        }
    }
    assert!(quiet > 100 && acted > 10, "{quiet} quiet samples, the guard acted in {acted}");
}

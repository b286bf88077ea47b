//! The fixtures the closed-loop tests share: the paper's robot, the forward
//! gait, the controller fixtures, and a run of them.
#![allow(dead_code)]
use biped_control::{AnyController, ControllerParams};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use biped_sim::{Disturbance, Metrics, Outcome, Sample, SimSettings, Simulation, Switching};

pub(crate) fn robot() -> Robot {
    Robot::new(ron::from_str(include_str!("../../../../fixtures/robot/paper.ron")).unwrap()).unwrap()
}

pub(crate) fn plan(robot: &Robot, cycles: usize) -> GaitPlan {
    let p: GaitParams = ron::from_str(include_str!("../../../../fixtures/gait/forward.ron")).unwrap();
    GaitPlan::new(robot, &p, cycles).unwrap()
}

pub(crate) fn controller(name: &str) -> ControllerParams {
    let path = format!("{}/../../fixtures/control/{name}.ron", env!("CARGO_MANIFEST_DIR"));
    ron::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub(crate) fn controllers(name: &str) -> (AnyController<6>, AnyController<5>) {
    let c = controller(name);
    (AnyController::new(&c).unwrap(), AnyController::new(&c).unwrap())
}

/// The paper's idealisation: phase switches at the plan's instants.
pub(crate) fn scheduled() -> SimSettings {
    SimSettings { switching: Switching::Scheduled, ..SimSettings::default() }
}

/// The default settings with the layer's pieces chosen: `replan`, the
/// support guard (defaults) and the contact-timed clock.
pub(crate) fn layer(replan: Option<biped_sim::Replanning>, guard: bool, retime: bool) -> SimSettings {
    let mut s =
        SimSettings { replan, guard: guard.then(biped_sim::SupportGuard::default), ..SimSettings::default() };
    s.events.retime = retime;
    s
}

/// A run of the forward gait on the exact model with controller fixture `name`.
pub(crate) fn simulate_with(
    name: &str,
    cycles: usize,
    settings: SimSettings,
    pushes: Vec<Disturbance>,
    observe: impl FnMut(&Sample),
) -> (Outcome, Metrics) {
    let robot = robot();
    let plan = plan(&robot, cycles);
    let (ssp, dsp) = controllers(name);
    Simulation::new(&plan, &robot, &robot, settings, pushes).unwrap().run(ssp, dsp, observe)
}

/// Like [`simulate_with`], collecting the samples.
pub(crate) fn samples(name: &str, cycles: usize, settings: SimSettings) -> (Outcome, Metrics, Vec<Sample>) {
    let mut v = Vec::new();
    let (o, m) = simulate_with(name, cycles, settings, vec![], |s| v.push(*s));
    (o, m, v)
}

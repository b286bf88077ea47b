//! The setup the closed-loop benches share: the paper's robot, one cycle of
//! the forward gait, a controller fixture, and a simulation of them on the
//! nominal robot with the default settings.
use biped_control::{AnyController, ControllerParams};
use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;
use biped_sim::{SimSettings, Simulation};

pub(crate) fn robot_and_plan() -> (Robot, GaitPlan) {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: GaitParams = ron::from_str(include_str!("../../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    (robot, plan)
}

pub(crate) fn controller(name: &str) -> ControllerParams {
    let path = format!("{}/../../fixtures/control/{name}.ron", env!("CARGO_MANIFEST_DIR"));
    ron::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub(crate) fn simulation<'a>(plan: &'a GaitPlan, robot: &'a Robot) -> Simulation<'a> {
    Simulation::new(plan, robot, robot, SimSettings::default(), vec![]).unwrap()
}

pub(crate) fn controllers(params: &ControllerParams) -> (AnyController<6>, AnyController<5>) {
    (AnyController::new(params).unwrap(), AnyController::new(params).unwrap())
}

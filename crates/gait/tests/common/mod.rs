//! Shared fixtures of the gait tests.
#![allow(dead_code, unreachable_pub)]

use biped_gait::{GaitParams, GaitPlan};
use biped_model::Robot;

pub fn robot() -> Robot {
    Robot::new(ron::from_str(include_str!("../../../../fixtures/robot/paper.ron")).unwrap()).unwrap()
}

pub fn paper_gait() -> GaitParams {
    ron::from_str(include_str!("../../../../fixtures/gait/paper.ron")).unwrap()
}

pub fn forward_gait() -> GaitParams {
    ron::from_str(include_str!("../../../../fixtures/gait/forward.ron")).unwrap()
}

/// Both shipped fixtures, by name.
pub fn fixtures() -> [(&'static str, GaitParams); 2] {
    [("paper", paper_gait()), ("forward", forward_gait())]
}

pub fn plan(p: &GaitParams, cycles: usize) -> GaitPlan {
    GaitPlan::new(&robot(), p, cycles).unwrap_or_else(|e| panic!("plan: {e}"))
}

/// The field a parameter error names (any other error fails the test).
pub fn field(e: biped_gait::GaitError) -> String {
    match e {
        biped_gait::GaitError::InvalidParameter(p) => p.field,
        other => panic!("expected a parameter error, got {other}"),
    }
}

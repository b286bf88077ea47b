//! Closed-loop simulation of the planar biped (paper §6): the *real* robot
//! (the model crate with its own, possibly perturbed, parameters) tracks a
//! gait plan under a controller that uses the *nominal* model, with digital
//! sample-and-hold control, fixed-step RK4 between samples, the model's
//! heel-strike and toe-off maps at the plan's switches, external pushes, and
//! contact checks that end a run with a typed [`Outcome`] instead of a panic.
//!
//! This first version covers the closed loop, the outcomes and tracking
//! metrics; scenarios, chattering and ZMP metrics and traces follow
//! (see the repository's issue tracker).

mod closed_loop;
mod metrics;
mod uncertainty;

pub use closed_loop::{ContactState, Disturbance, FallReason, Outcome, Sample, SimSettings, Simulation};
pub use metrics::{JointStats, TrackingMetrics};
pub use uncertainty::Uncertainty;

/// Errors that prevent a simulation from starting.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting is out of range.
    #[error("invalid simulation setting: {0}")]
    InvalidSetting(#[from] biped_core::ParamError),
    /// The plan could not be evaluated.
    #[error("gait plan: {0}")]
    Gait(#[from] biped_gait::GaitError),
}

//! Closed-loop simulation of the planar biped (paper §6): the *real* robot
//! (the model crate with its own, possibly perturbed, parameters) tracks a
//! gait plan under a controller that uses the *nominal* model, with digital
//! sample-and-hold control, fixed-step RK4 between samples, the model's
//! heel-strike and toe-off maps at the plan's switches, external pushes, and
//! contact checks that end a run with a typed [`Outcome`] instead of a panic.
//!
//! [`Simulation::run`] walks the whole plan; [`Simulation::start`] gives a
//! [`Run`] to step one control period at a time. Every run streams its [`Metrics`] (tracking, chattering, ZMP, contact,
//! impacts, effort; O(1) memory) and hands each control [`Sample`] to an
//! observer (for traces). Options: an adaptive Dormand–Prince integrator,
//! measurement noise, torque limits, a control delay, and a contact policy
//! that records failures instead of ending the run.
//!
//! This crate does no I/O; `biped-study` reads scenario files and writes
//! traces.

mod chatter;
mod closed_loop;
mod integrate;
mod metrics;
mod noise;
mod settings;
mod table;
mod uncertainty;

pub use chatter::{ChatterError, ChatterMeter, ChatterStats, SwitchCounter};
pub use closed_loop::{ContactState, FallReason, Outcome, Run, Sample, Simulation};
pub use metrics::{
    Chatter, ChatterMetrics, ContactMetrics, EffortMetrics, JointStats, Metrics, TrackingMetrics, ZmpMetrics,
};
pub use settings::{ContactPolicy, Disturbance, Integrator, MAX_DELAY, MetricSettings, Noise, SimSettings};
pub use table::ReferenceTable;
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
    /// A reference table does not match the plan or the control period.
    #[error("reference table: {0}")]
    Table(String),
}

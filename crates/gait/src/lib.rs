//! Gait synthesis for the planar biped of Takhmar et al. (2013), §2: foot
//! and hip trajectories through the paper's break points (Eq. 3–8), inverse
//! kinematics to joint references with analytic rates, and the trunk motion
//! that makes the CoM follow a linear inverted pendulum driven by the
//! desired ZMP (Eq. 31–32).
//!
//! ```no_run
//! # fn demo(robot: &biped_model::Robot, params: &biped_gait::GaitParams) -> Result<(), biped_gait::GaitError> {
//! let plan = biped_gait::GaitPlan::new(robot, params, 3)?;
//! let r = plan.reference(1.234)?;          // q_d, q̇_d, q̈_d, phase, CoM, ZMP at t
//! let summary = biped_gait::summarize(&plan, 0.005)?;
//! # Ok(()) }
//! ```
//!
//! Beyond the paper, [`GaitPlan::replanned`] re-solves the CoM (and so the
//! trunk) on line for a constant horizontal push, keeping the reference C²
//! at the re-planning instant and the feet and hip as planned, and
//! [`GaitPlan::replanned_in_support`] picks the transition that keeps the
//! planned centre of pressure furthest inside the support:
//!
//! ```no_run
//! # fn demo(plan: &biped_gait::GaitPlan) -> Result<(), biped_gait::GaitError> {
//! let h = plan.params().hip_height;
//! let pushed = plan.replanned_in_support(0.75, 20.0, h, 2.0)?; // 20 N at the hip from 0.75 s
//! let r = &pushed.replans()[0];
//! assert!(r.shift() > 0.0 && pushed.planned_force(1.0) == 20.0);
//! # Ok(()) }
//! ```
//!
//! [`GaitPlan::replanned_from`] starts the re-planned CoM from a measured
//! one (`[Δx, Δẋ]` off the plan's: capture-point feedback), and
//! [`lipm::Lipm::omega`] gives the pendulum's `ω` for the capture point
//! `x + ẋ/ω`. [`GaitPlan::stepped_from`] changes the step under way: the
//! swing lands earlier (a smooth change of the plan's clock) and further
//! (the later steps translated), with the CoM re-planned on the new
//! footholds and the hip following it:
//!
//! ```no_run
//! # fn demo(plan: &biped_gait::GaitPlan) -> Result<(), biped_gait::GaitError> {
//! use biped_gait::StepChange;
//! let h = plan.params().hip_height;
//! // at 1.466 s: land at 2.2 s instead of 3.5 s, 0.1 m further, under 20 N
//! let stepped = plan.stepped_from(1.466, StepChange { landing: 2.2, shift: 0.1, clearance: 0.0 }, 20.0, h, [0.0, 0.0])?;
//! assert!(stepped.duration() < plan.duration() && stepped.step_changes().len() == 1);
//! assert!(stepped.replans().last().unwrap().cop_margin() > 0.0);
//! # Ok(()) }
//! ```
//!
//! Decisions (interpolation, ZMP profile, CoM boundary conditions) are in
//! the repository's `docs/gait.md`; the re-planning is in `docs/robust.md`.

pub mod capture;
mod foot;
pub mod lipm;
mod params;
mod plan;
mod replan;
pub mod spline;
mod step;
mod summary;

pub use capture::{CaptureRegion, SupportSpan};
pub use foot::{Contact, FootState};
pub use params::{ComBoundary, ComPlan, GaitParams, Landing, ZmpCorrection, ZmpPlan, bounds};
pub use plan::{GaitPlan, Joints, Reference};
pub use replan::{
    ComReplan, JUMP_SPAN, MARGIN_AFTER, MAX_COP_RATE, MAX_REPLAN_FORCE, MIN_TRANSITION, RISE,
    TRANSITION_FRACTIONS,
};
pub use step::{
    MAX_STEP_CLEARANCE, MAX_STEP_SHIFT, MIN_LIFT_TIME, MIN_STEP_RATE, MIN_STEP_TIME, StepChange, StepCop,
    StepRecord, StepStyle, SwingPath, clock_peak_rate, earliest_landing, latest_landing,
};
pub use summary::{BreakPoint, PhaseStats, PlanSummary, break_points, summarize};

use biped_core::{LimitExceeded, ParamError};

// Resource limits of planning (fixed; listed in docs/cli.md). Each is
// checked before anything is allocated and refused with a
// `GaitError::Limit` naming it.

/// The most gait cycles one plan holds.
pub const MAX_CYCLES: usize = 1000;
/// The most samples [`summarize`] takes (`duration / dt`).
pub const MAX_PLAN_SAMPLES: usize = 1_000_000;
/// The most multibody-ZMP samples of the whole ZMP correction
/// (`iterations × duration / zmp_correction.step`).
pub const MAX_ZMP_CORRECTION_SAMPLES: usize = 2_000_000;

/// Errors of gait planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GaitError {
    /// A gait parameter is invalid.
    #[error("invalid gait parameter: {0}")]
    InvalidParameter(#[from] ParamError),
    /// A plan needs at least one cycle.
    #[error("a plan needs at least one cycle")]
    NoCycles,
    /// A break-point combination cannot be planned.
    #[error("infeasible gait at t = {t:.4} s: {what}")]
    Infeasible {
        /// When.
        t: f64,
        /// What.
        what: String,
    },
    /// A trajectory could not be interpolated.
    #[error("cannot interpolate the {what}: {source}")]
    Spline {
        /// Which trajectory.
        what: &'static str,
        /// Why.
        source: spline::SplineError,
    },
    /// The legs cannot reach a planned pose.
    #[error("unreachable pose at t = {t:.4} s: {source}")]
    Unreachable {
        /// When.
        t: f64,
        /// Which target and by how much.
        source: biped_model::Unreachable,
    },
    /// The task Jacobian is singular (a stretched leg).
    #[error("singular leg configuration at t = {t:.4} s (a leg is fully stretched)")]
    Singular {
        /// When.
        t: f64,
    },
    /// The trunk cannot put the CoM where the pendulum wants it.
    #[error(
        "at t = {t:.4} s the trunk CoM must be {required:+.4} m from the hip, beyond its reach of {reach:.4} m"
    )]
    TrunkOutOfReach {
        /// When.
        t: f64,
        /// Required horizontal offset of the trunk CoM from the hip \[m\].
        required: f64,
        /// The trunk CoM's distance from the hip \[m\].
        reach: f64,
    },
    /// The request needs more work or memory than a documented limit allows.
    #[error(transparent)]
    Limit(#[from] LimitExceeded),
    /// A sampling step that is not a positive finite number of seconds.
    #[error("sampling step dt = {0} s: must be a positive finite number of seconds")]
    SamplingStep(f64),
    /// The inverted pendulum problem is ill-posed.
    #[error("inverted pendulum: {0}")]
    Lipm(#[from] lipm::LipmError),
}

//! Closed-loop simulation of the planar biped (paper §6): the *real* robot
//! (the model crate with its own, possibly perturbed, parameters) tracks a
//! gait plan under controllers that use the *nominal* model, with digital
//! sample-and-hold control and a hybrid automaton for the contacts.
//!
//! By default ([`Switching::Events`]) the robot switches phase when its own
//! contacts say so: the swing heel reaching the floor (heel strike), the
//! front toe reaching the floor (the front foot lands flat, the rear toe
//! leaves) are guards located inside the integration step, the impact map
//! is applied at the located state and the reference is re-timed to follow
//! the robot (docs/simulation.md). [`Switching::Scheduled`] keeps the
//! paper's idealisation: switches at the plan's instants, the state
//! projected. Contacts are unilateral and frictional: lift-off, tipping,
//! slip, scuffing and feet below the floor end a run with a typed
//! [`Outcome`] instead of a panic.
//!
//! [`Simulation`] is the immutable description; [`Simulation::start`] with
//! any pair of [`biped_control::Controller`]s (SSP in 6 coordinates, DSP in
//! the 5 independent ones) gives a [`Run`] that owns all the mutable state
//! and is stepped one control period at a time. Every run streams its
//! [`Metrics`] (tracking, chattering, ZMP, contact and events, effort; O(1)
//! memory besides the event list) and hands each control [`Sample`] to an
//! observer (for traces). Signals are typed by phase ([`Coordinates`],
//! [`ControlSignals`]) and named by [`biped_model::Coordinate`] and
//! [`biped_model::Motor`].
//!
//! ```
//! use biped_control::{AnyController, ControllerParams};
//! use biped_gait::{GaitParams, GaitPlan};
//! use biped_model::Robot;
//! use biped_sim::{SimSettings, Simulation};
//! let robot = Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
//! let gait: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
//! let plan = GaitPlan::new(&robot, &gait, 1).unwrap();
//! let ctm: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/ctm.ron")).unwrap();
//! let sim = Simulation::new(&plan, &robot, &robot, SimSettings::default(), vec![]).unwrap();
//! let (ssp, dsp) = (AnyController::new(&ctm).unwrap(), AnyController::new(&ctm).unwrap());
//! let (outcome, metrics) = sim.run(ssp, dsp, |_| {});
//! assert!(outcome.walked(), "{outcome}");
//! assert!(metrics.contact.max_penetration <= 1e-6);
//! ```
//!
//! Beyond the paper, `settings.replan` adds a push-response layer to any
//! pair of controllers: a momentum observer estimates the hip force, the
//! CoM is re-planned on line for it ([`biped_gait::GaitPlan::replanned`])
//! and the estimate is fed forward (docs/robust.md). With it the paper's
//! fuzzy SMC walks the paper's 20 N push:
//!
//! ```
//! # use biped_control::{AnyController, ControllerParams};
//! # use biped_gait::{GaitParams, GaitPlan};
//! # use biped_model::{Landmark, Robot};
//! use biped_sim::{Disturbance, Replanning, SimSettings, Simulation};
//! # let robot = Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
//! # let gait: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
//! # let fuzzy: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/fuzzy.ron")).unwrap();
//! let plan = GaitPlan::new(&robot, &gait, 1)?;
//! let push = vec![Disturbance { at: Landmark::Hip, force: [20.0, 0.0], start: 0.7, end: None }];
//! let settings = SimSettings { replan: Some(Replanning::default()), ..SimSettings::default() };
//! let sim = Simulation::new(&plan, &robot, &robot, settings, push)?;
//! let (ssp, dsp) = (AnyController::new(&fuzzy)?, AnyController::new(&fuzzy)?);
//! let (outcome, metrics) = sim.run(ssp, dsp, |_| {});
//! assert!(outcome.walked(), "{outcome}");
//! assert!(metrics.replans.last().is_some_and(|r| (r.force - 20.0).abs() < 0.2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`SupportGuard`] (`settings.guard`) is a ZMP-consistent saturation of
//! any controller's torque: the nearest torque whose predicted contact
//! keeps the centre of pressure inside the support. It can be used on its
//! own, on a model state:
//!
//! ```
//! # use biped_core::Side;
//! # use biped_gait::{GaitParams, GaitPlan, Joints};
//! # use biped_model::Robot;
//! use biped_sim::SupportGuard;
//! # let robot = Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
//! # let gait: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
//! # let plan = GaitPlan::new(&robot, &gait, 1)?;
//! let Joints::Ssp { q, qd, qdd } = plan.reference(1.5)?.joints else { unreachable!() };
//! let m = robot.ssp(Side::Left);
//! let (st, sole) = (m.at(&q, &qd), m.support_polygon(0.0));
//! // the planned torque, with 40 N·m more at the stance ankle: the CoP past the toe
//! let mut tau = m.inverse_dynamics(&q, &qd, &qdd);
//! tau[0] += 40.0;
//! let g = SupportGuard::default();
//! // and within the robot's motors (100 N·m each)
//! let limits = robot.params().motors.map(|m| m.per_motor());
//! let out = g.ssp(&st, &m.mass_matrix(&q), &tau, &[], 0.0, sole, limits.as_ref());
//! let cop = st.ground_reaction(&st.forward_dynamics(&out.u, &[]), &[], 0.0).cop;
//! assert!(out.change > 0.0 && cop <= sole.hi - g.margin + 1e-9);
//! let motors = biped_model::motor_torques(&out.u.into());
//! assert!(motors.iter().all(|m| m.abs() <= 100.0));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! This crate does no I/O; `biped-study` reads scenario files and writes
//! traces.

mod events;
mod guard;
mod integrate;
mod layer;
mod metrics;
mod noise;
mod outcome;
mod plant;
mod reference;
mod run;
mod sample;
mod sensing;
mod settings;
mod table;
mod uncertainty;

pub use biped_signal::{ChatterError, ChatterMeter, ChatterStats, SwitchCounter};
pub use guard::{ANKLE_RATIO, GuardMetric, Guarded, SupportGuard, TASK_RATIO, TOLERANCE as GUARD_TOLERANCE};
pub use layer::{
    Capture, CaptureBound, Feedforward, Identify, MAX_SCALE, MAX_STEP_CANDIDATES, MIN_SCALE, PlanMargins,
    ReplanRecord, ReplanTrigger, Replanning, StepSearch, StepSelect, StepTaken, Stepping,
};
pub use metrics::{
    BandPower, ChatterMetrics, ContactMetrics, EffortMetrics, EndCapture, GuardMetrics, JointStats, Metrics,
    PhaseChatter, SpectralChatter, TrackingMetrics, ZmpMetrics, band_power, spectrum_settings,
    torque_spectra,
};
pub use outcome::{FallReason, Outcome};
pub use run::{Run, Simulation};
pub use sample::{
    ContactState, ControlSignals, Coordinates, Event, EventKind, LayerSignals, Sample, Signal, Signals,
};
pub use sensing::AT_LIMIT;
pub use settings::{
    ContactPolicy, Disturbance, EventSettings, Integrator, LateReference, MAX_DELAY, MetricSettings, Noise,
    SimSettings, Switching,
};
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
    #[error(
        "reference table: {samples} samples at dt = {dt} s, the run needs {needed} at dt = {control_dt} s"
    )]
    Table {
        /// Samples in the table.
        samples: usize,
        /// Its period \[s\].
        dt: f64,
        /// Samples the run needs.
        needed: usize,
        /// The run's control period \[s\].
        control_dt: f64,
    },
}

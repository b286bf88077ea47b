//! Model-based tracking controllers for mechanical systems
//! `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` (Takhmar et al. 2013, §4–5):
//! computed torque, sliding mode with `sgn` or with a boundary layer, and
//! sliding mode whose switching gain is regulated by the paper's fuzzy
//! system; beyond the paper, disturbance-observer feedforward for any of
//! them ([`Compensated`]), adaptation of one model scale for any of them
//! ([`Adaptive`], one [`SharedScale`] per run shared by the phase
//! controllers) and the Slotine–Li adaptive controller ([`SlotineLi`]).
//!
//! Controllers see the model only through [`biped_core::Dynamics`] (or the
//! [`DynamicsTerms`] a caller evaluated), never a robot type, so this crate
//! drives a manipulator as well as a biped phase.
//!
//! ```
//! use biped_control::{Controller, SlidingMode, SlidingModeParams, PerJoint, ModelBound, Switching, EtaRule, State, Setpoint};
//! use biped_core::DynamicsTerms;
//! use nalgebra::{SMatrix, SVector};
//! let params = SlidingModeParams {
//!     lambda: PerJoint::All(5.0), eta: PerJoint::All(1.0), bound: ModelBound::Relative(0.2),
//!     switching: Switching::Saturation { phi: PerJoint::All(0.1) }, eta_rule: EtaRule::Constant,
//! };
//! let mut smc = SlidingMode::<2>::new(&params)?;
//! let terms = DynamicsTerms { mass: SMatrix::identity(), coriolis: SMatrix::zeros(), gravity: SVector::zeros() };
//! let x = State { q: SVector::repeat(0.1), qd: SVector::zeros() };
//! let r = Setpoint { q: SVector::zeros(), qd: SVector::zeros(), qdd: SVector::zeros() };
//! let tau = smc.step(&terms, &x, &r, 1e-3);
//! assert!(tau.iter().all(|t| *t < 0.0)); // pushes back toward the reference
//! # Ok::<(), biped_control::ControlError>(())
//! ```

mod adaptive;
mod compensated;
mod ctm;
mod observer;
mod params;
mod smc;

pub use adaptive::{Adaptive, SharedScale, SlotineLi};
pub use biped_core::{Dynamics, DynamicsTerms};
pub use compensated::Compensated;
pub use ctm::ComputedTorque;
pub use observer::MomentumObserver;
pub use params::{
    ComputedTorqueParams, ControllerParams, EtaRule, FuzzyScope, IntegralPolicy, ModelBound, PerJoint, Range,
    ScaleAdaptation, SlidingModeParams, SlotineLiParams, Switching, bounds,
};
pub use smc::SlidingMode;

use nalgebra::SVector;

/// Measured state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize> {
    /// Positions.
    pub q: SVector<f64, N>,
    /// Velocities.
    pub qd: SVector<f64, N>,
}

/// Desired motion at the control instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<const N: usize> {
    /// `q_d`.
    pub q: SVector<f64, N>,
    /// `q̇_d`.
    pub qd: SVector<f64, N>,
    /// `q̈_d`.
    pub qdd: SVector<f64, N>,
}

/// What a controller computed at its last step (for metrics and traces).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<const N: usize> {
    /// Sliding variable `s` (zero for computed torque).
    pub s: SVector<f64, N>,
    /// `η` used (zero for computed torque).
    pub eta: SVector<f64, N>,
    /// Switching gain `K` (zero for computed torque).
    pub gain: SVector<f64, N>,
    /// Equivalent (model-based) part of the torque.
    pub equivalent: SVector<f64, N>,
}

impl<const N: usize> Default for Diagnostics<N> {
    fn default() -> Self {
        let z = SVector::zeros();
        Diagnostics { s: z, eta: z, gain: z, equivalent: z }
    }
}

/// A tracking controller in `N` coordinates. A step is infallible and
/// allocation-free; invalid gains are rejected at construction.
pub trait Controller<const N: usize> {
    /// Torque for the measured state `x` and setpoint `r`, given the model
    /// terms at `x`; `dt` is the time since the previous step (for
    /// integrators).
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, dt: f64) -> SVector<f64, N>;

    /// [`Controller::step`] with the terms evaluated from `model` at `x`.
    fn control<D: Dynamics<N>>(
        &mut self,
        model: &D,
        x: &State<N>,
        r: &Setpoint<N>,
        dt: f64,
    ) -> SVector<f64, N>
    where
        Self: Sized,
    {
        let terms = model.terms(&x.q, &x.qd);
        self.step(&terms, x, r, dt)
    }

    /// Forgets all memory (integrals, last outputs).
    fn reset(&mut self);

    /// Called when the phase this controller drives begins (the simulator
    /// calls it at every phase switch, whatever its integral policy): a
    /// controller with memory tied to the phase's coordinates (an observer)
    /// restarts it here. Default: nothing.
    fn on_phase_start(&mut self) {}

    /// What the last step computed.
    fn diagnostics(&self) -> Diagnostics<N>;
}

/// Any controller of this crate (static dispatch).
// Built once, stepped in place: keeping the controllers inline avoids a
// pointer chase per control step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AnyController<const N: usize> {
    /// Computed torque.
    ComputedTorque(ComputedTorque<N>),
    /// Sliding mode.
    SlidingMode(SlidingMode<N>),
    /// Slotine–Li adaptive control (its own estimate, see
    /// [`AnyController::share_scale`]).
    SlotineLi(Adaptive<SlotineLi<N>, N>),
}

impl<const N: usize> AnyController<N> {
    /// Builds the controller a parameter set describes.
    pub fn new(params: &ControllerParams) -> Result<Self, ControlError> {
        Ok(match params {
            ControllerParams::ComputedTorque(p) => AnyController::ComputedTorque(ComputedTorque::new(p)?),
            ControllerParams::SlidingMode(p) => AnyController::SlidingMode(SlidingMode::new(p)?),
            ControllerParams::SlotineLi(p) => AnyController::SlotineLi(SlotineLi::adaptive(p)?),
        })
    }

    /// The adapted model scale, if this controller adapts one.
    #[must_use]
    pub fn scale(&self) -> Option<&SharedScale> {
        match self {
            AnyController::SlotineLi(c) => Some(c.scale()),
            _ => None,
        }
    }

    /// Makes an adaptive controller use `from`'s estimate (e.g. the DSP
    /// controller the SSP one's, so that both phases adapt one `â`); does
    /// nothing unless both adapt a scale.
    pub fn share_scale<const M: usize>(&mut self, from: &AnyController<M>) {
        if let (AnyController::SlotineLi(c), Some(s)) = (self, from.scale()) {
            c.share(s);
        }
    }
}

impl<const N: usize> Controller<N> for AnyController<N> {
    fn step(&mut self, terms: &DynamicsTerms<N>, x: &State<N>, r: &Setpoint<N>, dt: f64) -> SVector<f64, N> {
        match self {
            AnyController::ComputedTorque(c) => c.step(terms, x, r, dt),
            AnyController::SlidingMode(c) => c.step(terms, x, r, dt),
            AnyController::SlotineLi(c) => c.step(terms, x, r, dt),
        }
    }
    fn reset(&mut self) {
        match self {
            AnyController::ComputedTorque(c) => c.reset(),
            AnyController::SlidingMode(c) => c.reset(),
            AnyController::SlotineLi(c) => c.reset(),
        }
    }
    fn on_phase_start(&mut self) {
        match self {
            AnyController::ComputedTorque(c) => c.on_phase_start(),
            AnyController::SlidingMode(c) => c.on_phase_start(),
            AnyController::SlotineLi(c) => c.on_phase_start(),
        }
    }
    fn diagnostics(&self) -> Diagnostics<N> {
        match self {
            AnyController::ComputedTorque(c) => c.diagnostics(),
            AnyController::SlidingMode(c) => c.diagnostics(),
            AnyController::SlotineLi(c) => c.diagnostics(),
        }
    }
}

impl ControlError {
    /// The error with its field path under `parent` (`parent.field`).
    pub(crate) fn within(self, parent: &str) -> Self {
        match self {
            ControlError::InvalidGain { field, value, allowed } => {
                ControlError::InvalidGain { field: format!("{parent}.{field}"), value, allowed }
            }
            ControlError::WrongLength { field, len, expected } => {
                ControlError::WrongLength { field: format!("{parent}.{field}"), len, expected }
            }
            other => other,
        }
    }
}

/// Errors of controller construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain is out of range.
    #[error("gain `{field}` = {value}: allowed {allowed}")]
    InvalidGain {
        /// Field path.
        field: String,
        /// Value.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A per-joint list has the wrong length.
    #[error("gain `{field}` has {len} entries, the system has {expected} coordinates")]
    WrongLength {
        /// Field path.
        field: String,
        /// Entries given.
        len: usize,
        /// Coordinates of the system.
        expected: usize,
    },
    /// The fuzzy regulator is invalid.
    #[error("fuzzy regulator: {0}")]
    Fuzzy(#[from] biped_fuzzy::FuzzyError),
}

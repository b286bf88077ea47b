//! A planar 6-DOF biped with a trunk (Takhmar, Alghooneh & Moosavian 2013):
//! kinematics, single-support (SSP) and closed-chain double-support (DSP)
//! dynamics, impacts and phase maps, ZMP and ground reactions.
//!
//! Conventions are those of the repository's `docs/conventions.md` (after
//! MODEL.md): x forward, z up, angles counter-clockwise from +x, joint
//! torques acting on the distal body.
//!
//! ```
//! use biped_model::{Robot, RobotParams, Link, Leg, Foot, Landmark};
//! use biped_core::Side;
//! use nalgebra::Vector6;
//! let link = |m: f64, l: f64| Link { length: l, mass: m, inertia: m * l * l / 12.0, com: l / 2.0 };
//! let leg = Leg { thigh: link(1.0, 0.5), shank: link(1.0, 0.5),
//!                 foot: Foot { heel: 0.05, toe: 0.15, mass: 0.2, inertia: 1e-3 } };
//! let robot = Robot::new(RobotParams { gravity: 9.81, trunk: link(10.0, 0.5), left: leg, right: leg, motors: None })?;
//! let ssp = robot.ssp(Side::Left);
//! let q = Vector6::new(1.5, 0.2, 3.0, -0.3, 1.7, 0.1);
//! let qd = Vector6::zeros();
//! let qdd = ssp.forward_dynamics(&q, &qd, &Vector6::zeros(), &[]);
//! let zmp = ssp.zmp(&q, &qd, &qdd, 0.0);
//! let hip = ssp.landmark(Landmark::Hip, &q, 0.0);
//! assert!(hip.y > 0.5 && zmp.is_finite());
//! # Ok::<(), biped_model::ModelError>(())
//! ```
//!
//! Architecture: both phases are one planar tree ([`Chain`]) in which every
//! body turns with a *segment angle* that is the sum of the joint angles
//! from the root. The mass matrix is then `Pᵀ D P` with
//! `D_kl = c_kl cos(α_k − α_l)` and constant `c`, which gives `M`, the
//! Christoffel `C`, `G`, Jacobians and their derivatives in closed form,
//! with fixed-size `nalgebra` types and no allocation. [`rnea`] is an
//! independent recursive Newton–Euler formulation used to check it.

mod chain;
mod dsp;
mod ik;
mod maps;
mod params;
pub mod rnea;
mod signals;
mod ssp;
mod tree;

pub use chain::{
    Body, BodyInfo, Chain, ChainState, DspModel, DynamicsTerms, Landmark, PointForce, SspModel,
    SupportPolygon,
};
pub use dsp::{
    Baumgarte, DEPENDENT, DspAcceleration, DspPredictor, DspReaction, INDEPENDENT, MAX_PRESCRIBED_TORQUE,
    Reduced, ReducedDsp, SPLIT_WEIGHT, TorqueSplit, Vector5, Vector7,
};
pub use ik::{DspTarget, IkTarget, KneeBend, SSP_ANGLE_CENTRES, SspTarget, Unreachable, two_link};
pub use maps::{
    HeelStrike, Impact, ImpactModel, ToeOff, ToeOffProjection, plastic_impact, relabel, relabel_torque,
    relabel_velocity,
};
pub use params::bounds;
pub use params::{Foot, Leg, Link, MotorLimits, RobotParams, clip_motors, joint_torques, motor_torques};
pub use signals::{
    Coordinate, DSP_COORDINATES, DSP_INDEPENDENT, Motor, SSP_COORDINATES, controlled, coordinates,
};
pub use ssp::{SspPredictor, SspReaction};

use biped_core::{ParamError, Side, Validate};

/// Errors of this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is non-physical.
    #[error("invalid robot parameter: {0}")]
    InvalidParameter(#[from] ParamError),
    /// An inverse-kinematics target is out of reach.
    #[error("unreachable pose: {0}")]
    Unreachable(Unreachable),
}

impl From<Unreachable> for ModelError {
    fn from(u: Unreachable) -> Self {
        ModelError::Unreachable(u)
    }
}

/// A validated robot with its four chains (SSP and DSP, each stance side).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    params: RobotParams,
    ssp: [SspModel; 2],
    dsp: [DspModel; 2],
}

impl Robot {
    /// Validates `params` and builds the chains.
    pub fn new(params: RobotParams) -> Result<Self, ModelError> {
        params.validate()?;
        Ok(Robot {
            ssp: [Chain::build(&params, Side::Left), Chain::build(&params, Side::Right)],
            dsp: [Chain::build(&params, Side::Left), Chain::build(&params, Side::Right)],
            params,
        })
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The SSP chain standing on `stance`.
    #[must_use]
    pub fn ssp(&self, stance: Side) -> &SspModel {
        &self.ssp[stance as usize]
    }

    /// The DSP chain with `rear` as the rear (toe-pivoting) leg.
    #[must_use]
    pub fn dsp(&self, rear: Side) -> &DspModel {
        &self.dsp[rear as usize]
    }
}

//! Gait parameters (paper Table 2 and what the paper leaves out).

use biped_core::{ParamError, Side, Validate, check_range};
use biped_model::KneeBend;
use std::f64::consts::FRAC_PI_2;

/// The desired ZMP, piecewise linear in time: during each single support it
/// moves from `ssp_start` to `ssp_end` (metres from the stance ankle, along
/// x); during each double support it moves linearly from the last value on
/// the rear foot to the first on the front foot.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ZmpPlan {
    /// ZMP at the start of single support, from the stance ankle \[m\].
    pub ssp_start: f64,
    /// ZMP at the end of single support, from the stance ankle \[m\].
    pub ssp_end: f64,
}

/// Where the CoM boundary conditions of the inverted pendulum are imposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ComBoundary {
    /// At the start and end of every cycle, each cycle a two-point boundary
    /// value problem: the paper's choice. The CoM velocity may jump between
    /// cycles.
    EveryCycle,
    /// Only at the start and end of the whole plan: the CoM is C² across
    /// cycles (one banded system over the horizon).
    Ends,
    /// At every cycle boundary, like `EveryCycle`, with the values of the
    /// steady periodic walk (`x(t + Tc) = x(t) + D_s`): each cycle is still
    /// the paper's two-point problem, and the CoM is C² across cycles. The
    /// default; `offset` is not used.
    Periodic,
}

/// The CoM plan of the inverted pendulum (paper Eq. 31).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ComPlan {
    /// Where boundary conditions are imposed.
    pub boundary: ComBoundary,
    /// CoM x minus hip x at each boundary time \[m\] (`EveryCycle`, `Ends`).
    pub offset: f64,
    /// Pendulum height `Z_CM` \[m\]; `None`: the whole-body CoM height of the
    /// first planned pose with the trunk upright.
    pub height: Option<f64>,
}

/// Iterative correction of the pendulum's driving ZMP so that the *full
/// model's* ZMP of the planned motion approaches the desired one (beyond
/// the paper): `p_drive ← p_drive + (p_desired − p_multibody)`, sampled every
/// `step` seconds, then the pendulum and the trunk are planned again.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ZmpCorrection {
    /// Number of iterations (0: the paper's plan, no correction).
    pub iterations: usize,
    /// Sampling step of the correction \[s\].
    pub step: f64,
}

impl Default for ZmpCorrection {
    /// No correction; 50 ms sampling when enabled.
    fn default() -> Self {
        ZmpCorrection { iterations: 0, step: 0.05 }
    }
}

/// How the feet arrive at the floor. The paper's plan lands them at rest
/// (zeros, the default): the swing heel reaches the floor with zero
/// vertical speed and the front foot comes flat with zero angular rate, so
/// a small tracking error moves the robot's contact instant by a lot (the
/// time to close a gap `δ` grows like `√δ`). A small approach speed makes
/// the contact a (small) impact at a well-defined instant: the gap then
/// closes in `δ / speed` (docs/gait.md).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Landing {
    /// Downward speed of the swing heel at heel strike [m/s] (`≥ 0`).
    pub heel_speed: f64,
    /// Angular rate at which the front foot comes flat at the end of the
    /// double support [rad/s] (`≥ 0`).
    pub toe_rate: f64,
}

/// Gait parameters. Times in seconds from the start of a cycle, lengths in
/// metres, angles in radians (MODEL.md conventions).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct GaitParams {
    /// Cycle time `Tc` (the paper prints it `T_s`).
    pub cycle: f64,
    /// Double-support time `Td`, at the start of each cycle.
    pub double_support: f64,
    /// `T_max`: when the swing ankle is highest, from the cycle start.
    pub t_max: f64,
    /// Step length `D_s`: each foot moves `2 D_s` per swing.
    pub step: f64,
    /// `D_ed`: hip ahead of the stance ankle at the end of single support.
    pub hip_ahead: f64,
    /// `D_sd`: hip behind the new stance ankle at the end of double support.
    pub hip_behind: f64,
    /// `X_max`: swing ankle x at `T_max`, from its lift-off position.
    pub x_max: f64,
    /// `Z_max`: swing ankle height at `T_max`.
    pub z_max: f64,
    /// `q_b`: foot angle at toe-off (negative: heel up).
    pub lift_angle: f64,
    /// `q_e`: foot angle at heel strike (positive: toe up).
    pub strike_angle: f64,
    /// Constant hip height (Eq. 7; not given by the paper).
    pub hip_height: f64,
    /// Desired ZMP.
    pub zmp: ZmpPlan,
    /// Inverted-pendulum CoM plan.
    pub com: ComPlan,
    /// The leg that swings in cycle 0 (the paper: the right).
    pub first_swing: Side,
    /// Knee branch of the inverse kinematics.
    pub knee: KneeBend,
    /// Optional multibody-ZMP correction (default: none).
    #[cfg_attr(feature = "serde", serde(default))]
    pub zmp_correction: ZmpCorrection,
    /// Approach speeds of the landings (default: at rest, as the paper).
    #[cfg_attr(feature = "serde", serde(default))]
    pub landing: Landing,
}

/// Physical bounds of the gait parameters, `(lo, hi)` inclusive, checked
/// by [`Validate`] (listed in docs/cli.md): a cycle of 1e9 s or a step of
/// 1e200 m is refused instead of planned into overflow.
pub mod bounds {
    /// Cycle time `cycle` \[s\].
    pub const CYCLE: (f64, f64) = (0.1, 60.0);
    /// Lengths `step`, `x_max`, `z_max` \[m\].
    pub const LENGTH: (f64, f64) = (1e-3, 10.0);
    /// Hip offsets `hip_ahead`, `hip_behind` \[m\].
    pub const HIP_OFFSET: (f64, f64) = (-10.0, 10.0);
    /// Heights `hip_height`, `com.height` \[m\].
    pub const HEIGHT: (f64, f64) = (1e-3, 20.0);
    /// ZMP and CoM offsets `zmp.ssp_start`, `zmp.ssp_end`, `com.offset` \[m\].
    pub const OFFSET: (f64, f64) = (-1.0, 1.0);
    /// `zmp_correction.iterations`.
    pub const ZMP_CORRECTION_ITERATIONS: (f64, f64) = (0.0, 100.0);
    /// `landing.heel_speed` [m/s].
    pub const HEEL_SPEED: (f64, f64) = (0.0, 1.0);
    /// `landing.toe_rate` [rad/s].
    pub const TOE_RATE: (f64, f64) = (0.0, 10.0);
}

fn within(field: &str, value: f64, (lo, hi): (f64, f64)) -> Result<(), ParamError> {
    check_range(field, value, lo, hi)
}

impl Validate for GaitParams {
    fn validate(&self) -> Result<(), ParamError> {
        within("cycle", self.cycle, bounds::CYCLE)?;
        within("landing.heel_speed", self.landing.heel_speed, bounds::HEEL_SPEED)?;
        within("landing.toe_rate", self.landing.toe_rate, bounds::TOE_RATE)?;
        check_range("double_support", self.double_support, 0.0, self.cycle)?;
        if self.double_support <= 0.0 || self.double_support >= self.cycle {
            return Err(ParamError::new(
                "double_support",
                self.double_support,
                format!("in (0, cycle = {})", self.cycle),
            ));
        }
        if !(self.t_max > self.double_support && self.t_max < self.cycle) {
            return Err(ParamError::new(
                "t_max",
                self.t_max,
                format!("inside the swing, ({}, {})", self.double_support, self.cycle),
            ));
        }
        within("step", self.step, bounds::LENGTH)?;
        within("hip_ahead", self.hip_ahead, bounds::HIP_OFFSET)?;
        within("hip_behind", self.hip_behind, bounds::HIP_OFFSET)?;
        within("x_max", self.x_max, bounds::LENGTH)?;
        within("z_max", self.z_max, bounds::LENGTH)?;
        if !(self.lift_angle <= 0.0 && self.lift_angle > -FRAC_PI_2) {
            return Err(ParamError::new("lift_angle", self.lift_angle, "in (-π/2, 0] (heel up)"));
        }
        if !(self.strike_angle >= 0.0 && self.strike_angle < FRAC_PI_2) {
            return Err(ParamError::new("strike_angle", self.strike_angle, "in [0, π/2) (toe up)"));
        }
        within("hip_height", self.hip_height, bounds::HEIGHT)?;
        within("zmp.ssp_start", self.zmp.ssp_start, bounds::OFFSET)?;
        within("zmp.ssp_end", self.zmp.ssp_end, bounds::OFFSET)?;
        within("com.offset", self.com.offset, bounds::OFFSET)?;
        if let Some(h) = self.com.height {
            within("com.height", h, bounds::HEIGHT)?;
        }
        within(
            "zmp_correction.iterations",
            self.zmp_correction.iterations as f64,
            bounds::ZMP_CORRECTION_ITERATIONS,
        )?;
        if !(self.zmp_correction.step > 0.0 && self.zmp_correction.step < self.double_support) {
            return Err(ParamError::new(
                "zmp_correction.step",
                self.zmp_correction.step,
                format!("in (0, double_support = {})", self.double_support),
            ));
        }
        Ok(())
    }
}

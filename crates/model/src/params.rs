//! Physical parameters of the robot, per segment, as MODEL.md names them.

use biped_core::{ParamError, Side, Validate, check_range};

/// A link between two revolute joints (thigh or shank), or the trunk.
///
/// Units: metres, kilograms, kg·m². There is no `Default`: a robot's
/// parameters are always stated.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Link {
    /// Joint-to-joint length (for the trunk: hip to the top of the trunk) \[m\].
    pub length: f64,
    /// Mass \[kg\].
    pub mass: f64,
    /// Moment of inertia about the centre of mass [kg·m²].
    pub inertia: f64,
    /// Distance of the centre of mass from the *upper* joint along the link
    /// \[m\]: from the hip for the thigh and the trunk, from the knee for the
    /// shank (MODEL.md). Must lie on the link: `0 ≤ com ≤ length`.
    pub com: f64,
}

/// A foot: a rigid sole with the ankle on it (zero ankle height), the heel
/// `heel` metres behind and the toe `toe` metres ahead of the ankle. Its
/// centre of mass is at the ankle.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Foot {
    /// Ankle-to-heel distance `b1` \[m\].
    pub heel: f64,
    /// Ankle-to-toe distance `b2` \[m\].
    pub toe: f64,
    /// Mass \[kg\] (may be zero: the paper neglects it).
    pub mass: f64,
    /// Moment of inertia about the ankle [kg·m²]; must be positive, or the
    /// swing-foot coordinate has no inertia and the SSP mass matrix is
    /// singular.
    pub inertia: f64,
}

/// One leg: thigh, shank and foot.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Leg {
    /// Thigh, hip to knee; `com` measured from the hip.
    pub thigh: Link,
    /// Shank, knee to ankle; `com` measured from the knee.
    pub shank: Link,
    /// Foot.
    pub foot: Foot,
}

/// The peak torques of the robot's six motors [N·m]: an ankle, a knee and
/// a hip (between the trunk and the thigh) on each leg, both legs alike.
///
/// MODEL.md's torques `u = [τ1..τ5, τ0]` act on its relative coordinates;
/// they are the motors' torques `m` ([`motor_torques`]): `τ1`, `τ2` the
/// stance ankle and knee, `τ4`, `τ5` the swing knee and ankle, `τ3` the
/// swing hip (`θ3 − θ0` is the swing thigh's angle to the trunk) and
/// `τ0 = −(m_stance hip + m_swing hip)` (the trunk feels both hips). A
/// limit on the hips therefore bounds `τ3` and `τ3 + τ0`, not `τ0`; so
/// bounded, the limit does not depend on which leg stands.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MotorLimits {
    /// Each ankle motor's peak torque [N·m].
    pub ankle: f64,
    /// Each knee motor's peak torque [N·m].
    pub knee: f64,
    /// Each hip motor's peak torque (trunk to thigh) [N·m].
    pub hip: f64,
}

impl MotorLimits {
    /// The same limit on every motor [N·m].
    #[must_use]
    pub fn uniform(limit: f64) -> Self {
        MotorLimits { ankle: limit, knee: limit, hip: limit }
    }

    /// The limits in the order of [`motor_torques`]: stance ankle, knee,
    /// hip, then swing hip, knee, ankle.
    #[must_use]
    pub fn per_motor(&self) -> [f64; 6] {
        [self.ankle, self.knee, self.hip, self.hip, self.knee, self.ankle]
    }

    /// `tau` (`[τ1..τ5, τ0]`) with every motor's torque clipped to its
    /// limit, each motor on its own (a motor that saturates does not change
    /// the others'). Unchanged when no motor is over its limit.
    #[must_use]
    pub fn clip(&self, tau: &[f64; 6]) -> [f64; 6] {
        clip_motors(tau, &self.per_motor())
    }
}

/// `tau` (`[τ1..τ5, τ0]`) with each motor's torque ([`motor_torques`]
/// order) clipped to `limit`; unchanged, bit for bit, when none is over.
#[must_use]
pub fn clip_motors(tau: &[f64; 6], limit: &[f64; 6]) -> [f64; 6] {
    let m = motor_torques(tau);
    if m.iter().zip(limit).all(|(m, l)| m.abs() <= *l) {
        return *tau;
    }
    let c: [f64; 6] = std::array::from_fn(|i| m[i].clamp(-limit[i], limit[i]));
    joint_torques(&c)
}

/// The six motors' torques of MODEL.md's `u = [τ1..τ5, τ0]`: stance ankle
/// `τ1`, stance knee `τ2`, stance hip `−τ3 − τ0`, swing hip `τ3`, swing
/// knee `τ4`, swing ankle `τ5` (a hip motor's torque acts on its thigh,
/// the reaction on the trunk). The power is kept: `m · ω = τ · θ̇` with
/// the motors' rates `ω = [θ̇1, θ̇2, −θ̇0, θ̇3 − θ̇0, θ̇4, θ̇5]`.
#[must_use]
pub fn motor_torques(tau: &[f64; 6]) -> [f64; 6] {
    [tau[0], tau[1], -tau[2] - tau[5], tau[2], tau[3], tau[4]]
}

/// The inverse of [`motor_torques`].
#[must_use]
pub fn joint_torques(m: &[f64; 6]) -> [f64; 6] {
    [m[0], m[1], m[3], m[4], m[5], -m[2] - m[3]]
}

/// The whole robot: trunk, two legs, and gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct RobotParams {
    /// Gravitational acceleration, along −z [m/s²].
    pub gravity: f64,
    /// Trunk (link 0); `com` measured from the hip along the trunk.
    pub trunk: Link,
    /// Left leg.
    pub left: Leg,
    /// Right leg.
    pub right: Leg,
    /// The motors' peak torques; `None` (the default when the field is
    /// left out): unlimited.
    #[cfg_attr(feature = "serde", serde(default))]
    pub motors: Option<MotorLimits>,
}

impl RobotParams {
    /// The leg on `side`.
    #[must_use]
    pub fn leg(&self, side: Side) -> &Leg {
        match side {
            Side::Left => &self.left,
            Side::Right => &self.right,
        }
    }

    /// Total mass \[kg\].
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        let leg = |l: &Leg| l.thigh.mass + l.shank.mass + l.foot.mass;
        self.trunk.mass + leg(&self.left) + leg(&self.right)
    }
}

/// Physical bounds of the robot parameters, `(lo, hi)` inclusive, checked
/// by [`Validate`]. They keep every derived quantity (total mass, `M`,
/// `M⁻¹`, energies) finite: a mass of 1e308 kg or a leg of 1e200 m
/// overflows, 1e-300 kg underflows. Listed in docs/cli.md.
pub mod bounds {
    /// Gravitational acceleration [m/s²].
    pub const GRAVITY: (f64, f64) = (0.0, 1000.0);
    /// Link (thigh, shank, trunk) length \[m\].
    pub const LENGTH: (f64, f64) = (1e-3, 10.0);
    /// Link mass \[kg\].
    pub const MASS: (f64, f64) = (1e-3, 1e4);
    /// Link moment of inertia about its CoM [kg·m²].
    pub const INERTIA: (f64, f64) = (0.0, 1e4);
    /// Foot heel and toe distances from the ankle \[m\].
    pub const FOOT_LENGTH: (f64, f64) = (1e-3, 10.0);
    /// Foot mass \[kg\] (zero allowed: the paper neglects it).
    pub const FOOT_MASS: (f64, f64) = (0.0, 1e4);
    /// Foot moment of inertia about the ankle [kg·m²] (must be positive:
    /// the swing-foot coordinate needs inertia).
    pub const FOOT_INERTIA: (f64, f64) = (1e-6, 1e4);
    /// A motor's peak torque [N·m].
    pub const MOTOR_TORQUE: (f64, f64) = (1e-6, 1e6);
}

fn within(field: &str, value: f64, (lo, hi): (f64, f64)) -> Result<(), ParamError> {
    check_range(field, value, lo, hi)
}

fn validate_link(link: &Link) -> Result<(), ParamError> {
    within("length", link.length, bounds::LENGTH)?;
    within("mass", link.mass, bounds::MASS)?;
    within("inertia", link.inertia, bounds::INERTIA)?;
    check_range("com", link.com, 0.0, link.length)
}

impl Validate for Link {
    fn validate(&self) -> Result<(), ParamError> {
        validate_link(self)
    }
}

impl Validate for Foot {
    fn validate(&self) -> Result<(), ParamError> {
        within("heel", self.heel, bounds::FOOT_LENGTH)?;
        within("toe", self.toe, bounds::FOOT_LENGTH)?;
        within("mass", self.mass, bounds::FOOT_MASS)?;
        within("inertia", self.inertia, bounds::FOOT_INERTIA)
    }
}

impl Validate for Leg {
    fn validate(&self) -> Result<(), ParamError> {
        self.thigh.validate().map_err(|e| e.within("thigh"))?;
        self.shank.validate().map_err(|e| e.within("shank"))?;
        self.foot.validate().map_err(|e| e.within("foot"))
    }
}

impl Validate for RobotParams {
    fn validate(&self) -> Result<(), ParamError> {
        within("gravity", self.gravity, bounds::GRAVITY)?;
        self.trunk.validate().map_err(|e| e.within("trunk"))?;
        let t = &self.trunk;
        if t.inertia + t.mass * t.com * t.com <= 0.0 {
            return Err(ParamError::new(
                "trunk.inertia",
                t.inertia,
                "> 0 when trunk.com = 0 (the trunk coordinate would have no inertia)",
            ));
        }
        self.left.validate().map_err(|e| e.within("left"))?;
        self.right.validate().map_err(|e| e.within("right"))?;
        if let Some(m) = &self.motors {
            m.validate().map_err(|e| e.within("motors"))?;
        }
        Ok(())
    }
}

impl Validate for MotorLimits {
    fn validate(&self) -> Result<(), ParamError> {
        within("ankle", self.ankle, bounds::MOTOR_TORQUE)?;
        within("knee", self.knee, bounds::MOTOR_TORQUE)?;
        within("hip", self.hip, bounds::MOTOR_TORQUE)
    }
}

//! The "real" robot: the nominal parameters scaled per body.

use biped_core::{ParamError, Validate, check_range};
use biped_model::{Leg, Link, RobotParams};

/// Relative errors of the real robot against the nominal model: every mass
/// and inertia of a body is multiplied by `1 + error` (the paper tests a
/// model up to 100 % off). Lengths and centre-of-mass offsets are kept, so
/// the kinematics (and the plan) are the same for both.
///
/// `all` applies to every body on top of its own error: the factor of a
/// body is `(1 + all)(1 + body)` (so a sweep over `all` is the paper's
/// "model n % off"); `legs` applies to every leg body on top of that
/// (thigh: `(1 + all)(1 + legs)(1 + thigh)`), so a map of `trunk` × `legs`
/// is the non-uniform model error.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Uncertainty {
    /// Error of every body (e.g. 1.0: the whole robot twice as heavy).
    pub all: f64,
    /// Trunk mass and inertia error (e.g. 1.0: twice as heavy).
    pub trunk: f64,
    /// Error of every leg body (thighs, shanks, feet).
    pub legs: f64,
    /// Thighs.
    pub thigh: f64,
    /// Shanks.
    pub shank: f64,
    /// Feet.
    pub foot: f64,
}

impl Uncertainty {
    /// The same relative error on every body.
    #[must_use]
    pub fn uniform(error: f64) -> Self {
        Uncertainty { all: error, ..Uncertainty::default() }
    }

    /// The real robot's parameters.
    #[must_use]
    pub fn apply(&self, p: &RobotParams) -> RobotParams {
        let k = |e: f64| (1.0 + self.all) * (1.0 + e);
        let kl = |e: f64| (1.0 + self.legs) * k(e);
        let link = |l: Link, e: f64| Link { mass: l.mass * kl(e), inertia: l.inertia * kl(e), ..l };
        let leg = |l: Leg| Leg {
            thigh: link(l.thigh, self.thigh),
            shank: link(l.shank, self.shank),
            foot: biped_model::Foot {
                mass: l.foot.mass * kl(self.foot),
                inertia: l.foot.inertia * kl(self.foot),
                ..l.foot
            },
        };
        let trunk =
            Link { mass: p.trunk.mass * k(self.trunk), inertia: p.trunk.inertia * k(self.trunk), ..p.trunk };
        RobotParams { trunk, left: leg(p.left), right: leg(p.right), ..*p }
    }
}

impl Validate for Uncertainty {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("all", self.all, -0.9, 10.0)?;
        check_range("trunk", self.trunk, -0.9, 10.0)?;
        check_range("legs", self.legs, -0.9, 10.0)?;
        check_range("thigh", self.thigh, -0.9, 10.0)?;
        check_range("shank", self.shank, -0.9, 10.0)?;
        check_range("foot", self.foot, -0.9, 10.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legs_scale_every_leg_body_and_not_the_trunk() {
        let p: RobotParams = ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap();
        let a = Uncertainty { legs: 0.5, all: 0.2, ..Uncertainty::default() }.apply(&p);
        let b =
            Uncertainty { thigh: 0.5, shank: 0.5, foot: 0.5, all: 0.2, ..Uncertainty::default() }.apply(&p);
        assert_eq!(a, b);
        assert_eq!(a.trunk.mass, p.trunk.mass * 1.2);
        assert_eq!(a.left.thigh.mass, p.left.thigh.mass * 1.2 * 1.5);
    }
}

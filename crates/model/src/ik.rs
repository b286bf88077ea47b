//! Closed-form inverse kinematics of both phases.
//!
//! Each leg is a two-link chain. For a base point `p0`, a target `p` at
//! distance `d` and links `a` (from the base) and `b`, the law of cosines
//! gives the angle `δ = acos((a² + d² − b²) / (2 a d))` between the first
//! link and the base–target line, so the first link points along
//! `atan2(p − p0) ± δ`; the second link points from the middle joint to the
//! target. The sign is the knee branch ([`KneeBend`]). These are the paper's
//! Eq. 10–12, 16–17 and 21–27 derived afresh (the printed ones are garbled,
//! see MODEL.md errata).

use crate::chain::{DspModel, SspModel};
use crate::dsp::Vector7;
use biped_core::wrap_near;
use nalgebra::{Vector2, Vector6};
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

/// Which way the knees bend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum KneeBend {
    /// Human knee: the knee lies in front (+x) of the hip–ankle line when
    /// the leg is below the hip (stance `θ2 ≥ 0`, swing `θ4 ≤ 0`).
    #[default]
    Forward,
    /// Bird knee: behind the hip–ankle line.
    Backward,
}

/// Which IK target could not be reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkTarget {
    /// The hip, from the stance (rear) ankle.
    StanceHip,
    /// The swing (front) ankle, from the hip.
    SwingAnkle,
}

impl fmt::Display for IkTarget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IkTarget::StanceHip => "hip (from the stance ankle)",
            IkTarget::SwingAnkle => "swing ankle (from the hip)",
        })
    }
}

/// An unreachable IK target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    /// Which target.
    pub target: IkTarget,
    /// Its distance from the chain's base \[m\].
    pub distance: f64,
    /// Shortest reachable distance `|a − b|` \[m\].
    pub min: f64,
    /// Longest reachable distance `a + b` \[m\].
    pub max: f64,
}

impl Unreachable {
    /// How far outside the reachable annulus the target is \[m\] (positive).
    #[must_use]
    pub fn excess(&self) -> f64 {
        if self.distance > self.max { self.distance - self.max } else { self.min - self.distance }
    }
}

impl std::error::Error for Unreachable {}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let how = if self.distance > self.max { "too far" } else { "too close" };
        write!(
            f,
            "{} is {:.6} m away, reachable is [{:.6}, {:.6}] m: {:.3e} m {how}",
            self.target,
            self.distance,
            self.min,
            self.max,
            self.excess()
        )
    }
}

/// Absolute directions `(α_a, α_b)` of a two-link chain from `base` to `target`.
///
/// `sign = +1` turns the first link counter-clockwise from the base–target
/// line. Targets within `1e-12` m outside the annulus are clamped onto it
/// (round-off of a fully stretched leg).
pub fn two_link(
    base: Vector2<f64>,
    target: Vector2<f64>,
    a: f64,
    b: f64,
    sign: f64,
    which: IkTarget,
) -> Result<(f64, f64), Unreachable> {
    let v = target - base;
    let d = v.norm();
    let (min, max) = ((a - b).abs(), a + b);
    const TOL: f64 = 1e-12;
    if !d.is_finite() || d > max + TOL || d < min - TOL || d == 0.0 {
        return Err(Unreachable { target: which, distance: d, min, max });
    }
    let cos_delta = ((a * a + d * d - b * b) / (2.0 * a * d)).clamp(-1.0, 1.0);
    let alpha_a = v.y.atan2(v.x) + sign * cos_delta.acos();
    let joint = base + biped_core::e(alpha_a) * a;
    let w = target - joint;
    Ok((alpha_a, w.y.atan2(w.x)))
}

/// SSP target: everything in world coordinates, the stance ankle at `(origin, 0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SspTarget {
    /// Hip position.
    pub hip: Vector2<f64>,
    /// Swing ankle position.
    pub swing_ankle: Vector2<f64>,
    /// Absolute angle of the swing foot `α5` (0 = flat, toe ahead).
    pub swing_foot_angle: f64,
    /// Absolute trunk angle `α0` (π/2 = upright).
    pub trunk_angle: f64,
}

/// DSP target: the rear toe at `(origin, 0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DspTarget {
    /// Rear foot angle `φ1` (0 flat, negative heel up).
    pub rear_foot_angle: f64,
    /// Hip position.
    pub hip: Vector2<f64>,
    /// Front ankle position.
    pub front_ankle: Vector2<f64>,
    /// Absolute angle of the front foot (0 flat, positive toe up).
    pub front_foot_angle: f64,
    /// Absolute trunk angle `α0`.
    pub trunk_angle: f64,
}

/// Centres of the 2π windows the joint angles are wrapped into, SSP order
/// `[θ1..θ5, θ0]`: the upright pose `(π/2, 0, π, 0, π/2, 0)`.
pub const SSP_ANGLE_CENTRES: [f64; 6] = [FRAC_PI_2, 0.0, PI, 0.0, FRAC_PI_2, 0.0];

fn signs(knee: KneeBend) -> (f64, f64) {
    // Stance leg runs ankle→knee→hip, swing leg hip→knee→ankle.
    match knee {
        KneeBend::Forward => (-1.0, 1.0),
        KneeBend::Backward => (1.0, -1.0),
    }
}

/// Joint angles from absolute segment directions, wrapped into the windows.
fn relative_angles(base: f64, a: [f64; 6]) -> [f64; 6] {
    // a = [shank, thigh, swing thigh, swing shank, swing foot, trunk]
    let raw = [a[0] - base, a[1] - a[0], a[2] - a[1], a[3] - a[2], a[4] - a[3], a[5] - a[1]];
    let mut out = [0.0; 6];
    for i in 0..6 {
        out[i] = wrap_near(raw[i], SSP_ANGLE_CENTRES[i]);
    }
    out
}

impl SspModel {
    /// Joint angles `[θ1..θ5, θ0]` that put the hip, the swing ankle, the
    /// swing foot and the trunk where `target` says.
    pub fn inverse_kinematics(
        &self,
        target: &SspTarget,
        origin: f64,
        knee: KneeBend,
    ) -> Result<Vector6<f64>, Unreachable> {
        let (s_st, s_sw) = signs(knee);
        let ankle = Vector2::new(origin, 0.0);
        let (st, sw) = (&self.stance_leg, &self.swing_leg);
        let (a1, a2) =
            two_link(ankle, target.hip, st.shank.length, st.thigh.length, s_st, IkTarget::StanceHip)?;
        let (a3, a4) = two_link(
            target.hip,
            target.swing_ankle,
            sw.thigh.length,
            sw.shank.length,
            s_sw,
            IkTarget::SwingAnkle,
        )?;
        let r = relative_angles(0.0, [a1, a2, a3, a4, target.swing_foot_angle, target.trunk_angle]);
        Ok(Vector6::from(r))
    }
}

impl DspModel {
    /// Joint angles `[φ1, θ1..θ5, θ0]` for a DSP target.
    pub fn inverse_kinematics(
        &self,
        target: &DspTarget,
        origin: f64,
        knee: KneeBend,
    ) -> Result<Vector7, Unreachable> {
        let (s_st, s_sw) = signs(knee);
        let (st, sw) = (&self.stance_leg, &self.swing_leg);
        let phi = target.rear_foot_angle;
        let ankle = Vector2::new(origin, 0.0) - biped_core::e(phi) * st.foot.toe;
        let (a1, a2) =
            two_link(ankle, target.hip, st.shank.length, st.thigh.length, s_st, IkTarget::StanceHip)?;
        let (a3, a4) = two_link(
            target.hip,
            target.front_ankle,
            sw.thigh.length,
            sw.shank.length,
            s_sw,
            IkTarget::SwingAnkle,
        )?;
        let r = relative_angles(phi, [a1, a2, a3, a4, target.front_foot_angle, target.trunk_angle]);
        Ok(Vector7::from_column_slice(&[phi, r[0], r[1], r[2], r[3], r[4], r[5]]))
    }
}

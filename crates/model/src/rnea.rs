//! An independent second formulation: recursive Newton–Euler inverse
//! dynamics written body by body from MODEL.md's point formulas.
//!
//! It shares no code with the closed-form Lagrangian of [`crate::Chain`]
//! (no coefficient vectors, no congruence), so agreement of the two on `M`,
//! `C q̇` and `G` is evidence that both are right. It is slower and
//! allocation-free but not tuned; use it for checks and for the joint
//! reaction forces it exposes.

use crate::params::RobotParams;
use biped_core::{Side, cross, e, e_perp};
use nalgebra::{SVector, Vector2};

/// Position, velocity and acceleration of a point.
#[derive(Debug, Clone, Copy)]
struct Motion {
    p: Vector2<f64>,
    v: Vector2<f64>,
    a: Vector2<f64>,
}

impl Motion {
    /// The point `d` metres along a body at angle `a` (rate `w`, acceleration `wd`) from `self`.
    fn along(&self, d: f64, ang: f64, w: f64, wd: f64) -> Motion {
        Motion {
            p: self.p + e(ang) * d,
            v: self.v + e_perp(ang) * (d * w),
            a: self.a + e_perp(ang) * (d * wd) - e(ang) * (d * w * w),
        }
    }
}

/// One moving body for the backward pass.
#[derive(Debug, Clone, Copy)]
struct NeBody {
    parent: Option<usize>,
    joint: Vector2<f64>,
    com: Motion,
    wd: f64,
    mass: f64,
    inertia: f64,
}

/// Result of the recursive Newton–Euler pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonEuler<const N: usize> {
    /// Generalized forces (joint torques; in the DSP the first entry is the
    /// torque the toe contact would have to supply).
    pub tau: SVector<f64, N>,
    /// Force of the base on the root body at the root joint \[N\] (SSP: the
    /// stance foot on the stance shank at the ankle; DSP: the ground on the
    /// rear foot at the toe).
    pub base_force: Vector2<f64>,
}

fn backward<const N: usize>(bodies: &[NeBody; N], g: f64) -> NewtonEuler<N> {
    let mut f = [Vector2::zeros(); N];
    let mut n = [0.0; N];
    for i in (0..N).rev() {
        let b = &bodies[i];
        let mut fi = (b.com.a + Vector2::new(0.0, g)) * b.mass;
        let mut ni = b.inertia * b.wd;
        for c in (i + 1)..N {
            if bodies[c].parent == Some(i) {
                fi += f[c];
                ni += n[c] + cross(&(bodies[c].joint - b.com.p), &f[c]);
            }
        }
        ni -= cross(&(b.joint - b.com.p), &fi);
        f[i] = fi;
        n[i] = ni;
    }
    NewtonEuler { tau: SVector::from(n), base_force: f[0] }
}

/// SSP inverse dynamics, `q = [θ1..θ5, θ0]`, stance ankle at the origin.
#[must_use]
pub fn ssp_inverse_dynamics(
    p: &RobotParams,
    stance: Side,
    q: &SVector<f64, 6>,
    qd: &SVector<f64, 6>,
    qdd: &SVector<f64, 6>,
) -> NewtonEuler<6> {
    let base = Motion { p: Vector2::zeros(), v: Vector2::zeros(), a: Vector2::zeros() };
    let x = SVector::<f64, 7>::from_fn(|i, _| if i == 0 { 0.0 } else { q[i - 1] });
    let xd = SVector::<f64, 7>::from_fn(|i, _| if i == 0 { 0.0 } else { qd[i - 1] });
    let xdd = SVector::<f64, 7>::from_fn(|i, _| if i == 0 { 0.0 } else { qdd[i - 1] });
    let bodies = leg_bodies(p, stance, base, &x, &xd, &xdd);
    let six: [NeBody; 6] = std::array::from_fn(|i| {
        let mut b = bodies[i + 1];
        b.parent = b.parent.and_then(|k| k.checked_sub(1));
        b
    });
    backward(&six, p.gravity)
}

/// DSP inverse dynamics of the free tree (no heel force), `q = [φ1, θ1..θ5, θ0]`,
/// rear toe at the origin.
#[must_use]
pub fn dsp_inverse_dynamics(
    p: &RobotParams,
    rear: Side,
    q: &SVector<f64, 7>,
    qd: &SVector<f64, 7>,
    qdd: &SVector<f64, 7>,
) -> NewtonEuler<7> {
    let toe = Motion { p: Vector2::zeros(), v: Vector2::zeros(), a: Vector2::zeros() };
    let bodies = leg_bodies(p, rear, toe, q, qd, qdd);
    backward(&bodies, p.gravity)
}

/// The seven bodies of the DSP tree rooted at the rear toe; with `φ1 = 0`
/// and zero rates the first one is the flat stance foot of the SSP.
fn leg_bodies(
    p: &RobotParams,
    stance: Side,
    toe: Motion,
    q: &SVector<f64, 7>,
    qd: &SVector<f64, 7>,
    qdd: &SVector<f64, 7>,
) -> [NeBody; 7] {
    let st = p.leg(stance);
    let sw = p.leg(stance.other());
    // Absolute angles, rates and accelerations (MODEL.md).
    let (f, s1, t2, t3, s4, f5) = (0, 1, 2, 3, 4, 5);
    let mut ang = [0.0; 7];
    let mut w = [0.0; 7];
    let mut wd = [0.0; 7];
    let parent_of = [None, Some(f), Some(s1), Some(t2), Some(t3), Some(s4), Some(t2)];
    for i in 0..7 {
        let (a0, w0, wd0) = parent_of[i].map_or((0.0, 0.0, 0.0), |k| (ang[k], w[k], wd[k]));
        ang[i] = a0 + q[i];
        w[i] = w0 + qd[i];
        wd[i] = wd0 + qdd[i];
    }
    let tr = 6;
    let ankle = toe.along(-st.foot.toe, ang[f], w[f], wd[f]);
    let knee1 = ankle.along(st.shank.length, ang[s1], w[s1], wd[s1]);
    let hip = knee1.along(st.thigh.length, ang[t2], w[t2], wd[t2]);
    let knee2 = hip.along(sw.thigh.length, ang[t3], w[t3], wd[t3]);
    let ankle2 = knee2.along(sw.shank.length, ang[s4], w[s4], wd[s4]);
    let body = |parent, joint: &Motion, com: Motion, i: usize, mass, inertia| NeBody {
        parent,
        joint: joint.p,
        com,
        wd: wd[i],
        mass,
        inertia,
    };
    [
        body(None, &toe, ankle, f, st.foot.mass, st.foot.inertia),
        body(
            Some(f),
            &ankle,
            knee1.along(-st.shank.com, ang[s1], w[s1], wd[s1]),
            s1,
            st.shank.mass,
            st.shank.inertia,
        ),
        body(
            Some(s1),
            &knee1,
            hip.along(-st.thigh.com, ang[t2], w[t2], wd[t2]),
            t2,
            st.thigh.mass,
            st.thigh.inertia,
        ),
        body(
            Some(t2),
            &hip,
            hip.along(sw.thigh.com, ang[t3], w[t3], wd[t3]),
            t3,
            sw.thigh.mass,
            sw.thigh.inertia,
        ),
        body(
            Some(t3),
            &knee2,
            knee2.along(sw.shank.com, ang[s4], w[s4], wd[s4]),
            s4,
            sw.shank.mass,
            sw.shank.inertia,
        ),
        body(Some(s4), &ankle2, ankle2, f5, sw.foot.mass, sw.foot.inertia),
        body(
            Some(t2),
            &hip,
            hip.along(p.trunk.com, ang[tr], w[tr], wd[tr]),
            tr,
            p.trunk.mass,
            p.trunk.inertia,
        ),
    ]
}

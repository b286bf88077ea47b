//! The reference: which sample of the plan the controllers track, in the
//! robot's contact configuration.
//!
//! The plan keeps its clock. With events, when the robot's contact comes
//! before or after the plan's switch, the plan's reference is mapped into
//! the robot's contact configuration (the same body pose and motion in the
//! coordinates of the robot's phase; [`mapped`]); a late contact is helped
//! by lowering the landing point (swing heel, front toe) at
//! `events.late_speed`, and a mismatch that lasts longer than
//! `events.max_wait` is a missed contact.

use crate::FallReason;
use biped_core::{Phase, Side, wrap_near};
use biped_gait::{Joints, Reference};
use biped_model::{Landmark, Robot, SSP_ANGLE_CENTRES, Vector5, Vector7, relabel, relabel_velocity};
use nalgebra::{Matrix2x3, Vector2, Vector3, Vector6};

/// The plan's reference `r` in the robot's contact configuration (`phase`
/// on `stance`) when the two differ because the robot's contact came early
/// or late: the same body pose and motion in the robot's coordinates.
/// `late` (the time since the plan's switch, for a contact that is late)
/// adds the motion that lowers the landing point at `speed` (SSP: the
/// swing heel, the swing foot angle kept, by the swing leg's joints; DSP:
/// the front toe, by the independent coordinates, minimum norm).
/// [`FallReason::PhaseGap`] if the mismatch is not one of the four
/// early/late cases (the plan's phase on the other leg: a whole phase
/// apart), [`FallReason::Plan`] if the lowering's direction is singular.
pub(crate) fn mapped(
    nominal: &Robot,
    r: &Reference,
    phase: Phase,
    stance: Side,
    late: Option<f64>,
    speed: f64,
) -> Result<Joints, FallReason> {
    let sum6 = |v: &Vector7| v.iter().take(6).sum::<f64>();
    let joints = match (r.joints, phase) {
        // early heel strike (same legs): the plan's SSP pose with φ1 = 0
        (Joints::Ssp { q, qd, qdd }, Phase::Dsp) if stance == r.stance => {
            let pad = |v: Vector6<f64>| Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { v[i - 1] });
            Joints::Dsp { q: pad(q), qd: pad(qd), qdd: pad(qdd) }
        }
        // late heel strike (same legs): the plan's DSP pose on a flat stance foot
        (Joints::Dsp { q, qd, qdd }, Phase::Ssp) if stance == r.stance => {
            let flat = |v: Vector7| Vector6::from_fn(|i, _| if i == 0 { v[0] + v[1] } else { v[i + 1] });
            Joints::Ssp { q: flat(q), qd: flat(qd), qdd: flat(qdd) }
        }
        // early toe touchdown (legs swap): the plan's DSP pose relabelled,
        // the front foot's small angle absorbed by the new stance ankle
        (Joints::Dsp { q, qd, qdd }, Phase::Ssp) if stance == r.stance.other() => {
            let theta = |v: Vector7| Vector6::from_fn(|i, _| v[i + 1]);
            let mut q6 = relabel(&theta(q));
            q6[0] = wrap_near(q6[0] + wrap_near(sum6(&q), 0.0), SSP_ANGLE_CENTRES[0]);
            let mut qd6 = relabel_velocity(&theta(qd));
            qd6[0] += sum6(&qd);
            let mut qdd6 = relabel_velocity(&theta(qdd));
            qdd6[0] += sum6(&qdd);
            Joints::Ssp { q: q6, qd: qd6, qdd: qdd6 }
        }
        // late toe touchdown (legs swap back): the plan's SSP pose in the
        // DSP chain rooted at the old rear toe, φ1 the swing foot's angle
        (Joints::Ssp { q, qd, qdd }, Phase::Dsp) if stance == r.stance.other() => {
            let m = nominal.ssp(r.stance);
            let foot = wrap_near(m.body_angle(biped_model::Body::SwingFoot, &q), 0.0);
            let (t, td, tdd) = (relabel(&q), relabel_velocity(&qd), relabel_velocity(&qdd));
            let rate = |v: &Vector6<f64>| v.iter().take(5).sum::<f64>();
            let with =
                |first: f64, v: Vector6<f64>| Vector7::from_fn(|i, _| if i == 0 { first } else { v[i - 1] });
            Joints::Dsp { q: with(foot, t), qd: with(rate(&qd), td), qdd: with(rate(&qdd), tdd) }
        }
        (j, _) if r.phase == phase && r.stance == stance => j,
        // the plan's phase on the other leg: the robot a whole phase ahead
        // of it (or behind), which no mapping bridges
        _ => return Err(FallReason::PhaseGap { robot: phase, plan: r.phase }),
    };
    match late {
        Some(tau) => lower(nominal, stance, joints, tau, speed).ok_or(FallReason::Plan),
        None => Ok(joints),
    }
}

/// `joints` plus the motion over `tau` seconds that lowers the landing
/// point at `speed`.
fn lower(nominal: &Robot, stance: Side, joints: Joints, tau: f64, speed: f64) -> Option<Joints> {
    match joints {
        Joints::Ssp { q, qd, qdd } => {
            let m = nominal.ssp(stance);
            let j = m.landmark_jacobian(Landmark::SwingHeel, &q);
            // unknowns θ3, θ4, θ5: heel height rate −speed, foot angle rate 0
            let a = Matrix2x3::new(j[(1, 2)], j[(1, 3)], j[(1, 4)], 1.0, 1.0, 1.0);
            let x: Vector3<f64> =
                a.transpose() * (a * a.transpose()).try_inverse()? * Vector2::new(-speed, 0.0);
            let dir = Vector6::new(0.0, 0.0, x[0], x[1], x[2], 0.0);
            Some(Joints::Ssp { q: q + dir * tau, qd: qd + dir, qdd })
        }
        Joints::Dsp { q, qd, qdd } => {
            let m = nominal.dsp(stance);
            let psi = m.orthogonal_complement(&q)?;
            let jz = m.landmark_jacobian(Landmark::SwingToe, &q).row(1).into_owned();
            let g = jz * psi;
            let n2 = g.norm_squared();
            if !(n2 > 1e-12) {
                return None;
            }
            let beta: Vector5 = g.transpose() * (-speed / n2);
            let dir: Vector7 = psi * beta;
            Some(Joints::Dsp { q: q + dir * tau, qd: qd + dir, qdd })
        }
    }
}

/// The robot's own phase extended past its planned end: `last` (the plan's
/// last sample of that phase, `since` seconds ago) moved on at its
/// velocity, acceleration dropped, plus the motion that lowers the landing
/// point (`lower` over `late` seconds at `speed`).
pub(crate) fn extended(
    nominal: &Robot,
    last: &Reference,
    since: f64,
    stance: Side,
    late: f64,
    speed: f64,
) -> Option<Joints> {
    let joints = match last.joints {
        Joints::Ssp { q, qd, .. } => Joints::Ssp { q: q + qd * since, qd, qdd: Vector6::zeros() },
        Joints::Dsp { q, qd, .. } => Joints::Dsp { q: q + qd * since, qd, qdd: Vector7::zeros() },
    };
    lower(nominal, stance, joints, late, speed)
}

/// Whether the reference `r` is for the plant's phase and stance.
pub(crate) fn matches(r: &Reference, phase: Phase, stance: Side) -> bool {
    r.phase == phase && r.stance == stance
}

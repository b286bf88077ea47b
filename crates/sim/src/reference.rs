//! The reference clock: which sample of the plan the controllers track.
//!
//! With scheduled switching the clock is the plan's. With events the plan
//! is re-timed to follow the robot: the reference switches phase when the
//! robot does (an early contact skips the rest of the plan's phase); when
//! the plan's phase is over and the robot's contact has not come, the
//! reference holds the phase's last sample, extrapolated with its velocity
//! plus a small motion that brings the landing point (swing heel, front
//! toe) down at `events.late_speed`, for at most `events.max_wait`.

use biped_core::{Phase, Side};
use biped_gait::{GaitPlan, Joints, Reference};
use biped_model::{Landmark, Robot, Vector5, Vector7};
use nalgebra::{Matrix2x3, Vector2, Vector3, Vector6};

/// A phase segment of the plan at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Segment {
    /// First sample index.
    pub(crate) start: usize,
    /// The plan's instant of the switch into it [s].
    pub(crate) planned_t: f64,
    pub(crate) phase: Phase,
}

/// The plan's phase segments at period `dt` (sample `j` at `j·dt`).
pub(crate) fn segments(plan: &GaitPlan, dt: f64) -> Vec<Segment> {
    let phase = |j: usize| plan.phase_at(j as f64 * dt).1;
    let mut v = vec![Segment { start: 0, planned_t: 0.0, phase: phase(0) }];
    for (t, p) in plan.switches() {
        // the first sample at or after t whose phase is p
        let mut j = ((t / dt).floor() as usize).saturating_sub(1);
        while j as f64 * dt < t + dt && !(phase(j) == p && (j == 0 || phase(j - 1) != p)) {
            j += 1;
        }
        v.push(Segment { start: j, planned_t: t, phase: p });
    }
    v
}

/// The reference clock: plan sample `j = k + offset` at control sample `k`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Clock {
    pub(crate) offset: isize,
    /// Samples waited for a late contact (0: not waiting).
    pub(crate) waited: usize,
}

impl Clock {
    pub(crate) fn index(&self, k: usize) -> isize {
        k as isize + self.offset
    }
}

/// The late-contact reference: `r` (the last sample of the plan's phase)
/// extrapolated over `tau` seconds with its velocity plus the motion that
/// lowers the landing point at `speed` (SSP: the swing heel, the swing foot
/// angle kept, by the swing leg's joints; DSP: the front toe, by the
/// independent coordinates, minimum norm). `None` if the direction is
/// singular.
pub(crate) fn late(nominal: &Robot, r: &Reference, tau: f64, speed: f64) -> Option<Joints> {
    match r.joints {
        Joints::Ssp { q, qd, .. } => {
            let m = nominal.ssp(r.stance);
            let j = m.landmark_jacobian(Landmark::SwingHeel, &q);
            // unknowns θ3, θ4, θ5: heel height rate −speed, foot angle rate 0
            let a = Matrix2x3::new(j[(1, 2)], j[(1, 3)], j[(1, 4)], 1.0, 1.0, 1.0);
            let x: Vector3<f64> =
                a.transpose() * (a * a.transpose()).try_inverse()? * Vector2::new(-speed, 0.0);
            let dir = Vector6::new(0.0, 0.0, x[0], x[1], x[2], 0.0);
            let v = qd + dir;
            Some(Joints::Ssp { q: q + v * tau, qd: v, qdd: Vector6::zeros() })
        }
        Joints::Dsp { q, qd, .. } => {
            let m = nominal.dsp(r.stance);
            let psi = m.orthogonal_complement(&q)?;
            let jz = m.landmark_jacobian(Landmark::SwingToe, &q).row(1).into_owned();
            let g = jz * psi;
            let n2 = g.norm_squared();
            if !(n2 > 1e-12) {
                return None;
            }
            let beta: Vector5 = g.transpose() * (-speed / n2);
            let dir: Vector7 = psi * beta;
            let v = qd + dir;
            Some(Joints::Dsp { q: q + v * tau, qd: v, qdd: Vector7::zeros() })
        }
    }
}

/// Whether the reference `r` is for the plant's phase and stance.
pub(crate) fn matches(r: &Reference, phase: Phase, stance: Side) -> bool {
    r.phase == phase && r.stance == stance
}

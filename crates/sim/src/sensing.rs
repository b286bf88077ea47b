//! Sensing and actuation: what the controllers see (seeded measurement
//! noise), what the motors apply (delay line, torque limits), and the
//! setpoint blend after a phase switch.

use crate::noise::Gaussian;
use crate::settings::{MAX_DELAY, Noise};
use biped_control::{Setpoint, State};
use biped_core::Side;
use biped_model::{MotorLimits, relabel_torque};
use nalgebra::Vector6;

/// Measurement noise on angles and rates.
#[derive(Debug, Clone)]
pub(crate) struct Sensor {
    noise: Option<(Gaussian, Noise)>,
}

impl Sensor {
    pub(crate) fn new(noise: Option<Noise>) -> Self {
        Sensor { noise: noise.map(|n| (Gaussian::new(n.seed), n)) }
    }

    /// A measured angle (`position`) or rate from the true value.
    pub(crate) fn measure(&mut self, x: f64, position: bool) -> f64 {
        match &mut self.noise {
            Some((g, n)) => x + g.sample() * if position { n.position } else { n.velocity },
            None => x,
        }
    }
}

/// A motor is at its limit when its torque is within this fraction of it
/// (a guard that saturates a motor puts it there up to rounding).
pub const AT_LIMIT: f64 = 1e-9;

/// The motors: a delay line of commands and the torque limits. Commands
/// are stored with the stance leg they were computed for, so that a delayed
/// command applied after the legs swapped drives the same physical motors
/// ([`relabel_torque`]).
#[derive(Debug, Clone)]
pub(crate) struct Actuator {
    /// Last commands, the newest at `(commands − 1) % len`.
    line: [(Side, [f64; 6]); MAX_DELAY + 1],
    commands: usize,
    delay: usize,
    limit: Option<MotorLimits>,
    /// Whether the last applied torque had a motor at its limit (clipped,
    /// or within [`AT_LIMIT`] of it).
    pub(crate) at_limit: bool,
}

impl Actuator {
    pub(crate) fn new(delay: usize, limit: Option<MotorLimits>) -> Self {
        Actuator { line: [(Side::Left, [0.0; 6]); MAX_DELAY + 1], commands: 0, delay, limit, at_limit: false }
    }

    /// The motors' limits ([`MotorLimits::per_motor`] order) divided by
    /// `a` (for a guard that judges `u/a` on a model `1/a` times the robot).
    pub(crate) fn limits_over(&self, a: f64) -> Option<[f64; 6]> {
        self.limit.map(|l| l.per_motor().map(|x| x / a))
    }

    /// The torque applied over this period for a robot standing on
    /// `stance`: the command of `delay` samples ago (the first one before
    /// that), in this stance's labelling, each motor clipped to its limit.
    pub(crate) fn apply(&mut self, stance: Side, command: [f64; 6]) -> [f64; 6] {
        let len = MAX_DELAY + 1;
        self.line[self.commands % len] = (stance, command);
        self.commands += 1;
        let age = self.delay.min(self.commands - 1);
        let (side, mut u) = self.line[(self.commands - 1 - age) % len];
        if side != stance {
            u = relabel_torque(&Vector6::from(u)).into();
        }
        self.at_limit = false;
        if let Some(limit) = &self.limit {
            u = limit.clip(&u);
            let m = biped_model::motor_torques(&u);
            self.at_limit = m.iter().zip(limit.per_motor()).any(|(m, l)| m.abs() >= l * (1.0 - AT_LIMIT));
        }
        u
    }
}

/// The setpoint offset that starts at the measured error after a phase
/// switch and fades out smoothly: `o(t) = (e0 + ė0 t) s(t/T)` with the
/// quintic `s(τ) = 1 − 10τ³ + 15τ⁴ − 6τ⁵` (so `o(0) = e0`, `ȯ(0) = ė0`,
/// and `o`, `ȯ`, `ö` vanish at `T`).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Blend {
    pending: bool,
    active: bool,
    t0: f64,
    e0: [f64; 6],
    ed0: [f64; 6],
}

impl Blend {
    /// Arms the blend at a phase switch (if blending is on).
    pub(crate) fn arm(len: f64) -> Self {
        Blend { pending: len > 0.0, ..Blend::default() }
    }

    /// Offset, rate and acceleration of coordinate `i` at `t` for length `len`.
    fn offset(&self, t: f64, len: f64, i: usize) -> (f64, f64, f64) {
        let tau = (t - self.t0) / len;
        if !self.active || tau >= 1.0 {
            return (0.0, 0.0, 0.0);
        }
        let dt = t - self.t0;
        let s = 1.0 - tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let s1 = -30.0 * tau * tau * (1.0 - tau).powi(2) / len;
        let s2 = -60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (len * len);
        let base = self.e0[i] + self.ed0[i] * dt;
        (base * s, self.ed0[i] * s + base * s1, 2.0 * self.ed0[i] * s1 + base * s2)
    }

    /// The setpoint with the post-switch offset of length `len`; arms the
    /// offset at the first sample after a switch from the measured error.
    pub(crate) fn apply<const N: usize>(
        &mut self,
        t: f64,
        len: f64,
        mut sp: Setpoint<N>,
        x: &State<N>,
    ) -> Setpoint<N> {
        if len <= 0.0 {
            return sp;
        }
        if self.pending {
            for i in 0..N {
                self.e0[i] = x.q[i] - sp.q[i];
                self.ed0[i] = x.qd[i] - sp.qd[i];
            }
            self.t0 = t;
            self.pending = false;
            self.active = true;
        }
        for i in 0..N {
            let (o, od, odd) = self.offset(t, len, i);
            sp.q[i] += o;
            sp.qd[i] += od;
            sp.qdd[i] += odd;
        }
        sp
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The setpoint blend starts at the error and its rate, and it and its
    /// two derivatives vanish at the end (finite differences agree).
    #[test]
    fn blend_offset_starts_at_the_error_and_fades_out_smoothly() {
        let b = Blend { pending: false, active: true, t0: 1.0, e0: [0.02; 6], ed0: [-0.3; 6] };
        let len = 0.2;
        let (o, od, odd) = b.offset(1.0, len, 0);
        assert!((o - 0.02).abs() < 1e-15 && (od + 0.3).abs() < 1e-15, "{o} {od} {odd}");
        let end = b.offset(1.0 + len * (1.0 - 1e-9), len, 3);
        assert!(end.0.abs() < 1e-12 && end.1.abs() < 1e-9 && end.2.abs() < 1e-6, "{end:?}");
        assert_eq!(b.offset(1.0 + 2.0 * len, len, 0), (0.0, 0.0, 0.0));
        let h = 1e-6;
        for t in [1.03, 1.1, 1.17] {
            let (p, m) = (b.offset(t + h, len, 1), b.offset(t - h, len, 1));
            let c = b.offset(t, len, 1);
            assert!(((p.0 - m.0) / (2.0 * h) - c.1).abs() < 1e-6);
            assert!(((p.1 - m.1) / (2.0 * h) - c.2).abs() < 1e-4);
        }
    }

    /// A delayed command keeps driving the same physical motors when the
    /// legs swap in between.
    #[test]
    fn delayed_commands_follow_the_leg_swap() {
        let mut a = Actuator::new(1, None);
        let c0 = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(a.apply(Side::Left, c0), c0);
        let applied = a.apply(Side::Right, [0.0; 6]);
        assert_eq!(applied, <[f64; 6]>::from(relabel_torque(&Vector6::from(c0))));
    }
}

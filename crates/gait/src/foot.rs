//! Foot and hip trajectories through the paper's break points (Eq. 3–8).

use crate::spline::{Knot, QuinticSpline, SplineError, periodic_states};
use crate::{GaitError, GaitParams};
use biped_core::{Side, e, e_perp};
use nalgebra::Vector2;

/// How a foot touches the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Contact {
    /// Flat on the ground, at rest.
    Flat,
    /// Pivoting on its toe (rear foot in double support).
    Toe,
    /// In the air (swing).
    Air,
    /// Pivoting on its heel (front foot in double support).
    Heel,
}

/// Position, velocity and acceleration of an ankle and its foot angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootState {
    /// Ankle position, velocity, acceleration (world frame).
    pub ankle: [Vector2<f64>; 3],
    /// Foot angle (0 flat, positive toe up), rate, acceleration.
    pub angle: [f64; 3],
    /// Contact state.
    pub contact: Contact,
}

/// One foot's motion from flat at `x_start` to flat at `x_end`: toe pivot
/// during the double support of cycle `k`, swing in its single support,
/// heel pivot in the double support of cycle `k + 1`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Swing {
    pub(crate) side: Side,
    pub(crate) x_start: f64,
    pub(crate) x_end: f64,
    /// Start of the motion, `k Tc`.
    pub(crate) t0: f64,
    pub(crate) lift: f64,
    pub(crate) strike: f64,
    pub(crate) t1: f64,
    heel: f64,
    toe: f64,
    angle: QuinticSpline,
    x: QuinticSpline,
    z: QuinticSpline,
    /// Shifts of the air path along x (step changes, base time).
    pub(crate) shifts: Vec<crate::step::Ramp>,
    /// Raises of the air path along z (step changes, base time).
    pub(crate) raises: Vec<crate::step::Bump>,
    /// Re-targeted air paths along x (step changes, in the plan's time):
    /// the last one begun is the ankle's x until its landing.
    pub(crate) retargets: Vec<Retarget>,
}

/// The swing ankle's x re-targeted by a step change
/// ([`crate::SwingPath::Retargeted`]): from `a` to the landing `b` (the
/// plan's time, after the change's clock warp), the quintic `x` from the
/// ankle's state at `a` to its state at the moved heel strike.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Retarget {
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) x: QuinticSpline,
}

fn pivot(contact: Vector2<f64>, arm: f64, th: [f64; 3]) -> [Vector2<f64>; 3] {
    // ankle = contact + arm e(θ): arm = −b2 about the toe, +b1 about the heel
    let (u, n) = (e(th[0]), e_perp(th[0]));
    [contact + u * arm, n * (arm * th[1]), (n * th[2] - u * (th[1] * th[1])) * arm]
}

fn spline(knots: &[Knot], what: &'static str) -> Result<QuinticSpline, GaitError> {
    QuinticSpline::new(knots).map_err(|source: SplineError| GaitError::Spline { what, source })
}

impl Swing {
    pub(crate) fn new(
        p: &GaitParams,
        side: Side,
        k: i64,
        x_start: f64,
        heel: f64,
        toe: f64,
    ) -> Result<Self, GaitError> {
        let tc = p.cycle;
        let t0 = k as f64 * tc;
        let (lift, strike, t1) = (t0 + p.double_support, t0 + tc, t0 + tc + p.double_support);
        let x_end = x_start + 2.0 * p.step;
        // The foot is momentarily at rest (θ̇ = θ̈ = 0) at lift-off and at heel
        // strike: each piece is then a rest-to-rest quintic, monotone, so q_b
        // and q_e are the extremes of the angle (a C⁴ spline through the same
        // points over-rotates by about 80 %), and the ankle leaves and reaches
        // the ground with zero velocity and acceleration (docs/gait.md).
        let rest = |t, y| Knot::clamped(t, y, 0.0, 0.0);
        // the front foot comes flat at `landing.toe_rate` (0: at rest)
        let flat_rate = if p.landing.toe_rate == 0.0 { 0.0 } else { -p.landing.toe_rate };
        let angle = spline(
            &[
                Knot::clamped(t0, 0.0, 0.0, 0.0),
                rest(lift, p.lift_angle),
                rest(strike, p.strike_angle),
                Knot::clamped(t1, 0.0, flat_rate, 0.0),
            ],
            "foot angle",
        )?;
        let off = pivot(Vector2::new(x_start + toe, 0.0), -toe, angle.eval(lift));
        let on = pivot(Vector2::new(x_end - heel, 0.0), heel, angle.eval(strike));
        let t_top = t0 + p.t_max;
        let x_top = x_start + p.x_max;
        if !(x_top > off[0].x && x_top < on[0].x) {
            return Err(GaitError::Infeasible {
                t: t_top,
                what: format!(
                    "x_max puts the swing ankle at {x_top:.4} m, outside its lift-off {:.4} m and strike {:.4} m",
                    off[0].x, on[0].x
                ),
            });
        }
        if !(p.z_max > off[0].y && p.z_max > on[0].y) {
            return Err(GaitError::Infeasible {
                t: t_top,
                what: format!(
                    "z_max = {} m is not above the lift-off ({:.4} m) and strike ({:.4} m) ankle heights",
                    p.z_max, off[0].y, on[0].y
                ),
            });
        }
        // At the top: forward velocity the weighted harmonic mean of the two
        // chord slopes (Fritsch–Butland) and zero acceleration, so that each
        // piece is monotone and the ankle never moves backwards (solving the
        // acceleration for continuous jerk instead makes it dip back by 7 mm/s
        // with the paper's break points; docs/gait.md).
        let (h1, h2) = (t_top - lift, strike - t_top);
        let (d1, d2) = ((x_top - off[0].x) / h1, (on[0].x - x_top) / h2);
        let v_top = 3.0 * (h1 + h2) / ((2.0 * h2 + h1) / d1 + (h2 + 2.0 * h1) / d2);
        let x = spline(
            &[
                Knot::clamped(lift, off[0].x, off[1].x, off[2].x),
                Knot::clamped(t_top, x_top, v_top, 0.0),
                Knot::clamped(strike, on[0].x, on[1].x, on[2].x),
            ],
            "ankle x",
        )?;
        let z = spline(
            &[
                Knot::clamped(lift, off[0].y, off[1].y, off[2].y),
                Knot { t: t_top, y: p.z_max, v: Some(0.0), a: None },
                // the heel reaches the floor moving down at `landing.heel_speed` (0: at rest)
                Knot::clamped(strike, on[0].y, on[1].y - p.landing.heel_speed, on[2].y),
            ],
            "ankle z",
        )?;
        Ok(Swing {
            side,
            x_start,
            x_end,
            t0,
            lift,
            strike,
            t1,
            heel,
            toe,
            angle,
            x,
            z,
            shifts: Vec::new(),
            raises: Vec::new(),
            retargets: Vec::new(),
        })
    }

    /// The height of the ankle's air path at base time `t` (any earlier
    /// raises included).
    pub(crate) fn air_height(&self, t: f64) -> f64 {
        self.z.eval(t)[0] + crate::step::raised(&self.raises, t)[0]
    }

    /// The ankle `[x, ẋ, ẍ]` along x at the heel strike (the heel pivot's
    /// start, at `x_end`).
    pub(crate) fn strike_ankle_x(&self) -> [f64; 3] {
        let on = pivot(Vector2::new(self.x_end - self.heel, 0.0), self.heel, self.angle.eval(self.strike));
        [on[0].x, on[1].x, on[2].x]
    }

    /// Moves the landing `delta` further along x, the ankle's x in the air
    /// re-targeted from `start` = `[x, ẋ, ẍ]` at the plan's time `a` to the
    /// moved heel strike at the plan's time `b` ([`Retarget`]).
    pub(crate) fn retarget(&mut self, a: f64, b: f64, start: [f64; 3], delta: f64) -> Result<(), GaitError> {
        self.x_end += delta;
        let end = self.strike_ankle_x();
        let x = spline(
            &[Knot::clamped(a, start[0], start[1], start[2]), Knot::clamped(b, end[0], end[1], end[2])],
            "re-targeted ankle x",
        )?;
        self.retargets.push(Retarget { a, b, x });
        Ok(())
    }

    /// `f`, this foot's state at the plan's time `s`, with the ankle's x
    /// of the re-target in force if the foot is in the air.
    pub(crate) fn retargeted(&self, mut f: FootState, s: f64) -> FootState {
        if f.contact != Contact::Air {
            return f;
        }
        if let Some(r) = self.retargets.iter().rev().find(|r| r.a <= s && s < r.b) {
            let x = r.x.eval(s);
            for (i, v) in x.iter().enumerate() {
                f.ankle[i].x = *v;
            }
        }
        f
    }

    /// The foot at time `t` (flat before and after its motion).
    pub(crate) fn state(&self, t: f64) -> FootState {
        let zero = Vector2::zeros();
        if t <= self.t0 || t >= self.t1 {
            let x = if t <= self.t0 { self.x_start } else { self.x_end };
            return FootState {
                ankle: [Vector2::new(x, 0.0), zero, zero],
                angle: [0.0; 3],
                contact: Contact::Flat,
            };
        }
        let th = self.angle.eval(t);
        if t < self.lift {
            FootState {
                ankle: pivot(Vector2::new(self.x_start + self.toe, 0.0), -self.toe, th),
                angle: th,
                contact: Contact::Toe,
            }
        } else if t < self.strike {
            let (x, z, d) = (self.x.eval(t), self.z.eval(t), crate::step::shifted(&self.shifts, t));
            let x = [x[0] + d[0], x[1] + d[1], x[2] + d[2]];
            let r = crate::step::raised(&self.raises, t);
            let z = [z[0] + r[0], z[1] + r[1], z[2] + r[2]];
            FootState {
                ankle: [Vector2::new(x[0], z[0]), Vector2::new(x[1], z[1]), Vector2::new(x[2], z[2])],
                angle: th,
                contact: Contact::Air,
            }
        } else {
            FootState {
                ankle: pivot(Vector2::new(self.x_end - self.heel, 0.0), self.heel, th),
                angle: th,
                contact: Contact::Heel,
            }
        }
    }
}

/// The hip's horizontal motion (Eq. 6, 8): C⁴ quintic spline through
/// `(k−1)D_s + D_ed` at `kTc` and `kD_s − D_sd` at `kTc + Td`, periodic in
/// velocity and acceleration (its knot derivatives are those of the
/// periodic spline of one cycle, repeated).
pub(crate) fn hip_spline(p: &GaitParams, cycles: usize) -> Result<QuinticSpline, GaitError> {
    let (tc, td, ds) = (p.cycle, p.double_support, p.step);
    let st = periodic_states(&[0.0, td, tc], &[-ds + p.hip_ahead, -p.hip_behind], ds)
        .map_err(|source| GaitError::Spline { what: "hip x", source })?;
    let mut knots = Vec::with_capacity(2 * cycles + 1);
    for k in 0..=cycles {
        let off = k as f64;
        knots.push(Knot::clamped(off * tc, st[0][0] + off * ds, st[0][1], st[0][2]));
        if k < cycles {
            knots.push(Knot::clamped(off * tc + td, st[1][0] + off * ds, st[1][1], st[1][2]));
        }
    }
    spline(&knots, "hip x")
}

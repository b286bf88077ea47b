//! Step adjustment (beyond the paper): the current swing lands earlier and
//! elsewhere than planned, and the rest of the walk follows.
//!
//! A step change made at `t` in a single support has two parts, both smooth
//! (the reference stays C² at `t` and everywhere after):
//!
//! - **timing**: the plan's clock runs faster (or slower) from `t` to the
//!   new landing `t_l`, so that the heel strike the plan had at `t_s` comes
//!   at `t_l`, and everything after it comes `t_s − t_l` earlier (later,
//!   if negative). The clock map `σ(s)` from the new plan's time `s` to the
//!   old one's is the identity before `t`, `s + (t_s − t_l)` after `t_l`,
//!   and between them the quintic with `σ' = 1`, `σ'' = 0` at both ends
//!   (its rate is extreme halfway: `1 + 15/8 · (t_s − t_l)/(t_l − t)`; a
//!   later landing is refused if that falls below [`MIN_STEP_RATE`]). The
//!   feet and the hip keep their paths: they travel them faster (slower).
//! - **location**: the swing foot lands `Δ` further along x. Its ankle path
//!   gets `Δ·r(σ)` added (and, where it is low, a raise that keeps it
//!   clear of the floor: [`StepChange::clearance`]), `r` the rest-to-rest quintic ramp from 0 at `t` to
//!   1 at the (old) heel strike ([`SwingPath::Shifted`], the default), or
//!   its x is a quintic in the plan's time from its state at `t` to the
//!   moved heel strike's ([`SwingPath::Retargeted`]); the hip gets the same ramp, ending with the
//!   next double support; the next swing of the current stance foot lands
//!   `Δ` further too (ramped over its air phase), and every later step is
//!   translated by `Δ`. The joint references of a translated step are the
//!   old ones: only the two steps that change length are new.
//!
//! The CoM is then re-planned from `t` as in [`GaitPlan::replanned_from`],
//! on the old desired ZMP carried over to the new clock and moved by `Δ`
//! from the next double support on (linearly over it, as the plan's own
//! ZMP moves from foot to foot).

use crate::lipm::LipmSolution;
use crate::spline::QuinticSpline;
use crate::{GaitError, GaitPlan};
use biped_core::{Phase, check_range};

/// The quintic rest-to-rest step `10u³ − 15u⁴ + 6u⁵` and its first two
/// derivatives in `u`.
fn smoothstep(u: f64) -> [f64; 3] {
    let u = u.clamp(0.0, 1.0);
    let (u2, u3) = (u * u, u * u * u);
    [
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - 2.0 * u + u2),
        60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
    ]
}

/// A smooth change of the plan's clock (docs/robust.md, section 7): old time
/// `σ(s)` of the new plan's time `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Warp {
    /// Where it starts (`σ = s` before) \[s\].
    pub(crate) a: f64,
    /// Where it ends (`σ = s + gain` after) \[s\].
    pub(crate) b: f64,
    /// How much the old clock gains \[s\].
    pub(crate) gain: f64,
}

impl Warp {
    /// `[σ, σ', σ'']` at `s`.
    pub(crate) fn eval(&self, s: f64) -> [f64; 3] {
        if s <= self.a {
            return [s, 1.0, 0.0];
        }
        if s >= self.b {
            return [s + self.gain, 1.0, 0.0];
        }
        let h = self.b - self.a;
        let [r, rd, rdd] = smoothstep((s - self.a) / h);
        [s + self.gain * r, 1.0 + self.gain * rd / h, self.gain * rdd / (h * h)]
    }

    /// The new time `s` at which the old clock reads `u` (the map is
    /// strictly increasing: bisection to a few ulps).
    pub(crate) fn inverse(&self, u: f64) -> f64 {
        if u <= self.a {
            return u;
        }
        if u >= self.b + self.gain {
            return u - self.gain;
        }
        let (mut lo, mut hi) = (self.a, self.b);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.eval(mid)[0] < u {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// A smooth shift of a path along x by `delta` \[m\], in the base plan's
/// time: 0 before `a`, `delta` after `b`, the rest-to-rest quintic between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ramp {
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) delta: f64,
}

impl Ramp {
    /// A constant shift.
    pub(crate) fn constant(delta: f64) -> Self {
        Ramp { a: f64::NEG_INFINITY, b: f64::NEG_INFINITY, delta }
    }

    /// `[x, ẋ, ẍ]` of the shift at base time `u`.
    pub(crate) fn eval(&self, u: f64) -> [f64; 3] {
        if u >= self.b {
            return [self.delta, 0.0, 0.0];
        }
        if u <= self.a {
            return [0.0; 3];
        }
        let h = self.b - self.a;
        let [r, rd, rdd] = smoothstep((u - self.a) / h);
        [self.delta * r, self.delta * rd / h, self.delta * rdd / (h * h)]
    }
}

/// A smooth raise of the swing's air path by up to `height` \[m\], in the
/// base plan's time: `height · 64 u³ (1 − u)³` of `u = (t − a)/(b − a)`,
/// so the path, its velocity and acceleration are unchanged at both ends
/// (the landing's heel speed is the plan's) and it peaks halfway.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bump {
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) height: f64,
}

impl Bump {
    /// `[z, ż, z̈]` of the raise at base time `u`.
    pub(crate) fn eval(&self, u: f64) -> [f64; 3] {
        if u <= self.a || u >= self.b || self.height == 0.0 {
            return [0.0; 3];
        }
        let h = self.b - self.a;
        let v = (u - self.a) / h;
        let w = 1.0 - v;
        let f = 64.0 * v * v * v * w * w * w;
        let fd = 192.0 * v * v * w * w * (1.0 - 2.0 * v);
        let fdd = 384.0 * v * w * ((1.0 - 2.0 * v) * (1.0 - 2.0 * v) - v * w);
        [self.height * f, self.height * fd / h, self.height * fdd / (h * h)]
    }
}

/// The sum of the raises at base time `u`.
pub(crate) fn raised(bumps: &[Bump], u: f64) -> [f64; 3] {
    summed(bumps.iter().map(|b| b.eval(u)))
}

/// The hip after a step change: from the landing `b` on (the plan's time)
/// it keeps the base plan's offset from the CoM, at the step's re-planned
/// CoM, so that the body moves with its CoM instead of the trunk leaning
/// alone; from the change `a` to `b` it is the quintic `bridge` from the old
/// hip's state to that one.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct HipFollow {
    pub(crate) a: f64,
    pub(crate) b: f64,
    pub(crate) com: LipmSolution,
    pub(crate) bridge: Option<QuinticSpline>,
}

/// The sum of the shifts at base time `u`.
pub(crate) fn shifted(ramps: &[Ramp], u: f64) -> [f64; 3] {
    summed(ramps.iter().map(|r| r.eval(u)))
}

/// The sum of `[x, ẋ, ẍ]` terms, in order.
fn summed(terms: impl Iterator<Item = [f64; 3]>) -> [f64; 3] {
    terms.fold([0.0; 3], |acc, v| [acc[0] + v[0], acc[1] + v[1], acc[2] + v[2]])
}

/// A step change ([`GaitPlan::stepped_from`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepChange {
    /// When the swing heel lands (the plan's new heel strike) \[s\].
    pub landing: f64,
    /// How much further along x it lands than planned \[m\] (negative:
    /// shorter).
    pub shift: f64,
    /// Least height \[m\] of the swing ankle halfway (in the plan's time)
    /// from the change to the landing, above its height at the landing: a
    /// swing that is already low when its step is lengthened would travel
    /// the extra length just above the floor, where a robot lagging behind
    /// the faster clock strikes early and short. If the path is lower there
    /// it is raised by a bump `H · 64 u³ (1 − u)³` over the rest of the
    /// swing (`u` from 0 at the change to 1 at the landing), which keeps
    /// the path, its velocity and acceleration at both ends (0: the path's
    /// own height).
    pub clearance: f64,
}

/// Where a step change puts the desired centre of pressure after the
/// landing ([`GaitPlan::stepped_from_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum StepCop {
    /// The plan's own, moved with the support (the default): the plateau
    /// held to the landing takes the whole capture.
    #[default]
    Plan,
    /// The plan's own plus an offset `b` held from the landing to the end
    /// of the next double support and ramped out linearly over the next
    /// single support, `b` chosen (in 5 mm steps within ±0.5 m) so that
    /// the desired centre of pressure stays furthest inside the support of
    /// the changed steps from the change to [`crate::MARGIN_AFTER`] after
    /// the next double support, before and after the landing alike
    /// ([`GaitPlan::stepped_spans`]; 5 ms samples, not within 2 ms of a
    /// support switch): the new footholds share the capture, as the
    /// pendulum's capture bound lets them ([`crate::capture`]).
    Balanced,
}

/// How the changed swing's ankle travels along x to the moved landing
/// ([`GaitPlan::stepped_from_with`]; its height is the plan's path on the
/// changed clock either way, raised by [`StepChange::clearance`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SwingPath {
    /// The plan's air path on the changed clock, plus the shift ramped in
    /// by the rest-to-rest quintic of the base plan's time from the change
    /// to the old heel strike (the default). The two have different
    /// shapes, so a much shorter step runs the plan's path forward before
    /// the ramp takes it back (tested: with the landing 0.25 m back and
    /// 0.2 s after the change, the ankle passes the landing point by more
    /// than 0.1 m).
    #[default]
    Shifted,
    /// The quintic in the plan's time from the ankle's `[x, ẋ, ẍ]` at the
    /// change to its state at the moved heel strike (the heel pivot's, at
    /// rest in the paper's gait): the least-jerk path of that duration,
    /// whatever the clock does in between. It passes the landing point
    /// only if the ankle's speed at the change is too much for the time
    /// left.
    Retargeted,
}

/// How a step change is shaped ([`GaitPlan::stepped_from_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStyle {
    /// The desired centre of pressure after the landing.
    pub cop: StepCop,
    /// The swing's path along x.
    pub swing: SwingPath,
}

/// A step change made ([`GaitPlan::step_changes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// When it was made \[s\].
    pub at: f64,
    /// The heel strike the plan had then \[s\].
    pub planned_landing: f64,
    /// The change.
    pub change: StepChange,
    /// The hurried lift-off of a change made in a double support
    /// ([`GaitPlan::lifted_from`]; `None`: made in the single support).
    pub lift: Option<f64>,
    /// The heel strike and the end of the following double support, in the
    /// plan's time before any step change \[s\].
    pub(crate) strike: f64,
    pub(crate) next_dsp: f64,
}

/// What the desired centre of pressure of a step change is at a knot
/// ([`GaitPlan::stepped_from_with`], [`GaitPlan::lifted_from`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cop {
    /// The plateau `c` that keeps `ẋ` continuous.
    Plateau,
    /// Held in the double support's polygon until the hurried lift-off.
    Dsp,
    /// The plan's own, moved with the support.
    Plan,
}

/// Shortest time \[s\] from a change in a double support to its hurried
/// lift-off ([`GaitPlan::lifted_from`]).
pub const MIN_LIFT_TIME: f64 = 0.02;

/// How long after a changed heel strike (and the end of its double
/// support) the desired ZMP takes to jump to the new support \[s\].
const JUMP: f64 = 1e-3;

/// Shortest time \[s\] from a step change to its landing.
pub const MIN_STEP_TIME: f64 = 0.05;

/// Largest change of a landing point \[m\].
pub const MAX_STEP_SHIFT: f64 = 1.0;

/// Largest clearance of a changed swing \[m\] ([`StepChange::clearance`]).
pub const MAX_STEP_CLEARANCE: f64 = 0.5;

/// Slowest rate of the plan's clock in a step change that lands later than
/// planned (the clock map's rate halfway, relative to the plan's): the
/// latest landing of a decision `D` before the planned heel strike is then
/// `D · k / (1 − k)` after it, `k = 8/15 · (1 − MIN_STEP_RATE)` (`2/3 D`).
pub const MIN_STEP_RATE: f64 = 0.25;

/// The peak rate of the plan's clock, relative to the plan's, in a step
/// change decided at `t` that moves the heel strike planned at `planned`
/// to `landing` (docs/robust.md, section 7): `1 + 15/8 · (planned − landing) /
/// (landing − t)`, halfway to the landing (below 1 for a later landing).
#[must_use]
pub fn clock_peak_rate(t: f64, planned: f64, landing: f64) -> f64 {
    1.0 + 15.0 / 8.0 * (planned - landing) / (landing - t)
}

/// The earliest landing of a step change decided at `t` (heel strike
/// planned at `planned`) whose clock peaks at no more than `max_rate`
/// ([`clock_peak_rate`] is `max_rate` there and lower for any later
/// landing): `(planned + k t) / (1 + k)`, `k = 8/15 · (max_rate − 1)`.
#[must_use]
pub fn earliest_landing(t: f64, planned: f64, max_rate: f64) -> f64 {
    let k = 8.0 / 15.0 * (max_rate - 1.0);
    (planned + k * t) / (1.0 + k)
}

/// The latest landing [`GaitPlan::stepped_from`] takes for a decision at
/// `t` with the heel strike planned at `planned` ([`MIN_STEP_RATE`]).
#[must_use]
pub fn latest_landing(t: f64, planned: f64) -> f64 {
    let k = 8.0 / 15.0 * (1.0 - MIN_STEP_RATE);
    planned + (planned - t).max(0.0) * k / (1.0 - k)
}

impl GaitPlan {
    /// The step changes made, in time order.
    #[must_use]
    pub fn step_changes(&self) -> &[StepRecord] {
        &self.steps
    }

    /// When the heel strike that ends the single support running at `t`
    /// comes (`None` if `t` is not in a single support).
    #[must_use]
    pub fn landing_after(&self, t: f64) -> Option<f64> {
        let (k, phase) = self.phase_at(t);
        (phase == Phase::Ssp).then(|| self.plan_time((k + 1) as f64 * self.params().cycle))
    }

    /// Whether `t` is in the walk's last single support, whose step
    /// [`GaitPlan::stepped_from`] does not change: the walk ends at its
    /// landing, with no support after it to judge a change by.
    #[must_use]
    pub fn in_last_swing(&self, t: f64) -> bool {
        let (k, phase) = self.phase_at(t);
        phase == Phase::Ssp && k + 1 >= self.cycles()
    }

    /// This plan with the swing of the single support running at `t`
    /// landing at `change.landing` and `change.shift` further along x, the
    /// rest of the walk following (docs/robust.md, section 7), and the CoM
    /// re-planned from `t` for a constant horizontal force `force` \[N\] at
    /// `height` \[m\], from a CoM `offset` = `[Δx, Δẋ]` off the plan's (as
    /// [`GaitPlan::replanned_from`]; the record's transition is the time to
    /// the end of the new double support). The plan before `t` is unchanged
    /// and the reference is C² at `t` for a zero offset and an unchanged
    /// force; the walk ends `planned landing − change.landing` earlier
    /// (later, for a later landing).
    ///
    /// # Errors
    /// `t` not in a single support or in the walk's last one (the walk
    /// ends at that landing: nothing after it would show the change
    /// holds), a landing not in
    /// `[t + MIN_STEP_TIME, latest_landing(t, planned landing)]`, a shift beyond
    /// ±[`MAX_STEP_SHIFT`], a force, height or offset out of range (the
    /// field named), or a pose the legs or the trunk cannot reach on the
    /// 10 ms grid from `t` on (a step too long or too fast).
    pub fn stepped_from(
        &self,
        t: f64,
        change: StepChange,
        force: f64,
        height: f64,
        offset: [f64; 2],
    ) -> Result<GaitPlan, GaitError> {
        self.stepped_from_with(t, change, force, height, offset, StepStyle::default())
    }

    /// [`GaitPlan::stepped_from`] with the desired centre of pressure after
    /// the landing and the swing's path as `style` says ([`StepCop`],
    /// [`SwingPath`]).
    ///
    /// # Errors
    /// As [`GaitPlan::stepped_from`].
    pub fn stepped_from_with(
        &self,
        t: f64,
        change: StepChange,
        force: f64,
        height: f64,
        offset: [f64; 2],
        style: StepStyle,
    ) -> Result<GaitPlan, GaitError> {
        self.step_core(t, None, change, force, height, offset, style)
    }

    /// This plan with the double support running at `t` ending at `lift`
    /// (its clock hurried: the warp from `t` to `lift` that brings the
    /// planned toe-off there, everything after it that much earlier), and
    /// then the step of the single support that follows changed as
    /// [`GaitPlan::stepped_from_with`] changes it, decided at `t`: the
    /// swing (the rear foot) lifts at `lift` and lands at `change.landing`,
    /// `change.shift` further (docs/robust.md, section 7, "In a double
    /// support"). The desired centre of pressure goes from the old plan's
    /// at `t` (plus the new force's shift) to that value clamped to the
    /// double support's polygon less a quarter of its length at each end
    /// by `t + ε`, is held there to `lift`, and then goes to the plateau
    /// `c` over `ε` (`ε` = [`crate::RISE`], at most half the time), held to
    /// the landing as in a single support's change. Recorded with
    /// [`StepRecord::lift`].
    ///
    /// # Errors
    /// `t` not in a double support, `lift` not in `[t + MIN_LIFT_TIME,
    /// planned toe-off)`, and otherwise as [`GaitPlan::stepped_from`] with
    /// the landing's range taken from `lift` and the hurried plan's
    /// heel strike.
    #[allow(clippy::too_many_arguments)]
    pub fn lifted_from(
        &self,
        t: f64,
        lift: f64,
        change: StepChange,
        force: f64,
        height: f64,
        offset: [f64; 2],
        style: StepStyle,
    ) -> Result<GaitPlan, GaitError> {
        self.step_core(t, Some(lift), change, force, height, offset, style)
    }

    /// When the double support running at `t` ends, in the plan's time
    /// (`None` if `t` is not in a double support).
    #[must_use]
    pub fn toe_off_after(&self, t: f64) -> Option<f64> {
        let (k, phase) = self.phase_at(t);
        (phase == Phase::Dsp)
            .then(|| self.plan_time(k as f64 * self.params().cycle + self.params().double_support))
    }

    /// [`GaitPlan::stepped_from_with`] (`lift` `None`) and
    /// [`GaitPlan::lifted_from`].
    #[allow(clippy::too_many_arguments)]
    fn step_core(
        &self,
        t: f64,
        lift: Option<f64>,
        change: StepChange,
        force: f64,
        height: f64,
        offset: [f64; 2],
        style: StepStyle,
    ) -> Result<GaitPlan, GaitError> {
        let cop = style.cop;
        check_range("t", t, 0.0, self.duration())?;
        crate::replan::check_offset(offset)?;
        let p = *self.params();
        let (k, _) = self.phase_at(t);
        let tc = p.cycle;
        // the plan's time the swing starts from (`t`, or the hurried toe-off),
        // the heel strike planned then, and the double support's hurry
        let (from, planned, hurry) = match lift {
            None => match self.landing_after(t) {
                Some(planned) => (t, planned, None),
                None => {
                    return Err(GaitError::Infeasible {
                        t,
                        what: "a step can only be changed in a single support".into(),
                    });
                }
            },
            Some(lift) => {
                let (Some(toe_off), Some(planned)) = (self.toe_off_after(t), self.lifted_landing(t, lift))
                else {
                    return Err(GaitError::Infeasible {
                        t,
                        what: "a lift-off can only be hurried in a double support".into(),
                    });
                };
                check_range("lift", lift, t + MIN_LIFT_TIME, toe_off - 1e-6)?;
                (lift, planned, Some(Warp { a: t, b: lift, gain: toe_off - lift }))
            }
        };
        check_range("landing", change.landing, from + MIN_STEP_TIME, latest_landing(from, planned))?;
        check_range("shift", change.shift, -MAX_STEP_SHIFT, MAX_STEP_SHIFT)?;
        check_range("clearance", change.clearance, 0.0, MAX_STEP_CLEARANCE)?;
        let last_step = k + 1 >= self.cycles();
        // base-plan times: the swing's start (now, or the planned toe-off),
        // the heel strike, the end of the next double support
        let now = match lift {
            None => self.base_time(t)[0],
            Some(_) => k as f64 * tc + p.double_support,
        };
        let strike = (k + 1) as f64 * tc;
        let next_dsp = strike + p.double_support;
        let delta = change.shift;
        let mut plan = self.clone();
        plan.warps.extend(hurry);
        // the swing ankle's x when it starts (a re-targeted path starts there)
        let start_x = {
            let f = plan.foot(plan.swings[k + 1].side, from);
            [f.ankle[0].x, f.ankle[1].x, f.ankle[2].x]
        };
        plan.warps.push(Warp { a: from, b: change.landing, gain: planned - change.landing });
        // swings[i] moves in cycle i − 1: swings[k + 1] is the changed swing
        let swing = &mut plan.swings[k + 1];
        match style.swing {
            SwingPath::Retargeted => swing.retarget(from, change.landing, start_x, delta)?,
            SwingPath::Shifted => {
                swing.x_end += delta;
                swing.shifts.push(Ramp { a: now, b: strike, delta });
            }
        }
        if change.clearance > 0.0 {
            // halfway to the strike the ankle is `clearance` above its
            // landing height, raised if it is lower
            let above = swing.air_height(0.5 * (now + strike)) - swing.air_height(strike);
            let height = (change.clearance - above).max(0.0);
            swing.raises.push(Bump { a: now, b: strike, height });
        }
        translate_later(&mut plan.swings, k + 2, (next_dsp, strike + tc), delta);
        let planned_landing = planned + hurry.map_or(0.0, |w| w.gain);
        plan.steps.push(StepRecord { at: t, planned_landing, change, lift, strike, next_dsp });
        // The desired centre of pressure: from the old plan's at `t` (plus
        // the new force's shift, which the push moved it by before it was
        // known) to a constant `c` by `t + ε`, held to the landing; from the landing on the plan's own,
        // moved with the support (by Δ/2 from the heel strike: the double-
        // support polygon's middle; by Δ from its end: the new stance foot).
        // `c` is the one value that keeps ẋ continuous at `t`. So the
        // excursions of earlier re-plans are not carried over, and the new
        // footholds, not the stance foot, take the capture.
        crate::replan::check_replan(force, height, 1.0)?;
        let (old_drive, _, old_com) = self.pendulum_at(t);
        let shift = self.zmp_shift(force, height);
        let landing = change.landing;
        let start = old_drive.eval(t).0 + shift;
        // in a double support: the CoP held in its polygon, a quarter of
        // its length inside, until the hurried lift-off
        let dsp_cop = match lift {
            None => start,
            Some(_) => {
                let poly = self.support(&self.reference(t)?);
                let q = 0.25 * (poly.hi - poly.lo);
                start.clamp(poly.lo + q, poly.hi - q)
            }
        };
        let eps_dsp = crate::replan::RISE.min(0.5 * (from - t));
        let eps = crate::replan::RISE.min(0.5 * (landing - from));
        // (the CoP's first rise: in a single support the plateau's)
        let rise = if lift.is_some() { eps_dsp } else { eps };
        // the plateau from here on
        let held_from = from + eps;
        // knots: (time, base time to evaluate at, what the CoP is there)
        let mut at: Vec<(f64, f64, Cop)> = vec![(held_from, plan.base_time(held_from)[0], Cop::Plateau)];
        if lift.is_some() {
            at.push((t + eps_dsp, 0.0, Cop::Dsp));
            at.push((from, 0.0, Cop::Dsp));
        }
        let mut jumps = Vec::new();
        for st in &plan.steps {
            for j in [st.strike, st.next_dsp] {
                let s = plan.plan_time(j);
                if s > held_from + 1e-9 && s + JUMP < plan.duration() {
                    // the jump, over a millisecond after the switch
                    jumps.push(s);
                    let held = if (s - landing).abs() < 1e-9 { Cop::Plateau } else { Cop::Plan };
                    at.push((s, j - 1e-9, held));
                    at.push((s + JUMP, plan.base_time(s + JUMP)[0], Cop::Plan));
                }
            }
        }
        for &(u, _) in self.drive_profile().knots() {
            let s = plan.plan_time(u);
            if s > held_from + 1e-9 && !jumps.iter().any(|j| (j - s).abs() < 1e-9) {
                // (the walk's last step: the plateau is held to its end, the landing)
                let held = if s < landing - 1e-9 || last_step { Cop::Plateau } else { Cop::Plan };
                at.push((s, u, held));
            }
        }
        // the balanced offset's ramp: 1 from the landing to the end of the
        // next double support, down to 0 at the next heel strike
        let (dsp_end, next_strike) = (plan.plan_time(next_dsp), plan.plan_time(strike + tc));
        if cop == StepCop::Balanced && next_strike < plan.duration() - 1e-9 {
            at.push((next_strike, strike + tc, Cop::Plan));
        }
        at.sort_by(|a, b| a.0.total_cmp(&b.0));
        at.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-9);
        let ramp = |s: f64| {
            if s < landing || s > next_strike {
                0.0
            } else if s <= dsp_end {
                1.0
            } else {
                (next_strike - s) / (next_strike - dsp_end)
            }
        };
        let base = self.drive_profile();
        let profile = |c: f64, b: f64| {
            let mut knots = vec![(t, start - shift)];
            knots.extend(at.iter().map(|&(s, u, held)| {
                let cop = match held {
                    Cop::Plateau => c,
                    Cop::Dsp => dsp_cop,
                    Cop::Plan => base.eval(u).0 + plan.moved(u) + b * ramp(s),
                };
                (s, cop - shift)
            }));
            crate::lipm::ZmpProfile::new(knots)
        };
        let u_end = p.cycle * self.cycles() as f64;
        let x_end = self.com.eval(u_end)[0] + plan.moved(u_end) - shift;
        let x0 = old_com.eval(t);
        let x0 = [x0[0] + offset[0], x0[1] + offset[1]];
        let b = match cop {
            StepCop::Plan => 0.0,
            StepCop::Balanced => {
                // c is affine in b (the pendulum is linear): two solves give
                // it, and the supports of the changed steps the margins
                let c_of = |b: f64| plan.continuous(t, x0, x_end, |c| Ok(profile(c, b)?)).map(|r| r.0);
                let (c0, c1) = (c_of(0.0)?, c_of(1.0)?);
                let spans = match lift {
                    None => self.stepped_spans(t, change)?,
                    Some(lift) => self.lifted_spans(t, lift, change)?,
                };
                let horizon = landing + p.double_support + crate::replan::MARGIN_AFTER;
                let margin = |b: f64| {
                    let c = c0 + (c1 - c0) * b;
                    let Ok(prof) = profile(c, b) else { return f64::NEG_INFINITY };
                    let mut m = f64::INFINITY;
                    let mut s = t + rise;
                    while s <= horizon {
                        // (not within 2 ms of a support switch: the jumps)
                        if let Some(sp) = spans.iter().find(|sp| s >= sp.start + 2e-3 && s < sp.end - 2e-3) {
                            let x = prof.eval(s).0 + shift;
                            m = m.min((x - sp.lo).min(sp.hi - x));
                        }
                        s += 5e-3;
                    }
                    m
                };
                (-100..=100)
                    .map(|i| f64::from(i) * 5e-3)
                    .fold((0.0, f64::NEG_INFINITY), |best, b| {
                        let m = margin(b);
                        if m > best.1 { (b, m) } else { best }
                    })
                    .0
            }
        };
        let (c, drive, com) = plan.continuous(t, x0, x_end, |c| Ok(profile(c, b)?))?;
        let follow = Some((landing, self.reference(t)?.hip.map(|h| h.x)));
        let solved = crate::replan::Solved {
            t,
            transition: landing - t + p.double_support,
            rise,
            force,
            height,
            shift,
            plateau: c,
            drive,
            com,
        };
        plan.adopt(solved, follow)
    }

    /// This plan with the front foot of the double support running at `t`
    /// standing `shift` further along x than planned from its heel strike
    /// on (where the robot's heel landed, early or late, short or long;
    /// the plan before the heel strike is unchanged), the rest of the walk
    /// following as after a step change (docs/robust.md, section 7): the rear
    /// foot's next swing lands `shift` further (ramped over its air phase),
    /// every later step is translated, the desired ZMP moves with the
    /// supports (by `shift/2` at once: the double-support polygon's middle;
    /// by `shift` from the end of this double support: the new stance
    /// foot), and the CoM is re-planned from `t` as in
    /// [`GaitPlan::replanned_from`] on that moved ZMP, for a constant
    /// horizontal force `force` \[N\] at `height` \[m\] reached over
    /// `transition` seconds, from a CoM `offset` = `[Δx, Δẋ]` off the
    /// plan's, its end moved by `shift`; the hip follows the new CoM from
    /// the end of this double support on, bridged from its state at `t`.
    /// Recorded as a step change landing at `t` ([`GaitPlan::step_changes`]).
    /// The reference jumps at `t` (the front foot is elsewhere, and the CoM
    /// starts from the offset): call it at the heel strike, when the
    /// robot's coordinates change anyway.
    ///
    /// # Errors
    /// `t` not in a double support or too close to its end (the bridge
    /// needs [`MIN_STEP_TIME`]), a shift beyond ±[`MAX_STEP_SHIFT`], a
    /// force, height, transition or offset out of range (the field named),
    /// or a pose the legs or the trunk cannot reach.
    pub fn reanchored(
        &self,
        t: f64,
        shift: f64,
        force: f64,
        height: f64,
        transition: f64,
        offset: [f64; 2],
    ) -> Result<GaitPlan, GaitError> {
        check_range("t", t, 0.0, self.duration())?;
        check_range("shift", shift, -MAX_STEP_SHIFT, MAX_STEP_SHIFT)?;
        crate::replan::check_offset(offset)?;
        crate::replan::check_replan(force, height, transition)?;
        let (c, phase) = self.phase_at(t);
        let p = *self.params();
        let (tc, td) = (p.cycle, p.double_support);
        // base-plan times: this double support's start (the heel strike) and end
        let strike = c as f64 * tc;
        let next_dsp = strike + td;
        let end = self.plan_time(next_dsp);
        if phase != Phase::Dsp || end - t < MIN_STEP_TIME {
            return Err(GaitError::Infeasible {
                t,
                what: "a landing can only be re-anchored in a double support, before its last 50 ms".into(),
            });
        }
        let hip = self.reference(t)?.hip.map(|h| h.x);
        let mut plan = self.clone();
        // swings[c] is this double support's front foot, swings[c + 1] its rear one
        if let Some(front) = plan.swings.get_mut(c) {
            front.x_end += shift;
        }
        translate_later(&mut plan.swings, c + 1, (next_dsp, strike + tc), shift);
        let change = StepChange { landing: t, shift, clearance: 0.0 };
        plan.steps.push(StepRecord { at: t, planned_landing: t, change, lift: None, strike, next_dsp });
        // the driving ZMP in force, moved with the supports from `t` on
        let (old_drive, old_shift, old_com) = self.pendulum_at(t);
        let moved = |s: f64| {
            if s < t {
                0.0
            } else if s < end {
                0.5 * shift
            } else {
                shift
            }
        };
        let mut knots: Vec<(f64, f64)> = vec![(t, old_drive.eval(t).0 + 0.5 * shift)];
        if end + JUMP < plan.duration() {
            knots.push((end, old_drive.eval(end).0 + 0.5 * shift));
            knots.push((end + JUMP, old_drive.eval(end + JUMP).0 + shift));
        }
        knots.extend(
            old_drive
                .knots()
                .iter()
                .filter(|k| k.0 > t && (k.0 - end).abs() > JUMP)
                .map(|&(s, v)| (s, v + moved(s))),
        );
        let last = plan.duration();
        knots.push((last, old_drive.eval(last).0 + shift));
        knots.sort_by(|a, b| a.0.total_cmp(&b.0));
        knots.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-9);
        let drive = crate::lipm::ZmpProfile::new(knots)?;
        let x0 = old_com.eval(t);
        let transfer = crate::replan::Transfer {
            drive: &drive,
            old_shift,
            x0: [x0[0] + offset[0], x0[1] + offset[1]],
            x_end: old_com.eval(last)[0] + shift,
            follow: Some((end, hip)),
        };
        plan.replan_core(t, force, height, transition, transfer)
    }

    /// How far the step changes moved the desired ZMP at the base plan's
    /// time `u` \[m\].
    pub(crate) fn moved(&self, u: f64) -> f64 {
        self.steps
            .iter()
            .map(|st| 0.5 * st.change.shift * (f64::from(u >= st.strike) + f64::from(u >= st.next_dsp)))
            .sum()
    }

    /// The old plan's time and its first two derivatives at the new
    /// plan's time `s` (every warp, the latest first).
    pub(crate) fn base_time(&self, s: f64) -> [f64; 3] {
        self.warps.iter().rev().fold([s, 1.0, 0.0], |[u, ud, udd], w| {
            let [v, vd, vdd] = w.eval(u);
            [v, vd * ud, vdd * ud * ud + vd * udd]
        })
    }

    /// The plan's time at which the base plan's clock reads `u`.
    pub(crate) fn plan_time(&self, u: f64) -> f64 {
        self.warps.iter().fold(u, |v, w| w.inverse(v))
    }
}

/// The steps after a landing moved `delta` along x: `swings[next]` (the
/// other foot's next swing) lands `delta` further, ramped over its air
/// phase `air` (base time), and every later swing is translated by `delta`
/// ([`GaitPlan::stepped_from_with`], [`GaitPlan::reanchored`]).
fn translate_later(swings: &mut [crate::foot::Swing], next: usize, air: (f64, f64), delta: f64) {
    for (i, swing) in swings.iter_mut().enumerate().skip(next) {
        let ramp = if i == next {
            Ramp { a: air.0, b: air.1, delta }
        } else {
            swing.x_start += delta;
            Ramp::constant(delta)
        };
        swing.x_end += delta;
        swing.shifts.push(ramp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_warp_is_smooth_monotone_and_inverted() {
        let w = Warp { a: 1.0, b: 1.5, gain: 0.8 };
        assert_eq!(w.eval(0.9), [0.9, 1.0, 0.0]);
        assert_eq!(w.eval(1.6), [1.6 + 0.8, 1.0, 0.0]);
        let h = 1e-6;
        let mut last = f64::NEG_INFINITY;
        for i in 0..=100 {
            let s = 0.95 + 0.006 * i as f64;
            let [v, vd, vdd] = w.eval(s);
            assert!(v > last && vd >= 1.0, "increasing at {s}");
            last = v;
            let num_d = (w.eval(s + h)[0] - w.eval(s - h)[0]) / (2.0 * h);
            let num_dd = (w.eval(s + h)[1] - w.eval(s - h)[1]) / (2.0 * h);
            assert!((num_d - vd).abs() < 1e-6 && (num_dd - vdd).abs() < 1e-4, "derivatives at {s}");
            assert!((w.inverse(v) - s).abs() < 1e-12, "inverse at {s}");
        }
        // the rate peaks at 1 + 15/8 gain/(b − a) halfway
        assert!((w.eval(1.25)[1] - (1.0 + 15.0 / 8.0 * 0.8 / 0.5)).abs() < 1e-12);
        // as `clock_peak_rate` says for the change from 1.0 to a landing
        // at 1.5 of the strike planned at 2.3, and the peak is the maximum
        assert!((clock_peak_rate(1.0, 2.3, 1.5) - w.eval(1.25)[1]).abs() < 1e-12);
        assert!((0..=100).all(|i| w.eval(1.0 + 0.005 * f64::from(i))[1] <= w.eval(1.25)[1] + 1e-12));
        // the earliest landing within a rate is where the peak is that rate
        for rate in [1.5, 3.0, 25.0] {
            let l = earliest_landing(1.0, 2.3, rate);
            assert!(l > 1.0 && l < 2.3 && (clock_peak_rate(1.0, 2.3, l) - rate).abs() < 1e-12, "{rate}: {l}");
        }
    }

    #[test]
    fn a_bump_is_c2_rest_to_rest_and_peaks_halfway() {
        let b = Bump { a: 1.0, b: 1.4, height: 0.03 };
        assert_eq!(b.eval(1.0), [0.0; 3]);
        assert_eq!(b.eval(1.4), [0.0; 3]);
        assert!((b.eval(1.2)[0] - 0.03).abs() < 1e-15 && b.eval(1.2)[1].abs() < 1e-12);
        // the end derivatives vanish, approached continuously
        for u in [1.0 + 1e-6, 1.4 - 1e-6] {
            let [z, zd, zdd] = b.eval(u);
            assert!(z.abs() < 1e-15 && zd.abs() < 1e-9 && zdd.abs() < 1e-3, "{u}: {z} {zd} {zdd}");
        }
        let e = 1e-6;
        for u in [1.05, 1.13, 1.2, 1.31, 1.38] {
            let (m, c, p) = (b.eval(u - e), b.eval(u), b.eval(u + e));
            assert!(((p[0] - m[0]) / (2.0 * e) - c[1]).abs() < 1e-7, "{u}");
            assert!(((p[1] - m[1]) / (2.0 * e) - c[2]).abs() < 1e-5, "{u}");
        }
    }

    #[test]
    fn a_ramp_is_rest_to_rest() {
        let r = Ramp { a: 2.0, b: 3.0, delta: 0.1 };
        assert_eq!(r.eval(2.0), [0.0; 3]);
        assert_eq!(r.eval(3.0), [0.1, 0.0, 0.0]);
        let m = r.eval(2.5);
        assert!((m[0] - 0.05).abs() < 1e-15 && (m[1] - 0.1 * 15.0 / 8.0).abs() < 1e-12 && m[2].abs() < 1e-12);
        assert_eq!(Ramp::constant(0.2).eval(-1e300), [0.2, 0.0, 0.0]);
    }
}

//! Force-aware re-planning of the CoM (beyond the paper): the inverted
//! pendulum with a constant horizontal external force, re-solved on line
//! from the instant the force is known, the feet and the hip kept.
//!
//! A horizontal force `F` at height `h` on a pendulum of mass `m` and
//! height `z_c` adds the moment `F h` about the ZMP `p`:
//!
//! ```text
//! m g (x − p) − m ẍ z_c + F h = 0   ⇒   ẍ = ω² (x − (p − δ)),   δ = F h / (m g),
//! ```
//!
//! so the pendulum is driven by the ZMP shifted by `−δ`: to keep the
//! centre of pressure on the plan's desired ZMP, the CoM (and with it the
//! trunk, Eq. 32) moves back by `δ` against a forward push.
//!
//! Re-planned at `t_r` with a change `Δ = δ − δ_old`, the desired centre
//! of pressure on `[t_r, T]` (`T` the end of the plan) is the old one plus
//!
//! ```text
//! Δ·a(t) + c·b(t),    p_drive = p_cop − δ,
//! ```
//!
//! `a` falling linearly from 1 at `t_r` to 0 at `t_r + ε` (`ε` =
//! [`RISE`], at most `τ/4`), `b` rising from 0 at `t_r` to 1 at `t_r + ε`,
//! held to `t_r + τ/2` and back to 0 at `t_r + τ` (`τ` the transition): the
//! CoP starts `Δ` off (the push moved it there before it was known), goes
//! to a plateau `c` and returns to the plan's. The CoM is a two-point
//! boundary-value problem with `x(t_r)` the old plan's and
//! `x(T) = x_old(T) − Δ`; `c` is the one value that makes `ẋ(t_r)` the
//! old plan's too (the solution is affine in `c`: two solves), and
//! `ẍ(t_r) = ω²(x − p_drive)` is continuous because `p_drive(t_r)` is the
//! old one. So the reference is C² at the re-planning instant, and the
//! plateau is the smallest constant CoP excursion that captures the
//! pendulum within the transition: against a forward push it is ahead of
//! the plan, and with the transition long against `1/ω` it tends to `Δ`.

use crate::lipm::{LipmSolution, ZmpProfile};
use crate::{GaitError, GaitPlan};

/// A CoM re-planned from [`ComReplan::start`] on, for a constant
/// horizontal force ([`GaitPlan::replanned`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ComReplan {
    pub(crate) start: f64,
    pub(crate) transition: f64,
    pub(crate) force: f64,
    pub(crate) height: f64,
    pub(crate) shift: f64,
    pub(crate) plateau: f64,
    pub(crate) margin: f64,
    pub(crate) cop_margin: f64,
    pub(crate) min_normal: f64,
    /// The driving ZMP from `start` on.
    pub(crate) drive: ZmpProfile,
    /// The desired centre of pressure from `start` on (`drive + shift`).
    pub(crate) zmp: ZmpProfile,
    pub(crate) com: LipmSolution,
}

impl ComReplan {
    /// When the re-planned CoM takes over \[s\].
    #[must_use]
    pub fn start(&self) -> f64 {
        self.start
    }

    /// The transition `τ` \[s\] (shortened to the time left in the plan).
    #[must_use]
    pub fn transition(&self) -> f64 {
        self.transition
    }

    /// The horizontal force planned for \[N\] (world x).
    #[must_use]
    pub fn force(&self) -> f64 {
        self.force
    }

    /// Its height above the floor \[m\].
    #[must_use]
    pub fn height(&self) -> f64 {
        self.height
    }

    /// The ZMP shift `δ = F h / (m g)` of the pendulum \[m\].
    #[must_use]
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The smallest distance of the planned motion's full-model centre of
    /// pressure (its ZMP plus `δ`) inside the support over the transition
    /// and [`MARGIN_AFTER`] beyond \[m\] (negative: outside; the LIPM is a
    /// model of the robot, not the robot). `−∞` where the motion needs a
    /// vertical ground force that is not positive ([`ComReplan::min_normal`]):
    /// no centre of pressure exists there. Where that force is small but
    /// positive the margin is large and negative: the moment the motion
    /// needs over a small force.
    #[must_use]
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The least vertical ground force the planned motion needs over the
    /// samples of [`ComReplan::margin`], as a fraction of the robot's
    /// weight (1: standing still; not positive: the plan asks the ground to
    /// pull). What makes a full-model margin of metres readable: a CoP far
    /// outside the support where this is near zero is a plan that lifts the
    /// robot off, not one that tips it.
    #[must_use]
    pub fn min_normal(&self) -> f64 {
        self.min_normal
    }

    /// The smallest distance of the planned (desired) centre of pressure
    /// inside the support from the end of its rise ([`RISE`]) to
    /// [`MARGIN_AFTER`] beyond the transition \[m\]: whether the pendulum's
    /// plan is feasible, the robot's own dynamics aside (negative: outside).
    #[must_use]
    pub fn cop_margin(&self) -> f64 {
        self.cop_margin
    }

    /// The plateau `c` of the centre-of-pressure change \[m\], the value
    /// that keeps `ẋ` continuous.
    #[must_use]
    pub fn plateau(&self) -> f64 {
        self.plateau
    }
}

/// The ranges of a re-plan's force, height and transition.
pub(crate) fn check_replan(force: f64, height: f64, transition: f64) -> Result<(), GaitError> {
    biped_core::check_range("force", force, -MAX_REPLAN_FORCE, MAX_REPLAN_FORCE)?;
    biped_core::check_range("height", height, 0.0, 10.0)?;
    biped_core::check_range("transition", transition, MIN_TRANSITION, 100.0)?;
    Ok(())
}

/// Refuses a CoM offset `[Δx, Δẋ]` out of ±1 m, ±10 m/s (the field named).
pub(crate) fn check_offset(offset: [f64; 2]) -> Result<(), GaitError> {
    biped_core::check_range("offset[0]", offset[0], -1.0, 1.0)?;
    biped_core::check_range("offset[1]", offset[1], -10.0, 10.0)?;
    Ok(())
}

/// A solved CoM re-plan ([`GaitPlan::adopt`]).
pub(crate) struct Solved {
    pub(crate) t: f64,
    pub(crate) transition: f64,
    /// How long the centre of pressure takes to leave the old plan's \[s\].
    pub(crate) rise: f64,
    pub(crate) force: f64,
    pub(crate) height: f64,
    pub(crate) shift: f64,
    pub(crate) plateau: f64,
    pub(crate) drive: ZmpProfile,
    pub(crate) com: LipmSolution,
}

/// What a CoM re-plan starts from and ends at: the driving ZMP it
/// changes (on the new plan's clock), the ZMP shift that drive was for,
/// the CoM state at the start and the CoM position at the end before the
/// new force's shift.
pub(crate) struct Transfer<'a> {
    pub(crate) drive: &'a ZmpProfile,
    pub(crate) old_shift: f64,
    pub(crate) x0: [f64; 2],
    pub(crate) x_end: f64,
    /// The hip follows the new CoM from this time on, bridged from its
    /// state `[x, ẋ, ẍ]` at the start (a step change; `None`: the hip is
    /// kept).
    pub(crate) follow: Option<(f64, [f64; 3])>,
}

/// Largest force \[N\] a re-plan accepts (beyond it every pendulum shift is
/// metres).
pub const MAX_REPLAN_FORCE: f64 = 1e4;

/// How fast the centre of pressure moves from the push's `Δ` to the
/// plateau \[s\] (at most a quarter of the transition).
pub const RISE: f64 = 0.05;

/// The transitions [`GaitPlan::replanned_in_support`] tries, as
/// fractions of the longest.
pub const TRANSITION_FRACTIONS: [f64; 4] = [0.4, 0.6, 0.8, 1.0];

/// How long after the transition the support margin of a re-plan is
/// still measured \[s\].
pub const MARGIN_AFTER: f64 = 0.3;

/// Fastest desired centre of pressure \[m/s\] whose support margin a
/// re-plan measures ([`ComReplan::cop_margin`]) in a burst: a burst this
/// fast that is over within [`JUMP_SPAN`] (the jumps of a step change at a
/// contact switch), and the 2 ms around it, is not measured; a centre of
/// pressure this fast for longer is.
pub const MAX_COP_RATE: f64 = 10.0;

/// The longest burst faster than [`MAX_COP_RATE`] taken for a jump of the
/// centre of pressure \[s\]: fast at both `s − JUMP_SPAN/2` and
/// `s + JUMP_SPAN/2`, the sample `s` is on a slope, and measured.
pub const JUMP_SPAN: f64 = 0.01;

/// Shortest transition \[s\] a re-plan accepts.
pub const MIN_TRANSITION: f64 = 1e-2;

impl GaitPlan {
    /// The CoM re-plans, in time order.
    #[must_use]
    pub fn replans(&self) -> &[ComReplan] {
        &self.replans
    }

    /// The re-plan in force at `t`, if any.
    pub(crate) fn replan_at(&self, t: f64) -> Option<&ComReplan> {
        self.replans.iter().rev().find(|r| r.start <= t)
    }

    /// The horizontal force the plan accounts for at `t` \[N\] (0 before
    /// any re-plan).
    #[must_use]
    pub fn planned_force(&self, t: f64) -> f64 {
        self.replan_at(t).map_or(0.0, |r| r.force)
    }

    /// The pendulum's ZMP shift `δ = F h / (m g)` \[m\] for a horizontal force
    /// `force` \[N\] at `height` \[m\] on this plan's robot.
    #[must_use]
    pub fn zmp_shift(&self, force: f64, height: f64) -> f64 {
        force * height / self.weight()
    }

    /// This plan with its CoM (and trunk) re-planned from `t` on for a
    /// constant horizontal force `force` \[N\] at `height` \[m\], reached over
    /// `transition` seconds (module docs): the reference stays C² at `t`,
    /// the feet and the hip are kept, and the plan before `t` is unchanged.
    /// Re-plans after `t` are dropped. If the transition ends in the single
    /// support it starts in, the plateau holds the centre of pressure still
    /// (the plan's own forward drift of the ZMP is paused); otherwise it
    /// is an offset on the plan's ZMP. Checked like a new plan (every
    /// sample of a 10 ms grid from `t` on must be reachable); it allocates
    /// (the profiles), so call it when the force estimate changes, not per
    /// sample.
    ///
    /// # Errors
    /// A force, height or transition out of range (the field named), too
    /// little time left in the plan, or a re-planned pose the legs or the
    /// trunk cannot reach.
    pub fn replanned(&self, t: f64, force: f64, height: f64, transition: f64) -> Result<GaitPlan, GaitError> {
        self.replanned_from(t, force, height, transition, [0.0, 0.0])
    }

    /// [`GaitPlan::replanned`] from a CoM that is `offset` = `[Δx, Δẋ]`
    /// [m, m/s] off the plan's at `t` (the measured CoM minus the
    /// reference's: the capture-point feedback of a push-response layer).
    /// The re-planned CoM starts there, so the reference jumps by the
    /// offset at `t` (and is C² there only for a zero offset); the plateau
    /// is the CoP excursion that captures the offset pendulum too.
    ///
    /// # Errors
    /// As [`GaitPlan::replanned`]; a non-finite offset is refused by name
    /// (`offset`, within ±1 m and ±10 m/s).
    pub fn replanned_from(
        &self,
        t: f64,
        force: f64,
        height: f64,
        transition: f64,
        offset: [f64; 2],
    ) -> Result<GaitPlan, GaitError> {
        check_offset(offset)?;
        biped_core::check_range("t", t, 0.0, self.duration())?;
        let (drive, old_shift, com) = self.pendulum_at(t);
        let x0 = com.eval(t);
        let transfer = Transfer {
            drive,
            old_shift,
            x0: [x0[0] + offset[0], x0[1] + offset[1]],
            x_end: com.eval(self.duration())[0],
            follow: None,
        };
        self.clone().replan_core(t, force, height, transition, transfer)
    }

    /// The pendulum in force at `t`: its driving ZMP, its ZMP shift and
    /// its CoM.
    pub(crate) fn pendulum_at(&self, t: f64) -> (&ZmpProfile, f64, &LipmSolution) {
        match self.replan_at(t) {
            Some(r) => (&r.drive, r.shift, &r.com),
            None => (self.drive_profile(), 0.0, &self.com),
        }
    }

    /// Re-plans the CoM of `self` (feet and hip as they are) from `t` on
    /// ([module docs](self)).
    pub(crate) fn replan_core(
        self,
        t: f64,
        force: f64,
        height: f64,
        transition: f64,
        transfer: Transfer<'_>,
    ) -> Result<GaitPlan, GaitError> {
        check_replan(force, height, transition)?;
        let end = self.duration();
        let tau = transition.min(end - t);
        if tau < MIN_TRANSITION {
            return Err(GaitError::Infeasible {
                t,
                what: format!("{:.3} s left in the plan: too little to re-plan the CoM", end - t),
            });
        }
        let Transfer { drive: old_drive, old_shift, x0, x_end, follow } = transfer;
        let shift = self.zmp_shift(force, height);
        let delta = shift - old_shift;
        let x_end = x_end - delta;
        // the CoP change: Δ at t (the push, before it was known), to the
        // plateau c by t + ε, held to t + τ/2, back to 0 at t + τ
        let eps = RISE.min(0.25 * tau);
        let freeze = {
            let (k0, p0) = self.phase_at(t);
            let (k1, p1) = self.phase_at(t + tau);
            k0 == k1 && p0 == biped_core::Phase::Ssp && p1 == p0
        };
        let mut times: Vec<f64> = vec![t, t + eps, t + 0.5 * tau, t + tau, end];
        times.extend(old_drive.knots().iter().map(|k| k.0).filter(|&s| s > t && s < end));
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let onset = |s: f64| (1.0 - (s - t) / eps).clamp(0.0, 1.0);
        let plateau = |s: f64| {
            if s <= t + eps {
                ((s - t) / eps).clamp(0.0, 1.0)
            } else {
                (2.0 * (t + tau - s) / tau).clamp(0.0, 1.0)
            }
        };
        let p_at = old_drive.eval(t).0;
        let drift = |s: f64| if freeze { old_drive.eval(s).0 - p_at } else { 0.0 };
        let change = |s: f64, c: f64| delta * onset(s) + (c - drift(s)) * plateau(s);
        let profile = |c: f64| {
            ZmpProfile::new(times.iter().map(|&s| (s, old_drive.eval(s).0 + change(s, c) - delta)).collect())
        };
        let (c, drive, com) = self.continuous(t, x0, x_end, |c| Ok(profile(c)?))?;
        let solved = Solved { t, transition: tau, rise: eps, force, height, shift, plateau: c, drive, com };
        self.adopt(solved, follow)
    }

    /// The CoM from `x0` at `t` to `x_end` at the plan's end on the driving
    /// ZMP `profile(c)`, affine in `c`, with `c` the one value that makes
    /// `ẋ(t) = x0[1]` (two solves): `(c, drive, CoM)`.
    pub(crate) fn continuous(
        &self,
        t: f64,
        x0: [f64; 2],
        x_end: f64,
        profile: impl Fn(f64) -> Result<ZmpProfile, GaitError>,
    ) -> Result<(f64, ZmpProfile, LipmSolution), GaitError> {
        let (lipm, end) = (self.pendulum()?, self.duration());
        let solve = |c: f64| -> Result<(ZmpProfile, LipmSolution), GaitError> {
            let p = profile(c)?;
            let com = lipm.solve_exact(&p, &[(t, x0[0]), (end, x_end)])?;
            Ok((p, com))
        };
        let (v0, v1) = (solve(0.0)?.1.eval(t)[1], solve(1.0)?.1.eval(t)[1]);
        if !((v1 - v0).abs() > 1e-12) {
            return Err(GaitError::Infeasible {
                t,
                what: "the CoM velocity cannot be kept continuous".into(),
            });
        }
        let c = (x0[1] - v0) / (v1 - v0);
        let (drive, com) = solve(c)?;
        Ok((c, drive, com))
    }

    /// `self` with the solved re-plan `solved` in force from its start (the
    /// hip following it from `follow` on, for a step change), its support
    /// margins measured and every reference from its start on checked.
    pub(crate) fn adopt(
        self,
        solved: Solved,
        follow: Option<(f64, [f64; 3])>,
    ) -> Result<GaitPlan, GaitError> {
        let Solved { t, transition: tau, rise: eps, force, height, shift, plateau: c, drive, com } = solved;
        let end = self.duration();
        let zmp = ZmpProfile::new(drive.knots().iter().map(|&(s, p)| (s, p + shift)).collect())?;
        let mut plan = self;
        if let Some((b, start)) = follow {
            plan.follow_hip(t, b, start, com.clone())?;
        }
        plan.replans.retain(|r| r.start < t);
        plan.replans.push(ComReplan {
            start: t,
            transition: tau,
            force,
            height,
            shift,
            plateau: c,
            margin: f64::NAN,
            cop_margin: f64::NAN,
            min_normal: f64::NAN,
            drive,
            zmp,
            com,
        });
        let n = ((end - t) / 0.01).floor() as usize;
        let (mut margin, mut cop_margin, mut min_normal) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        let weight = plan.weight();
        let horizon = t + tau + MARGIN_AFTER;
        let fast = |plan: &GaitPlan, s: f64| plan.zmp_rate(s).abs() > MAX_COP_RATE;
        for i in 0..=n {
            let s = t + i as f64 * 0.01;
            let r = plan.reference(s)?;
            if s <= horizon {
                let support = plan.support(&r);
                let (zmp, normal) = plan.multibody_zmp_and_normal(&r);
                // (no centre of pressure where the ground would have to pull)
                margin =
                    margin.min(if normal > 0.0 { support.margin(zmp + shift) } else { f64::NEG_INFINITY });
                min_normal = min_normal.min(normal / weight);
                // (a step change's jumps of the CoP at a contact switch are not measured)
                let burst = (-4..=4).any(|k| fast(&plan, s + f64::from(k) * 5e-4));
                let slope = fast(&plan, s - 0.5 * JUMP_SPAN) && fast(&plan, s + 0.5 * JUMP_SPAN);
                if s >= t + eps && (!burst || slope) {
                    cop_margin = cop_margin.min(support.margin(r.zmp));
                }
            }
        }
        plan.reference(end)?;
        // (no sample measured: the margin is still the loop's start)
        if cop_margin == f64::INFINITY {
            return Err(GaitError::Infeasible {
                t,
                what:
                    "no sample of the re-planned centre of pressure to measure: too close to the walk's end"
                        .into(),
            });
        }
        if let Some(last) = plan.replans.last_mut() {
            last.margin = margin;
            last.cop_margin = cop_margin;
            last.min_normal = min_normal;
        }
        Ok(plan)
    }

    /// [`GaitPlan::replanned`] with the transition among
    /// [`TRANSITION_FRACTIONS`] of `longest` that keeps the planned motion's
    /// full-model centre of pressure (its ZMP plus the force's `δ`)
    /// furthest inside the support over the transition and
    /// [`MARGIN_AFTER`] beyond ([`ComReplan::margin`]); ties go to the
    /// shorter transition.
    ///
    /// # Errors
    /// As [`GaitPlan::replanned`], if no transition gives a plan.
    pub fn replanned_in_support(
        &self,
        t: f64,
        force: f64,
        height: f64,
        longest: f64,
    ) -> Result<GaitPlan, GaitError> {
        self.replanned_in_support_from(t, force, height, longest, [0.0, 0.0])
    }

    /// [`GaitPlan::replanned_in_support`] from a CoM `offset` off the
    /// plan's ([`GaitPlan::replanned_from`]).
    ///
    /// # Errors
    /// As [`GaitPlan::replanned_from`], if no transition gives a plan.
    pub fn replanned_in_support_from(
        &self,
        t: f64,
        force: f64,
        height: f64,
        longest: f64,
        offset: [f64; 2],
    ) -> Result<GaitPlan, GaitError> {
        let mut best: Option<GaitPlan> = None;
        let mut first_error = None;
        for f in TRANSITION_FRACTIONS {
            match self.replanned_from(t, force, height, (f * longest).max(MIN_TRANSITION), offset) {
                Ok(p) => {
                    let better =
                        |b: &GaitPlan| p.replans.last().unwrap().margin > b.replans.last().unwrap().margin;
                    if best.as_ref().is_none_or(better) {
                        best = Some(p);
                    }
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        match (best, first_error) {
            (Some(p), _) => Ok(p),
            (None, Some(e)) => Err(e),
            (None, None) => unreachable!("TRANSITION_FRACTIONS is not empty"),
        }
    }
}

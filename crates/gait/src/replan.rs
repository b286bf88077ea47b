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
//! Re-planned at `t_r` with a change `Δ = δ − δ_old`, the new driving ZMP
//! on `[t_r, T]` (`T` the end of the plan) is
//!
//! ```text
//! p_drive(t) = p_drive,old(t) − Δ ρ(t) + c η(t),
//! ```
//!
//! `ρ` a linear ramp from 0 at `t_r` to 1 at `t_r + τ` (`τ` the
//! transition), `η` a hat on `[t_r, t_r + τ]` peaking at its middle, and the
//! CoM a two-point boundary-value problem with `x(t_r)` the old plan's and
//! `x(T) = x_old(T) − Δ`. The hat's height `c` is the one value that makes
//! `ẋ(t_r)` the old plan's too (the solution is affine in `c`: two solves);
//! `ẍ(t_r) = ω²(x − p_drive)` is continuous because `ρ(t_r) = η(t_r) = 0`.
//! So the reference is C² at the re-planning instant. After the
//! transition the desired centre of pressure is the plan's again; during
//! it, it is `p_old + Δ (1 − ρ) + c η` (what [`GaitPlan::zmp`] returns):
//! it starts `Δ` ahead (the push moved it there before it was known) and
//! comes back, the hat steering the CoM so that it stays bounded.

use crate::lipm::{LipmSolution, ZmpProfile};
use crate::{GaitError, GaitPlan};
use biped_core::Side;

/// A CoM re-planned from [`ComReplan::start`] on, for a constant
/// horizontal force ([`GaitPlan::replanned`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ComReplan {
    pub(crate) start: f64,
    pub(crate) transition: f64,
    pub(crate) force: f64,
    pub(crate) height: f64,
    pub(crate) shift: f64,
    pub(crate) hat: f64,
    /// The driving ZMP from `start` on.
    pub(crate) drive: ZmpProfile,
    /// The desired centre of pressure from `start` on (`drive + shift`).
    pub(crate) zmp: ZmpProfile,
    pub(crate) com: LipmSolution,
}

impl ComReplan {
    /// When the re-planned CoM takes over [s].
    #[must_use]
    pub fn start(&self) -> f64 {
        self.start
    }

    /// The transition `τ` [s] (shortened to the time left in the plan).
    #[must_use]
    pub fn transition(&self) -> f64 {
        self.transition
    }

    /// The horizontal force planned for [N] (world x).
    #[must_use]
    pub fn force(&self) -> f64 {
        self.force
    }

    /// Its height above the floor [m].
    #[must_use]
    pub fn height(&self) -> f64 {
        self.height
    }

    /// The ZMP shift `δ = F h / (m g)` of the pendulum [m].
    #[must_use]
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The hat's height `c` [m] that keeps `ẋ` continuous.
    #[must_use]
    pub fn hat(&self) -> f64 {
        self.hat
    }
}

/// Largest force [N] a re-plan accepts (beyond it every pendulum shift is
/// metres).
pub const MAX_REPLAN_FORCE: f64 = 1e4;

/// Shortest transition [s] a re-plan accepts.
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

    /// The horizontal force the plan accounts for at `t` [N] (0 before
    /// any re-plan).
    #[must_use]
    pub fn planned_force(&self, t: f64) -> f64 {
        self.replan_at(t).map_or(0.0, |r| r.force)
    }

    /// The pendulum's ZMP shift `δ = F h / (m g)` [m] for a horizontal force
    /// `force` [N] at `height` [m] on this plan's robot.
    #[must_use]
    pub fn zmp_shift(&self, force: f64, height: f64) -> f64 {
        let m = self.robot().ssp(Side::Left).total_mass();
        force * height / (m * self.robot().params().gravity)
    }

    /// This plan with its CoM (and trunk) re-planned from `t` on for a
    /// constant horizontal force `force` [N] at `height` [m], reached over
    /// `transition` seconds (module docs): the reference stays C² at `t`,
    /// the feet and the hip are kept, and the plan before `t` is unchanged.
    /// Re-plans after `t` are dropped. Checked like a new plan (every
    /// sample of a 10 ms grid from `t` on must be reachable); it allocates
    /// (the profiles), so call it when the force estimate changes, not per
    /// sample.
    ///
    /// # Errors
    /// A force, height or transition out of range (the field named), too
    /// little time left in the plan, or a re-planned pose the legs or the
    /// trunk cannot reach.
    pub fn replanned(&self, t: f64, force: f64, height: f64, transition: f64) -> Result<GaitPlan, GaitError> {
        biped_core::check_range("force", force, -MAX_REPLAN_FORCE, MAX_REPLAN_FORCE)?;
        biped_core::check_range("height", height, 0.0, 10.0)?;
        biped_core::check_range("transition", transition, MIN_TRANSITION, 100.0)?;
        biped_core::check_range("t", t, 0.0, self.duration())?;
        let end = self.duration();
        let tau = transition.min(end - t);
        if tau < MIN_TRANSITION {
            return Err(GaitError::Infeasible {
                t,
                what: format!("{:.3} s left in the plan: too little to re-plan the CoM", end - t),
            });
        }
        let (old_drive, old_shift, old_com) = match self.replan_at(t) {
            Some(r) => (&r.drive, r.shift, &r.com),
            None => (self.drive_profile(), 0.0, &self.com),
        };
        let shift = self.zmp_shift(force, height);
        let delta = shift - old_shift;
        let x0 = old_com.eval(t);
        let x_end = old_com.eval(end)[0] - delta;
        let mut times: Vec<f64> = vec![t, t + 0.5 * tau, t + tau, end];
        times.extend(old_drive.knots().iter().map(|k| k.0).filter(|&s| s > t && s < end));
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let ramp = |s: f64| ((s - t) / tau).clamp(0.0, 1.0);
        let hat = |s: f64| 1.0 - (2.0 * (s - t) / tau - 1.0).abs().min(1.0);
        let profile = |c: f64| {
            ZmpProfile::new(
                times.iter().map(|&s| (s, old_drive.eval(s).0 - delta * ramp(s) + c * hat(s))).collect(),
            )
        };
        let lipm = self.pendulum()?;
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
        let zmp = ZmpProfile::new(drive.knots().iter().map(|&(s, p)| (s, p + shift)).collect())?;
        let mut plan = self.clone();
        plan.replans.retain(|r| r.start < t);
        plan.replans.push(ComReplan {
            start: t,
            transition: tau,
            force,
            height,
            shift,
            hat: c,
            drive,
            zmp,
            com,
        });
        let n = ((end - t) / 0.01).floor() as usize;
        for i in 0..=n {
            plan.reference(t + i as f64 * 0.01)?;
        }
        plan.reference(end)?;
        Ok(plan)
    }
}

//! The gait plan: foot, hip and CoM motion for a number of cycles, and the
//! joint references they give through the inverse kinematics.

use crate::foot::{FootState, Swing, hip_spline};
use crate::lipm::{Lipm, LipmSolution, ZmpProfile};
use crate::spline::Knot;
use crate::spline::QuinticSpline;
use crate::step::{HipFollow, StepRecord, Warp};
use crate::{ComBoundary, GaitError, GaitParams};
use biped_core::linalg::SmallLu;
use biped_core::{LimitExceeded, Phase, Side, Validate};
use biped_model::{Body, Chain, DspTarget, Landmark, Robot, SspTarget, SupportPolygon, Vector7};
use nalgebra::{SMatrix, SVector, Vector2, Vector6};
use std::f64::consts::FRAC_PI_2;

/// Joint references of one phase: `q_d`, `q̇_d`, `q̈_d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Joints {
    /// SSP coordinates `[θ1..θ5, θ0]`.
    Ssp {
        /// Position.
        q: Vector6<f64>,
        /// Velocity.
        qd: Vector6<f64>,
        /// Acceleration.
        qdd: Vector6<f64>,
    },
    /// DSP coordinates `[φ1, θ1..θ5, θ0]`.
    Dsp {
        /// Position.
        q: Vector7,
        /// Velocity.
        qd: Vector7,
        /// Acceleration.
        qdd: Vector7,
    },
}

/// Everything the plan says about one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Time \[s\].
    pub t: f64,
    /// Gait cycle (0-based).
    pub cycle: usize,
    /// Phase.
    pub phase: Phase,
    /// Stance leg (rear leg in the DSP).
    pub stance: Side,
    /// Chain origin: stance ankle x (SSP) or rear toe x (DSP) \[m\].
    pub origin: f64,
    /// Joint references.
    pub joints: Joints,
    /// Hip position, velocity, acceleration.
    pub hip: [Vector2<f64>; 3],
    /// The swing (SSP) or front (DSP) foot.
    pub swing_foot: FootState,
    /// The stance (SSP) or rear (DSP) foot.
    pub stance_foot: FootState,
    /// Planned CoM x of the inverted pendulum: position, velocity, acceleration.
    pub com: [f64; 3],
    /// Desired ZMP x \[m\].
    pub zmp: f64,
    /// Absolute trunk angle, rate, acceleration.
    pub trunk: [f64; 3],
}

impl Reference {
    /// `(q, q̇, q̈)` as 7-vectors `[φ1, θ1..θ5, θ0]` (φ1 = 0 in the SSP).
    #[must_use]
    pub fn as_dsp_coordinates(&self) -> [Vector7; 3] {
        match self.joints {
            Joints::Dsp { q, qd, qdd } => [q, qd, qdd],
            Joints::Ssp { q, qd, qdd } => {
                let up = |v: &Vector6<f64>| Vector7::from_fn(|i, _| if i == 0 { 0.0 } else { v[i - 1] });
                [up(&q), up(&qd), up(&qdd)]
            }
        }
    }
}

/// A planned walk of `cycles` gait cycles.
#[derive(Debug, Clone)]
pub struct GaitPlan {
    robot: Robot,
    params: GaitParams,
    cycles: usize,
    hip: QuinticSpline,
    /// `swings[k + 1]` is the motion of the foot that swings in cycle `k`,
    /// for `k = −1 ..= cycles − 1` (cycle −1's heel pivot is cycle 0's front foot).
    pub(crate) swings: Vec<Swing>,
    /// The desired ZMP.
    zmp: ZmpProfile,
    /// The ZMP that drives the pendulum: the desired one, or its corrected version.
    drive: ZmpProfile,
    pub(crate) com: LipmSolution,
    com_height: f64,
    /// CoM re-plans for a push, in time order ([`GaitPlan::replanned`]).
    pub(crate) replans: Vec<crate::replan::ComReplan>,
    /// Clock changes of step changes, in time order ([`GaitPlan::stepped_from`]):
    /// the plan's time `s` reads the base plan's at `σ(s)`.
    pub(crate) warps: Vec<Warp>,
    /// The step changes made.
    pub(crate) steps: Vec<StepRecord>,
    /// The hip following the CoM of step changes, in time order.
    pub(crate) hip_follows: Vec<HipFollow>,
}

/// `[x, ẋ, ẍ]` in the plan's time of a motion given in the base plan's
/// time, `w = [σ, σ', σ'']` the clock map: `ẋ = x'σ'`, `ẍ = x''σ'² + x'σ''`.
fn retimed(x: [f64; 3], w: &[f64; 3]) -> [f64; 3] {
    [x[0], x[1] * w[1], x[2] * w[1] * w[1] + x[1] * w[2]]
}

/// A foot state of the base plan's time in the plan's time.
fn retimed_foot(f: FootState, w: &[f64; 3]) -> FootState {
    let v = |a: [Vector2<f64>; 3]| [a[0], a[1] * w[1], a[2] * (w[1] * w[1]) + a[1] * w[2]];
    FootState { ankle: v(f.ankle), angle: retimed(f.angle, w), contact: f.contact }
}

/// Pendulum height used when none is given: the whole-body CoM height of
/// the pose at `t = 0` (cycle 0's double support) with the trunk upright.
fn upright_com_height(
    robot: &Robot,
    p: &GaitParams,
    swings: &[Swing],
    hip: &QuinticSpline,
) -> Result<f64, GaitError> {
    let (rear, front) = (&swings[1], &swings[0]);
    let dsp = robot.dsp(rear.side);
    let (r, f) = (rear.state(0.0), front.state(0.0));
    let target = DspTarget {
        rear_foot_angle: r.angle[0],
        hip: Vector2::new(hip.eval(0.0)[0], p.hip_height),
        front_ankle: f.ankle[0],
        front_foot_angle: f.angle[0],
        trunk_angle: FRAC_PI_2,
    };
    let origin = rear.x_start + dsp.stance_leg().foot.toe;
    let q = dsp
        .inverse_kinematics(&target, origin, p.knee)
        .map_err(|source| GaitError::Unreachable { t: 0.0, source })?;
    Ok(dsp.com(&q, origin).y)
}

/// The CoM at `t = 0` of the periodic walk: the boundary value `a` with
/// `x(0) = a`, `x(Tc) = a + D_s` on cycle 0's ZMP for which the velocity at
/// the end of the cycle equals the one at its start. The end-minus-start
/// velocity is affine in `a`, so two solves give it.
fn periodic_com(lipm: &Lipm, p: &GaitParams) -> Result<f64, GaitError> {
    let (tc, ds) = (p.cycle, p.step);
    let zmp = ZmpProfile::new(vec![
        (0.0, -ds + p.zmp.ssp_end),
        (p.double_support, p.zmp.ssp_start),
        (tc, p.zmp.ssp_end),
    ])?;
    let mismatch = |a: f64| -> Result<f64, GaitError> {
        let s = lipm.solve_exact(&zmp, &[(0.0, a), (tc, a + ds)])?;
        Ok(s.eval(tc)[1] - s.eval(0.0)[1])
    };
    let (f0, f1) = (mismatch(0.0)?, mismatch(1.0)?);
    let slope = f1 - f0;
    if !(slope.abs() > 1e-12) {
        return Err(GaitError::Infeasible {
            t: 0.0,
            what: "no periodic CoM motion for this ZMP profile".into(),
        });
    }
    Ok(-f0 / slope)
}

impl GaitPlan {
    /// Plans `cycles` cycles for `robot`. Fails with a typed error saying
    /// what and when if the parameters are invalid, a break point cannot be
    /// reached, or the trunk cannot place the CoM.
    pub fn new(robot: &Robot, params: &GaitParams, cycles: usize) -> Result<Self, GaitError> {
        params.validate()?;
        if cycles == 0 {
            return Err(GaitError::NoCycles);
        }
        let p = params;
        LimitExceeded::check(
            "gait cycles",
            cycles as f64,
            crate::MAX_CYCLES as u64,
            "biped_gait::MAX_CYCLES",
            || "plan fewer cycles".into(),
        )?;
        if p.zmp_correction.iterations > 0 {
            let samples =
                p.zmp_correction.iterations as f64 * (cycles as f64 * p.cycle / p.zmp_correction.step);
            LimitExceeded::check(
                "ZMP-correction samples (iterations × duration / zmp_correction.step)",
                samples,
                crate::MAX_ZMP_CORRECTION_SAMPLES as u64,
                "biped_gait::MAX_ZMP_CORRECTION_SAMPLES",
                || {
                    "raise `zmp_correction.step`, lower `zmp_correction.iterations` or plan fewer cycles"
                        .into()
                },
            )?;
        }
        let mut swings = Vec::with_capacity(cycles + 1);
        for k in -1..cycles as i64 {
            let side = if k.rem_euclid(2) == 0 { p.first_swing } else { p.first_swing.other() };
            let foot = robot.params().leg(side).foot;
            let x_start = (k - 1) as f64 * p.step;
            swings.push(Swing::new(p, side, k, x_start, foot.heel, foot.toe)?);
        }
        let hip = hip_spline(p, cycles)?;
        let tc = p.cycle;
        let mut knots = Vec::with_capacity(2 * cycles + 1);
        for k in 0..cycles {
            let kf = k as f64;
            knots.push((kf * tc, (kf - 1.0) * p.step + p.zmp.ssp_end));
            knots.push((kf * tc + p.double_support, kf * p.step + p.zmp.ssp_start));
        }
        knots.push((cycles as f64 * tc, (cycles as f64 - 1.0) * p.step + p.zmp.ssp_end));
        let zmp = ZmpProfile::new(knots)?;
        let com_height = match p.com.height {
            Some(h) => h,
            None => upright_com_height(robot, p, &swings, &hip)?,
        };
        let lipm = Lipm::new(robot.params().gravity, com_height)?;
        let bcs: Vec<(f64, f64)> = match p.com.boundary {
            ComBoundary::Periodic => {
                let a = periodic_com(&lipm, p)?;
                (0..=cycles).map(|k| (k as f64 * tc, a + k as f64 * p.step)).collect()
            }
            b => (0..=cycles)
                .filter(|&k| b == ComBoundary::EveryCycle || k == 0 || k == cycles)
                .map(|k| {
                    let t = k as f64 * tc;
                    (t, hip.eval(t)[0] + p.com.offset)
                })
                .collect(),
        };
        let com = lipm.solve_exact(&zmp, &bcs)?;
        let drive = zmp.clone();
        let mut plan = GaitPlan {
            robot: robot.clone(),
            params: *p,
            cycles,
            hip,
            swings,
            zmp,
            drive,
            com,
            com_height,
            replans: Vec::new(),
            warps: Vec::new(),
            steps: Vec::new(),
            hip_follows: Vec::new(),
        };
        for _ in 0..p.zmp_correction.iterations {
            plan.correct_zmp(&lipm, &bcs)?;
        }
        // Check feasibility at every break point and on a 10 ms grid.
        let mut times: Vec<f64> =
            (0..=(plan.duration() / 0.01).round() as usize).map(|i| i as f64 * 0.01).collect();
        for k in 0..cycles {
            let t0 = k as f64 * tc;
            times.extend([t0, t0 + p.double_support, t0 + p.t_max, t0 + tc - 1e-9]);
        }
        for t in times {
            plan.reference(t.min(plan.duration()))?;
        }
        Ok(plan)
    }

    /// One correction step: sample the multibody ZMP error on a grid that
    /// includes every knot of the desired ZMP, add it to the driving ZMP,
    /// and solve the pendulum again from the plan's first to its last
    /// boundary value (interior boundary values are dropped so that the
    /// corrected CoM stays C² across cycles).
    fn correct_zmp(&mut self, lipm: &Lipm, bcs: &[(f64, f64)]) -> Result<(), GaitError> {
        let step = self.params.zmp_correction.step;
        let mut times: Vec<f64> = self.zmp.knots().iter().map(|k| k.0).collect();
        let (t0, t1) = self.zmp.horizon();
        let n = ((t1 - t0) / step).ceil() as usize;
        times.extend((1..n).map(|i| t0 + i as f64 * step));
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-3 * step);
        let mut knots = Vec::with_capacity(times.len());
        for &t in &times {
            let r = self.reference(t)?;
            knots.push((t, self.drive.eval(t).0 + (r.zmp - self.multibody_zmp(&r))));
        }
        self.drive = ZmpProfile::new(knots)?;
        let ends = [bcs[0], bcs[bcs.len() - 1]];
        self.com = lipm.solve_exact(&self.drive, &ends)?;
        Ok(())
    }

    /// The ZMP profile that drives the pendulum (the desired one unless
    /// `zmp_correction` is on).
    #[must_use]
    pub fn drive_profile(&self) -> &ZmpProfile {
        &self.drive
    }

    /// The robot the plan is for.
    #[must_use]
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &GaitParams {
        &self.params
    }

    /// Number of cycles.
    #[must_use]
    pub fn cycles(&self) -> usize {
        self.cycles
    }

    /// Total duration \[s\]: `cycles · Tc`, less what step changes gained
    /// ([`GaitPlan::stepped_from`]).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.cycles as f64 * self.params.cycle - self.warps.iter().map(|w| w.gain).sum::<f64>()
    }

    /// Height of the inverted pendulum \[m\].
    #[must_use]
    pub fn com_height(&self) -> f64 {
        self.com_height
    }

    /// The desired-ZMP profile the pendulum is driven by.
    #[must_use]
    pub fn zmp_profile(&self) -> &ZmpProfile {
        &self.zmp
    }

    /// The inverted pendulum of the plan.
    pub fn pendulum(&self) -> Result<Lipm, GaitError> {
        Ok(Lipm::new(self.robot.params().gravity, self.com_height)?)
    }

    /// The planned CoM `[x, ẋ, ẍ]` at `t`.
    #[must_use]
    pub fn com(&self, t: f64) -> [f64; 3] {
        match self.replan_at(t) {
            Some(r) => r.com.eval(t),
            None => self.com.eval(t),
        }
    }

    /// The desired ZMP at `t`.
    #[must_use]
    pub fn zmp(&self, t: f64) -> f64 {
        match self.replan_at(t) {
            Some(r) => r.zmp.eval(t).0,
            None => self.zmp.eval(t).0,
        }
    }

    /// The rate of the desired ZMP at `t` [m/s].
    #[must_use]
    pub fn zmp_rate(&self, t: f64) -> f64 {
        match self.replan_at(t) {
            Some(r) => r.zmp.eval(t).1,
            None => self.zmp.eval(t).1,
        }
    }

    /// Cycle index and phase at `t` (clamped to the plan).
    #[must_use]
    pub fn phase_at(&self, t: f64) -> (usize, Phase) {
        let t = self.base_time(t.clamp(0.0, self.duration()))[0];
        self.base_phase(t)
    }

    /// Cycle index and phase at the base plan's time `t`.
    fn base_phase(&self, t: f64) -> (usize, Phase) {
        let tc = self.params.cycle;
        let t = t.clamp(0.0, self.cycles as f64 * tc);
        let k = ((t / tc).floor() as usize).min(self.cycles - 1);
        let local = t - k as f64 * tc;
        (k, if local < self.params.double_support { Phase::Dsp } else { Phase::Ssp })
    }

    /// The cycle, and the motions of the swinging (rear in the DSP) foot and
    /// of the other foot, at the base plan's time `u`.
    fn feet_at(&self, u: f64) -> (usize, &Swing, &Swing) {
        let (k, _) = self.base_phase(u);
        (k, &self.swings[k + 1], &self.swings[k])
    }

    /// Times of phase switches: `(t, phase after)`.
    #[must_use]
    pub fn switches(&self) -> Vec<(f64, Phase)> {
        self.switch_times().collect()
    }

    /// [`GaitPlan::switches`] without allocating.
    pub fn switch_times(&self) -> impl Iterator<Item = (f64, Phase)> + '_ {
        let (tc, td) = (self.params.cycle, self.params.double_support);
        (0..self.cycles).flat_map(move |k| {
            let t0 = k as f64 * tc;
            let strike = (k > 0).then(|| (self.plan_time(t0), Phase::Dsp));
            strike.into_iter().chain(std::iter::once((self.plan_time(t0 + td), Phase::Ssp)))
        })
    }

    /// The support polygon at `t` for the reference `r`.
    #[must_use]
    pub fn support(&self, r: &Reference) -> SupportPolygon {
        match r.joints {
            Joints::Ssp { .. } => self.robot.ssp(r.stance).support_polygon(r.origin),
            Joints::Dsp { q, .. } => self.robot.dsp(r.stance).support_polygon(&q, r.origin, 1e-9),
        }
    }

    /// The full-model ZMP of the reference motion at `r`.
    #[must_use]
    pub fn multibody_zmp(&self, r: &Reference) -> f64 {
        self.multibody_zmp_and_normal(r).0
    }

    /// [`GaitPlan::multibody_zmp`] and the vertical ground force the
    /// reference motion at `r` needs \[N\] (`ChainState::zmp_and_normal`;
    /// not positive: the plan asks the ground to pull).
    #[must_use]
    pub fn multibody_zmp_and_normal(&self, r: &Reference) -> (f64, f64) {
        match r.joints {
            Joints::Ssp { q, qd, qdd } => self.robot.ssp(r.stance).at(&q, &qd).zmp_and_normal(&qdd, r.origin),
            Joints::Dsp { q, qd, qdd } => self.robot.dsp(r.stance).at(&q, &qd).zmp_and_normal(&qdd, r.origin),
        }
    }

    /// The robot's weight `m g` \[N\].
    pub(crate) fn weight(&self) -> f64 {
        let chain = self.robot.ssp(Side::Left);
        chain.total_mass() * chain.gravity_constant()
    }

    /// The reference at time `t` (clamped to `[0, duration]`). Allocation-free.
    pub fn reference(&self, t: f64) -> Result<Reference, GaitError> {
        let t = t.clamp(0.0, self.duration());
        let w = self.base_time(t);
        let u = w[0].min(self.cycles as f64 * self.params.cycle);
        let (k, phase) = self.base_phase(u);
        let (_, moving, other) = self.feet_at(u);
        let h = self.hip_at(t, u, &w);
        let hip =
            [Vector2::new(h[0], self.params.hip_height), Vector2::new(h[1], 0.0), Vector2::new(h[2], 0.0)];
        let (com, zmp) = (self.com(t), self.zmp(t));
        let knee = self.params.knee;
        let unreachable = |source| GaitError::Unreachable { t, source };
        match phase {
            Phase::Ssp => {
                let chain = self.robot.ssp(other.side);
                let swing = moving.retargeted(retimed_foot(moving.state(u), &w), t);
                let stance = retimed_foot(other.state(u), &w);
                let origin = stance.ankle[0].x;
                let target = SspTarget {
                    hip: hip[0],
                    swing_ankle: swing.ankle[0],
                    swing_foot_angle: swing.angle[0],
                    trunk_angle: FRAC_PI_2,
                };
                let q = chain.inverse_kinematics(&target, origin, knee).map_err(unreachable)?;
                let (q, qd, qdd, trunk) = self.rates::<6>(chain, q, origin, &hip, &swing, None, com, t)?;
                Ok(Reference {
                    t,
                    cycle: k,
                    phase,
                    stance: other.side,
                    origin,
                    joints: Joints::Ssp { q, qd, qdd },
                    hip,
                    swing_foot: swing,
                    stance_foot: stance,
                    com,
                    zmp,
                    trunk,
                })
            }
            Phase::Dsp => {
                let chain = self.robot.dsp(moving.side);
                let rear = retimed_foot(moving.state(u), &w);
                let front = retimed_foot(other.state(u), &w);
                let origin = moving.x_start + chain.stance_leg().foot.toe;
                let target = DspTarget {
                    rear_foot_angle: rear.angle[0],
                    hip: hip[0],
                    front_ankle: front.ankle[0],
                    front_foot_angle: front.angle[0],
                    trunk_angle: FRAC_PI_2,
                };
                let q = chain.inverse_kinematics(&target, origin, knee).map_err(unreachable)?;
                let (q, qd, qdd, trunk) =
                    self.rates::<7>(chain, q, origin, &hip, &front, Some(&rear), com, t)?;
                Ok(Reference {
                    t,
                    cycle: k,
                    phase,
                    stance: moving.side,
                    origin,
                    joints: Joints::Dsp { q, qd, qdd },
                    hip,
                    swing_foot: front,
                    stance_foot: rear,
                    com,
                    zmp,
                    trunk,
                })
            }
        }
    }

    /// Analytic joint rates and accelerations from the task motion
    /// (`q̇ = J⁻¹ẋ`, `q̈ = J⁻¹(ẍ − J̇q̇)`), then the trunk from the CoM plan
    /// (Eq. 32 with every body, feet included).
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn rates<const N: usize>(
        &self,
        chain: &Chain<N>,
        mut q: SVector<f64, N>,
        origin: f64,
        hip: &[Vector2<f64>; 3],
        foot: &FootState,
        rear: Option<&FootState>,
        com: [f64; 3],
        t: f64,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>, SVector<f64, N>, [f64; 3]), GaitError> {
        let o = N - 6; // 1 in the DSP: φ1 comes first
        // Task rows: [φ1 (DSP)], hip x, z, foot ankle x, z, foot angle α5, trunk α0.
        let mut j = SMatrix::<f64, N, N>::zeros();
        let at_rest = chain.at(&q, &SVector::zeros());
        let jh = at_rest.landmark_jacobian(Landmark::Hip);
        let ja = at_rest.landmark_jacobian(Landmark::SwingAnkle);
        if o == 1 {
            j[(0, 0)] = 1.0;
        }
        for c in 0..N {
            j[(o, c)] = jh[(0, c)];
            j[(o + 1, c)] = jh[(1, c)];
            j[(o + 2, c)] = ja[(0, c)];
            j[(o + 3, c)] = ja[(1, c)];
            // α5 = Σ of every coordinate up to θ5; α0 = (φ1) + θ1 + θ2 + θ0
            j[(o + 4, c)] = if c <= o + 4 { 1.0 } else { 0.0 };
            j[(o + 5, c)] = if c <= o + 1 || c == o + 5 { 1.0 } else { 0.0 };
        }
        let mut v = SVector::<f64, N>::zeros();
        let mut a = SVector::<f64, N>::zeros();
        if let Some(r) = rear {
            v[0] = r.angle[1];
            a[0] = r.angle[2];
        }
        let singular = || GaitError::Singular { t };
        let fill = |v: &mut SVector<f64, N>, d: usize| {
            v[o] = hip[d].x;
            v[o + 1] = hip[d].y;
            v[o + 2] = foot.ankle[d].x;
            v[o + 3] = foot.ankle[d].y;
            v[o + 4] = foot.angle[d];
        };
        fill(&mut v, 1);
        // one factorisation for both solves, one trigonometry for both states
        let lu = SmallLu::new(&j).ok_or_else(singular)?;
        let mut qd = lu.solve(&v);
        fill(&mut a, 2);
        let moving = at_rest.with_rates(&qd);
        let bias_h = moving.landmark_jdot_qdot(Landmark::Hip);
        let bias_a = moving.landmark_jdot_qdot(Landmark::SwingAnkle);
        a[o] -= bias_h.x;
        a[o + 1] -= bias_h.y;
        a[o + 2] -= bias_a.x;
        a[o + 3] -= bias_a.y;
        let mut qdd = lu.solve(&a);

        // Trunk: the legs do not depend on θ0, so their part of q, q̇, q̈ is final.
        let m = chain.total_mass();
        let trunk = chain.body_info(Body::Trunk);
        let (m0, c0) = (trunk.mass, trunk.com_offset);
        let trunk_com = Landmark::Com(Body::Trunk);
        // S = Σ_{b ≠ trunk} m_b x_b = M x_CM − m0 x_trunk (independent of θ0)
        let s = m * moving.com(origin).x - m0 * moving.landmark(trunk_com, origin).x;
        let js = moving.com_jacobian() * m - moving.landmark_jacobian(trunk_com) * m0;
        let jdqd = moving.com_jdot_qdot() * m - moving.landmark_jdot_qdot(trunk_com) * m0;
        let sd = (js.row(0) * qd)[0];
        let sdd = (js.row(0) * qdd)[0] + jdqd.x;
        // Eq. 32, sign corrected: the trunk CoM x that puts the whole CoM at the plan.
        let x0 = [(m * com[0] - s) / m0, (m * com[1] - sd) / m0, (m * com[2] - sdd) / m0];
        let u = (x0[0] - hip[0].x) / c0;
        if !(u.abs() < 1.0) {
            return Err(GaitError::TrunkOutOfReach { t, required: x0[0] - hip[0].x, reach: c0 });
        }
        let ud = (x0[1] - hip[1].x) / c0;
        let udd = (x0[2] - hip[2].x) / c0;
        let alpha = u.acos();
        let (sa, ca) = alpha.sin_cos();
        let alpha_d = -ud / sa;
        let alpha_dd = -(udd + ca * alpha_d * alpha_d) / sa;
        // θ0 = α0 − α2, α2 = (φ1) + θ1 + θ2
        let a2 = |x: &SVector<f64, N>| (0..=o + 1).map(|i| x[i]).sum::<f64>();
        q[o + 5] = biped_core::wrap_near(alpha - a2(&q), 0.0);
        qd[o + 5] = alpha_d - a2(&qd);
        qdd[o + 5] = alpha_dd - a2(&qdd);
        Ok((q, qd, qdd, [alpha, alpha_d, alpha_dd]))
    }

    /// Foot states of both legs at `t`, by physical side.
    #[must_use]
    pub fn foot(&self, side: Side, t: f64) -> FootState {
        let w = self.base_time(t.clamp(0.0, self.duration()));
        let u = w[0].min(self.cycles as f64 * self.params.cycle);
        let (_, moving, other) = self.feet_at(u);
        let swing = if moving.side == side { moving } else { other };
        swing.retargeted(retimed_foot(swing.state(u), &w), t.clamp(0.0, self.duration()))
    }

    /// The hip's x `[x, ẋ, ẍ]` at the plan's time `s`, base time `u` (`w`
    /// the clock map there): the hip spline, or after a step change its
    /// bridge and then the base plan's offset from the step's CoM
    /// ([`HipFollow`]).
    fn hip_at(&self, s: f64, u: f64, w: &[f64; 3]) -> [f64; 3] {
        let h = self.hip.eval(u);
        match self.hip_follows.iter().rev().find(|f| f.a <= s) {
            None => retimed(h, w),
            Some(f) => match &f.bridge {
                Some(bridge) if s < f.b => bridge.eval(s),
                _ => {
                    let (c, m) = (self.com.eval(u), f.com.eval(s));
                    let off = retimed([h[0] - c[0], h[1] - c[1], h[2] - c[2]], w);
                    [off[0] + m[0], off[1] + m[1], off[2] + m[2]]
                }
            },
        }
    }

    /// The hip follows `com` from `b` on, bridged from `start` at `a`.
    pub(crate) fn follow_hip(
        &mut self,
        a: f64,
        b: f64,
        start: [f64; 3],
        com: LipmSolution,
    ) -> Result<(), GaitError> {
        self.hip_follows.push(HipFollow { a, b, com, bridge: None });
        let w = self.base_time(b);
        let end = self.hip_at(b, w[0], &w);
        let bridge = QuinticSpline::new(&[
            Knot::clamped(a, start[0], start[1], start[2]),
            Knot::clamped(b, end[0], end[1], end[2]),
        ])
        .map_err(|source| GaitError::Spline { what: "hip bridge", source })?;
        if let Some(f) = self.hip_follows.last_mut() {
            f.bridge = Some(bridge);
        }
        Ok(())
    }
}

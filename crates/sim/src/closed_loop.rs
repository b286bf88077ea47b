//! The closed loop: sample-and-hold control of the real robot.

use crate::{SimError, TrackingMetrics};
use biped_control::{AnyController, Controller, DynamicsTerms, IntegralPolicy, Setpoint, State};
use biped_core::{Phase, Side, Validate, check_positive, check_range, wrap_near};
use biped_gait::{GaitPlan, Joints};
use biped_model::{
    Baumgarte, INDEPENDENT, ImpactModel, Landmark, PointForce, Robot, TorqueSplit, Vector5, Vector7,
};
use nalgebra::{SVector, Vector2, Vector6};

/// Simulation settings (plain data; units in the field docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Control period [s] (default 1e-3: 1 kHz).
    pub control_dt: f64,
    /// RK4 substeps per control period (default 1: at 1 kHz one RK4 step per
    /// period is converged to ~1e-10, see docs/performance.md).
    pub substeps: usize,
    /// Baumgarte gain `a = b` of the DSP heel constraint [1/s] (default 20).
    pub baumgarte: f64,
    /// How the DSP controller's `τ̂` is split over the six motors.
    pub split: TorqueSplit,
    /// What happens to controller integrals at phase switches.
    pub integral: IntegralPolicy,
    /// A joint tracking error beyond this ends the run as a runaway [rad] (default 1).
    pub runaway: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            control_dt: 1e-3,
            substeps: 1,
            baumgarte: 20.0,
            split: TorqueSplit::default(),
            integral: IntegralPolicy::Reset,
            runaway: 1.0,
        }
    }
}

impl Validate for SimSettings {
    fn validate(&self) -> Result<(), biped_core::ParamError> {
        check_range("control_dt", self.control_dt, 1e-6, 0.1)?;
        check_range("substeps", self.substeps as f64, 1.0, 1000.0)?;
        check_positive("baumgarte", self.baumgarte)?;
        check_positive("runaway", self.runaway)
    }
}

/// A force on the real robot, active on `[start, end)` (constant, step with
/// `end = ∞`, or pulse).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance {
    /// Where it acts.
    pub at: Landmark,
    /// The force [N].
    pub force: Vector2<f64>,
    /// Start [s].
    pub start: f64,
    /// End [s].
    pub end: f64,
}

/// Why a run ended early.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FallReason {
    /// The state stopped being finite.
    Diverged,
    /// A contact's normal force went negative: the foot lifts off.
    LiftOff {
        /// Which contact: `"stance foot"`, `"rear toe"` or `"front heel"`.
        contact: &'static str,
        /// The normal force [N].
        normal_force: f64,
    },
    /// The centre of pressure left the support polygon: the foot tips.
    Tipping {
        /// Centre of pressure [m].
        cop: f64,
        /// Support polygon `[lo, hi]` [m].
        support: [f64; 2],
    },
    /// A joint's tracking error exceeded the runaway limit.
    Runaway {
        /// Coordinate index.
        joint: usize,
        /// Its error [rad].
        error: f64,
    },
    /// The reduced model or the torque split was singular.
    Singular,
    /// The plan could not be evaluated or disagrees with the plant's phase.
    Plan,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The whole plan was walked.
    Completed,
    /// It ended early at `t`.
    Fell {
        /// When [s].
        t: f64,
        /// Why.
        reason: FallReason,
    },
}

/// What the loop reports at each control sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Phase.
    pub phase: Phase,
    /// Stance (rear) leg.
    pub stance: Side,
    /// Tracking error (SSP `[θ1..θ5, θ0]`; DSP `[φ1, θ1, θ2, θ3, θ0, 0]`) [rad].
    pub error: [f64; 6],
    /// Motor torques `[τ1..τ5, τ0]` held over the period [N·m].
    pub torque: [f64; 6],
    /// Ground contact of the real robot at the sample, under that torque.
    pub contact: ContactState,
}

/// The real robot's ground contact at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// ZMP by the model formula from the simulated accelerations [m]
    /// (ignores external forces).
    pub zmp: f64,
    /// Centre of pressure of the ground reactions [m].
    pub cop: f64,
    /// Support polygon `[lo, hi]` [m].
    pub support: [f64; 2],
    /// Smallest normal force over the contacts [N].
    pub normal_min: f64,
    /// Largest required friction coefficient `|F_t| / F_n` over the contacts.
    pub friction: f64,
}

#[derive(Debug, Clone, Copy)]
enum Plant {
    Ssp { stance: Side, origin: f64, q: Vector6<f64>, qd: Vector6<f64> },
    Dsp { rear: Side, origin: f64, heel: Vector2<f64>, q: Vector7, qd: Vector7 },
}

/// One closed-loop run.
#[derive(Debug, Clone)]
pub struct Simulation<'a> {
    plan: &'a GaitPlan,
    real: &'a Robot,
    nominal: &'a Robot,
    ssp: AnyController<6>,
    dsp: AnyController<5>,
    settings: SimSettings,
    pushes: Vec<Disturbance>,
    active: Vec<PointForce>,
}

/// One RK4 step; `first` is the acceleration at the start if already known.
fn rk4<const N: usize>(
    q: &mut SVector<f64, N>,
    v: &mut SVector<f64, N>,
    h: f64,
    first: Option<SVector<f64, N>>,
    mut f: impl FnMut(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
) {
    let (q0, v0) = (*q, *v);
    let a1 = first.unwrap_or_else(|| f(&q0, &v0));
    let (q2, v2) = (q0 + v0 * (h / 2.0), v0 + a1 * (h / 2.0));
    let a2 = f(&q2, &v2);
    let (q3, v3) = (q0 + v2 * (h / 2.0), v0 + a2 * (h / 2.0));
    let a3 = f(&q3, &v3);
    let (q4, v4) = (q0 + v3 * h, v0 + a3 * h);
    let a4 = f(&q4, &v4);
    *q = q0 + (v0 + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0);
    *v = v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
}

impl<'a> Simulation<'a> {
    /// A run of `plan` on the `real` robot, the controllers using `nominal`.
    pub fn new(
        plan: &'a GaitPlan,
        real: &'a Robot,
        nominal: &'a Robot,
        ssp: AnyController<6>,
        dsp: AnyController<5>,
        settings: SimSettings,
        pushes: Vec<Disturbance>,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let n = pushes.len();
        Ok(Simulation { plan, real, nominal, ssp, dsp, settings, pushes, active: Vec::with_capacity(n) })
    }

    fn forces_at(&mut self, t: f64) {
        self.active.clear();
        for p in &self.pushes {
            if t >= p.start && t < p.end {
                self.active.push(PointForce { at: p.at, force: p.force });
            }
        }
    }

    /// Runs the plan; `observe` sees every control sample.
    pub fn run(&mut self, mut observe: impl FnMut(&Sample)) -> (Outcome, TrackingMetrics) {
        let mut metrics = TrackingMetrics::default();
        let fell = |t, reason| Outcome::Fell { t, reason };
        let Ok(r0) = self.plan.reference(0.0) else { return (fell(0.0, FallReason::Plan), metrics) };
        let Joints::Dsp { q, qd, .. } = r0.joints else { return (fell(0.0, FallReason::Plan), metrics) };
        let mut plant = Plant::Dsp {
            rear: r0.stance,
            origin: r0.origin,
            heel: self.real.dsp(r0.stance).heel(&q, r0.origin),
            q,
            qd,
        };
        let dt = self.settings.control_dt;
        let n = (self.plan.duration() / dt).round() as usize;
        for k in 0..n {
            let t = k as f64 * dt;
            let Ok(r) = self.plan.reference(t) else { return (fell(t, FallReason::Plan), metrics) };
            // phase switches of the real robot, at the plan's instants
            plant = match (plant, r.phase) {
                (Plant::Ssp { stance, origin, q, qd }, Phase::Dsp) => {
                    let Some(hs) = self.real.ssp(stance).heel_strike(
                        self.real.dsp(stance),
                        &q,
                        &qd,
                        origin,
                        ImpactModel::Unilateral,
                    ) else {
                        return (fell(t, FallReason::Singular), metrics);
                    };
                    self.switch();
                    Plant::Dsp { rear: stance, origin: hs.origin, heel: hs.heel, q: hs.q, qd: hs.qd }
                }
                (Plant::Dsp { rear, origin, q, qd, .. }, Phase::Ssp) => {
                    let Some(to) = self.real.dsp(rear).toe_off(&q, &qd, origin) else {
                        return (fell(t, FallReason::Singular), metrics);
                    };
                    self.switch();
                    Plant::Ssp { stance: rear.other(), origin: to.origin, q: to.q, qd: to.qd }
                }
                (p, _) => p,
            };
            let mut error = [0.0; 6];
            let (u, stance) = match (&plant, r.joints) {
                (Plant::Ssp { stance, q, qd, .. }, Joints::Ssp { q: rq, qd: rqd, qdd: rqdd })
                    if *stance == r.stance =>
                {
                    let terms = self.nominal.ssp(*stance).terms(q, qd);
                    for i in 0..6 {
                        error[i] = wrap_near(q[i] - rq[i], 0.0);
                    }
                    let x = State { q: rq + Vector6::from(error), qd: *qd };
                    let tau = self.ssp.step(&terms, &x, &Setpoint { q: rq, qd: rqd, qdd: rqdd }, dt);
                    (tau, *stance)
                }
                (Plant::Dsp { rear, q, qd, .. }, Joints::Dsp { q: rq, qd: rqd, qdd: rqdd })
                    if *rear == r.stance =>
                {
                    let Some(red) = self.nominal.dsp(*rear).reduced(q, qd) else {
                        return (fell(t, FallReason::Singular), metrics);
                    };
                    let pick = |v: &Vector7| Vector5::from_fn(|i, _| v[INDEPENDENT[i]]);
                    let (b, bd, rb) = (pick(q), pick(qd), pick(&rq));
                    for i in 0..5 {
                        error[i] = wrap_near(b[i] - rb[i], 0.0);
                    }
                    let terms =
                        DynamicsTerms { mass: red.mass, coriolis: red.coriolis, gravity: red.gravity };
                    let x = State { q: rb + Vector5::from_fn(|i, _| error[i]), qd: bd };
                    let tau_hat =
                        self.dsp.step(&terms, &x, &Setpoint { q: rb, qd: pick(&rqd), qdd: pick(&rqdd) }, dt);
                    let Some(u) = self.nominal.dsp(*rear).split_torque(&red, &tau_hat, &self.settings.split)
                    else {
                        return (fell(t, FallReason::Singular), metrics);
                    };
                    (u, *rear)
                }
                _ => return (fell(t, FallReason::Plan), metrics),
            };
            metrics.push(r.phase, &error[..if r.phase == Phase::Ssp { 6 } else { 5 }]);
            self.forces_at(t);
            let (contact, qdd0) = match self.contact(&plant, &u) {
                Ok(c) => c,
                Err(reason) => return (fell(t, reason), metrics),
            };
            observe(&Sample { t, phase: r.phase, stance, error, torque: u.into(), contact });
            if let Some((joint, e)) = error.iter().enumerate().find(|(_, e)| e.abs() > self.settings.runaway)
            {
                return (fell(t, FallReason::Runaway { joint, error: *e }), metrics);
            }
            // integrate the real robot over the period with the torque held
            let h = dt / self.settings.substeps as f64;
            for j in 0..self.settings.substeps {
                self.forces_at(t + j as f64 * h);
                let ext = &self.active;
                // the contact check already evaluated the first stage of the first substep
                let first = (j == 0).then_some(qdd0);
                match &mut plant {
                    Plant::Ssp { stance, q, qd, .. } => {
                        let m = self.real.ssp(*stance);
                        let first = first.map(|a| a.fixed_rows::<6>(0).into_owned());
                        rk4(q, qd, h, first, |q, v| m.forward_dynamics(q, v, &u, ext));
                    }
                    Plant::Dsp { rear, origin, heel, q, qd } => {
                        let m = self.real.dsp(*rear);
                        let b =
                            Baumgarte { heel: *heel, a: self.settings.baumgarte, b: self.settings.baumgarte };
                        let o = *origin;
                        rk4(q, qd, h, first, |q, v| m.constrained_dynamics(q, v, &u, ext, Some(&b), o).qdd);
                    }
                }
            }
            let finite = match &plant {
                Plant::Ssp { q, qd, .. } => q.iter().chain(qd.iter()).all(|x| x.is_finite()),
                Plant::Dsp { rear, origin, heel, q, qd } => {
                    let drift = (self.real.dsp(*rear).heel(q, *origin) - heel).norm();
                    metrics.max_heel_drift = metrics.max_heel_drift.max(drift);
                    q.iter().chain(qd.iter()).all(|x| x.is_finite())
                }
            };
            if !finite {
                return (fell(t + dt, FallReason::Diverged), metrics);
            }
        }
        (Outcome::Completed, metrics)
    }

    fn switch(&mut self) {
        if self.settings.integral == IntegralPolicy::Reset {
            self.ssp.reset();
            self.dsp.reset();
        }
    }

    /// Contacts are checked, not assumed: the real robot's reactions under
    /// the torque `u` at the current state; a negative normal force is a
    /// lift-off, a single-support centre of pressure outside the sole a tip.
    /// Also returns the acceleration it computed (SSP padded to 7 entries),
    /// which is the first RK4 stage of the period.
    fn contact(&self, plant: &Plant, u: &SVector<f64, 6>) -> Result<(ContactState, Vector7), FallReason> {
        let ext = &self.active;
        let ratio = |f: Vector2<f64>| (f.x / f.y).abs();
        match plant {
            Plant::Ssp { stance, origin, q, qd } => {
                let m = self.real.ssp(*stance);
                let qdd = m.forward_dynamics(q, qd, u, ext);
                let r = m.ground_reaction(q, qd, &qdd, ext, *origin);
                let sp = m.support_polygon(*origin);
                if !(r.force.y.is_finite() && r.cop.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                if !(r.force.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "stance foot", normal_force: r.force.y });
                }
                if !(sp.margin(r.cop) >= 0.0) {
                    return Err(FallReason::Tipping { cop: r.cop, support: [sp.lo, sp.hi] });
                }
                let state = ContactState {
                    zmp: m.zmp(q, qd, &qdd, *origin),
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    normal_min: r.force.y,
                    friction: ratio(r.force),
                };
                Ok((state, Vector7::from_fn(|i, _| if i < 6 { qdd[i] } else { 0.0 })))
            }
            Plant::Dsp { rear, origin, heel, q, qd } => {
                let m = self.real.dsp(*rear);
                let b = Baumgarte { heel: *heel, a: self.settings.baumgarte, b: self.settings.baumgarte };
                let acc = m.constrained_dynamics(q, qd, u, ext, Some(&b), *origin);
                let r = m.ground_reactions(q, qd, &acc, ext, *origin);
                let sp = m.support_polygon(q, *origin, 1e-6);
                if !(r.toe.y.is_finite() && r.heel.y.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                if !(r.toe.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "rear toe", normal_force: r.toe.y });
                }
                if !(r.heel.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "front heel", normal_force: r.heel.y });
                }
                let state = ContactState {
                    zmp: m.zmp(q, qd, &acc.qdd, *origin),
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    normal_min: r.toe.y.min(r.heel.y),
                    friction: ratio(r.toe).max(ratio(r.heel)),
                };
                Ok((state, acc.qdd))
            }
        }
    }
}

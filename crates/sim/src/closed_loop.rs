//! The closed loop: sample-and-hold control of the real robot.

use crate::integrate::{Dopri, step};
use crate::metrics::{Metrics, Recorder};
use crate::noise::Gaussian;
use crate::settings::{ContactPolicy, Integrator, MAX_DELAY};
use crate::{Disturbance, ReferenceTable, SimError, SimSettings};
use biped_control::{AnyController, Controller, DynamicsTerms, IntegralPolicy, Setpoint, State};
use biped_core::{Phase, Side, Validate, wrap_near};
use biped_gait::{GaitPlan, Joints, Reference};
use biped_model::{Baumgarte, INDEPENDENT, ImpactModel, PointForce, Robot, Vector5, Vector7};
use nalgebra::{SVector, Vector2, Vector6};
use serde::Serialize;

/// Why a run ended early.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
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
    /// The adaptive integrator needed more steps than allowed in a period.
    StepFailure,
    /// The plan could not be evaluated or disagrees with the plant's phase.
    Plan,
}

impl std::fmt::Display for FallReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::Diverged => write!(f, "diverged (non-finite state)"),
            FallReason::LiftOff { contact, normal_force } => {
                write!(f, "lift-off of the {contact} (normal force {normal_force:.2} N)")
            }
            FallReason::Tipping { cop, support } => write!(
                f,
                "tipping (centre of pressure {cop:.4} m outside [{:.4}, {:.4}] m)",
                support[0], support[1]
            ),
            FallReason::Runaway { joint, error } => {
                write!(f, "runaway of coordinate {joint} (error {error:.3} rad)")
            }
            FallReason::Singular => write!(f, "singular reduced model or torque split"),
            FallReason::StepFailure => write!(f, "adaptive integrator exceeded its step budget"),
            FallReason::Plan => write!(f, "plan could not be evaluated"),
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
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

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Outcome::Completed => write!(f, "completed"),
            Outcome::Fell { t, reason } => write!(f, "fell at {t:.3} s: {reason}"),
        }
    }
}

/// What the loop reports at each control sample (a trace row).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Phase.
    pub phase: Phase,
    /// Stance (rear) leg.
    pub stance: Side,
    /// World x of the chain's root: the stance ankle (SSP) or the rear toe
    /// (DSP), as the model's `origin` argument [m].
    pub origin: f64,
    /// Real robot's coordinates (SSP `[θ1..θ5, θ0, 0]`, DSP
    /// `[φ1, θ1..θ5, θ0]`) [rad].
    pub q: [f64; 7],
    /// Their rates [rad/s].
    pub qd: [f64; 7],
    /// Desired controlled coordinates (SSP `[θ1..θ5, θ0]`; DSP
    /// `[φ1, θ1, θ2, θ3, θ0, 0]`) [rad].
    pub desired: [f64; 6],
    /// Tracking error, true state minus desired, same order [rad].
    pub error: [f64; 6],
    /// Sliding variable of the active controller, same order [rad/s]
    /// (0 for computed torque).
    pub s: [f64; 6],
    /// `η` the controller used (the fuzzy-regulated value for the fuzzy
    /// sliding mode), same order [N·m].
    pub eta: [f64; 6],
    /// Switching gain `K` the controller used, same order [N·m].
    pub gain: [f64; 6],
    /// Motor torques `[τ1..τ5, τ0]` the controller commanded [N·m].
    pub command: [f64; 6],
    /// Motor torques applied over the period (after delay and limits) [N·m].
    pub torque: [f64; 6],
    /// The plan's ZMP [m].
    pub zmp_plan: f64,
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
    /// Ground forces `[F_x, F_z]` on the stance foot (SSP) or the rear toe
    /// (DSP) [N].
    pub rear: [f64; 2],
    /// Ground force on the front heel (DSP; zero in SSP) [N].
    pub front: [f64; 2],
    /// Smallest normal force over the contacts [N].
    pub normal_min: f64,
    /// Largest required friction coefficient `|F_t| / F_n` over the contacts.
    pub friction: f64,
}

impl ContactState {
    /// Signed distance of the centre of pressure to the support polygon
    /// (positive inside) [m].
    #[must_use]
    pub fn margin(&self) -> f64 {
        biped_model::SupportPolygon { lo: self.support[0], hi: self.support[1] }.margin(self.cop)
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Plant {
    Ssp { stance: Side, origin: f64, q: Vector6<f64>, qd: Vector6<f64> },
    Dsp { rear: Side, origin: f64, heel: Vector2<f64>, q: Vector7, qd: Vector7 },
}

impl Plant {
    fn finite(&self) -> bool {
        match self {
            Plant::Ssp { q, qd, .. } => q.iter().chain(qd.iter()).all(|x| x.is_finite()),
            Plant::Dsp { q, qd, .. } => q.iter().chain(qd.iter()).all(|x| x.is_finite()),
        }
    }

    /// Coordinates and rates padded to 7 entries.
    fn state(&self) -> ([f64; 7], [f64; 7]) {
        let mut out = ([0.0; 7], [0.0; 7]);
        match self {
            Plant::Ssp { q, qd, .. } => {
                out.0[..6].copy_from_slice(q.as_slice());
                out.1[..6].copy_from_slice(qd.as_slice());
            }
            Plant::Dsp { q, qd, .. } => {
                out.0.copy_from_slice(q.as_slice());
                out.1.copy_from_slice(qd.as_slice());
            }
        }
        out
    }

    fn origin(&self) -> f64 {
        match self {
            Plant::Ssp { origin, .. } | Plant::Dsp { origin, .. } => *origin,
        }
    }

    /// The six motor rates `[θ̇1..θ̇5, θ̇0]`.
    fn motor_rates(&self) -> [f64; 6] {
        let (_, qd) = self.state();
        match self {
            Plant::Ssp { .. } => qd[..6].try_into().unwrap_or_default(),
            Plant::Dsp { .. } => qd[1..].try_into().unwrap_or_default(),
        }
    }

    /// Total mechanical energy of the real robot [J].
    #[cfg(test)]
    pub(crate) fn energy(&self, robot: &Robot) -> f64 {
        match self {
            Plant::Ssp { stance, q, qd, .. } => {
                let m = robot.ssp(*stance);
                m.kinetic_energy(q, qd) + m.potential_energy(q)
            }
            Plant::Dsp { rear, q, qd, .. } => {
                let m = robot.dsp(*rear);
                m.kinetic_energy(q, qd) + m.potential_energy(q)
            }
        }
    }
}

/// One closed-loop run.
#[derive(Debug, Clone)]
pub struct Simulation<'a> {
    plan: &'a GaitPlan,
    table: Option<&'a ReferenceTable>,
    real: &'a Robot,
    nominal: &'a Robot,
    ssp: AnyController<6>,
    dsp: AnyController<5>,
    settings: SimSettings,
    pushes: Vec<Disturbance>,
    active: Vec<PointForce>,
    recorder: Recorder,
    /// What a run changes as it goes (rebuilt by every start).
    state: RunState,
}

/// The mutable state of one run besides the plant and the controllers.
#[derive(Debug, Clone)]
struct RunState {
    /// The adaptive integrator and its step size, if used.
    dopri: Option<Dopri>,
    noise: Option<Gaussian>,
    /// Last commands, the newest at `(commands − 1) % len`.
    delay_line: [[f64; 6]; MAX_DELAY + 1],
    commands: usize,
    /// Re-initialisation of the setpoint after a phase switch.
    blend: Blend,
}

impl RunState {
    fn new(s: &SimSettings) -> Self {
        let dopri = match s.integrator {
            Integrator::Rk4 { .. } => None,
            Integrator::Adaptive { rtol, atol, max_steps } => {
                Some(Dopri { rtol, atol, max_steps, h: s.control_dt })
            }
        };
        RunState {
            dopri,
            noise: s.noise.map(|n| Gaussian::new(n.seed)),
            delay_line: [[0.0; 6]; MAX_DELAY + 1],
            commands: 0,
            blend: Blend::default(),
        }
    }
}

/// A run in progress ([`Simulation::start`]): step it one control period
/// at a time, then [`Run::finish`].
#[derive(Debug)]
pub struct Run<'s, 'a> {
    sim: &'s mut Simulation<'a>,
    plant: Plant,
    k: usize,
    n: usize,
    recorder: Recorder,
    done: Option<Outcome>,
}

impl Run<'_, '_> {
    /// Advances one control period and returns its sample; `None` once the
    /// run has ended ([`Run::outcome`] says how). The sample at which a run
    /// ends (e.g. a runaway) is still returned.
    pub fn step(&mut self) -> Option<Sample> {
        if self.done.is_some() {
            return None;
        }
        if self.k >= self.n {
            self.done = Some(Outcome::Completed);
            return None;
        }
        let k = self.k;
        self.k += 1;
        match self.sim.advance(&mut self.plant, k, &mut self.recorder) {
            Ok(s) => Some(s),
            Err((sample, outcome)) => {
                self.done = Some(outcome);
                sample
            }
        }
    }

    /// How the run ended, once it has.
    #[must_use]
    pub fn outcome(&self) -> Option<Outcome> {
        self.done
    }

    /// Steps to the end (if not there yet) and returns the outcome and the
    /// metrics.
    pub fn finish(mut self) -> (Outcome, Metrics) {
        while self.step().is_some() {}
        let outcome = self.done.unwrap_or(Outcome::Completed);
        (outcome, self.recorder.finish())
    }
}

/// The setpoint offset that starts at the measured error after a phase
/// switch and fades out smoothly: `o(t) = (e0 + ė0 t) s(t/T)` with the
/// quintic `s(τ) = 1 − 10τ³ + 15τ⁴ − 6τ⁵` (so `o(0) = e0`, `ȯ(0) = ė0`,
/// and `o`, `ȯ`, `ö` vanish at `T`).
#[derive(Debug, Clone, Copy, Default)]
struct Blend {
    pending: bool,
    active: bool,
    t0: f64,
    e0: [f64; 6],
    ed0: [f64; 6],
}

impl Blend {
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
        for (i, p) in pushes.iter().enumerate() {
            p.validate().map_err(|e| e.within(&format!("disturbances[{i}]")))?;
        }
        let n = pushes.len();
        let recorder = Recorder::new(&settings).map_err(|e| {
            biped_core::ParamError::new("metrics.cutoff_hz", settings.metrics.cutoff_hz, e.to_string())
        })?;
        Ok(Simulation {
            plan,
            table: None,
            real,
            nominal,
            ssp,
            dsp,
            settings,
            pushes,
            active: Vec::with_capacity(n),
            recorder,
            state: RunState::new(&settings),
        })
    }

    /// Runs on `table` (the plan tabulated at the control period) instead
    /// of evaluating the plan at every sample: same results, faster.
    pub fn with_references(mut self, table: &'a ReferenceTable) -> Result<Self, SimError> {
        let n = (self.plan.duration() / self.settings.control_dt).round() as usize;
        if table.dt().to_bits() != self.settings.control_dt.to_bits() || table.references().len() != n {
            return Err(SimError::Table(format!(
                "{} samples at dt = {} s, the run needs {n} at dt = {} s",
                table.references().len(),
                table.dt(),
                self.settings.control_dt
            )));
        }
        self.table = Some(table);
        Ok(self)
    }

    fn forces_at(&mut self, t: f64) {
        self.active.clear();
        for p in &self.pushes {
            if p.active(t) {
                self.active.push(PointForce { at: p.at, force: Vector2::from(p.force) });
            }
        }
    }

    /// Runs the plan; `observe` sees every control sample. Returns how the
    /// run ended and its metrics (over the samples before the end).
    pub fn run(&mut self, mut observe: impl FnMut(&Sample)) -> (Outcome, Metrics) {
        let mut run = self.start();
        while let Some(sample) = run.step() {
            observe(&sample);
        }
        run.finish()
    }

    /// Starts a run to be stepped one control period at a time
    /// ([`Run::step`]); every start begins afresh (controllers reset, noise
    /// reseeded, delay line cleared), so runs of one simulation repeat.
    pub fn start(&mut self) -> Run<'_, 'a> {
        self.ssp.reset();
        self.dsp.reset();
        self.state = RunState::new(&self.settings);
        let recorder = self.recorder.clone();
        let n = (self.plan.duration() / self.settings.control_dt).round() as usize;
        let initial = self.plan.reference(0.0).ok().and_then(|r0| match r0.joints {
            Joints::Dsp { q, qd, .. } => Some(Plant::Dsp {
                rear: r0.stance,
                origin: r0.origin,
                heel: self.real.dsp(r0.stance).heel(&q, r0.origin),
                q,
                qd,
            }),
            Joints::Ssp { .. } => None,
        });
        let (plant, done) = match initial {
            Some(p) => (p, None),
            None => (
                Plant::Ssp { stance: Side::Left, origin: 0.0, q: Vector6::zeros(), qd: Vector6::zeros() },
                Some(Outcome::Fell { t: 0.0, reason: FallReason::Plan }),
            ),
        };
        Run { sim: self, plant, k: 0, n, recorder, done }
    }

    /// One control period from sample `k`: the sample, and the outcome if
    /// the run ended with it (the sample is still reported).
    // The error carries the last sample by value: boxing it would allocate
    // on the hot path's exit only, but keeping one shape is simpler.
    #[allow(clippy::result_large_err)]
    fn advance(
        &mut self,
        plant: &mut Plant,
        k: usize,
        rec: &mut Recorder,
    ) -> Result<Sample, (Option<Sample>, Outcome)> {
        let dt = self.settings.control_dt;
        let t = k as f64 * dt;
        let fell = |t, reason| Outcome::Fell { t, reason };
        let live;
        let r = match self.table {
            Some(table) => &table.references()[k],
            None => {
                live = self.plan.reference(t).map_err(|_| (None, fell(t, FallReason::Plan)))?;
                &live
            }
        };
        self.switch_phase(plant, r, rec).map_err(|reason| (None, fell(t, reason)))?;
        let (desired, error, command, stance) =
            self.control(plant, r).map_err(|reason| (None, fell(t, reason)))?;
        let torque = self.actuate(command);
        self.forces_at(t);
        let u = Vector6::from(torque);
        let (contact, qdd0) = self.contact(plant, &u).map_err(|reason| (None, fell(t, reason)))?;
        let [s, eta, gain] = self.sliding(r.phase);
        let (q, qd) = plant.state();
        let sample = Sample {
            t,
            phase: r.phase,
            stance,
            origin: plant.origin(),
            q,
            qd,
            desired,
            error,
            s,
            eta,
            gain,
            command,
            torque,
            zmp_plan: r.zmp,
            contact,
        };
        rec.sample(&sample, &plant.motor_rates(), dt);
        if let Some((joint, e)) = error.iter().enumerate().find(|(_, e)| e.abs() > self.settings.runaway) {
            return Err((Some(sample), fell(t, FallReason::Runaway { joint, error: *e })));
        }
        if let Err(reason) = self.integrate(plant, &u, qdd0, t) {
            return Err((Some(sample), fell(t + dt, reason)));
        }
        if let Plant::Dsp { rear, origin, heel, q, .. } = &*plant {
            rec.heel_drift((self.real.dsp(*rear).heel(q, *origin) - heel).norm());
        }
        if !plant.finite() {
            return Err((Some(sample), fell(t + dt, FallReason::Diverged)));
        }
        Ok(sample)
    }

    /// The real robot's phase switches, at the plan's instants.
    fn switch_phase(
        &mut self,
        plant: &mut Plant,
        r: &Reference,
        rec: &mut Recorder,
    ) -> Result<(), FallReason> {
        let next = match (*plant, r.phase) {
            (Plant::Ssp { stance, origin, q, qd }, Phase::Dsp) => {
                let hs = self
                    .real
                    .ssp(stance)
                    .heel_strike(self.real.dsp(stance), &q, &qd, origin, ImpactModel::Unilateral)
                    .ok_or(FallReason::Singular)?;
                rec.heel_strike(&hs.impact);
                Plant::Dsp { rear: stance, origin: hs.origin, heel: hs.heel, q: hs.q, qd: hs.qd }
            }
            (Plant::Dsp { rear, origin, q, qd, .. }, Phase::Ssp) => {
                let to = self
                    .real
                    .dsp(rear)
                    .toe_off_with(&q, &qd, origin, self.settings.toe_off)
                    .ok_or(FallReason::Singular)?;
                rec.toe_off(&to);
                Plant::Ssp { stance: rear.other(), origin: to.origin, q: to.q, qd: to.qd }
            }
            _ => return Ok(()),
        };
        *plant = next;
        rec.phase_switch();
        self.state.blend = Blend { pending: self.settings.blend > 0.0, ..Blend::default() };
        if self.settings.integral == IntegralPolicy::Reset {
            self.ssp.reset();
            self.dsp.reset();
        }
        Ok(())
    }

    /// Adds the measurement noise to a true value.
    fn measure(&mut self, x: f64, position: bool) -> f64 {
        match (&mut self.state.noise, &self.settings.noise) {
            (Some(g), Some(n)) => x + g.sample() * if position { n.position } else { n.velocity },
            _ => x,
        }
    }

    /// The controller of the plant's phase: desired coordinates, true error,
    /// commanded motor torques and stance side.
    #[allow(clippy::type_complexity)]
    fn control(
        &mut self,
        plant: &Plant,
        r: &Reference,
    ) -> Result<([f64; 6], [f64; 6], [f64; 6], Side), FallReason> {
        let dt = self.settings.control_dt;
        let (mut desired, mut error) = ([0.0; 6], [0.0; 6]);
        match (plant, r.joints) {
            (Plant::Ssp { stance, q, qd, .. }, Joints::Ssp { q: rq, qd: rqd, qdd: rqdd })
                if *stance == r.stance =>
            {
                for i in 0..6 {
                    error[i] = wrap_near(q[i] - rq[i], 0.0);
                    desired[i] = rq[i];
                }
                // what the controller sees: measured angles (unwrapped near the
                // reference) and rates
                let mq = Vector6::from_fn(|i, _| rq[i] + self.measure(error[i], true));
                let mqd = Vector6::from_fn(|i, _| self.measure(qd[i], false));
                let terms = self.nominal.ssp(*stance).terms(&mq, &mqd);
                let x = State { q: mq, qd: mqd };
                let sp = self.blended(r.t, Setpoint { q: rq, qd: rqd, qdd: rqdd }, &x);
                let tau = self.ssp.step(&terms, &x, &sp, dt);
                Ok((desired, error, tau.into(), *stance))
            }
            (Plant::Dsp { rear, q, qd, .. }, Joints::Dsp { q: rq, qd: rqd, qdd: rqdd })
                if *rear == r.stance =>
            {
                let mq = Vector7::from_fn(|i, _| rq[i] + self.measure(wrap_near(q[i] - rq[i], 0.0), true));
                let mqd = Vector7::from_fn(|i, _| self.measure(qd[i], false));
                let m = self.nominal.dsp(*rear);
                let red = m.reduced(&mq, &mqd).ok_or(FallReason::Singular)?;
                let pick = |v: &Vector7| Vector5::from_fn(|i, _| v[INDEPENDENT[i]]);
                let rb = pick(&rq);
                for i in 0..5 {
                    error[i] = wrap_near(q[INDEPENDENT[i]] - rb[i], 0.0);
                    desired[i] = rb[i];
                }
                let terms = DynamicsTerms { mass: red.mass, coriolis: red.coriolis, gravity: red.gravity };
                let x = State { q: pick(&mq), qd: pick(&mqd) };
                let sp = self.blended(r.t, Setpoint { q: rb, qd: pick(&rqd), qdd: pick(&rqdd) }, &x);
                let tau_hat = self.dsp.step(&terms, &x, &sp, dt);
                let u = m.split_torque(&red, &tau_hat, &self.settings.split).ok_or(FallReason::Singular)?;
                Ok((desired, error, u.into(), *rear))
            }
            _ => Err(FallReason::Plan),
        }
    }

    /// The setpoint with the post-switch offset (settings `blend`); arms
    /// the offset at the first sample after a switch from the measured
    /// error.
    fn blended<const N: usize>(&mut self, t: f64, mut sp: Setpoint<N>, x: &State<N>) -> Setpoint<N> {
        let len = self.settings.blend;
        if len <= 0.0 {
            return sp;
        }
        if self.state.blend.pending {
            for i in 0..N {
                self.state.blend.e0[i] = x.q[i] - sp.q[i];
                self.state.blend.ed0[i] = x.qd[i] - sp.qd[i];
            }
            self.state.blend.t0 = t;
            self.state.blend.pending = false;
            self.state.blend.active = true;
        }
        for i in 0..N {
            let (o, od, odd) = self.state.blend.offset(t, len, i);
            sp.q[i] += o;
            sp.qd[i] += od;
            sp.qdd[i] += odd;
        }
        sp
    }

    /// The active controller's sliding variable, `η` and switching gain,
    /// padded to 6.
    fn sliding(&self, phase: Phase) -> [[f64; 6]; 3] {
        let mut out = [[0.0; 6]; 3];
        match phase {
            Phase::Ssp => {
                let d = self.ssp.diagnostics();
                for (o, v) in out.iter_mut().zip([d.s, d.eta, d.gain]) {
                    o.copy_from_slice(v.as_slice());
                }
            }
            Phase::Dsp => {
                let d = self.dsp.diagnostics();
                for (o, v) in out.iter_mut().zip([d.s, d.eta, d.gain]) {
                    o[..5].copy_from_slice(v.as_slice());
                }
            }
        }
        out
    }

    /// The motors: the command of `delay` samples ago, clipped to the limits.
    fn actuate(&mut self, command: [f64; 6]) -> [f64; 6] {
        let len = MAX_DELAY + 1;
        self.state.delay_line[self.state.commands % len] = command;
        self.state.commands += 1;
        let age = self.settings.delay.min(self.state.commands - 1);
        let mut u = self.state.delay_line[(self.state.commands - 1 - age) % len];
        if let Some(limit) = &self.settings.torque_limit {
            for (u, l) in u.iter_mut().zip(limit) {
                *u = u.clamp(-l, *l);
            }
        }
        u
    }

    /// Integrates the real robot over one control period with `u` held;
    /// `qdd0` is the acceleration at the start (the contact check's).
    fn integrate(
        &mut self,
        plant: &mut Plant,
        u: &SVector<f64, 6>,
        qdd0: Vector7,
        t: f64,
    ) -> Result<(), FallReason> {
        let dt = self.settings.control_dt;
        let substeps = match self.settings.integrator {
            Integrator::Rk4 { substeps } => substeps,
            Integrator::Adaptive { .. } => 1,
        };
        let h = dt / substeps as f64;
        for j in 0..substeps {
            self.forces_at(t + j as f64 * h);
            let ext = &self.active;
            let first = (j == 0).then_some(qdd0);
            let ok = match plant {
                Plant::Ssp { stance, q, qd, .. } => {
                    let m = self.real.ssp(*stance);
                    let first = first.map(|a| a.fixed_rows::<6>(0).into_owned());
                    let f = |q: &Vector6<f64>, v: &Vector6<f64>| m.forward_dynamics(q, v, u, ext);
                    step(self.state.dopri.as_mut(), q, qd, h, first, f)
                }
                Plant::Dsp { rear, origin, heel, q, qd } => {
                    let m = self.real.dsp(*rear);
                    let b = Baumgarte { heel: *heel, a: self.settings.baumgarte, b: self.settings.baumgarte };
                    let o = *origin;
                    let f = |q: &Vector7, v: &Vector7| m.constrained_dynamics(q, v, u, ext, Some(&b), o).qdd;
                    step(self.state.dopri.as_mut(), q, qd, h, first, f)
                }
            };
            if !ok {
                return Err(if plant.finite() { FallReason::StepFailure } else { FallReason::Diverged });
            }
        }
        Ok(())
    }

    /// Contacts are checked, not assumed: the real robot's reactions under
    /// the torque `u` at the current state; a negative normal force is a
    /// lift-off, a single-support centre of pressure outside the sole a tip
    /// (a failure unless the contact policy only records it). Also returns
    /// the acceleration it computed (SSP padded to 7 entries), which is the
    /// first integration stage of the period.
    fn contact(&self, plant: &Plant, u: &SVector<f64, 6>) -> Result<(ContactState, Vector7), FallReason> {
        let ext = &self.active;
        let ratio = |f: Vector2<f64>| (f.x / f.y).abs();
        let strict = self.settings.contact == ContactPolicy::End;
        match plant {
            Plant::Ssp { stance, origin, q, qd } => {
                let m = self.real.ssp(*stance);
                let st = m.at(q, qd);
                let qdd = st.forward_dynamics(u, ext);
                let r = st.ground_reaction(&qdd, ext, *origin);
                let sp = m.support_polygon(*origin);
                if !(r.force.y.is_finite() && r.cop.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                if strict && !(r.force.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "stance foot", normal_force: r.force.y });
                }
                if strict && !(sp.margin(r.cop) >= 0.0) {
                    return Err(FallReason::Tipping { cop: r.cop, support: [sp.lo, sp.hi] });
                }
                let state = ContactState {
                    zmp: st.zmp(&qdd, *origin),
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    rear: r.force.into(),
                    front: [0.0; 2],
                    normal_min: r.force.y,
                    friction: ratio(r.force),
                };
                Ok((state, Vector7::from_fn(|i, _| if i < 6 { qdd[i] } else { 0.0 })))
            }
            Plant::Dsp { rear, origin, heel, q, qd } => {
                let m = self.real.dsp(*rear);
                let b = Baumgarte { heel: *heel, a: self.settings.baumgarte, b: self.settings.baumgarte };
                let st = m.at(q, qd);
                let acc = st.constrained_dynamics(u, ext, Some(&b), *origin);
                let r = st.ground_reactions(&acc, ext, *origin);
                let sp = st.support_polygon(*origin, 1e-6);
                if !(r.toe.y.is_finite() && r.heel.y.is_finite()) {
                    return Err(FallReason::Diverged);
                }
                if strict && !(r.toe.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "rear toe", normal_force: r.toe.y });
                }
                if strict && !(r.heel.y > 0.0) {
                    return Err(FallReason::LiftOff { contact: "front heel", normal_force: r.heel.y });
                }
                let state = ContactState {
                    zmp: st.zmp(&acc.qdd, *origin),
                    cop: r.cop,
                    support: [sp.lo, sp.hi],
                    rear: r.toe.into(),
                    front: r.heel.into(),
                    normal_min: r.toe.y.min(r.heel.y),
                    friction: ratio(r.toe).max(ratio(r.heel)),
                };
                Ok((state, acc.qdd))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_control::ControllerParams;
    use biped_gait::GaitParams;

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

    /// Unactuated runs conserve energy: the passive robot (zero torque, no
    /// push) integrated by the simulator's own integration path, in both
    /// phases and with both integrators, keeps its total energy, and the
    /// closed chain keeps its heel.
    #[test]
    fn unactuated_motion_conserves_energy_and_the_heel() {
        let robot =
            Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
        let p: GaitParams = ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
        let plan = GaitPlan::new(&robot, &p, 1).unwrap();
        let c: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/ctm.ron")).unwrap();
        let adaptive = Integrator::Adaptive { rtol: 1e-10, atol: 1e-12, max_steps: 10_000 };
        for integrator in [Integrator::Rk4 { substeps: 1 }, adaptive] {
            let settings =
                SimSettings { integrator, contact: ContactPolicy::Record, ..SimSettings::default() };
            let mut sim = Simulation::new(
                &plan,
                &robot,
                &robot,
                AnyController::new(&c).unwrap(),
                AnyController::new(&c).unwrap(),
                settings,
                vec![],
            )
            .unwrap();
            // the plan's states at the middle of a double and a single support,
            // released with zero torque for 0.3 s (300 periods)
            for t in [0.35, 2.0] {
                let r = plan.reference(t).unwrap();
                let mut plant = match r.joints {
                    Joints::Ssp { q, qd, .. } => Plant::Ssp { stance: r.stance, origin: r.origin, q, qd },
                    Joints::Dsp { q, qd, .. } => Plant::Dsp {
                        rear: r.stance,
                        origin: r.origin,
                        heel: robot.dsp(r.stance).heel(&q, r.origin),
                        q,
                        qd,
                    },
                };
                let u = SVector::<f64, 6>::zeros();
                let e0 = plant.energy(&robot);
                let mut worst: f64 = 0.0;
                for k in 0..300 {
                    // contacts recorded only: the passive robot falls, only the integration matters
                    let (_, qdd0) = sim.contact(&plant, &u).unwrap();
                    sim.integrate(&mut plant, &u, qdd0, k as f64 * 1e-3).unwrap();
                    worst = worst.max((plant.energy(&robot) - e0).abs());
                }
                let scale = robot.params().total_mass() * 9.81 * 1.0;
                println!("{integrator:?} t0 = {t}: energy drift {worst:.3e} J");
                assert!(worst < 1e-6 * scale, "{integrator:?}, t0 = {t}: energy drift {worst:e} J");
                if let Plant::Dsp { rear, origin, heel, q, .. } = &plant {
                    let drift = (robot.dsp(*rear).heel(q, *origin) - heel).norm();
                    assert!(drift < 1e-8, "heel drift {drift:e} m");
                }
            }
        }
    }
}

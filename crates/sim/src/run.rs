//! The closed loop: an immutable [`Simulation`] (plan, robots, settings,
//! pushes) and a [`Run`] that owns everything a run changes (plant,
//! controllers, sensor noise, delay line, blend, reference clock,
//! recorder). Each control period reads as
//! plan → reference → control → actuation → contact → metrics → plant.

use crate::events::locate;
use crate::integrate::Dopri;
use crate::layer::{
    PlanMargins, PushEstimator, ReplanRecord, ReplanTrigger, StepSearch, StepSelect, StepTaken, Stepping,
};
use crate::metrics::{Metrics, Recorder};
use crate::outcome::{Fall, FallReason, Outcome};
use crate::plant::{Forces, Guard, Heights, Hold, Kinematics, MAX_FORCES, Plant, check_contact};
use crate::reference::{extended, mapped, matches};
use crate::sample::{ControlSignals, Coordinates, Event, EventKind, LayerSignals, Sample, Signals};
use crate::sensing::{Actuator, Blend, Sensor};
use crate::settings::{ContactPolicy, Integrator, LateReference, Switching};
use crate::{Disturbance, ReferenceTable, SimError, SimSettings};
use biped_control::{Controller, DynamicsTerms, IntegralPolicy, Setpoint, State};
use biped_core::{Phase, Validate, wrap_near};
use biped_gait::{GaitPlan, Joints, Reference, StepChange, StepStyle};
use biped_model::{
    INDEPENDENT, ImpactModel, Landmark, Motor, PointForce, Robot, TorqueSplit, Vector5, Vector7, controlled,
    relabel_torque,
};
use nalgebra::{Vector2, Vector6};

/// Height the swing toe must reach after leaving the floor before touching
/// it again counts as a scuff \[m\].
pub(crate) const TOE_CLEARANCE: f64 = 1e-3;

/// A closed-loop simulation: the real robot walking a plan under
/// controllers that use the nominal model. Immutable; [`Simulation::start`]
/// makes a [`Run`] that owns all the mutable state, so one simulation can
/// run any number of times (and any controllers) with bit-identical results.
#[derive(Debug, Clone)]
pub struct Simulation<'a> {
    plan: &'a GaitPlan,
    table: Option<&'a ReferenceTable>,
    real: &'a Robot,
    nominal: &'a Robot,
    settings: SimSettings,
    pushes: Vec<Disturbance>,
    /// Plan samples.
    samples: usize,
    /// A fresh recorder (its low-pass kernels are built once).
    recorder: Recorder,
    /// The nominal robot is the real one: the controller's model at the
    /// measured state is the plant's kinematics whenever the measured state
    /// is the true one bit for bit.
    exact: bool,
}

impl<'a> Simulation<'a> {
    /// A simulation of `plan` on the `real` robot, the controllers using
    /// `nominal`, under `settings` and the `pushes`.
    pub fn new(
        plan: &'a GaitPlan,
        real: &'a Robot,
        nominal: &'a Robot,
        settings: SimSettings,
        pushes: Vec<Disturbance>,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        for (i, p) in pushes.iter().enumerate() {
            p.validate().map_err(|e| e.within(&format!("disturbances[{i}]")))?;
        }
        if pushes.len() >= MAX_FORCES {
            return Err(biped_core::ParamError::new(
                "disturbances",
                pushes.len(),
                format!("at most {} disturbances", MAX_FORCES - 1),
            )
            .into());
        }
        let recorder = Recorder::new(&settings)?;
        Ok(Simulation {
            plan,
            table: None,
            real,
            nominal,
            samples: (plan.duration() / settings.control_dt).round() as usize,
            settings,
            pushes,
            recorder,
            exact: real == nominal,
        })
    }

    /// Runs on `table` (the plan tabulated at the control period) instead
    /// of evaluating the plan at every sample: same results, faster.
    pub fn with_references(mut self, table: &'a ReferenceTable) -> Result<Self, SimError> {
        let n = self.samples;
        if table.dt().to_bits() != self.settings.control_dt.to_bits() || table.references().len() != n {
            return Err(SimError::Table {
                samples: table.references().len(),
                dt: table.dt(),
                needed: n,
                control_dt: self.settings.control_dt,
            });
        }
        self.table = Some(table);
        Ok(self)
    }

    /// The settings.
    #[must_use]
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Starts a run with these controllers (reset first) to be stepped one
    /// control period at a time ([`Run::step`]).
    pub fn start<S: Controller<6>, D: Controller<5>>(&self, mut ssp: S, mut dsp: D) -> Run<'_, S, D> {
        ssp.reset();
        dsp.reset();
        let s = &self.settings;
        let dopri = match s.integrator {
            Integrator::Rk4 { .. } => None,
            Integrator::Adaptive { rtol, atol, max_steps } => {
                Some(Dopri { rtol, atol, max_steps, h: s.control_dt })
            }
        };
        let mut run = Run {
            sim: self,
            ssp,
            dsp,
            plant: Plant::Ssp {
                stance: biped_core::Side::Left,
                origin: 0.0,
                q: Vector6::zeros(),
                qd: Vector6::zeros(),
                toe: None,
            },
            sensor: Sensor::new(s.noise),
            actuator: Actuator::new(s.delay, s.motor_limits(self.real.params())),
            blend: Blend::default(),
            mismatch: None,
            last_planned: None,
            toe_cleared: false,
            heights: None,
            dopri,
            active: Forces::default(),
            recorder: self.recorder.clone(),
            k: 0,
            done: None,
            plan: None,
            push: s
                .replan
                .and_then(|r| PushEstimator::new(r, self.plan.pendulum().map_or(1.0, |l| l.omega()))),
            clock: 0,
            rate: 1.0,
            warp: 0.0,
            stepped: false,
            lifted: false,
        };
        run.recorder.reserve_events(2 * self.plan.cycles() + 8);
        let initial = self.plan.reference(0.0).ok().and_then(|r0| match r0.joints {
            Joints::Dsp { q, qd, .. } => Some(Plant::Dsp {
                rear: r0.stance,
                origin: r0.origin,
                heel: self.real.dsp(r0.stance).heel(&q, r0.origin),
                q,
                qd,
                // the plan starts with the rear foot flat: its heel is a
                // contact until its normal force would pull (events)
                rear_flat: self.settings.switching == Switching::Events && q[0] == 0.0,
            }),
            Joints::Ssp { .. } => None,
        });
        match initial {
            Some(p) => run.plant = p,
            None => run.done = Some(Outcome::Fell { t: 0.0, reason: FallReason::Plan }),
        }
        run
    }

    /// Runs the plan with these controllers; `observe` sees every control
    /// sample. Returns how the run ended and its metrics.
    pub fn run<S: Controller<6>, D: Controller<5>>(
        &self,
        ssp: S,
        dsp: D,
        mut observe: impl FnMut(&Sample),
    ) -> (Outcome, Metrics) {
        let mut run = self.start(ssp, dsp);
        while let Some(sample) = run.step() {
            observe(&sample);
        }
        run.finish()
    }

    /// Plan sample `j`.
    fn reference(&self, j: usize) -> Result<Reference, FallReason> {
        match self.table {
            Some(table) => Ok(table.references()[j]),
            None => self.plan.reference(j as f64 * self.settings.control_dt).map_err(|_| FallReason::Plan),
        }
    }
}

/// A run in progress ([`Simulation::start`]): step it one control period
/// at a time, then [`Run::finish`].
#[derive(Debug)]
pub struct Run<'s, S, D> {
    sim: &'s Simulation<'s>,
    ssp: S,
    dsp: D,
    plant: Plant,
    sensor: Sensor,
    actuator: Actuator,
    blend: Blend,
    /// When the robot's contact state started to differ from the plan's
    /// phase.
    mismatch: Option<f64>,
    /// The plan's sample `k` last extended for a late contact (`events.late: extend`).
    last_planned: Option<(usize, Reference)>,
    /// Whether the swing toe has risen `TOE_CLEARANCE` in this single support.
    toe_cleared: bool,
    /// Foot heights of `plant` as the last step left it (`None` once the
    /// plant changed otherwise).
    heights: Option<Heights<'s>>,
    dopri: Option<Dopri>,
    /// The external forces acting now.
    active: Forces,
    recorder: Recorder,
    /// The next control sample.
    k: usize,
    done: Option<Outcome>,
    /// The plan as re-planned on line (`settings.replan`); `None`: the
    /// simulation's.
    plan: Option<GaitPlan>,
    /// The push estimator of `settings.replan`.
    push: Option<PushEstimator>,
    /// The plan's clock minus the run's, in samples (`events.retime`):
    /// sample `k` tracks the plan's sample `k + clock`.
    clock: i64,
    /// The plan's clock rate (`capture.hurry`; 1: the plan's pace).
    rate: f64,
    /// What a hurried clock has gained within the phase \[s\] (folded into
    /// `clock` at the next switch).
    warp: f64,
    /// Whether this phase has tried a step change (`capture.step`).
    stepped: bool,
    /// Whether a change in this double support already changed the next
    /// single support's step (`capture.step.lift_after`): that single
    /// support starts as stepped.
    lifted: bool,
}

impl<S: Controller<6>, D: Controller<5>> Run<'_, S, D> {
    /// Advances one control period and returns its sample; `None` once the
    /// run has ended ([`Run::outcome`] says how). The sample of the period
    /// in which a run ends (e.g. a runaway) is still returned.
    pub fn step(&mut self) -> Option<Sample> {
        if self.done.is_some() {
            return None;
        }
        match self.advance() {
            Ok(Some(s)) => Some(s),
            Ok(None) => {
                self.done = Some(self.end());
                None
            }
            Err(f) => {
                self.done = Some(f.into());
                None
            }
        }
    }

    /// The outcome of a run that reached the plan's end: walked, unless
    /// the pendulum cannot stop there (`events.end_capture`).
    fn end(&mut self) -> Outcome {
        let sim = self.sim;
        let set = &sim.settings;
        if set.switching != Switching::Events {
            return Outcome::Completed;
        }
        let settle = sim.plan.params().double_support;
        let end = self.plant.end_capture(sim.real, &self.active, settle);
        self.recorder.metrics.end_capture = Some(end);
        if set.events.end_capture && !(end.margin() >= 0.0) {
            let reason = FallReason::CannotStop { capture_point: end.capture_point, viable: end.viable };
            return Fall::at(self.k as f64 * set.control_dt, reason).into();
        }
        Outcome::Completed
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

    /// One control period; `None` when the plan is exhausted.
    fn advance(&mut self) -> Result<Option<Sample>, Fall> {
        let sim = self.sim;
        let set = &sim.settings;
        let dt = set.control_dt;
        let k = self.k;
        let t = k as f64 * dt;
        let fall = |reason| Fall::at(t, reason);
        // the events of this period are the ones recorded from here on
        let events_before = self.recorder.events_recorded();
        // the plan's time of this sample (`events.retime`)
        let tp = self.plan_index(k) as f64 * dt + self.warp;
        // plan → reference
        let Some((r, joints)) = self.reference(k, t)? else { return Ok(None) };
        if set.switching == Switching::Scheduled {
            self.switch_scheduled(&r, t).map_err(fall)?;
        }
        self.k += 1;
        // the kinematics of this state, from the last step's foot heights
        let kin = match &self.heights {
            Some(h) => h.kin,
            None => self.plant.kinematics(sim.real),
        };
        // control
        let (control, command, guarded) = self.control(&joints, t, tp, &kin).map_err(fall)?;
        // actuation
        let stance = self.plant.stance();
        let torque = self.actuator.apply(stance, command);
        self.forces_at(t);
        let u = Vector6::from(torque);
        if let Some(push) = &mut self.push {
            push.applied(&u);
        }
        self.replan(tp, t);
        // the held contact's force, computed once for the release check and the reactions
        let mut held = None;
        if self.plant.holds() {
            let h = self.plant.held_at(&kin, &u, &self.active, set.baumgarte);
            if self.plant.release_margin(&h, set.friction) <= 0.0 {
                // the new torque makes the held contact pull: it leaves now
                self.release(t, &u);
            } else {
                held = Some(h);
            }
        }
        // contact
        let (contact, qdd0) =
            self.plant.contact_at(&kin, &u, &self.active, set.baumgarte, held).map_err(fall)?;
        let phase = self.plant.phase();
        if set.contact == ContactPolicy::End {
            check_contact(phase, &contact, set.friction).map_err(fall)?;
        }
        // metrics
        let mut sample = Sample {
            t,
            phase,
            stance,
            origin: self.plant.origin(),
            state: self.plant.coordinates(),
            control,
            command,
            torque,
            zmp_plan: r.zmp,
            contact,
            event: None,
            penetration: 0.0,
            layer: self.push.as_ref().map(|p| LayerSignals {
                estimate: p.estimate(),
                planned: self.plan.as_ref().unwrap_or(sim.plan).planned_force(tp),
                scale: p.scale_estimate(),
            }),
            guard: guarded,
            swing_ankle: match &kin {
                Kinematics::Ssp(c) => Some(c.landmark(Landmark::SwingAnkle, self.plant.origin()).into()),
                Kinematics::Dsp(_) => None,
            },
            swing_ankle_plan: (phase == Phase::Ssp && r.phase == Phase::Ssp)
                .then(|| r.swing_foot.ankle[0].into()),
        };
        self.recorder.sample(&sample, &self.plant.motor_rates(), self.actuator.at_limit, dt, set.friction);
        let errors = sample.control.error();
        if let Some((i, e)) = errors.iter().enumerate().find(|(_, e)| e.abs() > set.runaway) {
            let coordinate = controlled(phase)[i].name();
            self.done = Some(fall(FallReason::Runaway { coordinate, error: *e }).into());
            return Ok(Some(sample));
        }
        if let Some((i, c)) = command.iter().enumerate().find(|(_, c)| !(c.abs() <= set.max_torque)) {
            let motor = Motor::ALL[i].name();
            self.done = Some(fall(FallReason::Torque { motor, torque: *c }).into());
            return Ok(Some(sample));
        }
        // plant
        match self.integrate(u, t, qdd0) {
            Ok(depth) => sample.penetration = depth,
            Err(f) => self.done = Some(f.into()),
        }
        sample.event = self.recorder.event_kind(events_before);
        if self.rate != 1.0 {
            self.warp += (self.rate - 1.0) * dt;
        }
        Ok(Some(sample))
    }

    /// The reference for sample `k`: the plan's sample
    /// `k`, mapped into the robot's contact configuration when a contact
    /// came early or late (events).
    fn reference(&mut self, k: usize, t: f64) -> Result<Option<(Reference, Joints)>, Fall> {
        let sim = self.sim;
        let set = &sim.settings;
        let fall = |reason| Fall::at(t, reason);
        let j = self.plan_index(k);
        let plan = self.plan.as_ref().unwrap_or(sim.plan);
        // a step change shortens the plan (`capture.step`)
        let samples = if plan.step_changes().is_empty() {
            sim.samples
        } else {
            (plan.duration() / set.control_dt).round() as usize
        };
        let (phase, stance) = (self.plant.phase(), self.plant.stance());
        let end =
            j >= samples || (self.warp != 0.0 && j as f64 * set.control_dt + self.warp > plan.duration());
        // the walk's last step lands before it is walked (`events.land_last`):
        // at the plan's end a robot in the air waits for its heel strike
        let landing = set.switching == Switching::Events && set.events.land_last && phase == Phase::Ssp;
        if end && !landing {
            return Ok(None);
        }
        let r = self.plan_sample(if end { samples.saturating_sub(1) } else { j }).map_err(fall)?;
        if !end && (set.switching == Switching::Scheduled || matches(&r, phase, stance)) {
            self.mismatch = None;
            return Ok(Some((r, r.joints)));
        }
        // the robot late: the plan is in the phase after the robot's (or over)
        let late = end
            || match (phase, r.phase) {
                (Phase::Ssp, Phase::Dsp) => stance == r.stance,
                (Phase::Dsp, Phase::Ssp) => stance != r.stance,
                _ => false,
            };
        // a late landing point resting on the floor has landed (`events.touch`)
        if late {
            let guard = if phase == Phase::Ssp { Guard::SwingHeel } else { Guard::FrontToe };
            let heights = self.heights.unwrap_or_else(|| self.plant.heights(sim.real));
            if heights.of(guard).is_some_and(|z| z <= set.events.touch) {
                self.heights = None;
                self.located(guard, t, &Vector6::zeros()).map_err(fall)?;
                self.mismatch = None;
                return self.reference(k, t);
            }
        }
        let since = *self.mismatch.get_or_insert(t);
        let waited = t - since;
        if waited > set.events.max_wait {
            let expected = match phase {
                Phase::Ssp if late => "heel strike",
                Phase::Dsp if late => "toe touchdown",
                Phase::Ssp => "plan's toe-off",
                Phase::Dsp => "plan's heel strike",
            };
            return Err(fall(FallReason::MissedContact { expected, waited }));
        }
        // how long the landing point has been lowered, including this period
        let pushed = waited + set.control_dt;
        // the plan's last sample of the robot's phase (the one before the mismatch began)
        // (at the plan's end there is no next phase to map to)
        let extend = end || set.events.late == LateReference::Extend;
        let last = match (late, extend) {
            (true, true) => {
                let k0 = self.plan_index(((since / set.control_dt).round() as usize).saturating_sub(1));
                // evaluated once per mismatch (a live plan costs a reference evaluation)
                let r0 = match self.last_planned {
                    Some((k, r0)) if k == k0 => r0,
                    _ => {
                        let r0 = self.plan_sample(k0).map_err(fall)?;
                        self.last_planned = Some((k0, r0));
                        r0
                    }
                };
                Some((k0, r0)).filter(|(_, r0)| matches(r0, phase, stance))
            }
            _ => None,
        };
        let joints = match last {
            Some((k0, r0)) => {
                let ago = t - k0 as f64 * set.control_dt;
                extended(sim.nominal, &r0, ago, stance, pushed, set.events.late_speed).ok_or(FallReason::Plan)
            }
            None => mapped(sim.nominal, &r, phase, stance, late.then_some(pushed), set.events.late_speed),
        };
        let joints = joints.map_err(fall)?;
        Ok(Some((r, joints)))
    }

    /// The plan's sample tracked at run sample `k` (`events.retime`).
    fn plan_index(&self, k: usize) -> usize {
        (k as i64 + self.clock).max(0) as usize
    }

    /// Plan sample `j`: of the re-planned plan if there is one; with a
    /// hurried clock (`capture.hurry`) the plan at `j dt + warp`, its rates
    /// and accelerations scaled by the clock's rate.
    fn plan_sample(&self, j: usize) -> Result<Reference, FallReason> {
        let dt = self.sim.settings.control_dt;
        if self.warp != 0.0 || self.rate != 1.0 {
            let plan = self.plan.as_ref().unwrap_or(self.sim.plan);
            let s = (j as f64 * dt + self.warp).min(plan.duration());
            let mut r = plan.reference(s).map_err(|_| FallReason::Plan)?;
            let (a, b) = (self.rate, self.rate * self.rate);
            r.joints = match r.joints {
                Joints::Ssp { q, qd, qdd } => Joints::Ssp { q, qd: qd * a, qdd: qdd * b },
                Joints::Dsp { q, qd, qdd } => Joints::Dsp { q, qd: qd * a, qdd: qdd * b },
            };
            return Ok(r);
        }
        match &self.plan {
            Some(p) => p.reference(j as f64 * dt).map_err(|_| FallReason::Plan),
            None => self.sim.reference(j),
        }
    }

    /// With `settings.replan`: re-plans the CoM at `t` if the estimated
    /// push calls for it.
    fn replan(&mut self, t: f64, run_t: f64) {
        let Some(push) = &mut self.push else { return };
        let base = self.plan.as_ref().unwrap_or(self.sim.plan);
        let (force, capture) = match push.due(t, base.planned_force(t)) {
            Some(f) => (f, false),
            None => match push.capture_due(t) {
                Some(f) => (f, true),
                None => return,
            },
        };
        let height = base.params().hip_height;
        let offset = push.offset();
        // a capture re-plan must keep the planned CoP inside the support
        let plan = base
            .replanned_in_support_from(t, force, height, push.transition(), offset)
            .ok()
            .filter(|p| !capture || p.replans().last().is_some_and(|r| r.margin() >= push.capture_margin()));
        let trigger = if capture { ReplanTrigger::Capture } else { ReplanTrigger::Force };
        let error = if push.captures() { push.capture_error() } else { 0.0 };
        let record =
            |accepted, margins| ReplanRecord::new(t, run_t, force, accepted, error, trigger, margins);
        // a force re-plan asking for a CoP outside the support late in a
        // swing: a step at once, the re-plan kept if none is found
        // (`capture.step.force_horizon`)
        let left = base.landing_after(t).map_or(f64::INFINITY, |l| l - t);
        let at_once = plan
            .as_ref()
            .filter(|p| !capture && p.replans().last().is_some_and(|r| r.cop_margin() < 0.0))
            .and_then(|_| push.stepping())
            .filter(|s| !self.stepped && self.plant.phase() == Phase::Ssp && left < s.force_horizon);
        let (stepping, fallback) = match plan {
            Some(p) if at_once.is_some() => (at_once, Some(p)),
            Some(p) => {
                let margins = install(&mut self.plan, &mut self.last_planned, p);
                push.replanned(t);
                self.recorder.metrics.replans.push(record(true, margins));
                return;
            }
            None => {
                push.refused(t);
                self.recorder.metrics.replans.push(record(false, None));
                // in a double support, a step only with a hurried lift-off
                // (`capture.step.lift_after`), when the robot is in it too
                let in_dsp = self.plant.phase() == Phase::Dsp && base.toe_off_after(t).is_some();
                let lifts = push.stepping().is_some_and(|s| s.lift_after > 0.0);
                if !capture || !(self.plant.phase() == Phase::Ssp || in_dsp && lifts) {
                    return;
                }
                // not capturable in place: a step change, or hurry to the next step
                // the capture-point error grows like e^{ω t} until the planned landing
                let landing = match base.toe_off_after(t) {
                    Some(toe_off) if in_dsp => base.lifted_landing(t, toe_off),
                    _ => base.landing_after(t),
                };
                let ahead = landing.map_or(0.0, |l| error.abs() * (push.omega() * (l - t)).exp());
                // (in a double support only what the pendulum cannot capture in place)
                let in_place = |s: &Stepping| {
                    in_dsp && viable_margin(base, t, None, None, force, height, offset, s.min_margin) >= 0.0
                };
                (push.stepping().filter(|s| !self.stepped && ahead > s.threshold && !in_place(s)), None)
            }
        };
        if let Some(stepping) = stepping {
            let lift = self.plant.phase() == Phase::Dsp;
            let (step, search) = best_step(base, &stepping, t, lift, force, height, offset);
            let accepted = step.is_some();
            let mut margins = None;
            let taken = step.map(|(p, s)| {
                margins = install(&mut self.plan, &mut self.last_planned, p);
                self.stepped = true;
                self.lifted = s.lift.is_some();
                s
            });
            if accepted {
                push.replanned(t);
            }
            let record = ReplanRecord {
                step: taken,
                search: Some(search),
                ..ReplanRecord::new(t, run_t, force, accepted, error, ReplanTrigger::Step, margins)
            };
            self.recorder.metrics.replans.push(record);
            if accepted {
                return;
            }
        }
        if let Some(p) = fallback {
            let margins = install(&mut self.plan, &mut self.last_planned, p);
            push.replanned(t);
            self.recorder.metrics.replans.push(record(true, margins));
            return;
        }
        if error > 0.0 {
            self.rate = self.push.as_ref().map_or(1.0, PushEstimator::hurry);
        }
    }

    /// Scheduled switching: the real robot switches when the plan does.
    fn switch_scheduled(&mut self, r: &Reference, t: f64) -> Result<(), FallReason> {
        match (self.plant.phase(), r.phase) {
            (Phase::Ssp, Phase::Dsp) => self.heel_strike(t, Some(t)),
            (Phase::Dsp, Phase::Ssp) => self.toe_touchdown(t, Some(t)),
            _ => Ok(()),
        }
    }

    /// Heel strike of the current SSP state at `t` (planned at `planned`).
    fn heel_strike(&mut self, t: f64, planned: Option<f64>) -> Result<(), FallReason> {
        let Plant::Ssp { stance, origin, q, qd, toe } = self.plant else { return Err(FallReason::Plan) };
        if toe.is_some() {
            // heel and toe of the swing foot both on the floor: a flat
            // landing, which the model has no phase for
            return Err(FallReason::Scuff { point: "swing toe" });
        }
        let real = self.sim.real;
        let hs = real
            .ssp(stance)
            .heel_strike(real.dsp(stance), &q, &qd, origin, ImpactModel::Unilateral)
            .ok_or(FallReason::Singular)?;
        self.recorder.heel_strike(&hs.impact);
        self.recorder.event(Event { kind: EventKind::HeelStrike, t, planned_t: planned });
        let events = self.sim.settings.switching == Switching::Events;
        // the rear foot is flat at heel strike: its heel stays on the floor
        // unless the impact already lifts it (then it is free)
        let rear_flat = events && (hs.impact.rear_foot_held || hs.qd[0] == 0.0);
        self.plant =
            Plant::Dsp { rear: stance, origin: hs.origin, heel: hs.heel, q: hs.q, qd: hs.qd, rear_flat };
        self.phase_switched();
        Ok(())
    }

    /// The front toe lands (the front foot is flat) and the rear toe
    /// leaves: toe-off of the current DSP state at `t`.
    fn toe_touchdown(&mut self, t: f64, planned: Option<f64>) -> Result<(), FallReason> {
        let Plant::Dsp { rear, origin, q, qd, .. } = self.plant else { return Err(FallReason::Plan) };
        let to = self
            .sim
            .real
            .dsp(rear)
            .toe_off_with(&q, &qd, origin, self.sim.settings.toe_off)
            .ok_or(FallReason::Singular)?;
        self.recorder.toe_off(&to);
        self.recorder.event(Event { kind: EventKind::ToeTouchdown, t, planned_t: planned });
        // with events the rear toe stays on the floor until its normal force
        // would pull (checked right after); scheduled, it leaves at once
        let toe = if self.sim.settings.switching == Switching::Events {
            Some(Hold { at: Vector2::new(origin, 0.0), slide: false })
        } else {
            self.recorder.event(Event { kind: EventKind::ToeLiftOff, t, planned_t: planned });
            None
        };
        self.plant = Plant::Ssp { stance: rear.other(), origin: to.origin, q: to.q, qd: to.qd, toe };
        self.phase_switched();
        Ok(())
    }

    /// What every phase switch does to the controllers and the meters.
    fn phase_switched(&mut self) {
        // a hurried clock returns to the plan's pace, its gain kept in whole samples
        let dt = self.sim.settings.control_dt;
        self.clock += (self.warp / dt).round() as i64;
        self.warp = 0.0;
        self.rate = 1.0;
        self.stepped = std::mem::take(&mut self.lifted) && self.plant.phase() == Phase::Ssp;
        self.toe_cleared = false;
        self.heights = None;
        self.recorder.phase_switch();
        self.blend = Blend::arm(self.sim.settings.blend);
        if let Some(push) = &mut self.push {
            push.restart();
        }
        match self.plant.phase() {
            Phase::Ssp => self.ssp.on_phase_start(),
            Phase::Dsp => self.dsp.on_phase_start(),
        }
        if self.sim.settings.integral == IntegralPolicy::Reset {
            self.ssp.reset();
            self.dsp.reset();
        }
    }

    /// The held contact would pull at `t` under `u`: it leaves the floor,
    /// or a sticking toe slides on.
    fn release(&mut self, t: f64, u: &Vector6<f64>) {
        let kind = match self.plant.phase() {
            Phase::Ssp => EventKind::ToeLiftOff,
            Phase::Dsp => EventKind::RearHeelLiftOff,
        };
        let set = &self.sim.settings;
        if !self.plant.release(self.sim.real, u, &self.active, set.baumgarte) {
            self.recorder.event(Event { kind, t, planned_t: None });
        }
    }

    /// The push the layer estimates, as the guard's external force (none
    /// without the layer).
    ///
    /// With a scale estimate `â` (`identify: force_and_scale`) the guard
    /// works on the model's mass: this is `F̂/â`, and the torque it judges
    /// is the command over `â` ([`Run::guard_scale`]).
    fn estimated_push(&self) -> Option<PointForce> {
        self.push.as_ref().map(|p| PointForce { at: Landmark::Hip, force: Vector2::from(p.planning_force()) })
    }

    /// The layer's scale estimate `â` (1 without the layer or with
    /// `identify: force`): the guard judges `u/â` on the model and applies
    /// `â` times its answer.
    fn guard_scale(&self) -> f64 {
        self.push.as_ref().map_or(1.0, PushEstimator::scale)
    }

    fn forces_at(&mut self, t: f64) {
        self.active.clear();
        for p in &self.sim.pushes {
            if p.active(t) {
                self.active.push(PointForce { at: p.at, force: Vector2::from(p.force) });
            }
        }
    }

    /// The controller of the plant's phase: its signals, the commanded
    /// motor torques `[τ1..τ5, τ0]` and, with `settings.guard`, how much the
    /// guard changed them (`|u − u_c|`).
    /// `kin`: the plant's kinematics (the model's, if the model is exact
    /// and the measurement too).
    fn control(
        &mut self,
        joints: &Joints,
        t: f64,
        tp: f64,
        kin: &Kinematics<'_>,
    ) -> Result<(ControlSignals, [f64; 6], Option<f64>), FallReason> {
        let sim = self.sim;
        let dt = sim.settings.control_dt;
        let len = sim.settings.blend;
        let plan = self.plan.as_ref().unwrap_or(sim.plan);
        if let Some(push) = &mut self.push {
            push.follow(|| plan.planned_force(tp), dt);
        }
        match (self.plant, joints) {
            (Plant::Ssp { stance, origin, q, qd, .. }, Joints::Ssp { q: rq, qd: rqd, qdd: rqdd }) => {
                let error: [f64; 6] = std::array::from_fn(|i| wrap_near(q[i] - rq[i], 0.0));
                // what the controller sees: measured angles (unwrapped near the
                // reference) and rates
                let mq = Vector6::from_fn(|i, _| rq[i] + self.sensor.measure(error[i], true));
                let mqd = Vector6::from_fn(|i, _| self.sensor.measure(qd[i], false));
                // the nominal model at the measured state, once, for the
                // controller's terms, the layer's hip Jacobian and the guard's
                // prediction (the plant's own kinematics where they are the same)
                let nominal = sim.nominal.ssp(stance);
                let at = match kin {
                    Kinematics::Ssp(st) if sim.exact && same(&mq, &q) && same(&mqd, &qd) => *st,
                    _ => nominal.at(&mq, &mqd),
                };
                let terms = at.terms();
                let x = State { q: mq, qd: mqd };
                let guard = sim.settings.guard;
                let hip = self.push.is_some().then(|| at.landmark_jacobian(Landmark::Hip));
                if let (Some(push), Some(j)) = (&mut self.push, &hip) {
                    if self.plant.holds() {
                        push.restart();
                    } else {
                        push.update_ssp(t, &terms, &x, j, dt);
                    }
                }
                if let Some(push) = &mut self.push
                    && push.captures()
                {
                    push.observe_com(com_offset(&at, &nominal.at(rq, rqd), &mqd, rqd));
                }
                let sp = self.blend.apply(t, len, Setpoint { q: *rq, qd: *rqd, qdd: *rqdd }, &x);
                let mut tau = self.ssp.step(&terms, &x, &sp, dt);
                if let (Some(push), Some(j)) = (&self.push, &hip) {
                    tau -= push.feedforward(j);
                }
                let guarded = guard.map(|g| {
                    let sp = nominal.support_polygon(origin);
                    let ext = self.estimated_push();
                    let a = self.guard_scale();
                    let limits = self.actuator.limits_over(a);
                    let r = g
                        .ssp(&at, &terms.mass, &(tau / a), ext.as_slice(), origin, sp, limits.as_ref())
                        .scaled(a);
                    tau = r.u;
                    r.change
                });
                let d = self.ssp.diagnostics();
                let signals = Signals {
                    desired: (*rq).into(),
                    error,
                    s: d.s.into(),
                    eta: d.eta.into(),
                    gain: d.gain.into(),
                };
                Ok((ControlSignals::Ssp(signals), tau.into(), guarded))
            }
            (Plant::Dsp { rear, origin, q, qd, .. }, Joints::Dsp { q: rq, qd: rqd, qdd: rqdd }) => {
                let mq =
                    Vector7::from_fn(|i, _| rq[i] + self.sensor.measure(wrap_near(q[i] - rq[i], 0.0), true));
                let mqd = Vector7::from_fn(|i, _| self.sensor.measure(qd[i], false));
                // the nominal model at the measured state, once, for the
                // reduced model, the layer's hip Jacobian, the friction-balanced
                // split and the guard (the plant's own kinematics where they are
                // the same)
                let m = sim.nominal.dsp(rear);
                let at = match kin {
                    Kinematics::Dsp(st) if sim.exact && same(&mq, &q) && same(&mqd, &qd) => *st,
                    _ => m.at(&mq, &mqd),
                };
                let red = at.reduced().ok_or(FallReason::Singular)?;
                let pick = |v: &Vector7| Vector5::from_fn(|i, _| v[INDEPENDENT[i]]);
                let rb = pick(rq);
                let error: [f64; 5] = std::array::from_fn(|i| wrap_near(q[INDEPENDENT[i]] - rb[i], 0.0));
                let terms = DynamicsTerms { mass: red.mass, coriolis: red.coriolis, gravity: red.gravity };
                let x = State { q: pick(&mq), qd: pick(&mqd) };
                let split = sim.settings.split;
                let guard = sim.settings.guard;
                let hip = self.push.is_some().then(|| at.landmark_jacobian(Landmark::Hip) * red.psi);
                if let (Some(push), Some(j)) = (&mut self.push, &hip) {
                    if self.plant.holds() {
                        push.restart();
                    } else {
                        push.update_dsp(t, &terms, &x, j, &red.input, dt);
                    }
                }
                if let Some(push) = &mut self.push
                    && push.captures()
                {
                    push.observe_com(com_offset(&at, &m.at(rq, rqd), &mqd, rqd));
                }
                let sp = self.blend.apply(t, len, Setpoint { q: rb, qd: pick(rqd), qdd: pick(rqdd) }, &x);
                let mut tau_hat = self.dsp.step(&terms, &x, &sp, dt);
                if let (Some(push), Some(j)) = (&self.push, &hip) {
                    tau_hat -= push.feedforward(j);
                }
                // the model's predictor at this state, once: for the
                // friction-balanced split without external forces (and given
                // the estimated push for the guard after it), for the guard
                // alone with the estimated push (the same predictor bit for
                // bit, `DspPredictor::with_external`)
                let balanced = split == TorqueSplit::FrictionBalanced;
                let ext = guard.and_then(|_| self.estimated_push());
                let predictor = if balanced {
                    at.predictor(&red, &[], origin)
                } else if guard.is_some() {
                    at.predictor(&red, ext.as_slice(), origin)
                } else {
                    None
                };
                let u = if balanced {
                    // (on a robot â times the model, as the guard: see `guard_scale`)
                    let a = self.guard_scale();
                    match &predictor {
                        Some(p) => p.balanced_split(&(tau_hat / a)),
                        None => at.split_torque_at(&red, &(tau_hat / a), &split, origin),
                    }
                    .map(|u| u * a)
                } else {
                    m.split_torque(&red, &tau_hat, &split)
                }
                .ok_or(FallReason::Singular)?;
                let (u, guarded) = match &guard {
                    Some(g) => {
                        let a = self.guard_scale();
                        let limits = self.actuator.limits_over(a);
                        let limits = limits.as_ref();
                        let r = match &predictor {
                            Some(p) if !balanced || ext.is_none() => g.dsp_predicted(p, &(u / a), limits),
                            Some(p) => g.dsp_predicted(&p.with_external(ext.as_slice()), &(u / a), limits),
                            None => g.dsp(&at, &red, &(u / a), ext.as_slice(), origin, limits),
                        }
                        .scaled(a);
                        (r.u, Some(r.change))
                    }
                    None => (u, None),
                };
                let d = self.dsp.diagnostics();
                let signals = Signals {
                    desired: rb.into(),
                    error,
                    s: d.s.into(),
                    eta: d.eta.into(),
                    gain: d.gain.into(),
                };
                Ok((ControlSignals::Dsp(signals), u.into(), guarded))
            }
            _ => Err(FallReason::Plan),
        }
    }

    /// Integrates the real robot over the period from `t` with the motor
    /// torques `u` held; `qdd0` is the acceleration at the start (the
    /// contact check's). With events, guards crossed inside a step are
    /// located, the reset applied at the located state and the integration
    /// restarted there. Returns the deepest foot point below the floor at
    /// the end of the period.
    fn integrate(&mut self, mut u: Vector6<f64>, t: f64, qdd0: Vector7) -> Result<f64, Fall> {
        let sim = self.sim;
        let set = &sim.settings;
        let dt = set.control_dt;
        let substeps = match set.integrator {
            Integrator::Rk4 { substeps } => substeps,
            Integrator::Adaptive { .. } => 1,
        };
        let h = dt / substeps as f64;
        let events = set.switching == Switching::Events;
        let mut first = Some(qdd0);
        let mut depth = 0.0;
        for j in 0..substeps {
            let t0 = t + j as f64 * h;
            self.forces_at(t0);
            // time into this substep, and resets in it (a bound against Zeno loops)
            let (mut s, mut resets) = (0.0, 0);
            loop {
                let span = h - s;
                let (x0, dopri0) = (self.plant, self.dopri);
                let mut x1 = x0;
                let ok = x1.propagate(
                    sim.real,
                    &u,
                    &self.active,
                    set.baumgarte,
                    span,
                    first.take(),
                    self.dopri.as_mut(),
                );
                if !ok {
                    let reason = if x1.finite() { FallReason::StepFailure } else { FallReason::Diverged };
                    return Err(Fall::at(t + dt, reason));
                }
                let h1 = x1.heights(sim.real);
                let crossing = if events && x1.finite() {
                    let h0 = self.heights.take().unwrap_or_else(|| x0.heights(sim.real));
                    self.crossing(&x0, &h0, &x1, &h1, &u, span, dopri0)
                } else {
                    None
                };
                let Some((guard, sigma, xe)) = crossing else {
                    self.plant = x1;
                    self.heights = Some(h1);
                    break;
                };
                let te = t0 + s + sigma;
                self.plant = xe;
                self.heights = None;
                if self.located(guard, te, &u).map_err(|r| Fall::at(te, r))? {
                    u = relabel_torque(&u);
                }
                if self.plant.holds()
                    && self.plant.guard(
                        sim.real,
                        Guard::Release,
                        &u,
                        &self.active,
                        set.baumgarte,
                        set.friction,
                    ) <= 0.0
                {
                    self.release(te, &u);
                }
                s += sigma;
                resets += 1;
                if resets > 8 {
                    return Err(Fall::at(te, FallReason::StepFailure));
                }
                if !(h - s > 1e-15) {
                    break;
                }
            }
            if !self.plant.finite() {
                return Err(Fall::at(t + dt, FallReason::Diverged));
            }
            if let Some(d) = self.plant.toe_slide(sim.real) {
                self.recorder.toe_slide(h, d);
            }
            if let Plant::Ssp { toe: None, .. } = self.plant
                && self.heights.and_then(|h| h.of(Guard::SwingToe)).is_some_and(|z| z > TOE_CLEARANCE)
            {
                self.toe_cleared = true;
            }
            let (d, point) = match &self.heights {
                Some(h) => h.penetration(),
                None => self.plant.penetration(sim.real),
            };
            depth = d;
            self.recorder.penetration(d);
            if events && set.contact == ContactPolicy::End && d > set.events.penetration {
                return Err(Fall::at(t0 + h, FallReason::Penetration { point, depth: d }));
            }
        }
        let drift = match &self.heights {
            Some(h) => self.plant.heel_drift_at(&h.kin),
            None => self.plant.heel_drift_at(&self.plant.kinematics(sim.real)),
        };
        self.recorder.heel_drift(drift);
        Ok(depth)
    }

    /// The earliest guard of `x0`'s phase crossed between `x0` and `x1`
    /// (one step of `span`): the guard, the located step length and the
    /// state there.
    #[allow(clippy::too_many_arguments)]
    fn crossing(
        &self,
        x0: &Plant,
        h0: &Heights<'_>,
        x1: &Plant,
        h1: &Heights<'_>,
        u: &Vector6<f64>,
        span: f64,
        dopri0: Option<Dopri>,
    ) -> Option<(Guard, f64, Plant)> {
        let sim = self.sim;
        let set = &sim.settings;
        let mut best: Option<(Guard, f64)> = None;
        let ext = &self.active;
        let (b, mu) = (set.baumgarte, set.friction);
        let to = |sigma: f64| {
            let mut x = *x0;
            let mut d = dopri0;
            x.propagate(sim.real, u, ext, b, sigma, None, d.as_mut());
            x
        };
        for &g in x0.guards() {
            let (g0, g1) = match (h0.of(g), h1.of(g)) {
                (Some(a), Some(c)) => (a, c),
                _ => (x0.guard(sim.real, g, u, ext, b, mu), x1.guard(sim.real, g, u, ext, b, mu)),
            };
            // a point above the floor, or resting on it (the rear heel at the
            // start of a double support, a released toe), that goes below it
            let armed = if g == Guard::Release { g0 > 0.0 } else { g0 >= -set.events.penetration && g0 > g1 };
            if !(armed && g1 <= 0.0) {
                continue;
            }
            let sigma =
                locate(|s| to(s).guard(sim.real, g, u, ext, b, mu), g0, span, g1, set.events.time_tolerance);
            if best.is_none_or(|(_, b)| sigma < b) {
                best = Some((g, sigma));
            }
        }
        best.map(|(g, sigma)| (g, sigma, to(sigma)))
    }

    /// Applies the reset of a located guard at `te`; `true` if the legs
    /// swapped (the held torques then change labels).
    fn located(&mut self, guard: Guard, te: f64, u: &Vector6<f64>) -> Result<bool, FallReason> {
        let strict = self.sim.settings.contact == ContactPolicy::End;
        match guard {
            Guard::SwingHeel => {
                let planned = self.planned(Phase::Dsp, te);
                self.heel_strike(te, planned)?;
                self.retime(te, planned);
                self.reanchor(te);
                Ok(false)
            }
            Guard::FrontToe => {
                let planned = self.planned(Phase::Ssp, te);
                self.toe_touchdown(te, planned)?;
                self.retime(te, planned);
                Ok(true)
            }
            Guard::SwingToe | Guard::RearHeel => {
                // a foot point that had left the floor comes back: the swing
                // toe is a trip under `end`; otherwise a plastic impact and
                // a held contact (the rear foot lands flat again, or the
                // recorded scuff)
                // a swing toe that never rose `TOE_CLEARANCE` since it left
                // the floor is the same contact again, not a trip
                let scuff = guard == Guard::SwingToe && self.toe_cleared;
                let kind =
                    if guard == Guard::SwingToe { EventKind::Scuff } else { EventKind::RearHeelTouchdown };
                if scuff || guard == Guard::RearHeel {
                    self.recorder.event(Event { kind, t: te, planned_t: None });
                }
                if strict && scuff {
                    return Err(FallReason::Scuff { point: "swing toe" });
                }
                self.plant.touch_down(self.sim.real).ok_or(FallReason::Singular)?;
                Ok(false)
            }
            Guard::Release => {
                self.release(te, u);
                Ok(false)
            }
        }
    }

    /// With `capture.step.reanchor`: after a heel strike at `te`, the plan's
    /// landing moved to where the robot's heel is, if it is further than
    /// the threshold from the plan's ([`Stepping::reanchor`]).
    fn reanchor(&mut self, te: f64) {
        let Some(push) = &mut self.push else { return };
        let Some(tol) = push.stepping().and_then(|s| s.reanchor) else { return };
        let Plant::Dsp { heel, .. } = self.plant else { return };
        let sim = self.sim;
        let dt = sim.settings.control_dt;
        let base = self.plan.as_ref().unwrap_or(sim.plan);
        // the plan's double support: now, or (an early strike the clock
        // did not jump to) from the plan's heel strike on
        let now = te + self.clock as f64 * dt + self.warp;
        let s = match base.phase_at(now).1 {
            Phase::Dsp => now,
            Phase::Ssp => match base.switch_times().find(|&(t, p)| t > now && p == Phase::Dsp) {
                Some((t, _)) => t,
                None => return,
            },
        };
        let Ok(r) = base.reference(s) else { return };
        if r.phase != Phase::Dsp {
            return;
        }
        // the plan's front heel: the pivot of its front foot
        let b1 = sim.nominal.dsp(r.stance).swing_leg().foot.heel;
        let planned = r.swing_foot.ankle[0].x - b1 * r.swing_foot.angle[0].cos();
        let shift = heel.x - planned;
        if shift.abs() <= tol {
            return;
        }
        let force = base.planned_force(s);
        let height = base.params().hip_height;
        let plan = base.reanchored(s, shift, force, height, push.transition(), push.offset());
        let accepted = plan.is_ok();
        let mut margins = None;
        // (the layer's timers run on the plan's clock, as `replan`'s)
        if let Ok(p) = plan {
            margins = install(&mut self.plan, &mut self.last_planned, p);
            push.replanned(now);
        }
        let capture = if push.captures() { push.capture_error() } else { 0.0 };
        self.recorder.metrics.replans.push(ReplanRecord {
            landed: Some(shift),
            ..ReplanRecord::new(now, te, force, accepted, capture, ReplanTrigger::Landing, margins)
        });
    }

    /// When the plan switches into `phase` nearest to `t` (the planned
    /// instant of an event that enters it), in the run's time.
    fn planned(&self, phase: Phase, t: f64) -> Option<f64> {
        let sim = self.sim;
        let shift = self.clock as f64 * sim.settings.control_dt + self.warp;
        let plan = self.plan.as_ref().unwrap_or(sim.plan);
        let end = std::iter::once(plan.duration()).filter(|_| phase == Phase::Dsp);
        let tp = t + shift;
        plan.switch_times()
            .filter(|(_, p)| *p == phase)
            .map(|(t, _)| t)
            .chain(end)
            .min_by(|a, b| (a - tp).abs().total_cmp(&(b - tp).abs()))
            .map(|s| s - shift)
    }

    /// With `events.retime`: after a contact at `te` that the plan has at
    /// `planned`, the plan's clock moves to the instant between its own
    /// time and `planned` at which the plan's hip is as far forward as the
    /// robot's (bisection on the plan, the hip measured through the
    /// nominal model), in whole samples: a robot pushed ahead goes on
    /// from where the plan has its hip, one that is only early in its foot
    /// does not jump.
    fn retime(&mut self, te: f64, planned: Option<f64>) {
        let sim = self.sim;
        let set = &sim.settings;
        if set.switching != Switching::Events || !set.events.retime {
            return;
        }
        let Some(switch) = planned else { return };
        let dt = set.control_dt;
        let plan = self.plan.as_ref().unwrap_or(sim.plan);
        let shift = self.clock as f64 * dt + self.warp;
        let now = te + shift;
        let hip = match self.plant.coordinates() {
            Coordinates::Ssp { q, .. } => sim.nominal.ssp(self.plant.stance()).landmark(
                Landmark::Hip,
                &Vector6::from(q),
                self.plant.origin(),
            ),
            Coordinates::Dsp { q, .. } => sim.nominal.dsp(self.plant.stance()).landmark(
                Landmark::Hip,
                &Vector7::from(q),
                self.plant.origin(),
            ),
        }
        .x;
        let hip_at = |s: f64| plan.reference(s.clamp(0.0, plan.duration())).ok().map(|r| r.hip[0].x);
        let (mut lo, mut hi) = (now.min(switch), now.max(switch));
        let (Some(h_lo), Some(h_hi)) = (hip_at(lo), hip_at(hi)) else { return };
        let target = if hip <= h_lo {
            lo
        } else if hip >= h_hi {
            hi
        } else {
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                match hip_at(mid) {
                    Some(h) if h < hip => lo = mid,
                    Some(_) => hi = mid,
                    None => break,
                }
            }
            0.5 * (lo + hi)
        };
        self.clock += ((target - now) / dt).round() as i64;
        self.mismatch = None;
        self.last_planned = None;
    }
}

/// The step change of `stepping`'s grid for a capture re-plan at `t`
/// (`GaitPlan::stepped_from_with`) and its record: of the candidates
/// [`Stepping::select`] accepts (`cop`: the planned centre of pressure keeps
/// `stepping.min_margin`; `viable`: the measured capture point is viable on
/// the changed supports shrunk by it), the least change
/// ([`Stepping::cost`]; ties to the earlier candidate), `None` if none is
/// accepted; and what the search found. With `in_dsp` (the robot in a
/// double support) and the plan in one, the change lifts the rear foot
/// early (`GaitPlan::lifted_from`, [`Stepping::lift_after`]).
#[allow(clippy::too_many_arguments)]
fn best_step(
    plan: &GaitPlan,
    stepping: &Stepping,
    t: f64,
    in_dsp: bool,
    force: f64,
    height: f64,
    offset: [f64; 2],
) -> (Option<(GaitPlan, StepTaken)>, StepSearch) {
    let mut search = StepSearch { tried: 0, out_of_reach: 0, best: None, accepted: 0, best_zmp: None };
    // in a double support the rear foot lifts `lift_after` from now, the
    // grid laid out from that lift-off to the hurried plan's heel strike
    let (from, lift, planned) = match plan.toe_off_after(t).filter(|_| in_dsp) {
        Some(toe_off) => {
            let lift = t + stepping.lift_after;
            let Some(planned) = plan.lifted_landing(t, lift) else { return (None, search) };
            if stepping.lift_after <= 0.0 || lift >= toe_off - biped_gait::MIN_LIFT_TIME {
                return (None, search);
            }
            (lift, Some(lift), planned)
        }
        None => match plan.landing_after(t) {
            Some(planned) => (t, None, planned),
            None => return (None, search),
        },
    };
    let mut best: Option<(GaitPlan, StepTaken, f64)> = None;
    for (landing, shift) in stepping.candidates(from, planned) {
        let cost = stepping.cost(from, planned, landing, shift);
        // a candidate that cannot beat the cheapest change found is not
        // compared, but it is re-planned for `accepted` and `best_zmp`
        let compared = best.as_ref().is_none_or(|(_, _, c)| cost < *c);
        if compared {
            search.tried += 1;
        }
        let change = StepChange { landing, shift, clearance: stepping.lift * shift.abs() };
        let style = StepStyle { cop: stepping.cop, swing: stepping.swing };
        let changed = match lift {
            None => plan.stepped_from_with(t, change, force, height, offset, style),
            Some(lift) => plan.lifted_from(t, lift, change, force, height, offset, style),
        };
        let Ok(p) = changed else {
            if compared {
                search.out_of_reach += 1;
            }
            continue;
        };
        let (margin, least) = match stepping.select {
            StepSelect::Cop => {
                (p.replans().last().map_or(f64::NEG_INFINITY, |r| r.cop_margin()), stepping.min_margin)
            }
            StepSelect::Viable => {
                (viable_margin(plan, t, lift, Some(change), force, height, offset, stepping.min_margin), 0.0)
            }
        };
        let supported =
            || stepping.min_normal.is_none_or(|n| p.replans().last().is_some_and(|r| r.min_normal() >= n));
        let accepted = margin >= least && supported();
        if accepted {
            search.accepted += 1;
            if let Some(z) = PlanMargins::of(&p).and_then(|m| m.zmp) {
                search.best_zmp = Some(search.best_zmp.map_or(z, |b| b.max(z)));
            }
        }
        if !compared {
            continue;
        }
        let candidate = StepTaken { landing, planned, shift, lift, margin };
        if search.best.is_none_or(|b| margin > b.margin) {
            search.best = Some(candidate);
        }
        if accepted {
            best = Some((p, candidate, cost));
        }
    }
    (best.map(|(p, s, _)| (p, s)), search)
}

/// How far the capture point `offset` (`[Δx, Δẋ]` of the CoM) off the
/// plan's at `t` is inside the viable interval of the supports `change`
/// makes, shrunk by `margin` ([`StepSelect::Viable`]); −∞ if the plan
/// cannot say.
#[allow(clippy::too_many_arguments)]
fn viable_margin(
    plan: &GaitPlan,
    t: f64,
    lift: Option<f64>,
    change: Option<StepChange>,
    force: f64,
    height: f64,
    offset: [f64; 2],
    margin: f64,
) -> f64 {
    let region = match (lift, change) {
        (Some(lift), Some(change)) => {
            plan.lifted_capture_region_within(t, lift, force, height, change, margin)
        }
        _ => plan.capture_region_within(t, force, height, change, margin),
    };
    let (Ok(region), Ok(lipm)) = (region, plan.pendulum()) else {
        return f64::NEG_INFINITY;
    };
    let dcm = region.dcm + offset[0] + offset[1] / lipm.omega();
    biped_gait::CaptureRegion { dcm, ..region }.margin()
}

/// The CoM of `measured` minus that of `reference` (the same chain at two
/// states, rates `qd` and `rqd`): `[Δx, Δẋ]` (capture-point feedback).
fn com_offset<const N: usize>(
    measured: &biped_model::ChainState<'_, N>,
    reference: &biped_model::ChainState<'_, N>,
    qd: &nalgebra::SVector<f64, N>,
    rqd: &nalgebra::SVector<f64, N>,
) -> [f64; 2] {
    let dx = measured.com(0.0).x - reference.com(0.0).x;
    let dv = (measured.com_jacobian() * qd).x - (reference.com_jacobian() * rqd).x;
    [dx, dv]
}

/// Makes `p` the run's plan and returns its margins for the record. The
/// cached extended sample of a late contact was the old plan's: dropped.
fn install(
    plan: &mut Option<GaitPlan>,
    last_planned: &mut Option<(usize, Reference)>,
    p: GaitPlan,
) -> Option<PlanMargins> {
    let margins = PlanMargins::of(&p);
    *plan = Some(p);
    *last_planned = None;
    margins
}

/// Whether two vectors are equal bit for bit.
fn same<const N: usize>(a: &nalgebra::SVector<f64, N>, b: &nalgebra::SVector<f64, N>) -> bool {
    a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The paper's robot and one cycle of the forward gait (unit tests).
#[cfg(test)]
fn robot_and_plan() -> (Robot, GaitPlan) {
    let robot =
        Robot::new(ron::from_str(include_str!("../../../fixtures/robot/paper.ron")).unwrap()).unwrap();
    let p: biped_gait::GaitParams =
        ron::from_str(include_str!("../../../fixtures/gait/forward.ron")).unwrap();
    let plan = GaitPlan::new(&robot, &p, 1).unwrap();
    (robot, plan)
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_control::{AnyController, ControllerParams};

    /// Unactuated runs conserve energy: the passive robot (zero torque, no
    /// push) integrated by the simulator's own integration path, in both
    /// phases and with both integrators, keeps its total energy, and the
    /// closed chain keeps its heel.
    #[test]
    fn unactuated_motion_conserves_energy_and_the_heel() {
        let (robot, plan) = robot_and_plan();
        let c: ControllerParams = ron::from_str(include_str!("../../../fixtures/control/ctm.ron")).unwrap();
        let adaptive = Integrator::Adaptive { rtol: 1e-10, atol: 1e-12, max_steps: 10_000 };
        for integrator in [Integrator::Rk4 { substeps: 1 }, adaptive] {
            // scheduled switching, contacts recorded only: the passive robot
            // falls through the floor, only the integration matters
            let settings = SimSettings {
                integrator,
                contact: ContactPolicy::Record,
                switching: Switching::Scheduled,
                ..SimSettings::default()
            };
            let sim = Simulation::new(&plan, &robot, &robot, settings, vec![]).unwrap();
            let mut run = sim.start(AnyController::new(&c).unwrap(), AnyController::<5>::new(&c).unwrap());
            // the plan's states at the middle of a double and a single support,
            // released with zero torque for 0.3 s (300 periods)
            for t in [0.35, 2.0] {
                let r = plan.reference(t).unwrap();
                run.plant = match r.joints {
                    Joints::Ssp { q, qd, .. } => {
                        Plant::Ssp { stance: r.stance, origin: r.origin, q, qd, toe: None }
                    }
                    Joints::Dsp { q, qd, .. } => Plant::Dsp {
                        rear: r.stance,
                        origin: r.origin,
                        heel: robot.dsp(r.stance).heel(&q, r.origin),
                        q,
                        qd,
                        rear_flat: false,
                    },
                };
                let u = Vector6::zeros();
                let e0 = run.plant.energy(&robot);
                let mut worst: f64 = 0.0;
                for k in 0..300 {
                    let (_, qdd0) =
                        run.plant.contact(&robot, &u, &Forces::default(), settings.baumgarte).unwrap();
                    run.integrate(u, k as f64 * 1e-3, qdd0).unwrap();
                    worst = worst.max((run.plant.energy(&robot) - e0).abs());
                }
                let scale = robot.params().total_mass() * 9.81 * 1.0;
                println!("{integrator:?} t0 = {t}: energy drift {worst:.3e} J");
                assert!(worst < 1e-6 * scale, "{integrator:?}, t0 = {t}: energy drift {worst:e} J");
                if let Plant::Dsp { .. } = &run.plant {
                    let drift = run.plant.heel_drift(&robot);
                    assert!(drift < 1e-8, "heel drift {drift:e} m");
                }
            }
        }
    }
}

#[cfg(test)]
mod event_tests {
    use super::*;
    use biped_control::Diagnostics;
    use biped_model::Landmark;
    use nalgebra::SVector;

    /// No torque at all.
    struct Limp;
    impl<const N: usize> Controller<N> for Limp {
        fn step(&mut self, _: &DynamicsTerms<N>, _: &State<N>, _: &Setpoint<N>, _: f64) -> SVector<f64, N> {
            SVector::zeros()
        }
        fn reset(&mut self) {}
        fn diagnostics(&self) -> Diagnostics<N> {
            Diagnostics::default()
        }
    }

    /// An unactuated robot released late in a single support falls onto its
    /// swing heel: the simulator's located heel strike (1 ms RK4 steps)
    /// agrees with an independent fine integration (RK4 at 1 µs, the
    /// crossing interpolated) to 1e-9 s, and the state there is on the floor.
    #[test]
    fn a_falling_swing_heel_is_located_to_a_nanosecond() {
        let (robot, plan) = robot_and_plan();
        let settings = SimSettings { contact: ContactPolicy::Record, ..SimSettings::default() };
        let sim = Simulation::new(&plan, &robot, &robot, settings, vec![]).unwrap();
        let mut run = sim.start(Limp, Limp);
        let r = plan.reference(3.3).unwrap();
        let Joints::Ssp { q, qd, .. } = r.joints else { panic!("not SSP") };
        run.plant = Plant::Ssp { stance: r.stance, origin: r.origin, q, qd, toe: None };
        run.k = 3300;
        let m = robot.ssp(r.stance);
        let heel = |q: &Vector6<f64>| m.landmark(Landmark::SwingHeel, q, r.origin).y;
        assert!(heel(&q) > 1e-4);
        // the simulator
        let u = Vector6::zeros();
        let mut located = None;
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let (_, qdd0) = run.plant.contact(&robot, &u, &Forces::default(), settings.baumgarte).unwrap();
            run.k = 3301 + k;
            run.integrate(u, t, qdd0).unwrap();
            located =
                run.recorder.metrics.contact.events.iter().find(|e| e.kind == EventKind::HeelStrike).copied();
            if located.is_some() {
                break;
            }
        }
        let located = located.expect("the heel reached the floor");
        // independent: classical RK4 at 1 µs on the same dynamics, crossing
        // interpolated linearly
        let f = |q: &Vector6<f64>, v: &Vector6<f64>| m.forward_dynamics(q, v, &u, &[]);
        let (mut x, mut v, mut t) = (q, qd, 0.0);
        let h = 1e-6;
        let exact = loop {
            let (k1v, k1a) = (v, f(&x, &v));
            let (k2v, k2a) = (v + k1a * (h / 2.0), f(&(x + k1v * (h / 2.0)), &(v + k1a * (h / 2.0))));
            let (k3v, k3a) = (v + k2a * (h / 2.0), f(&(x + k2v * (h / 2.0)), &(v + k2a * (h / 2.0))));
            let (k4v, k4a) = (v + k3a * h, f(&(x + k3v * h), &(v + k3a * h)));
            let xn = x + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
            let vn = v + (k1a + k2a * 2.0 + k3a * 2.0 + k4a) * (h / 6.0);
            let (g0, g1) = (heel(&x), heel(&xn));
            if g1 <= 0.0 {
                break t + h * g0 / (g0 - g1);
            }
            (x, v, t) = (xn, vn, t + h);
            assert!(t < 0.2, "no crossing");
        };
        println!("heel strike located at {:.12} s, fine integration {:.12} s", located.t, exact);
        assert!((located.t - exact).abs() < 1e-9, "located {} vs {}", located.t, exact);
        // the heel struck on the floor: the DSP holds it there
        let Plant::Dsp { heel: struck, .. } = run.plant else { panic!("no double support") };
        assert!(struck.y.abs() < 1e-9, "heel struck at height {:e} m", struck.y);
    }
    /// `events.late: extend`: while the toe touchdown is late (the plan is in
    /// its single support, the robot still in its double support with the
    /// front toe in the air), the reference is the plan's last
    /// double-support sample moved on at its planned velocity, plus the
    /// motion that lowers the front toe at `events.late_speed` with the
    /// front heel held, and no acceleration; it starts where the plan's
    /// double support ended (one period on). `map` tracks the plan's single
    /// support mapped into the double support instead: not the same.
    #[test]
    fn a_late_contact_extends_the_robots_own_phase() {
        use crate::settings::EventSettings;
        let (robot, plan) = robot_and_plan();
        let dt = SimSettings::default().control_dt;
        // the plan's first single-support sample and its last double-support one
        let ks = (plan.params().double_support / dt).round() as usize;
        let r0 = plan.reference((ks - 1) as f64 * dt).unwrap();
        assert_eq!((r0.phase, plan.reference(ks as f64 * dt).unwrap().phase), (Phase::Dsp, Phase::Ssp));
        let Joints::Dsp { q: q0, qd: qd0, .. } = r0.joints else { unreachable!() };
        let m = robot.dsp(r0.stance);
        let speed = EventSettings::default().late_speed;
        let mut tracked = Vec::new();
        for late in [LateReference::Extend, LateReference::Map] {
            let settings = SimSettings {
                events: EventSettings { late, ..EventSettings::default() },
                ..SimSettings::default()
            };
            let sim = Simulation::new(&plan, &robot, &robot, settings, vec![]).unwrap();
            let mut run = sim.start(Limp, Limp);
            // the robot still in the double support, its front toe well above the floor
            let early = plan.reference(0.1).unwrap();
            let Joints::Dsp { q, qd, .. } = early.joints else { unreachable!() };
            let heel = m.heel(&q, early.origin);
            run.plant =
                Plant::Dsp { rear: early.stance, origin: early.origin, heel, q, qd, rear_flat: false };
            assert!(run.plant.heights(&robot).of(Guard::FrontToe).unwrap() > 1e-3);
            let mut refs = Vec::new();
            for n in 0..20 {
                let k = ks + n;
                let t = k as f64 * dt;
                let (r, joints) = run.reference(k, t).unwrap().unwrap();
                assert_eq!(r, plan.reference(t).unwrap(), "the plan's own sample is kept");
                let Joints::Dsp { q, qd, qdd } = joints else { panic!("{late:?}: not a DSP reference") };
                refs.push((q, qd, qdd));
            }
            tracked.push(refs);
        }
        for (n, (q, qd, qdd)) in tracked[0].iter().enumerate() {
            let ago = (n + 1) as f64 * dt;
            // the planned velocity, plus the lowering direction
            let dir = qd - qd0;
            let expected = q0 + qd0 * ago + dir * ago;
            assert!((q - expected).amax() < 1e-12, "sample {n}: {q} vs {expected}");
            assert_eq!(*qdd, Vector7::zeros());
            // at the extended pose: the front toe lowered, the front heel held
            let pose = q0 + qd0 * ago;
            let toe_rate = (m.landmark_jacobian(Landmark::SwingToe, &pose) * dir).y;
            assert!((toe_rate + speed).abs() < 1e-12, "front toe lowered at {toe_rate} m/s");
            let heel_rate = m.constraint_jacobian(&pose) * dir;
            assert!(heel_rate.amax() < 1e-12, "front heel moved at {heel_rate}");
            if n == 0 {
                // continuity at the planned instant: one period on from the plan's last sample
                assert!((q - q0).amax() <= (qd0.amax() + dir.amax()) * dt * (1.0 + 1e-9));
            }
        }
        let gap = tracked[0].iter().zip(&tracked[1]).map(|(e, m)| (e.0 - m.0).amax()).fold(0.0, f64::max);
        assert!(gap > 1e-6, "extend and map track the same ({gap:e} rad)");
        assert!(tracked[1].iter().any(|(_, _, qdd)| qdd.amax() > 1e-3), "map keeps the plan's accelerations");
    }
}

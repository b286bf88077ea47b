//! Simulation settings and disturbances (plain data, serde).

use biped_control::IntegralPolicy;
use biped_core::{ParamError, Validate, check_positive, check_range};
use biped_model::{Landmark, MotorLimits, RobotParams, ToeOffProjection, TorqueSplit};
use serde::{Deserialize, Serialize};

/// Longest supported control delay \[samples\].
pub const MAX_DELAY: usize = 64;

/// How the real robot is integrated over one control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Classical fixed-step RK4 with `substeps` steps per control period.
    Rk4 {
        /// Steps per period (at 1 kHz one step is converged to ~1e-10).
        substeps: usize,
    },
    /// Dormand–Prince 5(4) with per-step error control (max-norm of the
    /// error estimate against `atol + rtol·|x|`), restarted at every control
    /// sample because the torque jumps there.
    Adaptive {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance [rad, rad/s].
        atol: f64,
        /// More accepted + rejected steps than this in one period ends the
        /// run as [`crate::FallReason::StepFailure`].
        max_steps: usize,
    },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Rk4 { substeps: 1 }
    }
}

/// What a contact failure (lift-off, centre of pressure outside the
/// support polygon) does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPolicy {
    /// End the run with [`crate::Outcome::Fell`] (default: contacts are
    /// unilateral, a real foot would lift or tip).
    #[default]
    End,
    /// Keep the feet glued (the idealisation the paper's simulations
    /// imply) and only count the time the contact would have failed.
    Record,
}

/// When the real robot switches phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Switching {
    /// From its own contacts (default): the guards of the hybrid automaton
    /// (swing heel reaches the floor, front toe reaches the floor, …) are
    /// located inside the integration step and the reference follows the
    /// robot (see [`EventSettings`] and docs/simulation.md).
    #[default]
    Events,
    /// At the plan's instants, with the state projected onto the next
    /// phase: the paper's idealisation, kept for comparison. Foot points
    /// below the floor are measured but do not end a run.
    Scheduled,
}

/// Event location and the reference policy for early and late contacts
/// (used with [`Switching::Events`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EventSettings {
    /// An event is located to within this time \[s\] (default 1e-10).
    pub time_tolerance: f64,
    /// A foot point deeper than this below the floor ends the run as a
    /// missed guard, `Fell { penetration }` \[m\] (default 1e-6).
    pub penetration: f64,
    /// When the robot is late (the plan's phase is over, the contact has
    /// not happened), the reference keeps moving the landing point (swing
    /// heel, front toe) down at this speed [m/s] (default 0.01).
    pub late_speed: f64,
    /// Waiting longer than this for a late contact ends the run as
    /// `Fell { missed_contact }` \[s\] (default 0.1).
    pub max_wait: f64,
    /// What the reference is while a contact is late (default `extend`).
    pub late: LateReference,
    /// A late landing point (swing heel, front toe) within this height of
    /// the floor at a control sample has landed \[m\] (default 1e-6, the
    /// penetration tolerance mirrored): the plan lands each foot
    /// tangentially, so a robot that tracks it closely brings the point to
    /// rest on the floor without ever crossing it. The landing's reset
    /// projects the state onto the floor, so this also bounds what the
    /// projection moves.
    pub touch: f64,
    /// An early or late contact moves the plan's clock so that the plan's
    /// switch into the robot's new phase happens when the robot's did: the
    /// reference goes on from the start of the plan's phase, and the walk
    /// ends that much earlier or later (default `false`: the plan keeps
    /// its clock, an early contact waits for it with the reference mapped
    /// into the robot's configuration). Beyond the paper: the timing half
    /// of a step adjustment (docs/robust.md).
    pub retime: bool,
    /// A walk is walked only once its last step has landed (default
    /// `true`): at the plan's end a robot whose swing heel has not struck
    /// waits for it as for any late contact (the reference extended,
    /// [`LateReference::Extend`]), up to `max_wait`, and the run ends
    /// `Fell { missed_contact }` if it does not come. `false`: the run
    /// ends at the plan's last sample whatever the robot's phase, so a
    /// robot falling with its swing foot in the air at that instant is
    /// counted as walked (the behaviour before 2026-12-24).
    pub land_last: bool,
    /// A walk is walked only if, at its end, the pendulum could stop on
    /// its feet (default `true`; docs/simulation.md): the real robot's
    /// capture point `x + ẋ/ω` (its CoM, `ω = √(g/z)` at the CoM's height)
    /// must lie in the interval from which a centre of pressure anywhere in
    /// the support holds it, under the external forces acting at the end
    /// held for ever (their ZMP shift `Σ F_x z / (m g)`). The support is
    /// the contacts the robot has at the end for the plan's double-support
    /// time (the time its gait takes to bring a foot flat), then both feet
    /// flat (in a single support: the stance foot). Otherwise the run ends
    /// `Fell { cannot_stop }` at its end. Measured in
    /// `Metrics::end_capture` either way. `false`: the behaviour before
    /// 2026-12-24 (a run that lands its last step is walked, however fast
    /// it is falling then).
    pub end_capture: bool,
}

/// The reference while the robot waits for a late contact (the plan's
/// phase is over, the robot's has not ended).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateReference {
    /// The robot's own phase goes on: its last planned sample extended at
    /// its planned velocity (first order), so the robot is never asked for
    /// the next phase's motion before the contact that starts it (lifting
    /// the rear foot before the front toe is down would pull on the rear
    /// toe).
    #[default]
    Extend,
    /// The next phase's reference mapped into the robot's contact
    /// configuration (the same body pose and motion), as for an early
    /// contact.
    Map,
}

impl Default for EventSettings {
    fn default() -> Self {
        EventSettings {
            time_tolerance: 1e-10,
            penetration: 1e-6,
            late_speed: 0.01,
            max_wait: 0.1,
            late: LateReference::Extend,
            touch: 1e-6,
            retime: false,
            land_last: true,
            end_capture: true,
        }
    }
}

impl Validate for EventSettings {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("time_tolerance", self.time_tolerance, 1e-14, 1e-4)?;
        check_range("penetration", self.penetration, 1e-12, 1e-2)?;
        check_range("late_speed", self.late_speed, 1e-6, 1.0)?;
        check_range("max_wait", self.max_wait, 0.0, 10.0)?;
        check_range("touch", self.touch, 0.0, 1e-2)
    }
}

/// Gaussian measurement noise on the state the controllers see
/// (deterministic: a seeded SplitMix64 stream with Box–Muller).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    /// Standard deviation of every measured angle \[rad\].
    pub position: f64,
    /// Standard deviation of every measured angular velocity [rad/s].
    pub velocity: f64,
    /// Seed of the stream.
    pub seed: u64,
}

/// Parameters of the chattering metrics (docs/metrics.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MetricSettings {
    /// Cutoff of the zero-phase Gaussian low-pass that separates the
    /// torque's high-frequency part \[Hz\] (default 20).
    pub cutoff_hz: f64,
    /// Hysteresis of the `sign(s)` switching counter [rad/s] (default 1e-3).
    pub hysteresis: f64,
    /// Welch window of the torque spectra \[s\] (default 0.128: 128 samples
    /// at 1 kHz, bins 7.8 Hz apart; rounded to whole samples, at least 8).
    pub spectrum_window: f64,
    /// The frequency at or above which the torque spectra's power counts
    /// as chattering \[Hz\] (default 50: above the gait's content and the
    /// Hann main lobe of content at `cutoff_hz`).
    pub spectrum_cutoff_hz: f64,
}

impl Default for MetricSettings {
    fn default() -> Self {
        MetricSettings { cutoff_hz: 20.0, hysteresis: 1e-3, spectrum_window: 0.128, spectrum_cutoff_hz: 50.0 }
    }
}

impl MetricSettings {
    /// The torque spectra's window in samples at the control period `dt`.
    #[must_use]
    pub fn spectrum_samples(&self, dt: f64) -> usize {
        (self.spectrum_window / dt).round().max(0.0) as usize
    }
}

/// Simulation settings (plain data; units in the field docs). Missing
/// fields take their defaults when read from a file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Control period \[s\] (default 1e-3: 1 kHz).
    pub control_dt: f64,
    /// Integrator of the real robot between samples (default one RK4 step
    /// per period).
    pub integrator: Integrator,
    /// Baumgarte gain `a = b` of the DSP heel constraint [1/s] (default 20).
    pub baumgarte: f64,
    /// How the DSP controller's `τ̂` is split over the six motors.
    pub split: TorqueSplit,
    /// What happens to controller integrals at phase switches.
    pub integral: IntegralPolicy,
    /// A joint tracking error beyond this ends the run as a runaway \[rad\] (default 1).
    pub runaway: f64,
    /// Motor torque limits `[ankle, knee, hip]` [N·m], each leg's motors
    /// alike, in place of the real robot's (`RobotParams::motors`): every
    /// motor's applied torque is clipped ([`biped_model::MotorLimits`];
    /// the controller is not told). `None` (default): the robot's motors.
    pub torque_limit: Option<[f64; 3]>,
    /// Control delay \[samples\]: the torque applied over period `k` is the
    /// one computed at `k − delay` (the first command before that). 0..=64.
    pub delay: usize,
    /// Measurement noise. `None`: exact measurements.
    pub noise: Option<Noise>,
    /// Contact failures end the run (default) or are only counted.
    pub contact: ContactPolicy,
    /// How toe-off puts a front foot that is not flat onto the ground
    /// (default `keep_body`: the foot turns, the body does not).
    pub toe_off: ToeOffProjection,
    /// Setpoint re-initialisation after each phase switch \[s\]: the
    /// controllers track the plan plus an offset that starts at the
    /// measured error (position and rate) and fades out over this time
    /// (quintic), instead of seeing the whole error at once. 0 (default):
    /// off, as in the paper. Tracking metrics stay against the plan.
    pub blend: f64,
    /// Chattering metric parameters.
    pub metrics: MetricSettings,
    /// Phase switches from the robot's contacts (default) or at the plan's
    /// instants.
    pub switching: Switching,
    /// Event location and the reference policy for early and late contacts.
    pub events: EventSettings,
    /// Friction coefficient of the floor: a contact whose tangential force
    /// exceeds `μ` times its normal force slips, `Fell { slip }` (default
    /// 0.6, rubber soles on a hard floor).
    pub friction: f64,
    /// A commanded motor torque beyond this is not a walk but a numerical
    /// blow-up (e.g. an ill-conditioned torque split): `Fell { torque }`
    /// [N·m] (default 500, about 20× the plan's peak inverse-dynamics
    /// torque on the paper's robot).
    pub max_torque: f64,
    /// On-line CoM re-planning for an estimated push (beyond the paper;
    /// `None`, the default: the plan is followed as made).
    pub replan: Option<crate::Replanning>,
    /// The support guard: the commanded torque is corrected to the nearest
    /// one whose predicted contact forces keep the CoP inside the support
    /// and the friction in bounds (beyond the paper, docs/robust.md;
    /// `None`, the default: torques as commanded).
    pub guard: Option<crate::SupportGuard>,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            control_dt: 1e-3,
            integrator: Integrator::default(),
            baumgarte: 20.0,
            split: TorqueSplit::default(),
            integral: IntegralPolicy::Reset,
            runaway: 1.0,
            torque_limit: None,
            delay: 0,
            noise: None,
            contact: ContactPolicy::End,
            toe_off: ToeOffProjection::KeepBody,
            blend: 0.0,
            metrics: MetricSettings::default(),
            switching: Switching::Events,
            events: EventSettings::default(),
            friction: 0.6,
            max_torque: 500.0,
            replan: None,
            guard: None,
        }
    }
}

impl SimSettings {
    /// The motors' limits a run on `robot` has: `torque_limit` if set,
    /// else the robot's `motors` (`None`: unlimited).
    #[must_use]
    pub fn motor_limits(&self, robot: &RobotParams) -> Option<MotorLimits> {
        self.torque_limit.map(|[ankle, knee, hip]| MotorLimits { ankle, knee, hip }).or(robot.motors)
    }
}

impl Validate for SimSettings {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("control_dt", self.control_dt, 1e-6, 0.1)?;
        match self.integrator {
            Integrator::Rk4 { substeps } => check_range("integrator.substeps", substeps as f64, 1.0, 1000.0)?,
            Integrator::Adaptive { rtol, atol, max_steps } => {
                check_range("integrator.rtol", rtol, 1e-14, 1e-2)?;
                check_range("integrator.atol", atol, 1e-16, 1e-2)?;
                check_range("integrator.max_steps", max_steps as f64, 1.0, 1e6)?;
            }
        }
        check_positive("baumgarte", self.baumgarte)?;
        check_positive("runaway", self.runaway)?;
        if let Some(limit) = &self.torque_limit {
            for (i, l) in limit.iter().enumerate() {
                check_positive(&format!("torque_limit[{i}]"), *l)?;
            }
        }
        check_range("delay", self.delay as f64, 0.0, MAX_DELAY as f64)?;
        check_range("blend", self.blend, 0.0, 10.0)?;
        if let Some(n) = &self.noise {
            check_range("noise.position", n.position, 0.0, 1.0)?;
            check_range("noise.velocity", n.velocity, 0.0, 100.0)?;
        }
        check_positive("metrics.cutoff_hz", self.metrics.cutoff_hz)?;
        check_range("metrics.cutoff_hz", self.metrics.cutoff_hz, 0.0, 0.5 / self.control_dt)?;
        check_range("metrics.hysteresis", self.metrics.hysteresis, 0.0, 1e6)?;
        check_range(
            "metrics.spectrum_window",
            self.metrics.spectrum_window,
            8.0 * self.control_dt,
            (biped_signal::Welch::MAX_SEGMENT as f64 * self.control_dt).min(10.0),
        )?;
        check_positive("metrics.spectrum_cutoff_hz", self.metrics.spectrum_cutoff_hz)?;
        check_range(
            "metrics.spectrum_cutoff_hz",
            self.metrics.spectrum_cutoff_hz,
            0.0,
            0.5 / self.control_dt,
        )?;
        self.split.validate().map_err(|e| e.within("split"))?;
        self.events.validate().map_err(|e| e.within("events"))?;
        if self.events.retime && self.switching == Switching::Scheduled {
            return Err(ParamError::new(
                "events.retime",
                true,
                "false with `switching: scheduled` (the robot then switches at the plan's instants, there is no \
                 contact to time the plan by)",
            ));
        }
        check_range("friction", self.friction, 0.0, 10.0)?;
        check_range("max_torque", self.max_torque, 1e-3, 1e7)?;
        if let Some(r) = &self.replan {
            r.validate_at(self.control_dt).map_err(|e| e.within("replan"))?;
        }
        if let Some(g) = &self.guard {
            g.validate().map_err(|e| e.within("guard"))?;
        }
        Ok(())
    }
}

/// A force on the real robot at a body point, active on `[start, end)`:
/// constant (`start = 0`, no end), a step (no end), or a pulse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// Where it acts (e.g. `hip`).
    pub at: Landmark,
    /// The force `[x, z]` \[N\] (world frame).
    pub force: [f64; 2],
    /// Start \[s\].
    pub start: f64,
    /// End \[s\]; `None`: it stays on.
    #[serde(default)]
    pub end: Option<f64>,
}

impl Disturbance {
    /// Whether it acts at `t`.
    #[must_use]
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && self.end.is_none_or(|end| t < end)
    }
}

impl Validate for Disturbance {
    fn validate(&self) -> Result<(), ParamError> {
        check_range("force[0]", self.force[0], -1e5, 1e5)?;
        check_range("force[1]", self.force[1], -1e5, 1e5)?;
        check_range("start", self.start, 0.0, 1e6)?;
        if let Some(end) = self.end
            && !(end > self.start && end.is_finite())
        {
            return Err(ParamError::new("end", end, "a finite time after start"));
        }
        Ok(())
    }
}

//! Streamed run metrics: O(1) memory per run (formulas in docs/metrics.md).

use crate::sample::{Event, EventKind};
use crate::{Sample, SimSettings};
use biped_core::Phase;
use biped_model::{Impact, ToeOff};
use biped_model::{Motor, controlled};
use biped_signal::{ChatterMeter, ChatterStats, SwitchCounter};
use biped_signal::{Spectrum, Welch, WelchSettings};
use serde::Serialize;

/// RMS and maximum of one joint's tracking error in one phase
/// (serialised as `{samples, rms, max}`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointStats {
    /// Samples.
    pub samples: usize,
    /// Sum of squared errors (for the RMS).
    sum_sq: f64,
    /// Max |error| \[rad\].
    pub max: f64,
}

impl Serialize for JointStats {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("JointStats", 3)?;
        st.serialize_field("samples", &self.samples)?;
        st.serialize_field("rms", &self.rms())?;
        st.serialize_field("max", &self.max)?;
        st.end()
    }
}

impl JointStats {
    fn push(&mut self, e: f64) {
        self.samples += 1;
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
    }

    /// RMS error \[rad\].
    #[must_use]
    pub fn rms(&self) -> f64 {
        if self.samples == 0 { 0.0 } else { (self.sum_sq / self.samples as f64).sqrt() }
    }

    fn pooled<'a>(all: impl Iterator<Item = &'a JointStats>) -> JointStats {
        all.fold(JointStats::default(), |a, s| JointStats {
            samples: a.samples + s.samples,
            sum_sq: a.sum_sq + s.sum_sq,
            max: a.max.max(s.max),
        })
    }
}

/// Serialises `values` as a map keyed by `names`.
fn named<S: serde::Serializer, T: Serialize>(
    s: S,
    names: impl Iterator<Item = &'static str>,
    values: &[T],
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut m = s.serialize_map(Some(values.len()))?;
    for (n, v) in names.zip(values) {
        m.serialize_entry(n, v)?;
    }
    m.end()
}

fn by_coordinate<S: serde::Serializer, T: Serialize>(
    phase: Phase,
    values: &[T],
    s: S,
) -> Result<S::Ok, S::Error> {
    named(s, controlled(phase).iter().map(|c| c.name()), values)
}

fn by_motor<S: serde::Serializer, T: Serialize>(values: &[T], s: S) -> Result<S::Ok, S::Error> {
    named(s, Motor::ALL.iter().map(|m| m.name()), values)
}

fn ssp_coordinates<S: serde::Serializer, T: Serialize>(v: &[T; 6], s: S) -> Result<S::Ok, S::Error> {
    by_coordinate(Phase::Ssp, v, s)
}

fn dsp_coordinates<S: serde::Serializer, T: Serialize>(v: &[T; 5], s: S) -> Result<S::Ok, S::Error> {
    by_coordinate(Phase::Dsp, v, s)
}

fn motors<S: serde::Serializer, T: Serialize>(v: &[T; 6], s: S) -> Result<S::Ok, S::Error> {
    by_motor(v, s)
}

/// Tracking error per joint and phase, SSP coordinates `[θ1..θ5, θ0]` and
/// DSP independent coordinates `[φ1, θ1, θ2, θ3, θ0]` (serialised keyed by
/// coordinate name).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TrackingMetrics {
    /// Single support, per coordinate.
    #[serde(serialize_with = "ssp_coordinates")]
    pub ssp: [JointStats; 6],
    /// Double support, per independent coordinate.
    #[serde(serialize_with = "dsp_coordinates")]
    pub dsp: [JointStats; 5],
    /// Largest distance of the real front heel from where it struck during
    /// the double supports (constraint drift of the integration) \[m\].
    pub max_heel_drift: f64,
}

impl TrackingMetrics {
    fn push(&mut self, phase: Phase, error: &[f64]) {
        match phase {
            Phase::Ssp => self.ssp.iter_mut().zip(error).for_each(|(s, e)| s.push(*e)),
            Phase::Dsp => self.dsp.iter_mut().zip(error).for_each(|(s, e)| s.push(*e)),
        }
    }

    /// Largest error over every joint and phase \[rad\].
    #[must_use]
    pub fn max(&self) -> f64 {
        self.ssp.iter().chain(&self.dsp).map(|s| s.max).fold(0.0, f64::max)
    }

    /// RMS over every joint and sample of both phases \[rad\].
    #[must_use]
    pub fn rms(&self) -> f64 {
        JointStats::pooled(self.ssp.iter().chain(&self.dsp)).rms()
    }
}

/// Chattering in one phase: each motor's commanded torque, and each
/// controlled coordinate's sliding variable (`N` = 6 in the SSP, the 5
/// independent coordinates in the DSP).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseChatter<const N: usize> {
    /// Per motor `[τ1..τ5, τ0]`: the torque's high-frequency RMS [N·m],
    /// total variations [N·m] and their ratio over the samples whose whole
    /// low-pass window lies in one phase segment.
    #[serde(serialize_with = "motors")]
    pub torque: [ChatterStats; 6],
    /// Per controlled coordinate: sign changes of its sliding variable per
    /// second (with hysteresis) [1/s].
    #[serde(serialize_with = "controlled_rates")]
    pub switching_rate: [f64; N],
}

/// The switching rates of a phase keyed by its controlled coordinates (6
/// in the SSP, the 5 independent ones in the DSP).
fn controlled_rates<S: serde::Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
    by_coordinate(if N == 6 { Phase::Ssp } else { Phase::Dsp }, v, s)
}

impl<const N: usize> Default for PhaseChatter<N> {
    fn default() -> Self {
        PhaseChatter { torque: [ChatterStats::default(); 6], switching_rate: [0.0; N] }
    }
}

/// One motor torque's spectral content at and above the spectral cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct BandPower {
    /// Welch windows averaged.
    pub windows: usize,
    /// `√(∫_{f ≥ f_c} S(f) df)`: RMS of the content at or above the cutoff
    /// [N·m].
    pub rms_above: f64,
    /// That power's share of the (detrended) torque's whole power (0 when
    /// the whole is 0).
    pub share_above: f64,
}

/// The commanded torques' Welch spectra (Hann windows, linear trend
/// removed, half overlapping; segments restarted at every phase switch, so
/// both phases pool per motor) reduced to the power at or above a cutoff
/// (docs/metrics.md).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SpectralChatter {
    /// Window length \[s\].
    pub window: f64,
    /// The cutoff `f_c` \[Hz\].
    pub cutoff_hz: f64,
    /// Per motor `[τ1..τ5, τ0]`.
    #[serde(serialize_with = "motors")]
    pub torque: [BandPower; 6],
}

impl SpectralChatter {
    /// RMS over the motors of the content at or above the cutoff [N·m].
    #[must_use]
    pub fn rms_above(&self) -> f64 {
        (self.torque.iter().map(|b| b.rms_above * b.rms_above).sum::<f64>() / 6.0).sqrt()
    }

    /// Largest share of a motor's torque power at or above the cutoff.
    #[must_use]
    pub fn max_share_above(&self) -> f64 {
        self.torque.iter().map(|b| b.share_above).fold(0.0, f64::max)
    }
}

/// Chattering per phase, and spectrally per motor.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ChatterMetrics {
    /// Single support.
    pub ssp: PhaseChatter<6>,
    /// Double support.
    pub dsp: PhaseChatter<5>,
    /// The torque spectra's content above the spectral cutoff.
    pub spectrum: SpectralChatter,
}

impl ChatterMetrics {
    fn torques(&self) -> impl Iterator<Item = &ChatterStats> {
        self.ssp.torque.iter().chain(&self.dsp.torque)
    }

    /// RMS of the high-frequency torque over all motors and both phases [N·m].
    #[must_use]
    pub fn hf_rms(&self) -> f64 {
        self.torques().fold(ChatterStats::default(), |a, c| a.combine(c)).hf_rms
    }

    /// Largest total-variation ratio over motors and phases.
    #[must_use]
    pub fn max_tv_ratio(&self) -> f64 {
        self.torques().map(|c| c.tv_ratio).fold(1.0, f64::max)
    }

    /// Largest switching rate over coordinates and phases [1/s].
    #[must_use]
    pub fn max_switching_rate(&self) -> f64 {
        self.ssp.switching_rate.iter().chain(&self.dsp.switching_rate).copied().fold(0.0, f64::max)
    }
}

/// ZMP of the real robot (the centre of pressure of the ground reactions,
/// which includes the effect of pushes) against the plan and the support.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ZmpMetrics {
    /// Largest `|CoP − planned ZMP|` \[m\].
    pub max_deviation: f64,
    /// RMS of `CoP − planned ZMP` \[m\].
    pub rms_deviation: f64,
    /// Smallest signed distance of the CoP to the support polygon
    /// (negative: outside) \[m\].
    pub min_margin: f64,
    /// Time with the CoP outside the support polygon \[s\].
    pub time_outside: f64,
}

impl Default for ZmpMetrics {
    fn default() -> Self {
        ZmpMetrics { max_deviation: 0.0, rms_deviation: 0.0, min_margin: f64::INFINITY, time_outside: 0.0 }
    }
}

/// Ground contact and phase-switch impacts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactMetrics {
    /// Smallest normal force over the contacts and samples \[N\].
    pub min_normal: f64,
    /// Largest required friction coefficient `|F_t|/F_n`.
    pub max_friction: f64,
    /// Time with a non-positive normal force (only non-zero when the
    /// contact policy records failures instead of ending the run) \[s\].
    pub time_lift_off: f64,
    /// Heel strikes.
    pub heel_strikes: usize,
    /// Kinetic energy lost in all heel strikes \[J\].
    pub heel_strike_energy_lost: f64,
    /// Largest heel-strike impulse magnitude [N·s].
    pub max_heel_impulse: f64,
    /// Toe-offs.
    pub toe_offs: usize,
    /// Largest front-foot angle error at a toe-off (the real foot is not
    /// flat when the plan lands it; the map makes it flat) \[rad\].
    pub max_toe_off_foot_angle: f64,
    /// Largest front-ankle height error at a toe-off \[m\].
    pub max_toe_off_ankle_height: f64,
    /// Kinetic energy lost in the toe-off landing impacts \[J\].
    pub toe_off_energy_lost: f64,
    /// Deepest point of either foot (heel, toe) below the floor over the
    /// run, any phase, at the ends of the integration steps (0 when none) \[m\].
    pub max_penetration: f64,
    /// Time with a contact needing more friction than the floor's `μ` (only
    /// non-zero when the contact policy records failures) \[s\].
    pub time_slip: f64,
    /// Swing-toe scuffs (only non-zero when the contact policy records
    /// failures).
    pub scuffs: usize,
    /// Time a held swing toe slid on the floor (its friction cone left, or
    /// its sticking force pulling while its normal force alone pushed) \[s\].
    pub time_toe_slide: f64,
    /// Farthest a sliding held toe moved along the floor from where it was
    /// held \[m\].
    pub max_toe_slide: f64,
    /// The contact events in time order.
    pub events: Vec<Event>,
    /// Largest `|t − planned_t|` over the events with a planned instant \[s\].
    pub max_timing_offset: f64,
}

impl Default for ContactMetrics {
    fn default() -> Self {
        ContactMetrics {
            min_normal: f64::INFINITY,
            max_friction: 0.0,
            time_lift_off: 0.0,
            heel_strikes: 0,
            heel_strike_energy_lost: 0.0,
            max_heel_impulse: 0.0,
            toe_offs: 0,
            max_toe_off_foot_angle: 0.0,
            max_toe_off_ankle_height: 0.0,
            toe_off_energy_lost: 0.0,
            max_penetration: 0.0,
            time_slip: 0.0,
            scuffs: 0,
            time_toe_slide: 0.0,
            max_toe_slide: 0.0,
            events: Vec::new(),
            max_timing_offset: 0.0,
        }
    }
}

/// Actuator effort per torque `[τ1..τ5, τ0]`, and of the six motors.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct EffortMetrics {
    /// Peak `|τ|` applied [N·m].
    #[serde(serialize_with = "motors")]
    pub peak: [f64; 6],
    /// `∫ |τ_i q̇_i| dt` (positive and negative work, no regeneration) \[J\].
    #[serde(serialize_with = "motors")]
    pub work: [f64; 6],
    /// The largest torque applied by one of the six motors (ankles, knees
    /// and hips, [`biped_model::motor_torques`]: a hip's is `τ3` or
    /// `−τ3 − τ0`) [N·m].
    pub motor_peak: f64,
    /// Time with a motor at its limit (`RobotParams::motors` or
    /// `settings.torque_limit`): clipped by the actuator, or held there by
    /// the support guard (within [`crate::AT_LIMIT`]) \[s\].
    pub time_at_limit: f64,
}

impl EffortMetrics {
    /// Largest peak over the motors [N·m].
    #[must_use]
    pub fn max_peak(&self) -> f64 {
        self.peak.iter().fold(0.0, |a, b| a.max(*b))
    }

    /// Work summed over the motors \[J\].
    #[must_use]
    pub fn total_work(&self) -> f64 {
        self.work.iter().sum()
    }
}

/// Everything a run measures.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Metrics {
    /// Simulated time (samples × control period) \[s\].
    pub duration: f64,
    /// Control samples.
    pub samples: usize,
    /// Tracking errors.
    pub tracking: TrackingMetrics,
    /// Chattering of the commanded torque and the sliding variables.
    pub chattering: ChatterMetrics,
    /// ZMP.
    pub zmp: ZmpMetrics,
    /// Contact and impacts.
    pub contact: ContactMetrics,
    /// Effort.
    pub effort: EffortMetrics,
    /// On-line re-plans for an estimated push (`settings.replan`), in
    /// time order.
    pub replans: Vec<crate::ReplanRecord>,
    /// What the support guard did (`settings.guard`; `None` without it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub guard: Option<GuardMetrics>,
    /// The push layer's last scale estimate `â` of the robot's masses
    /// against the model's (`settings.replan` with `identify:
    /// force_and_scale`; `None` otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layer_scale: Option<f64>,
    /// Whether the pendulum could stop at the walk's end
    /// (`events.end_capture`; `None` for a run that fell before its end or
    /// with `switching: scheduled`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_capture: Option<EndCapture>,
}

/// The pendulum of the real robot at the walk's end (`events.end_capture`):
/// its capture point and the interval from which the support can hold it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EndCapture {
    /// The measured capture point `x + ẋ/ω` \[m\].
    pub capture_point: f64,
    /// The viable interval `[L, U]` \[m\] (`biped_gait::capture::viable_dcm`).
    pub viable: [f64; 2],
    /// The ZMP shift of the external forces acting at the end,
    /// `Σ F_x z / (m g)` \[m\].
    pub shift: f64,
    /// `ω = √(g/z)` at the CoM's height \[1/s\].
    pub omega: f64,
}

impl EndCapture {
    /// How far the capture point is inside the viable interval \[m\]
    /// (negative: outside by that much; the pendulum cannot stop).
    #[must_use]
    pub fn margin(&self) -> f64 {
        let [lo, hi] = self.viable;
        biped_gait::CaptureRegion { dcm: self.capture_point, lo, hi }.margin()
    }
}

/// What the support guard did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct GuardMetrics {
    /// Time during which it changed the commanded torque \[s\].
    pub time_active: f64,
    /// Its largest change `|u − u_c|` [N·m].
    pub max_change: f64,
}

/// Accumulates [`Metrics`] sample by sample.
#[derive(Debug, Clone)]
pub(crate) struct Recorder {
    dt: f64,
    spectrum_cutoff_hz: f64,
    pub(crate) metrics: Metrics,
    zmp_sq: f64,
    /// Torque meters per phase (SSP, DSP) and motor.
    torque: [[ChatterMeter; 6]; 2],
    /// Sliding-variable switch counters per phase and coordinate.
    switches: [[SwitchCounter; 6]; 2],
    /// Welch spectra of the commanded torque per motor (both phases).
    spectra: [Welch; 6],
}

/// The Welch settings of the torque spectra of a run.
#[must_use]
pub fn spectrum_settings(s: &SimSettings) -> WelchSettings {
    WelchSettings::new(1.0 / s.control_dt, s.metrics.spectrum_samples(s.control_dt))
}

/// The Welch spectrum of each motor's commanded torque `[τ1..τ5, τ0]` over
/// `samples` (a run's, in time order), a segment per phase occurrence, with
/// the settings of the run: the spectra behind
/// [`ChatterMetrics::spectrum`], computed again from the samples.
///
/// # Errors
/// Spectrum settings out of range (see [`SimSettings`]'s validation).
pub fn torque_spectra(
    samples: &[Sample],
    settings: &SimSettings,
) -> Result<[Spectrum; 6], biped_signal::WelchError> {
    let welch = Welch::new(spectrum_settings(settings))?;
    let mut w: [Welch; 6] = std::array::from_fn(|_| welch.clone());
    let mut last = None;
    for s in samples {
        if last.is_some_and(|p| p != s.phase) {
            w.iter_mut().for_each(Welch::restart);
        }
        last = Some(s.phase);
        for (m, x) in w.iter_mut().zip(&s.command) {
            m.push(*x);
        }
    }
    Ok(std::array::from_fn(|i| w[i].spectrum()))
}

/// A spectrum's content at or above `f_c` \[Hz\].
#[must_use]
pub fn band_power(s: &Spectrum, f_c: f64) -> BandPower {
    BandPower { windows: s.windows, rms_above: s.power_above(f_c).sqrt(), share_above: s.share_above(f_c) }
}

fn phase_index(p: Phase) -> usize {
    match p {
        Phase::Ssp => 0,
        Phase::Dsp => 1,
    }
}

impl Recorder {
    /// A recorder for a run with settings `s` (an error names the metric
    /// setting it cannot be built with).
    pub(crate) fn new(s: &SimSettings) -> Result<Self, biped_core::ParamError> {
        let m = &s.metrics;
        let meter = ChatterMeter::new(1.0 / s.control_dt, m.cutoff_hz)
            .map_err(|e| biped_core::ParamError::new("metrics.cutoff_hz", m.cutoff_hz, e.to_string()))?;
        let counter = SwitchCounter::new(m.hysteresis)
            .map_err(|e| biped_core::ParamError::new("metrics.hysteresis", m.hysteresis, e.to_string()))?;
        let welch = Welch::new(spectrum_settings(s)).map_err(|e| {
            biped_core::ParamError::new("metrics.spectrum_window", s.metrics.spectrum_window, e.to_string())
        })?;
        Ok(Recorder {
            dt: s.control_dt,
            spectrum_cutoff_hz: s.metrics.spectrum_cutoff_hz,
            metrics: Metrics { guard: s.guard.map(|_| GuardMetrics::default()), ..Metrics::default() },
            zmp_sq: 0.0,
            torque: std::array::from_fn(|_| std::array::from_fn(|_| meter.clone())),
            switches: [[counter; 6]; 2],
            spectra: std::array::from_fn(|_| welch.clone()),
        })
    }

    pub(crate) fn sample(&mut self, s: &Sample, motor_rates: &[f64; 6], at_limit: bool, dt: f64, mu: f64) {
        let m = &mut self.metrics;
        m.samples += 1;
        if let Some(a) = s.layer.and_then(|l| l.scale) {
            m.layer_scale = Some(a);
        }
        m.tracking.push(s.phase, s.control.error());
        let p = phase_index(s.phase);
        for i in 0..6 {
            self.torque[p][i].push(s.command[i]);
            self.spectra[i].push(s.command[i]);
        }
        for (i, v) in s.control.sliding().iter().enumerate() {
            self.switches[p][i].push(*v);
        }
        let c = &s.contact;
        let dev = c.cop - s.zmp_plan;
        m.zmp.max_deviation = m.zmp.max_deviation.max(dev.abs());
        self.zmp_sq += dev * dev;
        let margin = c.margin();
        m.zmp.min_margin = m.zmp.min_margin.min(margin);
        if !(margin >= 0.0) {
            m.zmp.time_outside += dt;
        }
        if let (Some(g), Some(change)) = (&mut m.guard, s.guard) {
            if change > 0.0 {
                g.time_active += dt;
            }
            g.max_change = g.max_change.max(change);
        }
        m.contact.min_normal = m.contact.min_normal.min(c.normal_min);
        m.contact.max_friction = m.contact.max_friction.max(c.friction);
        if !(c.normal_min > 0.0) {
            m.contact.time_lift_off += dt;
        }
        if !(c.friction <= mu) {
            m.contact.time_slip += dt;
        }
        for i in 0..6 {
            m.effort.peak[i] = m.effort.peak[i].max(s.torque[i].abs());
            m.effort.work[i] += (s.torque[i] * motor_rates[i]).abs() * dt;
        }
        let motors = biped_model::motor_torques(&s.torque);
        m.effort.motor_peak = motors.iter().fold(m.effort.motor_peak, |a, b| a.max(b.abs()));
        if at_limit {
            m.effort.time_at_limit += dt;
        }
    }

    pub(crate) fn toe_slide(&mut self, dt: f64, distance: f64) {
        let c = &mut self.metrics.contact;
        c.time_toe_slide += dt;
        c.max_toe_slide = c.max_toe_slide.max(distance);
    }

    /// Events recorded so far.
    pub(crate) fn events_recorded(&self) -> usize {
        self.metrics.contact.events.len()
    }

    /// The kind of the `i`-th event recorded, if there is one.
    pub(crate) fn event_kind(&self, i: usize) -> Option<EventKind> {
        self.metrics.contact.events.get(i).map(|e| e.kind)
    }

    pub(crate) fn reserve_events(&mut self, n: usize) {
        self.metrics.contact.events.reserve(n);
    }

    pub(crate) fn penetration(&mut self, depth: f64) {
        let c = &mut self.metrics.contact;
        c.max_penetration = c.max_penetration.max(depth);
    }

    pub(crate) fn event(&mut self, e: Event) {
        let c = &mut self.metrics.contact;
        if let Some(p) = e.planned_t {
            c.max_timing_offset = c.max_timing_offset.max((e.t - p).abs());
        }
        if e.kind == EventKind::Scuff {
            c.scuffs += 1;
        }
        c.events.push(e);
    }

    pub(crate) fn heel_drift(&mut self, d: f64) {
        let t = &mut self.metrics.tracking;
        t.max_heel_drift = t.max_heel_drift.max(d);
    }

    pub(crate) fn phase_switch(&mut self) {
        self.torque.iter_mut().flatten().for_each(ChatterMeter::restart);
        self.switches.iter_mut().flatten().for_each(SwitchCounter::restart);
        self.spectra.iter_mut().for_each(Welch::restart);
    }

    pub(crate) fn heel_strike(&mut self, i: &Impact) {
        let c = &mut self.metrics.contact;
        c.heel_strikes += 1;
        c.heel_strike_energy_lost += i.energy_lost;
        c.max_heel_impulse = c.max_heel_impulse.max(i.impulse.norm());
    }

    pub(crate) fn toe_off(&mut self, t: &ToeOff) {
        let c = &mut self.metrics.contact;
        c.toe_offs += 1;
        c.max_toe_off_foot_angle = c.max_toe_off_foot_angle.max(t.foot_angle_error.abs());
        c.max_toe_off_ankle_height = c.max_toe_off_ankle_height.max(t.ankle_height_error.abs());
        c.toe_off_energy_lost += t.impact.map_or(0.0, |i| i.energy_lost);
    }

    pub(crate) fn finish(mut self) -> Metrics {
        let m = &mut self.metrics;
        m.duration = m.samples as f64 * self.dt;
        if m.samples > 0 {
            m.zmp.rms_deviation = (self.zmp_sq / m.samples as f64).sqrt();
        }
        let c = &mut m.chattering;
        c.ssp.torque = std::array::from_fn(|i| self.torque[0][i].stats());
        c.dsp.torque = std::array::from_fn(|i| self.torque[1][i].stats());
        c.ssp.switching_rate = std::array::from_fn(|i| self.switches[0][i].rate(self.dt));
        c.dsp.switching_rate = std::array::from_fn(|i| self.switches[1][i].rate(self.dt));
        let f_c = self.spectrum_cutoff_hz;
        c.spectrum = SpectralChatter {
            window: self.spectra[0].settings().segment as f64 * self.dt,
            cutoff_hz: f_c,
            torque: std::array::from_fn(|i| band_power(&self.spectra[i].spectrum(), f_c)),
        };
        self.metrics
    }
}

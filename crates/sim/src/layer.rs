//! The push-response layer of the simulator (beyond the paper): a
//! generalized-momentum observer estimates the horizontal force at the hip
//! from the measured state and the applied torque, and when the estimate
//! differs from the force the plan accounts for, the CoM (and trunk) is
//! re-planned on line for the new force ([`biped_gait::GaitPlan::replanned`]).
//! The feet and the hip keep their plan; the controllers track the new
//! reference whatever they are.
//!
//! The estimate uses the *nominal* model (what the robot's computer has),
//! so a model error shows in it as a force too, unless the estimator
//! identifies a scale of the robot's masses beside the force
//! ([`Identify::ForceAndScale`]). It is only trusted while no
//! contact the phase's model lacks is held (the rear toe early in the
//! single support, the rear heel early in the double support: their forces
//! would look like a push) and `settle` seconds after the observer
//! restarted (at every phase switch, whose coordinates change, and while a
//! contact is held); otherwise the last trusted value is kept.
//!
//! With [`Capture`] the layer also compares the measured CoM (nominal
//! model at the measured joints) with the reference's and re-plans from
//! the measured state when the capture point is off
//! ([`biped_gait::GaitPlan::replanned_in_support_from`]).

use biped_control::{MomentumObserver, State};
use biped_core::{DynamicsTerms, ParamError, Phase, check_range};
use biped_gait::{GaitPlan, StepChange};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use serde::{Deserialize, Serialize};

/// On-line re-planning for an estimated push (docs/robust.md). Missing
/// fields take their defaults when read from a file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Replanning {
    /// Bandwidth `K_o` of the estimator's momentum observer [1/s]
    /// (default 300; `K_o · control_dt ≤ 1`).
    pub bandwidth: f64,
    /// A re-plan is due when the estimated horizontal hip force differs
    /// from the planned one by more than this \[N\] (default 3) ...
    pub threshold: f64,
    /// ... for this long without interruption \[s\] (default 0.02).
    pub hold: f64,
    /// The longest transition of a re-planned CoM \[s\] (default 2.0): the
    /// desired centre of pressure returns to the plan's within this time;
    /// of the fractions `biped_gait::TRANSITION_FRACTIONS` of it, the one
    /// that keeps the planned centre of pressure furthest inside the
    /// support is used (`GaitPlan::replanned_in_support`).
    pub transition: f64,
    /// After the observer restarts its estimate is not trusted for this
    /// long \[s\] (default 0.02: six time constants at the default
    /// bandwidth).
    pub settle: f64,
    /// What hip force is fed forward, `τ −= Jᵀ F` with `J` the hip's
    /// Jacobian in the phase's coordinates (default `estimate`).
    pub feedforward: Feedforward,
    /// Capture-point feedback: re-plan the CoM from the measured one when
    /// the measured capture point leaves the reference's (`None`, the
    /// default: re-plans start from the plan's CoM).
    pub capture: Option<Capture>,
    /// What the estimator takes the observer's residual for ([`Identify`];
    /// default `force`).
    pub identify: Identify,
}

/// What the layer's estimator explains the momentum observer's residual
/// `r` by ([`Replanning::identify`], docs/robust.md, "A push on a wrong
/// model").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Identify {
    /// A hip force alone: `r ≈ Jᵀ F` (least squares). A model error shows
    /// in the estimate as a force (the default).
    #[default]
    Force,
    /// A hip force on a robot whose every mass and inertia is `a` times
    /// the model's: `r ≈ b τ̄ + Jᵀ G` with `τ̄` the applied generalized
    /// torque through the observer's own first-order lag, `b = (1 − a)/a`
    /// and `G = F/a` (least squares in `(b, G_x, G_z)`). Then `â = 1/(1 +
    /// b)`, the force is `F̂ = â G`, and the plan, whose pendulum has the
    /// model's mass, is re-planned for `G` (the same `F/m` on the pendulum).
    /// The support guard predicts with `u/â` and `G` on the model and
    /// scales its torque back by `â` (its conditions are homogeneous in the
    /// scale). Identifiable while the swing leg and the trunk carry torque
    /// the hip Jacobian cannot explain (in the single support: the swing
    /// leg's joints do not move the hip).
    ForceAndScale,
}

/// The largest scale `â` the estimator trusts ([`Identify::ForceAndScale`]):
/// a fit with `â = 1/(1 + b)` above it (or `1 + b ≤ 0`) is not trusted,
/// and the last trusted estimate is kept.
pub const MAX_SCALE: f64 = 20.0;
/// The smallest scale `â` the estimator trusts (as [`MAX_SCALE`]).
pub const MIN_SCALE: f64 = 0.05;

/// Capture-point (DCM) feedback of the layer: the measured CoM state
/// (nominal model at the measured joints) against the reference's; when
/// the capture-point error `Δx + Δẋ/ω` is larger than `threshold` for
/// `hold`, the CoM is re-planned from the measured state
/// (`GaitPlan::replanned_in_support_from`) for the current force
/// estimate. Every re-plan of the layer then starts from the measured
/// state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Capture {
    /// \[m\] (default 0.005).
    pub threshold: f64,
    /// \[s\] (default 0.02).
    pub hold: f64,
    /// At least this long between two capture re-plans \[s\] (default 0.05).
    pub interval: f64,
    /// A capture re-plan is only accepted if its planned CoP stays this
    /// far inside the support ([`biped_gait::ComReplan::margin`]) \[m\]
    /// (default 0: inside); otherwise the state cannot be captured in
    /// place and the old plan stays.
    pub min_margin: f64,
    /// When a capture re-plan is refused in the single support with the
    /// capture point ahead, the plan's clock runs this much faster until
    /// the next contact (the swing foot lands sooner; default 1: off).
    pub hurry: f64,
    /// Step adjustment: when a capture re-plan is refused in a single
    /// support (or, with [`Stepping::lift_after`], in a double support),
    /// the swing lands earlier and elsewhere (`GaitPlan::stepped_from`;
    /// `None`, the default: off). Tried before `hurry`.
    pub step: Option<Stepping>,
}

impl Default for Capture {
    fn default() -> Self {
        Capture { threshold: 0.005, hold: 0.02, interval: 0.05, min_margin: 0.0, hurry: 1.0, step: None }
    }
}

/// The step adjustment of the capture-point feedback ([`Capture::step`],
/// docs/robust.md): when a capture re-plan is refused in a single support
/// and the capture-point error is over `threshold`, the swing lands
/// earlier and elsewhere. At most one change per single support is made
/// (a refused search is tried again at the next refused capture re-plan).
///
/// The candidates are every landing time of `landings` spread evenly from
/// `earliest` after the decision (or, if later, the earliest landing
/// within `max_rate`) to the planned heel strike, and of
/// `late_landings` spread evenly after it up to `late` later (those the
/// plan's clock allows: `biped_gait::latest_landing`), with every
/// landing point of `shifts` spread evenly from `−max_shift` to
/// `max_shift` about the planned one, but for the planned landing at the
/// planned point (no change of the step: that CoP, held on the stance foot
/// to the planned heel strike, is not a step). Each is a re-planned walk
/// (`GaitPlan::stepped_from`); of those whose planned centre of pressure
/// keeps `min_margin` inside the support (`ComReplan::cop_margin`) the
/// least change is taken: the smallest `|shift|/max_shift` plus
/// `|planned − landing|/(planned − now)`, ties to the earlier candidate.
/// The walk's last step is changed like any other; the walk's stop then
/// judges its end (`events.end_capture`). With `lift_after`, a double
/// support's refused capture re-plan whose capture point the pendulum
/// cannot capture in place searches a step that lifts the rear foot early
/// (`GaitPlan::lifted_from`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Stepping {
    /// Only when the capture-point error, grown as the pendulum's
    /// (`e^{ω (t_s − t)}`) to the planned heel strike `t_s`, is larger than
    /// this \[m\] (default 0.05): late in a swing a small error is left to the
    /// planned landing.
    pub threshold: f64,
    /// Earliest landing after the decision \[s\] (default 0.15).
    pub earliest: f64,
    /// Fastest clock of a changed swing: candidates whose plan's clock
    /// would peak above this rate (`biped_gait::clock_peak_rate`: `1 + 15/8
    /// · (planned − landing) / (landing − now)`) are not tried (default 25:
    /// a whole 2.8 s swing of the paper's gait then takes at least 0.2 s).
    pub max_rate: f64,
    /// Number of landing times up to the planned heel strike (default 6;
    /// 1: the earliest only).
    pub landings: usize,
    /// Latest landing after the planned heel strike \[s\] (default 0: none
    /// later than planned).
    pub late: f64,
    /// Number of landing times after the planned heel strike, spread
    /// evenly up to `late` after it (default 0).
    pub late_landings: usize,
    /// Largest change of the landing point \[m\] (default 0.25).
    pub max_shift: f64,
    /// Number of landing points, spread evenly from `−max_shift` to
    /// `max_shift` (default 11; 1: `−max_shift` only, so keep it odd to
    /// include the planned point).
    pub shifts: usize,
    /// Clearance of the changed swing per metre of shift: halfway to the
    /// landing the swing ankle is at least `lift · |shift|` above its
    /// landing height (`biped_gait::StepChange::clearance`; default 0.15,
    /// 0: the plan's own path).
    pub lift: f64,
    /// Late in a swing a force re-plan that plans its centre of pressure
    /// outside the support (`ComReplan::cop_margin` < 0) searches a step
    /// at once, when the planned heel strike is less than this \[s\] away
    /// (default 1.0; 0: never): the capture-point error the other trigger
    /// waits for is measured against that re-plan, which already asks for
    /// the CoP the support cannot give, and grows as `e^{ω (t_s − t)}`,
    /// too little before a near landing. A found step replaces the force
    /// re-plan; otherwise the force re-plan is taken as without this.
    pub force_horizon: f64,
    /// In a double support, a refused capture re-plan (capture point over
    /// `threshold` grown to the heel strike after the double support)
    /// searches a step whose rear foot lifts this long after the decision
    /// \[s\]: the double support hurried to end then
    /// (`biped_gait::GaitPlan::lifted_from`), the grid laid out from that
    /// lift-off to the hurried plan's heel strike, the single support
    /// after it counted as stepped (default 0: no step in a double
    /// support; a lift-off later than [`biped_gait::MIN_LIFT_TIME`] before
    /// the planned toe-off is not tried).
    pub lift_after: f64,
    /// A step change is only taken if its planned centre of pressure
    /// stays this far inside the support (`ComReplan::cop_margin`) \[m\]
    /// (default 0.01: the support guard's margin).
    pub min_margin: f64,
    /// The changed plan's centre of pressure after the landing
    /// (`biped_gait::StepCop`; default `plan`: the plan's own, moved with
    /// the support; `balanced`: offset so that the margins before and after
    /// the landing are shared).
    pub cop: biped_gait::StepCop,
    /// The changed swing's path along x (`biped_gait::SwingPath`; default
    /// `shifted`: the plan's path plus a ramp; `retargeted`: a quintic from
    /// the ankle's state to the landing).
    pub swing: biped_gait::SwingPath,
    /// What makes a candidate acceptable ([`StepSelect`]; default `cop`).
    pub select: StepSelect,
    /// Re-anchoring of a landing: when the robot's heel strikes more than
    /// this \[m\] along x from where the plan has the heel (early strikes
    /// land short), the plan's front foot, every later step, the desired
    /// ZMP and the CoM move to where it landed
    /// (`biped_gait::GaitPlan::reanchored`; `None`, the default: the plan's
    /// double support stays for the planned heel).
    pub reanchor: Option<f64>,
    /// The least vertical ground force a candidate's planned motion may
    /// need, as a fraction of the robot's weight, anywhere from the decision
    /// to `MARGIN_AFTER` past its double support
    /// (`biped_gait::ComReplan::min_normal`): a candidate below it is not
    /// acceptable, whatever [`Stepping::select`] says (`Some(0.0)`: no plan
    /// that asks the ground to pull). `None`, the default: not judged (the
    /// pendulum, which `select` judges by, has no vertical dynamics).
    pub min_normal: Option<f64>,
}

/// What makes a step candidate acceptable to the layer ([`Stepping::select`]);
/// of the acceptable ones the least change is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepSelect {
    /// The re-planned walk's desired centre of pressure keeps `min_margin`
    /// inside the support (`ComReplan::cop_margin`; the default). Its
    /// margin starts where the centre of pressure is at the decision, which
    /// a support guard holds at its own margin when the capture point runs
    /// away: with `min_margin` at the guard's, such a search can refuse
    /// every candidate.
    #[default]
    Cop,
    /// The measured capture point (the reference's plus the layer's
    /// capture-point error) is inside the viable interval of the changed
    /// supports shrunk by `min_margin` (`GaitPlan::capture_region_within`):
    /// the pendulum, its centre of pressure anywhere `min_margin` inside
    /// the support, can capture it. The re-planned walk must exist (within
    /// the legs' reach); its own centre of pressure is not judged.
    Viable,
}

impl Default for Stepping {
    fn default() -> Self {
        Stepping {
            threshold: 0.05,
            earliest: 0.15,
            max_rate: 25.0,
            landings: 6,
            late: 0.0,
            late_landings: 0,
            max_shift: 0.25,
            shifts: 11,
            lift: 0.15,
            force_horizon: 1.0,
            lift_after: 0.0,
            min_margin: 0.01,
            cop: biped_gait::StepCop::Plan,
            swing: biped_gait::SwingPath::Shifted,
            select: StepSelect::Cop,
            reanchor: None,
            min_normal: None,
        }
    }
}

/// Most candidates of a step adjustment (`(landings + late_landings) × shifts`).
pub const MAX_STEP_CANDIDATES: usize = 128;

impl Stepping {
    /// How much a candidate changes the step: `|shift| / max_shift` plus
    /// how much earlier or later it lands, as a fraction of the time to the
    /// planned heel strike.
    pub(crate) fn cost(&self, t: f64, planned: f64, landing: f64, shift: f64) -> f64 {
        let lead = if planned > t { (planned - landing).abs() / (planned - t) } else { 0.0 };
        let reach = if self.max_shift > 0.0 { shift.abs() / self.max_shift } else { 0.0 };
        reach + lead
    }

    /// The candidate `(landing, shift)` of a decision at `t` with the
    /// planned heel strike at `planned`, in the grid's order.
    pub(crate) fn candidates(&self, t: f64, planned: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        // the earliest landing the clock's rate allows (`max_rate`): the
        // rate falls as the landing comes later, so none after it is faster
        let first =
            (t + self.earliest).max(biped_gait::earliest_landing(t, planned, self.max_rate)).min(planned);
        let span = planned - first;
        let (nl, ns) = (self.landings, self.shifts);
        let frac = |i: usize, n: usize| if n > 1 { i as f64 / (n - 1) as f64 } else { 0.0 };
        let latest = biped_gait::latest_landing(t, planned);
        let late =
            (1..=self.late_landings).map(move |i| planned + self.late * i as f64 / self.late_landings as f64);
        (0..nl)
            .map(move |i| first + span * frac(i, nl))
            .chain(late.filter(move |&landing| landing > planned && landing <= latest))
            .flat_map(move |landing| {
                (0..ns).map(move |j| (landing, self.max_shift * (2.0 * frac(j, ns) - 1.0)))
            })
            // (the planned landing at the planned point is no change)
            .filter(move |&(landing, shift)| landing != planned || shift != 0.0)
    }
}

/// What the plan's pendulum could capture of a constant push
/// ([`biped_gait::capture`]; docs/robust.md, "What the pendulum allows"):
/// a necessary condition for the layer, which keeps the pendulum's model,
/// margins and the legs' reach besides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaptureBound {
    /// With the plan's footholds and timing.
    pub in_place: biped_gait::CaptureRegion,
    /// The best change of the grid ([`Stepping::capture_bound`]): the
    /// candidate whose capture point is furthest inside its viable
    /// interval (`None`: no heel strike left to change).
    pub step: Option<(StepChange, biped_gait::CaptureRegion)>,
}

impl Stepping {
    /// What the plan's pendulum could capture of a constant horizontal
    /// force `force` \[N\] at `height` \[m\] from `onset` on, the centre of
    /// pressure anywhere in the support from the onset: in place, and with
    /// the best step change of this grid decided at the onset, or at the
    /// next lift-off if the onset is in a double support (and, with
    /// `lift_after`, lifting `lift_after` after the onset, as the layer
    /// may change it there). The layer decides later
    /// (its estimate takes time) and keeps `min_margin`, so what this
    /// cannot capture the layer cannot either.
    ///
    /// # Errors
    /// A force, height or onset out of range (the field named).
    pub fn capture_bound(
        &self,
        plan: &GaitPlan,
        onset: f64,
        force: f64,
        height: f64,
    ) -> Result<CaptureBound, biped_gait::GaitError> {
        let in_place = plan.capture_region(onset, force, height, None)?;
        let decision = match plan.phase_at(onset).1 {
            Phase::Ssp => Some(onset),
            Phase::Dsp => plan.switch_times().find(|&(s, p)| s > onset && p == Phase::Ssp).map(|(s, _)| s),
        };
        // the grid of a swing starting at `from`, its heel strike planned at `planned`
        let changes = |from: f64, planned: f64| {
            self.candidates(from, planned).map(|(landing, shift)| StepChange {
                landing,
                shift,
                clearance: self.lift * shift.abs(),
            })
        };
        let step = match decision.and_then(|d| plan.landing_after(d).map(|l| (d, l))) {
            Some((d, planned)) => plan.best_step_capture(onset, force, height, changes(d, planned))?,
            None => None,
        };
        // with `lift_after`, a double support's change lifting at once too
        let lifted = match plan.toe_off_after(onset) {
            Some(toe_off) if self.lift_after > 0.0 && decision.is_some() => {
                let lift = onset + self.lift_after;
                match plan.lifted_landing(onset, lift) {
                    Some(planned) if lift < toe_off - biped_gait::MIN_LIFT_TIME => {
                        plan.best_lifted_capture(onset, lift, force, height, changes(lift, planned))?
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        let step = match (step, lifted) {
            (Some(a), Some(b)) => Some(if b.1.margin() > a.1.margin() { b } else { a }),
            (a, b) => a.or(b),
        };
        Ok(CaptureBound { in_place, step })
    }
}

impl Default for Replanning {
    fn default() -> Self {
        Replanning {
            bandwidth: 300.0,
            threshold: 3.0,
            hold: 0.02,
            transition: 2.0,
            settle: 0.02,
            feedforward: Feedforward::Estimate,
            capture: None,
            identify: Identify::Force,
        }
    }
}

impl Replanning {
    /// Validates against the control period `dt` (field names relative to
    /// the settings: `bandwidth`, ...).
    pub(crate) fn validate_at(&self, dt: f64) -> Result<(), ParamError> {
        check_range("bandwidth", self.bandwidth, 1e-3, 1.0 / dt)?;
        check_range("threshold", self.threshold, 0.0, 1e4)?;
        check_range("hold", self.hold, 0.0, 10.0)?;
        check_range("transition", self.transition, biped_gait::MIN_TRANSITION, 100.0)?;
        check_range("settle", self.settle, 0.0, 10.0)?;
        if let Some(c) = &self.capture {
            check_range("capture.threshold", c.threshold, 0.0, 1.0)?;
            check_range("capture.hold", c.hold, 0.0, 10.0)?;
            check_range("capture.interval", c.interval, 0.0, 10.0)?;
            check_range("capture.min_margin", c.min_margin, -1.0, 1.0)?;
            check_range("capture.hurry", c.hurry, 1.0, 10.0)?;
            if let Some(st) = &c.step {
                check_range("capture.step.threshold", st.threshold, 0.0, 1.0)?;
                check_range("capture.step.earliest", st.earliest, biped_gait::MIN_STEP_TIME, 10.0)?;
                check_range("capture.step.max_rate", st.max_rate, 1.0, 1e3)?;
                check_range("capture.step.landings", st.landings as f64, 1.0, MAX_STEP_CANDIDATES as f64)?;
                check_range("capture.step.late", st.late, 0.0, 10.0)?;
                check_range(
                    "capture.step.late_landings",
                    st.late_landings as f64,
                    0.0,
                    MAX_STEP_CANDIDATES as f64,
                )?;
                check_range("capture.step.max_shift", st.max_shift, 0.0, biped_gait::MAX_STEP_SHIFT)?;
                check_range("capture.step.shifts", st.shifts as f64, 1.0, MAX_STEP_CANDIDATES as f64)?;
                let most_lift = biped_gait::MAX_STEP_CLEARANCE / st.max_shift.max(f64::MIN_POSITIVE);
                check_range("capture.step.lift", st.lift, 0.0, most_lift.min(10.0))?;
                check_range("capture.step.min_margin", st.min_margin, -1.0, 1.0)?;
                check_range("capture.step.force_horizon", st.force_horizon, 0.0, 10.0)?;
                check_range("capture.step.lift_after", st.lift_after, 0.0, 10.0)?;
                if let Some(n) = st.min_normal {
                    check_range("capture.step.min_normal", n, -10.0, 1.0)?;
                }
                if let Some(r) = st.reanchor {
                    check_range("capture.step.reanchor", r, 0.0, biped_gait::MAX_STEP_SHIFT)?;
                }
                if (st.landings + st.late_landings) * st.shifts > MAX_STEP_CANDIDATES {
                    return Err(ParamError::new(
                        "capture.step.shifts",
                        st.shifts,
                        format!(
                            "at most {MAX_STEP_CANDIDATES} candidates ((landings + late_landings) × shifts)"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The hip force the layer feeds forward.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Feedforward {
    /// None: the re-planned reference alone.
    Off,
    /// The estimate `F̂ = (F̂_x, F̂_z)`. It is a force in the world, so it
    /// carries over phase switches (where a per-phase observer such as
    /// `biped_control::Compensated` restarts from zero; do not combine
    /// both). Before the re-plan it resists a push the plan has not leaned
    /// against yet, which holds the CoP where the push moved it.
    Estimate,
    /// The horizontal force the plan accounts for, `(F_plan, 0)`, followed
    /// through a first-order lag of the estimator's bandwidth (a re-plan
    /// does not step the torque): consistent with the plan, and nothing
    /// before the first re-plan.
    Planned,
}

/// A re-plan of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplanRecord {
    /// When, on the plan's clock \[s\]: the plan's time of the sample it
    /// was made at, from which the re-planned reference starts (with
    /// `events.retime` the plan's clock runs ahead of or behind the run's
    /// once a contact came early or late; [`ReplanRecord::run_t`] is the
    /// run's time).
    pub t: f64,
    /// When, on the run's clock \[s\] (the time of the trace's sample, of
    /// the contact events and of a fall).
    pub run_t: f64,
    /// The estimated horizontal hip force planned for \[N\], on the model's
    /// mass (with [`Identify::ForceAndScale`] the estimated force over the
    /// estimated scale, `F̂/â`: the same force per mass).
    pub force: f64,
    /// Whether the plan could be changed (`false`: the re-planned pose is
    /// out of reach, e.g. the trunk cannot lean back far enough; the old
    /// plan stays).
    pub accepted: bool,
    /// The capture-point error `Δx + Δẋ/ω` it started from \[m\] (0
    /// without capture-point feedback).
    pub capture: f64,
    /// What called for it.
    pub trigger: ReplanTrigger,
    /// The step change it made (an accepted [`ReplanTrigger::Step`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<StepTaken>,
    /// What the step search found (a [`ReplanTrigger::Step`], accepted or
    /// refused).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<StepSearch>,
    /// How much further than planned the heel landed \[m\] (a
    /// [`ReplanTrigger::Landing`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub landed: Option<f64>,
    /// How far inside the support the accepted plan keeps its centre of
    /// pressure ([`PlanMargins`]; `None` for a refused re-plan). A force
    /// re-plan is accepted whatever these are (only a capture re-plan and a
    /// step change must keep a margin): negative values say the plan asks
    /// for a CoP outside the support, which the support guard, if on, does
    /// not give.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margins: Option<PlanMargins>,
}

impl ReplanRecord {
    /// A re-plan at the plan's time `t` and the run's `run_t` that changed
    /// no step and followed no landing.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        t: f64,
        run_t: f64,
        force: f64,
        accepted: bool,
        capture: f64,
        trigger: ReplanTrigger,
        margins: Option<PlanMargins>,
    ) -> Self {
        ReplanRecord {
            t,
            run_t,
            force,
            accepted,
            capture,
            trigger,
            step: None,
            search: None,
            landed: None,
            margins,
        }
    }
}

/// The margins of an accepted re-plan ([`ReplanRecord::margins`]), of its
/// re-planned CoM (`biped_gait::ComReplan`) \[m\], negative outside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanMargins {
    /// The planned motion's full-model centre of pressure (its ZMP plus the
    /// push's shift; `ComReplan::margin`, what `capture.min_margin` is
    /// checked against). `None` where the planned motion needs the ground
    /// to pull at some sample: there is no centre of pressure there
    /// (`ComReplan::margin` is `−∞`, and `normal` not positive).
    pub zmp: Option<f64>,
    /// The pendulum's planned (desired) centre of pressure
    /// (`ComReplan::cop_margin`, what a step candidate's `min_margin` is
    /// checked against with `select: cop`).
    pub cop: f64,
    /// The least vertical ground force the planned motion needs over the
    /// samples of `zmp`, as a fraction of the robot's weight
    /// (`ComReplan::min_normal`; not positive: the plan asks the ground to
    /// pull, and `zmp` is `None`).
    pub normal: f64,
}

impl PlanMargins {
    /// The margins of the last CoM re-plan of `plan` (`None` if it has none).
    pub(crate) fn of(plan: &GaitPlan) -> Option<Self> {
        plan.replans().last().map(|r| PlanMargins {
            zmp: Some(r.margin()).filter(|m| *m != f64::NEG_INFINITY),
            cop: r.cop_margin(),
            normal: r.min_normal(),
        })
    }
}

/// What one step search of the layer found ([`Stepping`]): why a refused
/// search found no step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepSearch {
    /// Candidates of the grid re-planned and compared (those that could not
    /// beat the cheapest change already found are skipped once one is
    /// found; `accepted` and `best_zmp` count them too).
    pub tried: usize,
    /// Of those, how many the plan refused: a pose out of the legs' reach
    /// or the trunk's (`GaitPlan::stepped_from` failed).
    pub out_of_reach: usize,
    /// The re-planned candidate with the largest margin
    /// ([`StepTaken::margin`]; `None` if none could be re-planned): in a
    /// refused search it is below what [`Stepping::select`] asks.
    pub best: Option<StepTaken>,
    /// Of every candidate of the grid (the skipped ones re-planned too, for
    /// this count), how many [`Stepping::select`] accepts: the steps that
    /// capture by the search's measure, of which the step taken is the
    /// least change (0 in a refused search).
    pub accepted: usize,
    /// Of those accepted, the largest margin of the full-model centre of
    /// pressure their planned motion asks of the floor ([`PlanMargins::zmp`])
    /// \[m\]: non-negative if some step that captures is one the whole body
    /// can follow, its multibody CoP inside the support. `None` where none
    /// is accepted, or every accepted one needs the ground to pull.
    pub best_zmp: Option<f64>,
}

/// A step change of the layer ([`Stepping`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepTaken {
    /// The new heel strike \[s\].
    pub landing: f64,
    /// The heel strike the plan had \[s\] (for a change in a double
    /// support, the hurried plan's: that much earlier than before, as the
    /// lift-off).
    pub planned: f64,
    /// How much further the heel lands \[m\].
    pub shift: f64,
    /// The hurried lift-off of a change made in a double support
    /// ([`Stepping::lift_after`]; `None`: made in the single support) \[s\].
    pub lift: Option<f64>,
    /// The candidate's margin \[m\] by the search's measure
    /// ([`Stepping::select`]): `cop`, the re-planned walk's
    /// `ComReplan::cop_margin`; `viable`, how far the measured capture
    /// point is inside the shrunk viable interval.
    pub margin: f64,
}

/// What called for a re-plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReplanTrigger {
    /// The force estimate left the planned force (refused: a pose out of
    /// reach).
    Force,
    /// The capture point left the reference's (refused: a pose out of
    /// reach, or a planned CoP closer to the support's edge than
    /// `capture.min_margin`: not capturable in place).
    Capture,
    /// A refused capture re-plan in a single support called for a step
    /// change ([`Capture::step`]; refused: no candidate keeps the margin).
    Step,
    /// A heel strike away from the plan's heel called for re-anchoring
    /// the landing ([`Stepping::reanchor`]; refused: a pose out of reach).
    Landing,
}

/// The estimator and the trigger of one run.
#[derive(Debug, Clone)]
pub(crate) struct PushEstimator {
    settings: Replanning,
    ssp: MomentumObserver<6>,
    dsp: MomentumObserver<5>,
    /// The generalized torque applied over the period that ends at the
    /// next update, in the current phase's coordinates.
    applied: [f64; 6],
    /// `ΨᵀS` of the last double-support update (`None` in the SSP).
    input: Option<SMatrix<f64, 5, 6>>,
    /// When the observer last restarted (`None`: at the next update).
    since: Option<f64>,
    /// The last trusted hip force estimate, for the model's mass: `G`
    /// (with [`Identify::ForceAndScale`]; the force itself is `â G`).
    estimate: Vector2<f64>,
    /// The last trusted scale estimate `â` (1 with [`Identify::Force`]).
    scale: f64,
    /// The applied generalized torque through the observer's lag, `τ̄`, in
    /// the current phase's coordinates (`None`: at the next update it
    /// starts, as the observer's residual does).
    lagged: Option<[f64; 6]>,
    /// Since when the estimate has differed from the plan's force.
    pending: Option<f64>,
    /// No re-plan before this time (after a refused one).
    quiet_until: f64,
    /// The lagged planned force ([`Feedforward::Planned`]) \[N\].
    planned: f64,
    /// The measured CoM minus the reference's, `[Δx, Δẋ]`, at the last
    /// sample (capture-point feedback).
    offset: [f64; 2],
    /// Since when the capture-point error has been over its threshold.
    capture_pending: Option<f64>,
    /// No capture re-plan before this time.
    capture_quiet: f64,
    /// The plan's pendulum frequency `ω` [1/s] (the capture point).
    omega: f64,
}

/// Whether a condition (`over`) has held for `hold` seconds at `t`, with
/// `pending` when it started (cleared when it stops, and when it is due).
fn held(pending: &mut Option<f64>, t: f64, over: bool, hold: f64) -> bool {
    if !over {
        *pending = None;
        return false;
    }
    let since = *pending.get_or_insert(t);
    let due = t - since >= hold - 1e-12;
    if due {
        *pending = None;
    }
    due
}

impl PushEstimator {
    /// The estimator of `settings` for a plan whose pendulum has frequency
    /// `omega` [1/s].
    pub(crate) fn new(settings: Replanning, omega: f64) -> Option<Self> {
        Some(PushEstimator {
            settings,
            ssp: MomentumObserver::new(settings.bandwidth).ok()?,
            dsp: MomentumObserver::new(settings.bandwidth).ok()?,
            applied: [0.0; 6],
            input: None,
            since: None,
            estimate: Vector2::zeros(),
            scale: 1.0,
            lagged: None,
            pending: None,
            quiet_until: 0.0,
            planned: 0.0,
            offset: [0.0; 2],
            capture_pending: None,
            capture_quiet: 0.0,
            omega,
        })
    }

    /// Restarts the observers (a phase switch, a held contact): the next
    /// update starts a new estimate.
    pub(crate) fn restart(&mut self) {
        self.ssp.reset();
        self.dsp.reset();
        self.since = None;
        self.lagged = None;
    }

    /// The motor torques `u` applied from now on, mapped to the current
    /// phase's coordinates (the six motors in the SSP, `ΨᵀS u` with the
    /// last DSP update's `ΨᵀS` in the DSP).
    pub(crate) fn applied(&mut self, u: &nalgebra::Vector6<f64>) {
        match &self.input {
            Some(b) => {
                let t = b * u;
                self.applied = [t[0], t[1], t[2], t[3], t[4], 0.0];
            }
            None => self.applied = (*u).into(),
        }
    }

    /// Updates the single-support estimate at `t`; `jacobian` is the hip's
    /// (2×6) at the measured state.
    pub(crate) fn update_ssp(
        &mut self,
        t: f64,
        terms: &DynamicsTerms<6>,
        x: &State<6>,
        jacobian: &SMatrix<f64, 2, 6>,
        dt: f64,
    ) {
        self.input = None;
        let tau = SVector::<f64, 6>::from_fn(|i, _| self.applied[i]);
        if let Ok(r) = self.ssp.update(terms, x, &tau, dt) {
            let lagged = self.lag(&tau, dt);
            self.trust(t, jacobian, &r, &lagged);
        }
    }

    /// Updates the double-support estimate at `t` (reduced coordinates);
    /// `jacobian` is the hip's in them (2×5, `J Ψ`).
    pub(crate) fn update_dsp(
        &mut self,
        t: f64,
        terms: &DynamicsTerms<5>,
        x: &State<5>,
        jacobian: &SMatrix<f64, 2, 5>,
        input: &SMatrix<f64, 5, 6>,
        dt: f64,
    ) {
        self.input = Some(*input);
        let tau = SVector::<f64, 5>::from_fn(|i, _| self.applied[i]);
        if let Ok(r) = self.dsp.update(terms, x, &tau, dt) {
            let lagged = self.lag(&tau, dt);
            self.trust(t, jacobian, &r, &lagged);
        }
    }

    /// The applied torque `tau` through the observer's discrete lag
    /// (`τ̄ ← τ̄ + K_o dt (τ − τ̄)`, zero at the first update after a
    /// restart, as the residual is): a constant `b` times the torque then
    /// shows in the residual as `b τ̄`.
    fn lag<const N: usize>(&mut self, tau: &SVector<f64, N>, dt: f64) -> SVector<f64, N> {
        let k = (self.settings.bandwidth * dt).min(1.0);
        let next = match self.lagged {
            None => [0.0; 6],
            Some(prev) => std::array::from_fn(|i| if i < N { prev[i] + k * (tau[i] - prev[i]) } else { 0.0 }),
        };
        self.lagged = Some(next);
        SVector::from_fn(|i, _| next[i])
    }

    /// What explains the residual `r` ([`Identify`], least squares), kept
    /// once the observer has settled: the force `F` with `Jᵀ F` nearest to
    /// `r`, or `(b, G)` with `b τ̄ + Jᵀ G` nearest to it.
    fn trust<const N: usize>(
        &mut self,
        t: f64,
        j: &SMatrix<f64, 2, N>,
        r: &SVector<f64, N>,
        lagged: &SVector<f64, N>,
    ) {
        let since = *self.since.get_or_insert(t);
        if t - since < self.settings.settle {
            return;
        }
        match self.settings.identify {
            Identify::Force => {
                let jjt: Matrix2<f64> = j * j.transpose();
                if let Some(f) = jjt.try_inverse().map(|inv| inv * (j * r))
                    && f.iter().all(|v| v.is_finite())
                {
                    self.estimate = f;
                }
            }
            Identify::ForceAndScale => {
                if let Some((b, g)) = fit_scale(j, r, lagged) {
                    let scale = 1.0 / (1.0 + b);
                    if (MIN_SCALE..=MAX_SCALE).contains(&scale) {
                        self.scale = scale;
                        self.estimate = g;
                    }
                }
            }
        }
    }

    /// The last trusted estimate of the hip force `[F_x, F_z]` \[N\] (`â G`
    /// with [`Identify::ForceAndScale`]).
    pub(crate) fn estimate(&self) -> [f64; 2] {
        let f = self.estimate * self.scale;
        [f.x, f.y]
    }

    /// The force the plan's pendulum, with the model's mass, is re-planned
    /// for: `G = F̂/â` (the estimate itself with [`Identify::Force`]).
    pub(crate) fn planning_force(&self) -> [f64; 2] {
        [self.estimate.x, self.estimate.y]
    }

    /// The last trusted scale estimate `â` of the robot's masses and
    /// inertias against the model's (1 with [`Identify::Force`]).
    pub(crate) fn scale(&self) -> f64 {
        self.scale
    }

    /// [`PushEstimator::scale`] where the estimator identifies a scale
    /// (`None` with [`Identify::Force`]).
    pub(crate) fn scale_estimate(&self) -> Option<f64> {
        (self.settings.identify == Identify::ForceAndScale).then_some(self.scale)
    }

    /// Whether a re-plan is due at `t` for a plan that accounts for
    /// `planned` \[N\]: the force to plan for (on the model's mass).
    pub(crate) fn due(&mut self, t: f64, planned: f64) -> Option<f64> {
        let fx = self.estimate.x;
        let over = t >= self.quiet_until && (fx - planned).abs() > self.settings.threshold;
        held(&mut self.pending, t, over, self.settings.hold).then_some(fx)
    }

    /// The least margin of an accepted capture re-plan \[m\].
    pub(crate) fn capture_margin(&self) -> f64 {
        self.settings.capture.map_or(f64::NEG_INFINITY, |c| c.min_margin)
    }

    /// The step adjustment's settings.
    pub(crate) fn stepping(&self) -> Option<Stepping> {
        self.settings.capture.and_then(|c| c.step)
    }

    /// The plan's pendulum frequency `ω` [1/s].
    pub(crate) fn omega(&self) -> f64 {
        self.omega
    }

    /// The hurried clock's rate.
    pub(crate) fn hurry(&self) -> f64 {
        self.settings.capture.map_or(1.0, |c| c.hurry)
    }

    /// Whether capture-point feedback is on.
    pub(crate) fn captures(&self) -> bool {
        self.settings.capture.is_some()
    }

    /// The measured CoM minus the reference's, `[Δx, Δẋ]`, at this sample.
    pub(crate) fn observe_com(&mut self, offset: [f64; 2]) {
        self.offset = offset;
    }

    /// The offset a re-plan starts from (zero without capture-point
    /// feedback).
    pub(crate) fn offset(&self) -> [f64; 2] {
        if self.captures() { self.offset } else { [0.0; 2] }
    }

    /// The capture-point error `Δx + Δẋ/ω` of the last sample \[m\] (`ω` the
    /// plan's pendulum's).
    pub(crate) fn capture_error(&self) -> f64 {
        self.offset[0] + self.offset[1] / self.omega
    }

    /// Whether a capture re-plan is due at `t`: the force to plan for (the
    /// estimate).
    pub(crate) fn capture_due(&mut self, t: f64) -> Option<f64> {
        let c = self.settings.capture?;
        let over = t >= self.capture_quiet && self.capture_error().abs() > c.threshold;
        held(&mut self.capture_pending, t, over, c.hold).then_some(self.estimate.x)
    }

    /// A re-plan happened at `t`: the next capture re-plan waits
    /// `capture.interval`.
    pub(crate) fn replanned(&mut self, t: f64) {
        if let Some(c) = self.settings.capture {
            self.capture_quiet = t + c.interval;
            self.capture_pending = None;
        }
    }

    /// A re-plan at `t` was refused: no new attempt for `hold` (at least
    /// one transition's tenth).
    pub(crate) fn refused(&mut self, t: f64) {
        self.quiet_until = t + self.settings.hold.max(0.1 * self.settings.transition);
    }

    /// The feedforward `Jᵀ F` for the hip Jacobian `j` in the phase's
    /// coordinates ([`Replanning::feedforward`]).
    pub(crate) fn feedforward<const N: usize>(&self, j: &SMatrix<f64, 2, N>) -> SVector<f64, N> {
        match self.settings.feedforward {
            Feedforward::Off => SVector::zeros(),
            Feedforward::Estimate => j.transpose() * (self.estimate * self.scale),
            Feedforward::Planned => j.transpose() * Vector2::new(self.planned * self.scale, 0.0),
        }
    }

    /// Follows the force the plan accounts for at this sample (`planned`,
    /// asked only for [`Feedforward::Planned`], the one feedforward that
    /// uses it).
    pub(crate) fn follow(&mut self, planned: impl FnOnce() -> f64, dt: f64) {
        if self.settings.feedforward == Feedforward::Planned {
            self.planned += (self.settings.bandwidth * dt).min(1.0) * (planned() - self.planned);
        }
    }

    /// Transition of a re-plan \[s\].
    pub(crate) fn transition(&self) -> f64 {
        self.settings.transition
    }
}

/// The least-squares fit `r ≈ b τ̄ + Jᵀ G` ([`Identify::ForceAndScale`]):
/// `(b, G)`, or `None` when the three columns are (nearly) dependent or the
/// fit is not finite.
fn fit_scale<const N: usize>(
    j: &SMatrix<f64, 2, N>,
    r: &SVector<f64, N>,
    lagged: &SVector<f64, N>,
) -> Option<(f64, Vector2<f64>)> {
    let a = SMatrix::<f64, N, 3>::from_fn(|i, c| if c == 0 { lagged[i] } else { j[(c - 1, i)] });
    // the columns scaled to unit length (the torque's and the Jacobian's
    // differ in units), so that the pivot floor is a bound on the cosine
    // between a column and the others' span
    let norms = nalgebra::Vector3::from_fn(|c, _| a.column(c).norm());
    if norms.iter().any(|&n| !(n > 0.0 && n.is_finite())) {
        return None;
    }
    let unit = SMatrix::<f64, N, 3>::from_fn(|i, c| a[(i, c)] / norms[c]);
    let chol = (unit.transpose() * unit).cholesky()?;
    if chol.l_dirty().diagonal().iter().any(|&d| !(d * d > FIT_PIVOT)) {
        return None;
    }
    let theta = chol.solve(&(unit.transpose() * r)).component_div(&norms);
    theta.iter().all(|v| v.is_finite()).then(|| (theta[0], Vector2::new(theta[1], theta[2])))
}

/// The least squared pivot of the scaled normal equations of [`fit_scale`]
/// (`1 − cos²` of a column against the others' span).
const FIT_PIVOT: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit of `r = b τ̄ + Jᵀ G` returns `(b, G)` to round-off, whatever
    /// the units of the columns, and refuses dependent columns (a torque
    /// the hip force could make) and a zero torque.
    #[test]
    fn the_scale_fit_recovers_the_scale_and_the_force_and_refuses_dependent_columns() {
        let j = SMatrix::<f64, 2, 6>::from_row_slice(&[
            0.9, 0.4, 0.0, 0.0, 0.0, 0.0, //
            -0.1, 0.3, 0.0, 0.0, 0.0, 0.0,
        ]);
        let tau = SVector::<f64, 6>::from_column_slice(&[40.0, -22.0, 3.5, -1.25, 0.7, 9.0]);
        for (b, g) in
            [(1.0, Vector2::new(40.0, -2.0)), (-0.5, Vector2::new(10.0, 0.0)), (0.0, Vector2::zeros())]
        {
            let r = tau * b + j.transpose() * g;
            let (fb, fg) = fit_scale(&j, &r, &tau).unwrap();
            assert!((fb - b).abs() < 1e-12, "{fb} vs {b}");
            assert!((fg - g).norm() < 1e-10, "{fg} vs {g}");
        }
        let made = j.transpose() * Vector2::new(3.0, 1.0);
        assert!(fit_scale(&j, &made, &made).is_none());
        assert!(fit_scale(&j, &made, &SVector::zeros()).is_none());
    }

    /// The step grid: `landings` from `earliest` to the planned strike (those
    /// within `max_rate`), then `late_landings` up to `late` after it (those
    /// the plan's clock allows), each with every shift but the unchanged
    /// step; the cost is symmetric in earlier and later.
    #[test]
    fn the_step_grid_spans_earlier_and_later_landings() {
        let st = Stepping { landings: 3, late: 0.4, late_landings: 2, shifts: 3, ..Stepping::default() };
        let (t, planned) = (2.0, 3.5);
        let c: Vec<_> = st.candidates(t, planned).collect();
        let mut grid = Vec::new();
        for l in [2.15, 2.825, 3.5, 3.7, 3.9] {
            for d in [-0.25, 0.0, 0.25] {
                // the planned landing at the planned point is not a change
                if (l, d) != (planned, 0.0) {
                    grid.push((l, d));
                }
            }
        }
        assert_eq!(c, grid);
        let (early, late) = (st.cost(t, planned, 3.2, 0.0), st.cost(t, planned, 3.8, 0.0));
        assert!((early - late).abs() < 1e-12 && early > 0.0, "{early} vs {late}");
        // too late for the plan's clock: 0.1 s before the strike the latest is 2/3 · 0.1 s after
        let close: Vec<_> = st.candidates(3.4, planned).map(|x| x.0).filter(|&l| l > planned).collect();
        assert!(close.is_empty(), "{close:?}");
        assert!(biped_gait::latest_landing(3.4, planned) < 3.7);
        // with `late` 0 there are no later landings (not the planned one again)
        let none = Stepping { late: 0.0, ..st };
        assert_eq!(none.candidates(t, planned).count(), 3 * 3 - 1);
    }

    /// Early in a long swing `earliest` is sooner than the clock's rate
    /// allows: the grid then starts at the earliest landing within
    /// `max_rate` (the clock's peak rate there is `max_rate`), and no
    /// landing of the grid is lost to the rate.
    #[test]
    fn the_step_grid_starts_at_the_earliest_landing_the_clock_allows() {
        let st = Stepping::default();
        let (t, planned) = (0.791, 3.5);
        let rate = |l: f64| biped_gait::clock_peak_rate(t, planned, l);
        let landings: Vec<f64> = st.candidates(t, planned).map(|c| c.0).collect();
        let mut distinct = landings.clone();
        distinct.dedup();
        assert_eq!(distinct.len(), st.landings, "{distinct:?}");
        assert_eq!(landings.len(), st.landings * st.shifts - 1);
        assert!(distinct[0] > t + st.earliest, "{distinct:?}");
        assert!((rate(distinct[0]) - st.max_rate).abs() < 1e-9, "{}", rate(distinct[0]));
        assert_eq!(*distinct.last().unwrap(), planned);
        // late in the swing `earliest` binds: the grid starts there
        let late: Vec<f64> = st.candidates(3.0, planned).map(|c| c.0).collect();
        assert_eq!(late[0], 3.0 + st.earliest);
        assert!(rate(late[0]) < st.max_rate);
    }
}

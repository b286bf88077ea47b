//! Capturability of the pushed pendulum (beyond the paper): from which
//! divergent components of motion a constant push can be taken at all by
//! the plan's pendulum, its centre of pressure free inside the support.
//!
//! The plan's pendulum under a constant horizontal force `F` at height `h`
//! is `ẍ = ω² (x − p + δ)`, `δ = F h / (m g)` ([`GaitPlan::zmp_shift`]), so
//! its divergent component of motion (the capture point) `ξ = x + ẋ/ω`
//! obeys `ξ̇ = ω (ξ − p + δ)` and the convergent part follows it. With the
//! centre of pressure `p(t)` anywhere in the support `[lo(t), hi(t)]`, the
//! capture points from which `ξ` can be kept bounded form an interval
//! `[L(t), U(t)]`, the viable set, with
//!
//! ```text
//! U(t) = ω ∫ₜ^∞ e^{−ω (s − t)} (hi(s) − δ) ds,   L(t) likewise with lo,
//! ```
//!
//! the last support held forever: the walk ends with its stop, the last
//! step's double support and then both feet flat
//! ([`GaitPlan::support_spans`]). Above `U` even
//! the centre of pressure at the front edge all the time cannot stop `ξ`,
//! below `L` the rear edge cannot; in between, the edge the nearer bound
//! asks for keeps it inside. On supports constant over spans the integral
//! is a backward recursion over the spans, exact.
//!
//! What this bounds: any response that keeps the pendulum's model (one
//! mass at one height, no angular momentum about the CoM) and the
//! centre of pressure in the support, with the plan's footholds and timing
//! ([`GaitPlan::capture_region`]) or with the next landing moved
//! ([`GaitPlan::capture_region`] with a [`StepChange`]). It is a
//! necessary condition, not a sufficient one: the legs' reach, the
//! trunk's lean, the swing's speed and the margins a layer keeps all
//! restrict what a real response can do further, and a whole-body
//! response that turns the trunk (a rate of angular momentum) can move
//! the centre of pressure the pendulum sees beyond the support.

use crate::{GaitError, GaitPlan, Joints, StepChange};
use biped_core::{Phase, check_range};
use biped_model::Landmark;

/// The support over one span of time: the centre of pressure can be
/// anywhere in `[lo, hi]` \[m\] from `start` to `end` \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportSpan {
    /// Start \[s\].
    pub start: f64,
    /// End \[s\].
    pub end: f64,
    /// Rear bound \[m\].
    pub lo: f64,
    /// Front bound \[m\].
    pub hi: f64,
}

/// The viable interval `[L, U]` of the capture point at `t` for the
/// pendulum `ω` [1/s] pushed by the ZMP shift `shift` (`δ`, \[m\]) on the
/// supports `spans` ([module docs](self)): contiguous spans in time order,
/// the last held forever after its end. Before the first span the first
/// one's bounds hold from `t` to its start.
#[must_use]
pub fn viable_dcm(spans: &[SupportSpan], omega: f64, shift: f64, t: f64) -> [f64; 2] {
    let Some(last) = spans.last() else {
        return [f64::NEG_INFINITY, f64::INFINITY];
    };
    // [lo, hi] viable at `at`, carried back over `dt` on the support `s`
    let back = |[lo, hi]: [f64; 2], s: &SupportSpan, dt: f64| {
        let decay = (-omega * dt).exp();
        [(s.lo - shift) + (lo - (s.lo - shift)) * decay, (s.hi - shift) + (hi - (s.hi - shift)) * decay]
    };
    let mut bounds = [last.lo - shift, last.hi - shift];
    let mut at = last.end.max(t);
    for s in spans.iter().rev() {
        if s.end <= t {
            break;
        }
        // from the span's end (where the bounds are viable) back to its start or t
        let from = s.start.max(t).min(at);
        bounds = back(bounds, s, at - from);
        at = from;
    }
    if t < at {
        // before the first span: its bounds
        bounds = back(bounds, &spans[0], at - t);
    }
    bounds
}

/// Where a push leaves the plan's capture point: the capture point and
/// the interval it must be in to be captured ([module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaptureRegion {
    /// The plan's capture point `x + ẋ/ω` \[m\].
    pub dcm: f64,
    /// The viable interval's rear bound `L` \[m\].
    pub lo: f64,
    /// The viable interval's front bound `U` \[m\].
    pub hi: f64,
}

impl CaptureRegion {
    /// How far the capture point is inside the viable interval \[m\]:
    /// positive if the push can be captured, negative (by how much it is
    /// out) if not.
    #[must_use]
    pub fn margin(&self) -> f64 {
        (self.dcm - self.lo).min(self.hi - self.dcm)
    }
}

/// One span of the plan's support with what a step change needs: the
/// phase and the chain's origin: in a single support the stance ankle, in
/// a double support the rear foot's toe (the front foot's heel is the
/// other bound).
#[derive(Debug, Clone, Copy)]
struct PhaseSupport {
    span: SupportSpan,
    phase: Phase,
    rear: f64,
    /// The walk's stop (the last span, held for ever): both feet flat,
    /// `[rear heel, rear toe, front heel, front toe]` \[m\]; `rear` is then
    /// the front ankle (where the last step landed).
    stand: Option<[f64; 4]>,
}

impl GaitPlan {
    /// The plan's supports, one span per phase from 0 to the plan's end: a
    /// single support's stance foot, a double support's polygon between
    /// the rear toe and the front heel ([`GaitPlan::support`] halfway
    /// through the phase; the supports are constant over a phase); then
    /// the walk's stop, as a simulated walk's end is judged
    /// (`events.end_capture` of `biped_sim`): the double support's polygon
    /// at the last heel strike for the plan's double-support time, and
    /// from then on both feet flat, from the rear heel to the front toe
    /// (an empty span at `duration + double_support`, held for ever).
    ///
    /// # Errors
    /// A reference that cannot be computed (as [`GaitPlan::reference`]).
    pub fn support_spans(&self) -> Result<Vec<SupportSpan>, GaitError> {
        Ok(self.phase_supports()?.into_iter().map(|p| p.span).collect())
    }

    /// [`GaitPlan::support_spans`] with both feet flat in every double
    /// support: its polygon from the rear foot's heel to the front foot's
    /// toe, the rear foot laid flat from its toe and the front foot from its
    /// heel (each sole's length `heel + toe` along the floor), instead of
    /// the rear toe to the front heel; the single supports and the walk's
    /// final stand as they are. The plan's double support has no such
    /// contact (its rear foot rolls on its toe, its front foot on its heel):
    /// this is the support a double support on flat feet would give, for
    /// [`GaitPlan::capture_region_flat`].
    ///
    /// # Errors
    /// As [`GaitPlan::support_spans`].
    pub fn flat_support_spans(&self) -> Result<Vec<SupportSpan>, GaitError> {
        let p = self.robot().params();
        let phases = self.phase_supports()?;
        let mut spans = Vec::with_capacity(phases.len());
        for (i, ps) in phases.iter().enumerate() {
            let mut span = ps.span;
            if ps.phase == Phase::Dsp {
                let flat = match phases.get(i + 1).filter(|n| n.stand.is_some()) {
                    // the stop's double support: the stand's (both feet flat)
                    Some(stand) => Some((stand.span.lo, stand.span.hi)),
                    None => {
                        let r = self.reference(0.5 * (span.start + span.end))?;
                        let (rf, ff) = (p.leg(r.stance).foot, p.leg(r.stance.other()).foot);
                        match r.joints {
                            Joints::Dsp { q, .. } => {
                                let dsp = self.robot().dsp(r.stance);
                                let heel = dsp.landmark(Landmark::SwingHeel, &q, r.origin).x;
                                Some((r.origin - (rf.heel + rf.toe), heel + (ff.heel + ff.toe)))
                            }
                            Joints::Ssp { .. } => None,
                        }
                    }
                };
                if let Some((rear_heel, front_toe)) = flat {
                    span.lo = span.lo.min(rear_heel);
                    span.hi = span.hi.max(front_toe);
                }
            }
            spans.push(span);
        }
        Ok(spans)
    }

    fn phase_supports(&self) -> Result<Vec<PhaseSupport>, GaitError> {
        let end = self.duration();
        let mut starts = vec![(0.0, Phase::Dsp)];
        starts.extend(self.switch_times().filter(|&(s, _)| s > 0.0 && s < end));
        let mut out = Vec::with_capacity(starts.len());
        for (i, &(start, phase)) in starts.iter().enumerate() {
            let stop = starts.get(i + 1).map_or(end, |n| n.0);
            let r = self.reference(0.5 * (start + stop))?;
            let poly = self.support(&r);
            out.push(PhaseSupport {
                span: SupportSpan { start, end: stop, lo: poly.lo, hi: poly.hi },
                phase,
                rear: r.origin,
                stand: None,
            });
        }
        // the stop: the last step's double support, then both feet flat
        let r = self.reference(end)?;
        let (p, td) = (self.robot().params(), self.params().double_support);
        let (rf, ff) = (p.leg(r.stance).foot, p.leg(r.stance.other()).foot);
        let front = self.swings[self.cycles()].x_end;
        let (rear_toe, front_heel) = (r.origin + rf.toe, front - ff.heel);
        let (lo, hi) = (rear_toe.min(front_heel), rear_toe.max(front_heel));
        let stand = [r.origin - rf.heel, rear_toe, front_heel, front + ff.toe];
        out.push(PhaseSupport {
            span: SupportSpan { start: end, end: end + td, lo, hi },
            phase: Phase::Dsp,
            rear: rear_toe,
            stand: None,
        });
        let (lo, hi) = (stand[0].min(stand[2]), stand[1].max(stand[3]));
        out.push(PhaseSupport {
            span: SupportSpan { start: end + td, end: end + td, lo, hi },
            phase: Phase::Ssp,
            rear: front,
            stand: Some(stand),
        });
        Ok(out)
    }

    /// The plan's supports with the heel strike that comes next after `t`
    /// moved to `change.landing` and `change.shift` further along x, the
    /// rest of the walk following as in [`GaitPlan::stepped_from`] (the
    /// double support after the landing from the rear toe to the moved
    /// heel, every later support translated and `planned − landing`
    /// earlier). `change.clearance` does not enter.
    ///
    /// # Errors
    /// No heel strike after `t`, a landing not after both `t` and the
    /// swing's lift-off or later than [`crate::latest_landing`] allows, a
    /// shift beyond ±[`crate::MAX_STEP_SHIFT`] (the field named).
    pub fn stepped_spans(&self, t: f64, change: StepChange) -> Result<Vec<SupportSpan>, GaitError> {
        let phases = self.phase_supports()?;
        let (k, from) = next_strike(&phases, t, false)?;
        spans_with_step(&phases, k, from, change)
    }

    /// [`GaitPlan::stepped_spans`] for a change made at `t` in a double
    /// support whose rear foot lifts at `lift` ([`GaitPlan::lifted_from`]):
    /// the double support ends at `lift`, the front foot stands alone,
    /// flat, until the landing.
    ///
    /// # Errors
    /// `t` not in a double support followed by a heel strike, `lift` not
    /// in `[t, planned toe-off)`, and as [`GaitPlan::stepped_spans`].
    pub fn lifted_spans(&self, t: f64, lift: f64, change: StepChange) -> Result<Vec<SupportSpan>, GaitError> {
        let phases = self.phase_supports()?;
        let k = lifted_strike(&phases, t, lift)?;
        spans_with_step(&phases, k, lift, change)
    }

    /// [`GaitPlan::best_step_capture`] for changes made at `t` in a double
    /// support whose rear foot lifts at `lift` ([`GaitPlan::lifted_spans`]).
    ///
    /// # Errors
    /// As [`GaitPlan::best_step_capture`]; `t` not in a double support
    /// followed by a heel strike, or `lift` not in `[t, planned toe-off)`.
    pub fn best_lifted_capture(
        &self,
        t: f64,
        lift: f64,
        force: f64,
        height: f64,
        changes: impl IntoIterator<Item = StepChange>,
    ) -> Result<Option<(StepChange, CaptureRegion)>, GaitError> {
        self.check_push(t, force, height)?;
        let phases = self.phase_supports()?;
        let k = lifted_strike(&phases, t, lift)?;
        self.best_of(&phases, (k, lift), t, force, height, changes)
    }

    /// The heel strike after the double support running at `t` with its
    /// toe-off hurried to `lift` ([`GaitPlan::lifted_from`]; `lift` at the
    /// planned toe-off: the plan's own), in the plan's time; `None` if `t`
    /// is not in a double support.
    #[must_use]
    pub fn lifted_landing(&self, t: f64, lift: f64) -> Option<f64> {
        let toe_off = self.toe_off_after(t)?;
        let (k, _) = self.phase_at(t);
        Some(self.plan_time((k + 1) as f64 * self.params().cycle) - (toe_off - lift))
    }

    /// The most an ankle can land from the other's (either way along x)
    /// with the hip at the plan's height above both \[m\]: `2 √(L² − h²)`,
    /// `L` the shorter leg (thigh plus shank) and `h` the hip height (0
    /// if the hip is too high for the legs).
    #[must_use]
    pub fn step_reach(&self) -> f64 {
        let p = self.robot().params();
        let leg =
            (p.left.thigh.length + p.left.shank.length).min(p.right.thigh.length + p.right.shank.length);
        let h = self.params().hip_height;
        2.0 * (leg * leg - h * h).max(0.0).sqrt()
    }

    /// The best single step any response of the pendulum's kind could
    /// take against a constant horizontal force `force` \[N\] at `height`
    /// \[m\] from `t` on ([module docs](self)): the swing foot lifts at `t`
    /// (in a double support the rear foot lifts then, the front one taking
    /// the whole weight flat), lands at one of `landings` times from
    /// `t + earliest` to the planned heel strike and anywhere within
    /// [`GaitPlan::step_reach`] of the stance ankle (`shifts` points), the
    /// rest of the walk following as in [`GaitPlan::stepped_spans`]. Not
    /// bounded by the clock's rate, a step grid's shifts or the trunk: only
    /// by the legs' reach and `earliest`. `None` if no heel strike is left
    /// to change.
    ///
    /// # Errors
    /// A force, height or time out of range, `earliest` not in `[0, 10]`,
    /// fewer than 2 `landings` or `shifts`, or more than 10⁴ of either
    /// (the field named).
    pub fn capture_limit(
        &self,
        t: f64,
        force: f64,
        height: f64,
        earliest: f64,
        landings: usize,
        shifts: usize,
    ) -> Result<Option<(StepChange, CaptureRegion)>, GaitError> {
        self.check_push(t, force, height)?;
        check_range("earliest", earliest, 0.0, 10.0)?;
        for (field, n) in [("landings", landings), ("shifts", shifts)] {
            if !(2..=10_000).contains(&n) {
                return Err(biped_core::ParamError::new(field, n, "an integer in [2, 10000]").into());
            }
        }
        let phases = self.phase_supports()?;
        let Ok((k, from)) = next_strike(&phases, t, true) else { return Ok(None) };
        let planned = phases[k].span.start;
        let (first, reach) = (from + earliest, self.step_reach());
        if first > planned {
            return Ok(None);
        }
        // the stance ankle (the swing's single support's origin), and the
        // planned landing's (the next single support's)
        let stance = phases[k - 1].rear;
        let Some(landing_at) = phases.get(k + 1).map(|p| p.rear) else { return Ok(None) };
        let lo = (stance - reach - landing_at).max(-crate::MAX_STEP_SHIFT);
        let hi = (stance + reach - landing_at).min(crate::MAX_STEP_SHIFT);
        let changes = (0..landings).flat_map(|i| {
            let landing = first + (planned - first) * i as f64 / (landings - 1) as f64;
            (0..shifts).map(move |j| StepChange {
                landing,
                shift: lo + (hi - lo) * j as f64 / (shifts - 1) as f64,
                clearance: 0.0,
            })
        });
        // (a landing at the lift-off itself, `earliest` 0, is no step: skipped)
        self.best_of(&phases, (k, from), t, force, height, changes)
    }

    /// Of the step changes `changes` of the heel strike after `t` (lifted
    /// as [`GaitPlan::stepped_spans`] lifts it), the one whose capture
    /// point for the push is furthest inside its viable interval, and that
    /// region (the first on ties; changes [`GaitPlan::stepped_spans`]
    /// refuses are skipped). `None` if none is left, or no heel strike is
    /// left to change.
    ///
    /// # Errors
    /// A force, height or time out of range (the field named).
    pub fn best_step_capture(
        &self,
        t: f64,
        force: f64,
        height: f64,
        changes: impl IntoIterator<Item = StepChange>,
    ) -> Result<Option<(StepChange, CaptureRegion)>, GaitError> {
        self.check_push(t, force, height)?;
        let phases = self.phase_supports()?;
        let Ok(strike) = next_strike(&phases, t, false) else { return Ok(None) };
        self.best_of(&phases, strike, t, force, height, changes)
    }

    /// The best of `changes` of the heel strike `phases[strike.0]`, lifted
    /// at `strike.1` ([`GaitPlan::best_step_capture`]).
    fn best_of(
        &self,
        phases: &[PhaseSupport],
        (k, from): (usize, f64),
        t: f64,
        force: f64,
        height: f64,
        changes: impl IntoIterator<Item = StepChange>,
    ) -> Result<Option<(StepChange, CaptureRegion)>, GaitError> {
        let (dcm, omega, delta) = (self.dcm(t)?, self.pendulum()?.omega(), self.zmp_shift(force, height));
        let mut best: Option<(StepChange, CaptureRegion)> = None;
        for change in changes {
            let Ok(spans) = spans_with_step(phases, k, from, change) else { continue };
            let [lo, hi] = viable_dcm(&spans, omega, delta, t);
            let region = CaptureRegion { dcm, lo, hi };
            if best.is_none_or(|(_, b)| region.margin() > b.margin()) {
                best = Some((change, region));
            }
        }
        Ok(best)
    }

    /// Refuses a push out of range: `force`, `height`, and `t` within the
    /// plan (the field named).
    fn check_push(&self, t: f64, force: f64, height: f64) -> Result<(), GaitError> {
        check_range("force", force, -crate::MAX_REPLAN_FORCE, crate::MAX_REPLAN_FORCE)?;
        check_range("height", height, 0.0, 10.0)?;
        check_range("t", t, 0.0, self.duration())?;
        Ok(())
    }

    /// The plan's capture point `x + ẋ/ω` at `t` \[m\].
    ///
    /// # Errors
    /// An invalid pendulum (as [`GaitPlan::pendulum`]).
    pub fn dcm(&self, t: f64) -> Result<f64, GaitError> {
        let omega = self.pendulum()?.omega();
        let [x, v, _] = self.com(t);
        Ok(x + v / omega)
    }

    /// Whether a constant horizontal force `force` \[N\] at `height` \[m\]
    /// that starts at `t` can be captured by the plan's pendulum
    /// ([module docs](self)): its capture point at `t` against the viable
    /// interval on the plan's supports, or with the next heel strike
    /// changed by `step` ([`GaitPlan::stepped_spans`]).
    ///
    /// # Errors
    /// A force or height out of range (the field named), or a step change
    /// [`GaitPlan::stepped_spans`] refuses.
    pub fn capture_region(
        &self,
        t: f64,
        force: f64,
        height: f64,
        step: Option<StepChange>,
    ) -> Result<CaptureRegion, GaitError> {
        self.capture_region_within(t, force, height, step, 0.0)
    }

    /// [`GaitPlan::capture_region`] in place on the supports of
    /// [`GaitPlan::flat_support_spans`]: what the pendulum could capture if
    /// every double support stood on both feet flat, from the rear heel to
    /// the front toe (a contact mode the plan does not have), with the
    /// plan's footholds and timing.
    ///
    /// # Errors
    /// As [`GaitPlan::capture_region`].
    pub fn capture_region_flat(&self, t: f64, force: f64, height: f64) -> Result<CaptureRegion, GaitError> {
        self.check_push(t, force, height)?;
        self.region_within(t, force, height, self.flat_support_spans()?, 0.0)
    }

    /// [`GaitPlan::capture_region`] with the centre of pressure kept
    /// `margin` \[m\] inside the support: every span's bounds moved inwards
    /// by `margin` (a span narrower than `2 margin` shrinks to its middle).
    /// What a response that keeps such a margin (a support guard's, say)
    /// can capture.
    ///
    /// # Errors
    /// As [`GaitPlan::capture_region`]; `margin` not in `[0, 1]` (the
    /// field named).
    pub fn capture_region_within(
        &self,
        t: f64,
        force: f64,
        height: f64,
        step: Option<StepChange>,
        margin: f64,
    ) -> Result<CaptureRegion, GaitError> {
        self.check_push(t, force, height)?;
        check_range("margin", margin, 0.0, 1.0)?;
        let spans = match step {
            Some(change) => self.stepped_spans(t, change)?,
            None => self.support_spans()?,
        };
        self.region_within(t, force, height, spans, margin)
    }

    /// [`GaitPlan::capture_region_within`] for a change made at `t` in a
    /// double support whose rear foot lifts at `lift`
    /// ([`GaitPlan::lifted_spans`]).
    ///
    /// # Errors
    /// As [`GaitPlan::capture_region_within`] and
    /// [`GaitPlan::lifted_spans`].
    pub fn lifted_capture_region_within(
        &self,
        t: f64,
        lift: f64,
        force: f64,
        height: f64,
        change: StepChange,
        margin: f64,
    ) -> Result<CaptureRegion, GaitError> {
        self.check_push(t, force, height)?;
        check_range("margin", margin, 0.0, 1.0)?;
        let spans = self.lifted_spans(t, lift, change)?;
        self.region_within(t, force, height, spans, margin)
    }

    /// The plan's capture point at `t` against the viable interval on
    /// `spans` shrunk by `margin` ([`GaitPlan::capture_region_within`]).
    fn region_within(
        &self,
        t: f64,
        force: f64,
        height: f64,
        mut spans: Vec<SupportSpan>,
        margin: f64,
    ) -> Result<CaptureRegion, GaitError> {
        for s in &mut spans {
            let mid = 0.5 * (s.lo + s.hi);
            (s.lo, s.hi) = ((s.lo + margin).min(mid), (s.hi - margin).max(mid));
        }
        let omega = self.pendulum()?.omega();
        let [lo, hi] = viable_dcm(&spans, omega, self.zmp_shift(force, height), t);
        Ok(CaptureRegion { dcm: self.dcm(t)?, lo, hi })
    }
}

/// The heel strike a step change after `t` moves: its phase index `k`
/// (a double support preceded by a single support) and when the swing
/// leaves the floor, `from`. With `lift_now`, a `t` in a double support
/// lifts the rear foot at `t` (its swing is the next single support's);
/// otherwise it lifts at the planned toe-off.
fn next_strike(phases: &[PhaseSupport], t: f64, lift_now: bool) -> Result<(usize, f64), GaitError> {
    let strike = phases.iter().position(|p| p.phase == Phase::Dsp && p.span.start > t);
    let Some(k) = strike.filter(|&k| k > 0 && phases[k - 1].phase == Phase::Ssp) else {
        return Err(GaitError::Infeasible { t, what: "no heel strike after t to move".into() });
    };
    let swing = phases[k - 1].span.start;
    Ok((k, if lift_now { t } else { swing.max(t) }))
}

/// The heel strike a change in the double support running at `t` moves,
/// its rear foot lifting at `lift`: the phase index `k` of
/// [`next_strike`], checked that `t` is in a double support and `lift` in
/// `[t, planned toe-off)`.
fn lifted_strike(phases: &[PhaseSupport], t: f64, lift: f64) -> Result<usize, GaitError> {
    let (k, from) = next_strike(phases, t, true)?;
    let toe_off = phases[k - 1].span.start;
    if from >= toe_off {
        return Err(GaitError::Infeasible {
            t,
            what: "a lift-off can only be hurried in a double support".into(),
        });
    }
    check_range("lift", lift, t, toe_off - 1e-9)?;
    Ok(k)
}

/// The supports of `phases` with the heel strike `phases[k]` moved by
/// `change`, the swing leaving the floor at `from` (before the planned
/// toe-off: the double support ends there and the front foot stands
/// alone, flat, until the landing).
fn spans_with_step(
    phases: &[PhaseSupport],
    k: usize,
    from: f64,
    change: StepChange,
) -> Result<Vec<SupportSpan>, GaitError> {
    let planned = phases[k].span.start;
    check_range("landing", change.landing, from + 1e-9, crate::latest_landing(from, planned))?;
    check_range("shift", change.shift, -crate::MAX_STEP_SHIFT, crate::MAX_STEP_SHIFT)?;
    let (dt, dx) = (change.landing - planned, change.shift);
    let swing = phases[k - 1].span.start;
    let mut out: Vec<SupportSpan> = phases[..k].iter().map(|p| p.span).collect();
    if from < swing {
        // lifted early: the double support ends at `from`, the single
        // support (the next one's foot) runs from there
        out.retain(|s| s.start < from);
        if let Some(d) = out.last_mut() {
            d.end = from;
        }
        out.push(SupportSpan { start: from, ..phases[k - 1].span });
    }
    if let Some(s) = out.last_mut() {
        s.end = change.landing;
    }
    for (i, p) in phases[k..].iter().enumerate() {
        let s = p.span;
        let (start, end) = (s.start + dt, s.end + dt);
        let (lo, hi) = if i == 0 {
            // the rear toe stays, the front heel moves
            let front = if (s.lo - p.rear).abs() <= (s.hi - p.rear).abs() { s.hi } else { s.lo };
            (p.rear.min(front + dx), p.rear.max(front + dx))
        } else if let (1, Some([rh, rt, fh, ft])) = (i, p.stand) {
            // the walk's stop after its last step: the rear foot stays
            (rh.min(fh + dx), rt.max(ft + dx))
        } else {
            (s.lo + dx, s.hi + dx)
        };
        out.push(SupportSpan { start, end, lo, hi });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The capture point with the centre of pressure held at one edge of
    /// the support (`front`: the front edge, the most any CoP can brake a
    /// forward divergence; else the rear edge), integrated forward (RK4,
    /// 1 ms) from `xi` at `t` until it runs away: `+1` forward, `-1`
    /// backward. The independent formulation of the viable set's bounds:
    /// from above `U` even the front edge lets it run forward, from below
    /// it the front edge brakes too much.
    fn runaway(spans: &[SupportSpan], omega: f64, shift: f64, t: f64, xi: f64, front: bool) -> i32 {
        // RK4 span by span (the steps end on the span boundaries), then on
        // the last support for ever
        let mut x = xi;
        let mut pieces: Vec<(f64, f64, f64)> = spans
            .iter()
            .filter(|sp| sp.end > t)
            .map(|sp| (sp.start.max(t), sp.end, if front { sp.hi } else { sp.lo }))
            .collect();
        let last = pieces.last().map_or(0.0, |p| p.2);
        let mut at = pieces.last().map_or(t, |p| p.1);
        while at < 1e3 {
            pieces.push((at, at + 1.0, last));
            at += 1.0;
        }
        for (a, b, edge) in pieces {
            let n = ((b - a) / 1e-3).ceil().max(1.0);
            let h = (b - a) / n;
            let f = |x: f64| omega * (x - edge + shift);
            for _ in 0..n as usize {
                let k1 = f(x);
                let k2 = f(x + 0.5 * h * k1);
                let k3 = f(x + 0.5 * h * k2);
                let k4 = f(x + h * k3);
                x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            if x.abs() > 10.0 {
                break;
            }
        }
        if x > 0.0 { 1 } else { -1 }
    }

    fn spans() -> Vec<SupportSpan> {
        vec![
            SupportSpan { start: 0.0, end: 0.7, lo: 0.10, hi: 0.15 },
            SupportSpan { start: 0.7, end: 3.5, lo: 0.25, hi: 0.45 },
            SupportSpan { start: 3.5, end: 4.2, lo: 0.40, hi: 0.45 },
            SupportSpan { start: 4.2, end: 7.0, lo: 0.55, hi: 0.75 },
        ]
    }

    #[test]
    fn constant_support_is_its_own_viable_set() {
        let one = [SupportSpan { start: 0.0, end: 1.0, lo: -0.05, hi: 0.15 }];
        for t in [-1.0, 0.0, 0.3, 1.0, 2.0] {
            let [lo, hi] = viable_dcm(&one, 3.3, 0.04, t);
            assert!((lo - (-0.09)).abs() < 1e-15 && (hi - 0.11).abs() < 1e-15, "{t}: {lo} {hi}");
        }
        assert_eq!(viable_dcm(&[], 3.3, 0.0, 0.0), [f64::NEG_INFINITY, f64::INFINITY]);
    }

    #[test]
    fn the_bounds_are_the_discounted_future_supports() {
        // U(t) = ω ∫ e^{−ω(s−t)} (hi(s) − δ) ds, by quadrature
        let (sp, w, d) = (spans(), 3.3, 0.07);
        for t in [0.0, 0.35, 0.7, 2.0, 3.49, 4.0, 6.9] {
            let (mut u, mut l, h) = (0.0, 0.0, 1e-4);
            let mut s = t + 0.5 * h;
            while s < t + 15.0 {
                let x = sp.iter().find(|x| s < x.end).unwrap_or(sp.last().unwrap());
                let wgt = w * (-w * (s - t)).exp() * h;
                u += wgt * (x.hi - d);
                l += wgt * (x.lo - d);
                s += h;
            }
            let [lo, hi] = viable_dcm(&sp, w, d, t);
            assert!((hi - u).abs() < 1e-6 && (lo - l).abs() < 1e-6, "{t}: {lo} {l} {hi} {u}");
        }
    }

    #[test]
    fn the_edges_of_the_viable_set_are_where_the_capture_point_escapes() {
        let (sp, w) = (spans(), 3.3);
        for d in [-0.1, 0.0, 0.06, 0.19] {
            for t in [0.0, 0.5, 1.2, 3.6] {
                let [lo, hi] = viable_dcm(&sp, w, d, t);
                let e = 1e-6;
                assert_eq!(runaway(&sp, w, d, t, hi + e, true), 1, "U {d} {t}");
                assert_eq!(runaway(&sp, w, d, t, hi - e, true), -1, "U {d} {t}");
                assert_eq!(runaway(&sp, w, d, t, lo - e, false), -1, "L {d} {t}");
                assert_eq!(runaway(&sp, w, d, t, lo + e, false), 1, "L {d} {t}");
            }
        }
    }

    #[test]
    fn a_push_moves_the_viable_set_by_its_shift() {
        let sp = spans();
        let [l0, h0] = viable_dcm(&sp, 3.3, 0.0, 1.0);
        let [l1, h1] = viable_dcm(&sp, 3.3, 0.12, 1.0);
        assert!((l0 - l1 - 0.12).abs() < 1e-14 && (h0 - h1 - 0.12).abs() < 1e-14);
    }
}

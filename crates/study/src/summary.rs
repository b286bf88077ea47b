//! The headline numbers of a run: one flat row for tables and sweep CSVs.

use crate::RunReport;
use biped_sim::Outcome;
use serde::Serialize;

/// Headline metrics of one run (units in the names; docs/metrics.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// 1 if the whole plan was walked, else 0.
    pub completed: f64,
    /// Simulated time \[s\] (where it fell if it did).
    pub t_end_s: f64,
    /// RMS tracking error over all coordinates and samples \[mrad\].
    pub rms_error_mrad: f64,
    /// Largest tracking error \[mrad\].
    pub max_error_mrad: f64,
    /// RMS of the commanded torque above the chattering cutoff [N·m].
    pub hf_torque_rms_nm: f64,
    /// Largest total-variation ratio of a motor torque.
    pub max_tv_ratio: f64,
    /// Largest `sign(s)` switching rate [1/s].
    pub max_switch_rate_hz: f64,
    /// RMS over the motors of the commanded torque's Welch-spectrum content
    /// at or above the spectral cutoff (`metrics.spectrum_cutoff_hz`,
    /// default 50 Hz) [N·m].
    pub spectral_hf_rms_nm: f64,
    /// Largest share of a motor torque's power at or above that cutoff.
    pub spectral_hf_share: f64,
    /// Largest CoP deviation from the planned ZMP \[mm\].
    pub zmp_max_dev_mm: f64,
    /// Smallest CoP margin to the support polygon \[mm\].
    pub zmp_min_margin_mm: f64,
    /// Smallest contact normal force \[N\].
    pub min_normal_n: f64,
    /// Largest required friction coefficient.
    pub max_friction: f64,
    /// Largest torque applied by one of the six motors (ankles, knees,
    /// hips: `EffortMetrics::motor_peak`) [N·m].
    pub peak_torque_nm: f64,
    /// Time with a motor at its limit \[s\].
    pub at_limit_s: f64,
    /// Motor work `Σ ∫|τ_i q̇_i| dt` \[J\].
    pub work_j: f64,
    /// Largest front-foot angle error at a toe-off \[mrad\].
    pub toe_off_foot_angle_mrad: f64,
}

impl Summary {
    /// Column names, in the order of [`Summary::values`].
    pub const COLUMNS: [&'static str; 17] = [
        "completed",
        "t_end_s",
        "rms_error_mrad",
        "max_error_mrad",
        "hf_torque_rms_nm",
        "max_tv_ratio",
        "max_switch_rate_hz",
        "spectral_hf_rms_nm",
        "spectral_hf_share",
        "zmp_max_dev_mm",
        "zmp_min_margin_mm",
        "min_normal_n",
        "max_friction",
        "peak_torque_nm",
        "at_limit_s",
        "work_j",
        "toe_off_foot_angle_mrad",
    ];

    /// The position of column `name` in [`Summary::COLUMNS`].
    #[must_use]
    pub fn column(name: &str) -> Option<usize> {
        Self::COLUMNS.iter().position(|c| *c == name)
    }

    /// The summary of a run.
    #[must_use]
    pub fn of(r: &RunReport) -> Self {
        let m = &r.metrics;
        let (completed, t_end) = match r.outcome {
            Outcome::Completed => (1.0, m.duration),
            Outcome::Fell { t, .. } => (0.0, t),
        };
        Summary {
            completed,
            t_end_s: t_end,
            rms_error_mrad: m.tracking.rms() * 1e3,
            max_error_mrad: m.tracking.max() * 1e3,
            hf_torque_rms_nm: m.chattering.hf_rms(),
            max_tv_ratio: m.chattering.max_tv_ratio(),
            max_switch_rate_hz: m.chattering.max_switching_rate(),
            spectral_hf_rms_nm: m.chattering.spectrum.rms_above(),
            spectral_hf_share: m.chattering.spectrum.max_share_above(),
            zmp_max_dev_mm: m.zmp.max_deviation * 1e3,
            zmp_min_margin_mm: m.zmp.min_margin * 1e3,
            min_normal_n: m.contact.min_normal,
            max_friction: m.contact.max_friction,
            peak_torque_nm: m.effort.motor_peak,
            at_limit_s: m.effort.time_at_limit,
            work_j: m.effort.total_work(),
            toe_off_foot_angle_mrad: m.contact.max_toe_off_foot_angle * 1e3,
        }
    }

    /// The values, in the order of [`Summary::COLUMNS`].
    #[must_use]
    pub fn values(&self) -> Vec<f64> {
        vec![
            self.completed,
            self.t_end_s,
            self.rms_error_mrad,
            self.max_error_mrad,
            self.hf_torque_rms_nm,
            self.max_tv_ratio,
            self.max_switch_rate_hz,
            self.spectral_hf_rms_nm,
            self.spectral_hf_share,
            self.zmp_max_dev_mm,
            self.zmp_min_margin_mm,
            self.min_normal_n,
            self.max_friction,
            self.peak_torque_nm,
            self.at_limit_s,
            self.work_j,
            self.toe_off_foot_angle_mrad,
        ]
    }
}

/// The step searches of a run's push-response layer
/// (`settings.replan.capture.step`; docs/robust.md), and how far inside
/// the support its accepted re-plans kept the planned CoP: the sweep CSVs'
/// columns after [`Summary`]'s, so a map says why its steps were lost and
/// which walks were planned outside the support. All 0 (and the margins
/// NaN) for a run without step searches or re-plans.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepSummary {
    /// Step searches made (accepted or refused).
    pub step_searches: f64,
    /// Step changes taken.
    pub steps_taken: f64,
    /// Of the refused searches, the largest planned support margin any
    /// candidate reached \[mm\] (below the search's `min_margin`; NaN: no
    /// refused search re-planned a candidate).
    pub step_best_margin_mm: f64,
    /// In the refused search with that margin, the candidates out of the
    /// legs' (or the trunk's) reach (0: no such search).
    pub step_out_of_reach: f64,
    /// The least planned CoP margin of the run's accepted re-plans
    /// (`biped_sim::PlanMargins::cop`) \[mm\] (negative: a plan that asked
    /// for a CoP outside the support; NaN: no accepted re-plan).
    pub replan_min_margin_mm: f64,
    /// The least margin of the full-model centre of pressure (the
    /// reference's multibody ZMP plus the push's shift,
    /// `biped_sim::PlanMargins::zmp`) that the run's step changes planned
    /// \[mm\] (negative: outside the support; NaN: no step taken). The
    /// search judges a candidate by the pendulum's centre of pressure, which
    /// does not see the swing leg's inertia; this is what the whole body
    /// was asked for. `−inf` where a step's planned motion needs the
    /// ground to pull (see `step_min_normal`).
    pub step_zmp_margin_mm: f64,
    /// The least vertical ground force that the run's step changes planned
    /// (`biped_sim::PlanMargins::normal`, over the samples of
    /// `step_zmp_margin_mm`), as a fraction of the robot's weight (NaN: no
    /// step taken). Near zero, the full-model margin is a moment over a
    /// vanishing force: metres outside the support, a plan that would
    /// lift the robot off the floor rather than tip it.
    pub step_min_normal: f64,
    /// Of every candidate the run's step searches accepted (each search's
    /// grid, the steps not taken too: `biped_sim::StepSearch::best_zmp`),
    /// the largest full-model CoP margin \[mm\]: non-negative if some step
    /// that captures by the search's measure planned a motion the whole
    /// body can follow; NaN if no search accepted a candidate; `−inf` if
    /// every accepted one needs the ground to pull.
    pub step_capture_zmp_mm: f64,
}

impl StepSummary {
    /// Column names, in the order of [`StepSummary::values`].
    pub const COLUMNS: [&'static str; 8] = [
        "step_searches",
        "steps_taken",
        "step_best_margin_mm",
        "step_out_of_reach",
        "replan_min_margin_mm",
        "step_zmp_margin_mm",
        "step_min_normal",
        "step_capture_zmp_mm",
    ];

    /// The step searches of a run.
    #[must_use]
    pub fn of(r: &RunReport) -> Self {
        let searches: Vec<_> =
            r.metrics.replans.iter().filter_map(|p| p.search.map(|s| (p.accepted, s))).collect();
        // the refused search whose best candidate came closest (the first on ties)
        let stepped = || r.metrics.replans.iter().filter(|p| p.step.is_some()).filter_map(|p| p.margins);
        let closest = searches
            .iter()
            .filter(|(accepted, _)| !accepted)
            .filter_map(|(_, s)| s.best.map(|b| (b.margin, s.out_of_reach)))
            .fold(None::<(f64, usize)>, |c, m| if c.is_some_and(|c| c.0 >= m.0) { c } else { Some(m) });
        StepSummary {
            step_searches: searches.len() as f64,
            steps_taken: searches.iter().filter(|(a, _)| *a).count() as f64,
            step_best_margin_mm: closest.map_or(f64::NAN, |c| c.0 * 1e3),
            step_out_of_reach: closest.map_or(0.0, |c| c.1 as f64),
            replan_min_margin_mm: r
                .metrics
                .replans
                .iter()
                .filter_map(|p| p.margins.map(|m| m.cop * 1e3))
                .reduce(f64::min)
                .unwrap_or(f64::NAN),
            step_zmp_margin_mm: stepped()
                .map(|m| m.zmp.map_or(f64::NEG_INFINITY, |z| z * 1e3))
                .reduce(f64::min)
                .unwrap_or(f64::NAN),
            step_min_normal: stepped().map(|m| m.normal).reduce(f64::min).unwrap_or(f64::NAN),
            step_capture_zmp_mm: searches
                .iter()
                .filter(|(_, s)| s.accepted > 0)
                .map(|(_, s)| s.best_zmp.map_or(f64::NEG_INFINITY, |z| z * 1e3))
                .reduce(f64::max)
                .unwrap_or(f64::NAN),
        }
    }

    /// The values, in the order of [`StepSummary::COLUMNS`].
    #[must_use]
    pub fn values(&self) -> [f64; 8] {
        [
            self.step_searches,
            self.steps_taken,
            self.step_best_margin_mm,
            self.step_out_of_reach,
            self.replan_min_margin_mm,
            self.step_zmp_margin_mm,
            self.step_min_normal,
            self.step_capture_zmp_mm,
        ]
    }
}

/// What the plan's pendulum could capture of a run's push
/// (`biped_sim::Stepping::capture_bound`; docs/robust.md, "What the
/// pendulum allows"): the sweep CSVs' columns after [`StepSummary`]'s, so
/// a map says which of its falls no pendulum-based response could have
/// walked. NaN unless the run has one constant horizontal push at the hip
/// held to the end. The plan's pendulum has the model's mass and the push
/// acts on the real robot: the bound is of the same force per mass, the
/// push times the model's total mass over the robot's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CaptureSummary {
    /// How far the plan's capture point at the onset is inside the viable
    /// interval of the plan's supports \[mm\] (negative: out, no response
    /// without a step can capture the push).
    pub capture_mm: f64,
    /// The same for the best step change of the run's step grid
    /// (`settings.replan.capture.step`) \[mm\] (NaN: no grid, or no heel
    /// strike left to change).
    pub step_capture_mm: f64,
    /// The same for the best single step within the legs' reach
    /// (`biped_gait::GaitPlan::capture_limit`: lifting at the onset,
    /// landing from the grid's `earliest` after it on, or the default
    /// grid's; [`LIMIT_LANDINGS`] × [`LIMIT_SHIFTS`] candidates) \[mm\]
    /// (NaN: no heel strike left to change).
    pub reach_capture_mm: f64,
    /// The same in place, with both feet flat in every double support (its
    /// polygon from the rear heel to the front toe,
    /// `biped_gait::GaitPlan::capture_region_flat`: a contact mode the
    /// plan does not have) \[mm\]: what such a double support would buy
    /// against `capture_mm`.
    pub flat_capture_mm: f64,
}

/// Landing times of the reach-limited bound ([`CaptureSummary`]).
pub const LIMIT_LANDINGS: usize = 40;
/// Landing points of the reach-limited bound ([`CaptureSummary`]).
pub const LIMIT_SHIFTS: usize = 81;

impl CaptureSummary {
    /// Column names, in the order of [`CaptureSummary::values`].
    pub const COLUMNS: [&'static str; 4] =
        ["capture_mm", "step_capture_mm", "reach_capture_mm", "flat_capture_mm"];

    /// The bound for the push of `prepared` (NaN if it has none of the
    /// kind, or the bound cannot be computed).
    #[must_use]
    pub fn of(prepared: &crate::Prepared) -> Self {
        match bounds(prepared) {
            None => CaptureSummary {
                capture_mm: f64::NAN,
                step_capture_mm: f64::NAN,
                reach_capture_mm: f64::NAN,
                flat_capture_mm: f64::NAN,
            },
            Some(b) => CaptureSummary {
                capture_mm: b.bound.in_place.margin() * 1e3,
                step_capture_mm: match (b.grid, b.bound.step) {
                    (Some(_), Some((_, r))) => r.margin() * 1e3,
                    _ => f64::NAN,
                },
                reach_capture_mm: b.limit.map_or(f64::NAN, |(_, r)| r.margin() * 1e3),
                flat_capture_mm: b.flat.margin() * 1e3,
            },
        }
    }

    /// The bound for the push of `prepared` in words, with the steps it
    /// found (`None` as [`CaptureSummary::of`] gives NaN): `capture bound
    /// (…): in place −32.6 mm; …`.
    #[must_use]
    pub fn describe(prepared: &crate::Prepared) -> Option<String> {
        let b = bounds(prepared)?;
        let mm = |m: f64| format!("{:+.1} mm", m * 1e3);
        let step = |c: &biped_gait::StepChange, r: &biped_gait::CaptureRegion| {
            format!("{} (landing at {:.3} s, {:+.1} mm along x)", mm(r.margin()), c.landing, c.shift * 1e3)
        };
        let mut o = format!(
            "capture bound (the plan's pendulum, CoP anywhere in the support from {:.3} s on; negative: not \
             capturable): in place {}",
            b.onset,
            mm(b.bound.in_place.margin())
        );
        if let (Some(_), Some((c, r))) = (b.grid, b.bound.step) {
            o.push_str(&format!("; with the best step of the grid {}", step(&c, &r)));
        }
        if let Some((c, r)) = b.limit {
            o.push_str(&format!("; with the best step within the legs' reach {}", step(&c, &r)));
        }
        o.push_str(&format!("; in place on flat feet in the double supports {}", mm(b.flat.margin())));
        Some(o)
    }

    /// The values, in the order of [`CaptureSummary::COLUMNS`].
    #[must_use]
    pub fn values(&self) -> [f64; 4] {
        [self.capture_mm, self.step_capture_mm, self.reach_capture_mm, self.flat_capture_mm]
    }
}

/// The capture bounds of a run's push ([`CaptureSummary`]).
struct Bounds {
    onset: f64,
    grid: Option<biped_sim::Stepping>,
    bound: biped_sim::CaptureBound,
    limit: Option<(biped_gait::StepChange, biped_gait::CaptureRegion)>,
    flat: biped_gait::CaptureRegion,
}

/// The bounds for the push of `prepared`: `None` unless it has one
/// constant horizontal push at the hip held to the end, within the plan.
fn bounds(prepared: &crate::Prepared) -> Option<Bounds> {
    let s = prepared.scenario();
    let [d] = s.disturbances.as_slice() else { return None };
    if d.at != biped_model::Landmark::Hip || d.force[1] != 0.0 || d.end.is_some() {
        return None;
    }
    let plan = prepared.plan();
    if d.start > plan.duration() {
        return None;
    }
    let grid = step_grid(s);
    let h = plan.params().hip_height;
    // the plan's pendulum has the model's mass; the push acts on the real
    // robot's: the same force per mass is this force on the pendulum
    let force =
        d.force[0] * (prepared.nominal().params().total_mass() / prepared.real().params().total_mass());
    let bound = grid.unwrap_or_default().capture_bound(plan, d.start, force, h).ok()?;
    let limit =
        plan.capture_limit(d.start, force, h, limit_earliest(s), LIMIT_LANDINGS, LIMIT_SHIFTS).ok()?;
    let flat = plan.capture_region_flat(d.start, force, h).ok()?;
    Some(Bounds { onset: d.start, grid, bound, limit, flat })
}

/// A scenario's step grid (`settings.replan.capture.step`), if it has one.
fn step_grid(s: &crate::Scenario) -> Option<biped_sim::Stepping> {
    s.settings.replan.and_then(|r| r.capture).and_then(|c| c.step)
}

/// The earliest landing after the onset of the reach-limited bound
/// ([`CaptureSummary::reach_capture_mm`]): the scenario's grid's, or the
/// default grid's \[s\].
pub(crate) fn limit_earliest(s: &crate::Scenario) -> f64 {
    step_grid(s).unwrap_or_default().earliest
}

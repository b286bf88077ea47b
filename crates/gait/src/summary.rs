//! What a plan gives: break-point table and a summary over a sampled run.

use crate::plan::{GaitPlan, Joints};
use crate::{Contact, GaitError};
use biped_core::Phase;
use std::collections::BTreeMap;
use std::fmt;

/// One break point of Eq. 3–6: the planned value against the paper's formula.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BreakPoint {
    /// Which quantity (`foot angle`, `ankle x`, `ankle z`, `hip x`).
    pub quantity: &'static str,
    /// Equation.
    pub equation: &'static str,
    /// Time \[s\].
    pub t: f64,
    /// The paper's value.
    pub formula: f64,
    /// The plan's value.
    pub planned: f64,
}

/// The break points of the foot that swings in cycle `k` and of the hip
/// over cycle `k` (requires `k + 1 < cycles` so that the heel pivot is inside the plan).
#[must_use]
pub fn break_points(plan: &GaitPlan, k: usize) -> Vec<BreakPoint> {
    let p = plan.params();
    let (tc, td, ds) = (p.cycle, p.double_support, p.step);
    let kf = k as f64;
    let t0 = kf * tc;
    let side = if k.is_multiple_of(2) { p.first_swing } else { p.first_swing.other() };
    let foot = plan.robot().params().leg(side).foot;
    let (b1, b2, qb, qe) = (foot.heel, foot.toe, p.lift_angle, p.strike_angle);
    let f = |t: f64| plan.foot(side, t);
    let mut v = Vec::new();
    let mut push = |quantity, equation, t: f64, formula: f64, planned: f64| {
        v.push(BreakPoint { quantity, equation, t, formula, planned });
    };
    let times = [t0, t0 + td, t0 + p.t_max, t0 + tc, t0 + tc + td];
    for (t, th) in [(times[0], 0.0), (times[1], qb), (times[3], qe), (times[4], 0.0)] {
        push("foot angle", "Eq. 3", t, th, f(t).angle[0]);
    }
    let xs = [
        (kf - 1.0) * ds,
        (kf - 1.0) * ds + b2 * (1.0 - qb.cos()),
        (kf - 1.0) * ds + p.x_max,
        (kf + 1.0) * ds - b1 * (1.0 - qe.cos()),
        (kf + 1.0) * ds,
    ];
    let zs = [0.0, -b2 * qb.sin(), p.z_max, b1 * qe.sin(), 0.0];
    for i in 0..5 {
        push("ankle x", "Eq. 4", times[i], xs[i], f(times[i]).ankle[0].x);
    }
    for i in 0..5 {
        push("ankle z", "Eq. 5", times[i], zs[i], f(times[i]).ankle[0].y);
    }
    let hx = [(kf - 1.0) * ds + p.hip_ahead, kf * ds - p.hip_behind, kf * ds + p.hip_ahead];
    for (t, x) in [(t0, hx[0]), (t0 + td, hx[1]), (t0 + tc, hx[2])] {
        let planned = plan.reference(t).map_or(f64::NAN, |r| r.hip[0].x);
        push("hip x", "Eq. 6", t, x, planned);
    }
    v
}

/// ZMP and support statistics over the samples of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PhaseStats {
    /// Number of samples.
    pub samples: usize,
    /// Max |multibody ZMP − desired ZMP| \[m\].
    pub zmp_error_max: f64,
    /// RMS of the same \[m\].
    pub zmp_error_rms: f64,
    /// Minimum signed margin of the multibody ZMP to the support polygon \[m\].
    pub min_margin: f64,
    /// Minimum margin of the desired ZMP \[m\].
    pub min_desired_margin: f64,
    /// Time with the multibody ZMP outside the support polygon \[s\].
    pub time_outside: f64,
}

/// Extremes of the swing foot between lift-off and heel strike.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SwingExtremes {
    /// Smallest forward ankle velocity [m/s] (negative: moves backwards).
    pub min_ankle_velocity_x: f64,
    /// Lowest sole point (heel or toe) above the ground \[m\].
    pub min_clearance: f64,
    /// Highest ankle \[m\].
    pub max_ankle_height: f64,
    /// Smallest foot angle over the whole motion \[rad\] (compare `q_b`).
    pub min_angle: f64,
    /// Largest foot angle \[rad\] (compare `q_e`).
    pub max_angle: f64,
}

/// A summary of a plan sampled every `dt`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PlanSummary {
    /// Cycles planned.
    pub cycles: usize,
    /// Duration \[s\].
    pub duration: f64,
    /// Sampling step \[s\].
    pub dt: f64,
    /// Inverted-pendulum height \[m\].
    pub com_height: f64,
    /// Iterations of the multibody-ZMP correction (0: none).
    pub zmp_correction_iterations: usize,
    /// `[min, max]` of each joint reference, by phase and coordinate name.
    pub joint_ranges: BTreeMap<String, [f64; 2]>,
    /// `[min, max]` of the absolute trunk angle \[rad\].
    pub trunk_angle: [f64; 2],
    /// Single-support ZMP statistics.
    pub ssp: PhaseStats,
    /// Double-support ZMP statistics.
    pub dsp: PhaseStats,
    /// `[min, max]` of the hip's forward velocity [m/s].
    pub hip_velocity: [f64; 2],
    /// Hip advance over each double support, `x(kTc + Td) − x(kTc)` \[m\].
    pub hip_dsp_advance: f64,
    /// Hip advance over each single support \[m\].
    pub hip_ssp_advance: f64,
    /// Whether the hip never moves backwards.
    pub hip_monotone: bool,
    /// Swing-foot extremes.
    pub swing: SwingExtremes,
    /// Largest jump of the planned CoM velocity at a cycle boundary [m/s]
    /// (non-zero with per-cycle boundary conditions, `ComBoundary::EveryCycle`).
    pub com_velocity_jump: f64,
}

const SSP_NAMES: [&str; 6] = ["theta1", "theta2", "theta3", "theta4", "theta5", "theta0"];
const DSP_NAMES: [&str; 7] = ["phi1", "theta1", "theta2", "theta3", "theta4", "theta5", "theta0"];

fn widen(r: &mut [f64; 2], x: f64) {
    r[0] = r[0].min(x);
    r[1] = r[1].max(x);
}

/// Samples the plan every `dt` and summarises it.
///
/// Refuses a `dt` that is not a positive finite number
/// ([`GaitError::SamplingStep`]) or that would take more than
/// [`crate::MAX_PLAN_SAMPLES`] samples ([`GaitError::Limit`]).
pub fn summarize(plan: &GaitPlan, dt: f64) -> Result<PlanSummary, GaitError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(GaitError::SamplingStep(dt));
    }
    let samples = (plan.duration() / dt).round();
    biped_core::LimitExceeded::check(
        "plan samples (duration / dt)",
        samples + 1.0,
        crate::MAX_PLAN_SAMPLES as u64,
        "biped_gait::MAX_PLAN_SAMPLES",
        || "sample with a larger dt or plan fewer cycles".into(),
    )?;
    let n = samples as usize;
    let empty = [f64::INFINITY, f64::NEG_INFINITY];
    let mut ranges: BTreeMap<String, [f64; 2]> = BTreeMap::new();
    let mut trunk = empty;
    let mut hip_v = empty;
    let mut stats =
        [PhaseStats { min_margin: f64::INFINITY, min_desired_margin: f64::INFINITY, ..Default::default() };
            2];
    let mut sq = [0.0; 2];
    let mut swing = SwingExtremes {
        min_ankle_velocity_x: f64::INFINITY,
        min_clearance: f64::INFINITY,
        max_ankle_height: f64::NEG_INFINITY,
        min_angle: f64::INFINITY,
        max_angle: f64::NEG_INFINITY,
    };
    for i in 0..=n {
        let t = (i as f64 * dt).min(plan.duration());
        let r = plan.reference(t)?;
        match r.joints {
            Joints::Ssp { q, .. } => {
                for (j, name) in SSP_NAMES.iter().enumerate() {
                    widen(ranges.entry(format!("ssp.{name}")).or_insert(empty), q[j]);
                }
            }
            Joints::Dsp { q, .. } => {
                for (j, name) in DSP_NAMES.iter().enumerate() {
                    widen(ranges.entry(format!("dsp.{name}")).or_insert(empty), q[j]);
                }
            }
        }
        widen(&mut trunk, r.trunk[0]);
        widen(&mut hip_v, r.hip[1].x);
        let ph = usize::from(r.phase == Phase::Dsp);
        let zmp = plan.multibody_zmp(&r);
        let support = plan.support(&r);
        let err = zmp - r.zmp;
        let s = &mut stats[ph];
        s.samples += 1;
        s.zmp_error_max = s.zmp_error_max.max(err.abs());
        sq[ph] += err * err;
        s.min_margin = s.min_margin.min(support.margin(zmp));
        s.min_desired_margin = s.min_desired_margin.min(support.margin(r.zmp));
        if support.margin(zmp) < 0.0 {
            s.time_outside += dt;
        }
        let f = r.swing_foot;
        swing.min_angle = swing.min_angle.min(f.angle[0]).min(r.stance_foot.angle[0]);
        swing.max_angle = swing.max_angle.max(f.angle[0]).max(r.stance_foot.angle[0]);
        if f.contact == Contact::Air {
            let chain = plan.robot().ssp(r.stance);
            if let Joints::Ssp { q, .. } = r.joints {
                swing.min_clearance = swing.min_clearance.min(chain.swing_foot_clearance(&q));
            }
            swing.min_ankle_velocity_x = swing.min_ankle_velocity_x.min(f.ankle[1].x);
            swing.max_ankle_height = swing.max_ankle_height.max(f.ankle[0].y);
        }
    }
    for ph in 0..2 {
        stats[ph].zmp_error_rms = (sq[ph] / stats[ph].samples.max(1) as f64).sqrt();
    }
    let p = plan.params();
    let hip_x = |t: f64| plan.reference(t).map(|r| r.hip[0].x);
    let dsp_adv = hip_x(p.double_support)? - hip_x(0.0)?;
    let ssp_adv = hip_x(p.cycle)? - hip_x(p.double_support)?;
    let mut jump: f64 = 0.0;
    for k in 1..plan.cycles() {
        let t = k as f64 * p.cycle;
        jump = jump.max((plan.com(t + 1e-12)[1] - plan.com(t - 1e-12)[1]).abs());
    }
    Ok(PlanSummary {
        cycles: plan.cycles(),
        duration: plan.duration(),
        dt,
        com_height: plan.com_height(),
        zmp_correction_iterations: p.zmp_correction.iterations,
        joint_ranges: ranges,
        trunk_angle: trunk,
        ssp: stats[0],
        dsp: stats[1],
        hip_velocity: hip_v,
        hip_dsp_advance: dsp_adv,
        hip_ssp_advance: ssp_adv,
        hip_monotone: hip_v[0] >= 0.0,
        swing,
        com_velocity_jump: jump,
    })
}

/// `x` with `d` decimals, without a minus sign on zero.
fn r(x: f64, d: usize) -> String {
    let s = format!("{x:.d$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { format!("{:.d$}", 0.0) } else { s }
}

impl fmt::Display for PlanSummary {
    /// A plain-text report, numbers rounded (what `biped plan` prints).
    fn fmt(&self, o: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self;
        writeln!(o, "cycles {}  duration {} s  sampled every {} s", s.cycles, r(s.duration, 3), s.dt)?;
        writeln!(
            o,
            "pendulum height {} m, multibody-ZMP correction iterations {}",
            r(s.com_height, 4),
            s.zmp_correction_iterations
        )?;
        writeln!(o, "joint ranges [rad]:")?;
        for (k, v) in &s.joint_ranges {
            writeln!(o, "  {k:<12} {:>8} .. {:>8}", r(v[0], 4), r(v[1], 4))?;
        }
        writeln!(o, "trunk angle {} .. {} rad", r(s.trunk_angle[0], 4), r(s.trunk_angle[1], 4))?;
        for (name, p) in [("ssp", &s.ssp), ("dsp", &s.dsp)] {
            writeln!(
                o,
                "{name}: zmp error max {} rms {} m, margin min {} m (desired {}), outside {} s",
                r(p.zmp_error_max, 4),
                r(p.zmp_error_rms, 4),
                r(p.min_margin, 4),
                r(p.min_desired_margin, 4),
                r(p.time_outside, 3)
            )?;
        }
        writeln!(
            o,
            "hip velocity {} .. {} m/s, advance dsp {} ssp {} m, monotone {}",
            r(s.hip_velocity[0], 4),
            r(s.hip_velocity[1], 4),
            r(s.hip_dsp_advance, 4),
            r(s.hip_ssp_advance, 4),
            s.hip_monotone
        )?;
        let w = &s.swing;
        writeln!(
            o,
            "swing: min ankle vx {} m/s, min clearance {} m, max height {} m, angle {} .. {} rad",
            r(w.min_ankle_velocity_x, 4),
            r(w.min_clearance, 4),
            r(w.max_ankle_height, 4),
            r(w.min_angle, 4),
            r(w.max_angle, 4)
        )?;
        writeln!(o, "CoM velocity jump at cycle boundaries {} m/s", r(s.com_velocity_jump, 4))?;
        Ok(())
    }
}

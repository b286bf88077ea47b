//! `biped plan`: plan a walk, print its summary, optionally write the CSV.

use crate::finite;
use crate::io::{self, Dest, Input, Sink};
use crate::model_cmd::load_robot;
use anyhow::{Context, Result, bail};
use biped_core::{LimitExceeded, format_value};
use biped_gait::{GaitParams, GaitPlan, Joints, MAX_CYCLES, MAX_PLAN_SAMPLES, summarize};
use std::io::{BufWriter, Write};
use std::path::Path;

/// CSV columns, in order (documented in docs/cli.md).
pub(crate) const HEADER: &str = "t,cycle,phase,stance,origin,\
phi1,theta1,theta2,theta3,theta4,theta5,theta0,\
d_phi1,d_theta1,d_theta2,d_theta3,d_theta4,d_theta5,d_theta0,\
dd_phi1,dd_theta1,dd_theta2,dd_theta3,dd_theta4,dd_theta5,dd_theta0,\
stance_ankle_x,stance_ankle_z,stance_foot_angle,swing_ankle_x,swing_ankle_z,swing_foot_angle,\
hip_x,hip_z,trunk_angle,com_plan_x,com_x,com_z,zmp_desired,zmp_multibody,support_lo,support_hi";

/// The arguments of `biped plan`.
pub(crate) struct PlanArgs<'a> {
    pub(crate) robot: Option<&'a Path>,
    pub(crate) gait: Option<&'a Path>,
    pub(crate) steps: i64,
    pub(crate) out: Option<Dest>,
    pub(crate) dt: f64,
    pub(crate) json: bool,
}

/// `--steps`, checked: a whole number of cycles in `1..=MAX_CYCLES`.
pub(crate) fn cycles_flag(flag: &str, n: i64) -> Result<usize> {
    if n < 1 {
        bail!("{flag} {n}: must be at least 1 (a whole number of gait cycles, at most {MAX_CYCLES})");
    }
    LimitExceeded::check("gait cycles", n as f64, MAX_CYCLES as u64, "biped_gait::MAX_CYCLES", || {
        format!("give a smaller {flag}")
    })
    .with_context(|| format!("{flag} {n}"))?;
    Ok(n as usize)
}

pub(crate) fn plan(args: &PlanArgs<'_>, stdout: &mut dyn Write) -> Result<()> {
    let dt = args.dt;
    if !(dt.is_finite() && dt > 0.0) {
        bail!("--dt {}: must be a positive number of seconds", format_value(dt));
    }
    let steps = cycles_flag("--steps", args.steps)?;
    let robot_in = Input::new(args.robot, &io::ROBOT);
    let gait_in = Input::new(args.gait, &io::GAIT);
    let robot = load_robot(&robot_in)?;
    let params: GaitParams = gait_in.load()?;
    // every phase sampled at least four times, or the summary has no numbers
    let shortest = params.double_support.min(params.cycle - params.double_support);
    if dt > shortest / 4.0 {
        bail!(
            "--dt {}: must be at most {} s, a quarter of the shortest phase ({shortest} s), \
             so that every phase is sampled",
            format_value(dt),
            shortest / 4.0
        );
    }
    let duration = steps as f64 * params.cycle;
    LimitExceeded::check(
        "plan samples (duration / --dt)",
        (duration / dt).round() + 1.0,
        MAX_PLAN_SAMPLES as u64,
        "biped_gait::MAX_PLAN_SAMPLES",
        || "give a larger --dt or fewer --steps".into(),
    )
    .with_context(|| format!("--dt {} over {steps} cycles of {} s", format_value(dt), params.cycle))?;
    let plan = GaitPlan::new(&robot, &params, steps).with_context(|| gait_in.label())?;
    let summary = summarize(&plan, dt)?;
    finite::check("summary", &summary)?;
    let title = format!("# Plan: {} on {}, {steps} cycles", gait_in.label(), robot_in.label());
    if let Some(dest) = &args.out {
        let sink = Sink::open(dest, &mut *stdout)?;
        write_csv(&plan, sink, dt).with_context(|| format!("{}: cannot write", dest.label()))?;
    }
    // with `--out -` the CSV is stdout and the report goes to stderr
    let mut stderr = std::io::stderr().lock();
    let report: &mut dyn Write = if args.out == Some(Dest::Stdout) { &mut stderr } else { stdout };
    if args.json {
        writeln!(report, "{}", serde_json::to_string_pretty(&summary)?)?;
    } else {
        writeln!(report, "{title}")?;
        write!(report, "{summary}")?;
        if let Some(Dest::File(path)) = &args.out {
            writeln!(report, "wrote {}", path.display())?;
        }
    }
    Ok(())
}

/// Writes the CSV to `sink` (a temporary renamed on success, or stdout).
fn write_csv(plan: &GaitPlan, sink: Sink<'_>, dt: f64) -> Result<()> {
    let mut w = BufWriter::new(sink);
    writeln!(w, "{HEADER}")?;
    let n = (plan.duration() / dt).round() as usize;
    for i in 0..=n {
        let r = plan.reference((i as f64 * dt).min(plan.duration()))?;
        let [q, qd, qdd] = r.as_dsp_coordinates();
        let (com, support) = match r.joints {
            Joints::Ssp { q, .. } => (plan.robot().ssp(r.stance).com(&q, r.origin), plan.support(&r)),
            Joints::Dsp { q, .. } => (plan.robot().dsp(r.stance).com(&q, r.origin), plan.support(&r)),
        };
        let mut row = format!("{},{},{},{},{}", r.t, r.cycle, r.phase, r.stance, r.origin);
        for v in [&q, &qd, &qdd] {
            for x in v.iter() {
                row.push_str(&format!(",{x}"));
            }
        }
        let (st, sw) = (&r.stance_foot, &r.swing_foot);
        for x in [
            st.ankle[0].x,
            st.ankle[0].y,
            st.angle[0],
            sw.ankle[0].x,
            sw.ankle[0].y,
            sw.angle[0],
            r.hip[0].x,
            r.hip[0].y,
            r.trunk[0],
            r.com[0],
            com.x,
            com.y,
            r.zmp,
            plan.multibody_zmp(&r),
            support.lo,
            support.hi,
        ] {
            row.push_str(&format!(",{x}"));
        }
        if row.contains("NaN") || row.contains("inf") {
            bail!("the plan sample at t = {} s is not finite: {row}", r.t);
        }
        writeln!(w, "{row}")?;
    }
    w.into_inner().map_err(|e| e.into_error())?.finish()
}

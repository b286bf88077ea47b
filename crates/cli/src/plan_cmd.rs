//! `biped plan`: plan a walk, print its summary, optionally write the CSV.

use crate::model_cmd::load_robot;
use anyhow::{Context, Result, bail};
use biped_gait::{GaitParams, GaitPlan, Joints, summarize};
use std::io::{BufWriter, Write};
use std::path::Path;

/// CSV columns, in order (documented in docs/cli.md).
pub(crate) const HEADER: &str = "t,cycle,phase,stance,origin,\
phi1,theta1,theta2,theta3,theta4,theta5,theta0,\
d_phi1,d_theta1,d_theta2,d_theta3,d_theta4,d_theta5,d_theta0,\
dd_phi1,dd_theta1,dd_theta2,dd_theta3,dd_theta4,dd_theta5,dd_theta0,\
stance_ankle_x,stance_ankle_z,stance_foot_angle,swing_ankle_x,swing_ankle_z,swing_foot_angle,\
hip_x,hip_z,trunk_angle,com_plan_x,com_x,com_z,zmp_desired,zmp_multibody,support_lo,support_hi";

pub(crate) fn plan(
    robot_path: &Path,
    gait_path: &Path,
    steps: usize,
    out: Option<&Path>,
    dt: f64,
    json: bool,
) -> Result<()> {
    if !(dt.is_finite() && dt > 0.0) {
        bail!("--dt {dt}: must be a positive number of seconds");
    }
    if steps == 0 {
        bail!("--steps 0: plan at least one cycle");
    }
    let robot = load_robot(robot_path)?;
    let params: GaitParams = biped_config::load(gait_path)?;
    let plan = GaitPlan::new(&robot, &params, steps).with_context(|| format!("{}", gait_path.display()))?;
    if let Some(path) = out {
        write_csv(&plan, path, dt).with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let summary = summarize(&plan, dt)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("# Plan: {} on {}, {steps} cycles", gait_path.display(), robot_path.display());
        print!("{summary}");
        if let Some(path) = out {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

fn write_csv(plan: &GaitPlan, path: &Path, dt: f64) -> Result<()> {
    let mut w = BufWriter::new(std::fs::File::create(path)?);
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
        writeln!(w, "{row}")?;
    }
    w.flush()?;
    Ok(())
}

//! Snapshots of what the shipped gait fixtures give: the break-point table
//! (formula against plan) and the plan summary (joint ranges, trunk, ZMP
//! error and margins per phase, hip monotonicity, swing-foot extremes),
//! rounded so they are stable across machines but move when the planner does.
mod common;

use biped_gait::{PlanSummary, break_points, summarize};
use std::fmt::Write;

fn r(x: f64, d: usize) -> String {
    let s = format!("{x:.d$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { format!("{:.d$}", 0.0) } else { s }
}

fn summary_text(s: &PlanSummary) -> String {
    let mut o = String::new();
    writeln!(o, "cycles {}  duration {} s  sampled every {} s", s.cycles, r(s.duration, 3), s.dt).unwrap();
    writeln!(o, "pendulum height {} m", r(s.com_height, 4)).unwrap();
    writeln!(o, "joint ranges [rad]:").unwrap();
    for (k, v) in &s.joint_ranges {
        writeln!(o, "  {k:<12} {:>8} .. {:>8}", r(v[0], 4), r(v[1], 4)).unwrap();
    }
    writeln!(o, "trunk angle {} .. {} rad", r(s.trunk_angle[0], 4), r(s.trunk_angle[1], 4)).unwrap();
    for (name, p) in [("ssp", &s.ssp), ("dsp", &s.dsp)] {
        writeln!(
            o,
            "{name}: zmp error max {} rms {} m, margin min {} m (desired {}), outside {} s",
            r(p.zmp_error_max, 4),
            r(p.zmp_error_rms, 4),
            r(p.min_margin, 4),
            r(p.min_desired_margin, 4),
            r(p.time_outside, 3)
        )
        .unwrap();
    }
    writeln!(
        o,
        "hip velocity {} .. {} m/s, advance dsp {} ssp {} m, monotone {}",
        r(s.hip_velocity[0], 4),
        r(s.hip_velocity[1], 4),
        r(s.hip_dsp_advance, 4),
        r(s.hip_ssp_advance, 4),
        s.hip_monotone
    )
    .unwrap();
    let w = &s.swing;
    writeln!(
        o,
        "swing: min ankle vx {} m/s, min clearance {} m, max height {} m, angle {} .. {} rad",
        r(w.min_ankle_velocity_x, 4),
        r(w.min_clearance, 4),
        r(w.max_ankle_height, 4),
        r(w.min_angle, 4),
        r(w.max_angle, 4)
    )
    .unwrap();
    writeln!(o, "CoM velocity jump at cycle boundaries {} m/s", r(s.com_velocity_jump, 4)).unwrap();
    o
}

#[test]
fn break_point_tables() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let mut o = String::from("quantity    eq      t [s]     formula     planned\n");
        for b in break_points(&plan, 1) {
            writeln!(
                o,
                "{:<11} {:<6} {:>6} {:>11} {:>11}",
                b.quantity,
                b.equation,
                r(b.t, 2),
                r(b.formula, 6),
                r(b.planned, 6)
            )
            .unwrap();
        }
        insta::assert_snapshot!(format!("break_points_{name}"), o);
    }
}

#[test]
fn plan_summaries() {
    for (name, p) in common::fixtures() {
        let plan = common::plan(&p, 3);
        let s = summarize(&plan, 0.005).unwrap();
        insta::assert_snapshot!(format!("summary_{name}"), summary_text(&s));
    }
}

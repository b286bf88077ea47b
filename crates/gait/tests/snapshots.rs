//! Snapshots of what the shipped gait fixtures give: the break-point table
//! (formula against plan) and the plan summary (joint ranges, trunk, ZMP
//! error and margins per phase, hip monotonicity, swing-foot extremes),
//! rounded so they are stable across machines but move when the planner does.
mod common;

use biped_gait::{break_points, summarize};
use std::fmt::Write;

fn r(x: f64, d: usize) -> String {
    let s = format!("{x:.d$}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { format!("{:.d$}", 0.0) } else { s }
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
        insta::assert_snapshot!(format!("summary_{name}"), s.to_string());
    }
}

//! The metrics of one run as a text table.

use crate::RunReport;
use std::fmt::Write;

/// When a re-plan was made, its times written by `num`: the run's time, and
/// the plan's where its clock (`events.retime`) is elsewhere, `1.234 s (the
/// plan's clock at 1.300 s)`; unlike an event's `(plan …)`, which is the
/// plan's instant for it in the run's time.
pub(crate) fn replan_when(r: &biped_sim::ReplanRecord, num: impl Fn(f64) -> String) -> String {
    if r.t == r.run_t {
        format!("{} s", num(r.run_t))
    } else {
        format!("{} s (the plan's clock at {} s)", num(r.run_t), num(r.t))
    }
}

/// [`replan_when`] with three decimals, as the rest of this table.
fn replan_time(r: &biped_sim::ReplanRecord) -> String {
    replan_when(r, |v| format!("{v:.3}"))
}

fn row(out: &mut String, label: &str, values: impl IntoIterator<Item = f64>, scale: f64, prec: usize) {
    let _ = write!(out, "  {label:<22}");
    for v in values {
        let _ = write!(out, " {:>9.prec$}", v * scale);
    }
    out.push('\n');
}

fn head(out: &mut String, label: &str, names: &[&str]) {
    let _ = write!(out, "{label:<24}");
    for n in names {
        let _ = write!(out, " {n:>9}");
    }
    out.push('\n');
}

/// A plain-text table of a run's outcome and metrics (units in the rows).
#[must_use]
pub fn metrics_table(r: &RunReport) -> String {
    let m = &r.metrics;
    let mut o = String::new();
    let _ = writeln!(o, "scenario {}: {}", r.scenario, r.outcome);
    let _ = writeln!(o, "simulated {:.3} s ({} control samples)\n", m.duration, m.samples);
    const SSP: [&str; 6] = ["θ1", "θ2", "θ3", "θ4", "θ5", "θ0"];
    const DSP: [&str; 5] = ["φ1", "θ1", "θ2", "θ3", "θ0"];
    const MOTORS: [&str; 6] = ["τ1", "τ2", "τ3", "τ4", "τ5", "τ0"];
    let t = &m.tracking;
    head(&mut o, "tracking error [mrad]", &SSP);
    row(&mut o, "SSP RMS", t.ssp.iter().map(|s| s.rms()), 1e3, 3);
    row(&mut o, "SSP max", t.ssp.iter().map(|s| s.max), 1e3, 3);
    head(&mut o, "", &DSP);
    row(&mut o, "DSP RMS", t.dsp.iter().map(|s| s.rms()), 1e3, 3);
    row(&mut o, "DSP max", t.dsp.iter().map(|s| s.max), 1e3, 3);
    let _ = writeln!(o, "  {:<22} {:>9.3} (max {:.3})\n", "all RMS", t.rms() * 1e3, t.max() * 1e3);
    let c = &m.chattering;
    head(&mut o, "chattering (command)", &MOTORS);
    row(&mut o, "SSP HF RMS [N m]", c.ssp.torque.iter().map(|c| c.hf_rms), 1.0, 4);
    row(&mut o, "SSP TV ratio", c.ssp.torque.iter().map(|c| c.tv_ratio), 1.0, 2);
    row(&mut o, "DSP HF RMS [N m]", c.dsp.torque.iter().map(|c| c.hf_rms), 1.0, 4);
    row(&mut o, "DSP TV ratio", c.dsp.torque.iter().map(|c| c.tv_ratio), 1.0, 2);
    head(&mut o, "sign(s) switches [1/s]", &["s1", "s2", "s3", "s4", "s5", "s6"]);
    row(&mut o, "SSP", c.ssp.switching_rate.iter().copied(), 1.0, 1);
    row(&mut o, "DSP", c.dsp.switching_rate.iter().copied(), 1.0, 1);
    let _ = writeln!(
        o,
        "  {:<22} HF RMS {:.4} N m, max TV ratio {:.2}, max switching {:.1}/s\n",
        "overall",
        c.hf_rms(),
        c.max_tv_ratio(),
        c.max_switching_rate()
    );
    let e = &m.effort;
    head(&mut o, "effort", &MOTORS);
    row(&mut o, "peak |τ| [N m]", e.peak, 1.0, 3);
    row(&mut o, "∫|τ q̇| dt [J]", e.work, 1.0, 3);
    let _ = writeln!(o, "  {:<22} {:.3} J\n", "total work", e.total_work());
    let z = &m.zmp;
    let _ = writeln!(
        o,
        "ZMP (CoP of the real robot)  max deviation from plan {:.2} mm, RMS {:.2} mm, min margin {:.2} mm, time outside {:.3} s",
        z.max_deviation * 1e3,
        z.rms_deviation * 1e3,
        z.min_margin * 1e3,
        z.time_outside
    );
    let k = &m.contact;
    let _ = writeln!(
        o,
        "contact  min normal force {:.2} N, max friction ratio {:.4}, lift-off time {:.3} s, deepest foot point \
         {:.2e} m below the floor, held toe sliding {:.3} s (at most {:.2e} m)",
        k.min_normal, k.max_friction, k.time_lift_off, k.max_penetration, k.time_toe_slide, k.max_toe_slide
    );
    let _ = write!(o, "events  ");
    for (i, e) in k.events.iter().enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = match e.planned_t {
            Some(p) => write!(o, "{sep}{} {:.4} s (plan {p:.3})", e.kind.name(), e.t),
            None => write!(o, "{sep}{} {:.4} s", e.kind.name(), e.t),
        };
    }
    let _ = writeln!(
        o,
        "{}; max timing offset {:.4} s",
        if k.events.is_empty() { "none" } else { "" },
        k.max_timing_offset
    );
    let _ = writeln!(
        o,
        "impacts  {} heel strikes (energy lost {:.4} J, max impulse {:.4} N s); {} toe-offs (max foot angle error {:.2e} rad, ankle height {:.2e} m, energy lost {:.4} J)",
        k.heel_strikes,
        k.heel_strike_energy_lost,
        k.max_heel_impulse,
        k.toe_offs,
        k.max_toe_off_foot_angle,
        k.max_toe_off_ankle_height,
        k.toe_off_energy_lost
    );
    if !m.replans.is_empty() {
        let list: Vec<String> = m
            .replans
            .iter()
            .map(|r| {
                let why = match r.trigger {
                    biped_sim::ReplanTrigger::Force => "out of reach",
                    biped_sim::ReplanTrigger::Capture => "out of reach or not capturable in place",
                    biped_sim::ReplanTrigger::Step => "no step change keeps the margin",
                    biped_sim::ReplanTrigger::Landing => "out of reach",
                };
                let from = match r.trigger {
                    biped_sim::ReplanTrigger::Force => String::new(),
                    biped_sim::ReplanTrigger::Capture => {
                        format!(" from a capture-point error of {:.1} mm", r.capture * 1e3)
                    }
                    biped_sim::ReplanTrigger::Step => {
                        format!(" with a step change from a capture-point error of {:.1} mm", r.capture * 1e3)
                    }
                    biped_sim::ReplanTrigger::Landing => format!(
                        " re-anchoring a landing {:+.1} mm from the plan's",
                        r.landed.unwrap_or(f64::NAN) * 1e3
                    ),
                };
                if r.accepted {
                    // for a step, how many of the grid's steps capture, and the best
                    // full-model margin of them (negative: none the whole body
                    // could follow)
                    let grid = r.search.filter(|s| s.accepted > 0).map_or(String::new(), |s| {
                        let best = s.best_zmp.map_or("none with a full-model CoP".into(), |z| {
                            format!("the best full-model margin of them {:+.1} mm", z * 1e3)
                        });
                        format!("; {} steps of the grid capture, {best}", s.accepted)
                    });
                    // how far inside the support the plan keeps its CoP (negative:
                    // outside), and the least vertical force its motion needs
                    // (a full-model margin of metres is a moment over a small one)
                    let inside = r.margins.map_or(String::new(), |m| {
                        let full = m.zmp.map_or("no full-model CoP: the ground would pull".into(), |z| {
                            format!("{:+.1} mm full-model", z * 1e3)
                        });
                        format!(
                            " (CoP margin {:+.1} mm planned, {full}; vertical force down to {:.2} of the \
                             weight{grid})",
                            m.cop * 1e3,
                            m.normal
                        )
                    });
                    return format!("{} for {:.2} N{from}{inside}", replan_time(r), r.force);
                }
                // a refused step search: how close its best candidate came
                let found = r.search.map_or(String::new(), |s| {
                    let best = s.best.map_or(String::new(), |b| {
                        format!(
                            "; the best {:.1} mm inside, {:+.3} m further at {:.3} s",
                            b.margin * 1e3,
                            b.shift,
                            b.landing
                        )
                    });
                    format!("{best}; {} of {} out of reach", s.out_of_reach, s.tried)
                });
                format!("{} for {:.2} N{from} (refused: {why}{found})", replan_time(r), r.force)
            })
            .collect();
        // a long list (capture-point feedback re-plans often) is cut; the JSON has every one
        const SHOWN: usize = 8;
        if list.len() > SHOWN {
            let refused = m.replans[SHOWN..].iter().filter(|r| !r.accepted).count();
            let _ = writeln!(
                o,
                "re-plans  {}, and {} more ({refused} of them refused) to {}",
                list[..SHOWN].join(", "),
                list.len() - SHOWN,
                replan_time(&m.replans[m.replans.len() - 1])
            );
        } else {
            let _ = writeln!(o, "re-plans  {}", list.join(", "));
        }
    }
    let steps: Vec<String> = m
        .replans
        .iter()
        .filter_map(|r| {
            r.step.map(|s| {
                let lift = s.lift.map_or(String::new(), |l| format!("lift-off hurried to {l:.3} s, "));
                format!(
                    "at {}: {lift}heel strike moved from {:.3} s to {:.3} s (times on the plan's clock), {:+.1} mm \
                     along x, margin {:.1} mm",
                    replan_time(r),
                    s.planned,
                    s.landing,
                    s.shift * 1e3,
                    s.margin * 1e3
                )
            })
        })
        .collect();
    if !steps.is_empty() {
        let _ = writeln!(o, "step changes  {}", steps.join("; "));
    }
    let landings: Vec<String> = m
        .replans
        .iter()
        .filter(|r| r.trigger == biped_sim::ReplanTrigger::Landing)
        .map(|r| {
            let refused = if r.accepted { "" } else { " (refused: out of reach)" };
            format!(
                "at {}: {:+.1} mm from the plan's heel{refused}",
                replan_time(r),
                r.landed.unwrap_or(f64::NAN) * 1e3
            )
        })
        .collect();
    if !landings.is_empty() {
        let _ = writeln!(o, "landings re-anchored  {}", landings.join("; "));
    }
    if let Some(g) = &m.guard {
        let _ = writeln!(
            o,
            "support guard  active {:.3} s, largest torque change {:.3} N m",
            g.time_active, g.max_change
        );
    }
    if let Some(a) = r.model_scale {
        let _ = writeln!(o, "adapted model scale  â = {a:.4} at the end");
    }
    if let Some(a) = m.layer_scale {
        let _ = writeln!(
            o,
            "layer's scale estimate  â = {a:.4} at the end (the re-plans' forces are on the model's mass: the \
             robot's force over â)"
        );
    }
    if let Some(e) = &m.end_capture {
        let _ = writeln!(
            o,
            "stop at the end (events.end_capture: the pendulum on the feet, the forces then held)  capture \
             point {:.4} m, viable [{:.4}, {:.4}] m, margin {:+.1} mm",
            e.capture_point,
            e.viable[0],
            e.viable[1],
            e.margin() * 1e3
        );
    }
    let _ = writeln!(o, "integration  max heel drift {:.2e} m", t.max_heel_drift);
    o
}

//! The figure set of the reproduction: the paper's Figs. 9–13 and the
//! comparisons, written as SVG files.

use crate::StudyError;
use crate::figures::{
    RunTrace, condition_color, controller_color, eta_surface, push_figure, stick_figures, swing_foot_figure,
    torque_figure, tracking_figure, walking_animation,
};
use crate::reproduce::{Cell, contact_model, write_file};
use biped_sim::Outcome;
use std::path::{Path, PathBuf};

/// What names the runs of a figure apart.
#[derive(Clone, Copy)]
enum Label {
    /// The controller (every run of one condition), in its colour.
    Controller,
    /// The condition (every run of one controller), the nominal one in the
    /// controller's colour.
    Condition,
    /// Both.
    Both,
}

fn trace(c: &Cell, by: Label) -> RunTrace {
    let (label, color) = match by {
        Label::Controller => (c.controller.clone(), controller_color(&c.controller)),
        Label::Condition => {
            (c.condition.clone(), condition_color(&c.condition).or_else(|| controller_color(&c.controller)))
        }
        Label::Both => (format!("{} ({})", c.controller, c.condition), controller_color(&c.controller)),
    };
    let mut run = RunTrace::new(label, c.samples.clone()).with_disturbances(c.scenario.disturbances.clone());
    if let Some(color) = color {
        run = run.with_color(color);
    }
    if let Outcome::Fell { t, reason } = &c.report.outcome {
        run = run.with_fall(*t, reason.to_string());
    }
    run
}

/// Writes the figures under `dir`; returns `(file name relative to the
/// report, caption)` for each.
pub(crate) fn write_study_figures(
    cells: &[Cell],
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<(String, String)>, StudyError> {
    let find = |ctrl: &str, cond: &str| cells.iter().find(|c| c.controller == ctrl && c.condition == cond);
    let mut out = Vec::new();
    let mut put = |name: &str, svg: String, caption: String| -> Result<(), StudyError> {
        write_file(&dir.join(name), &svg, written)?;
        out.push((format!("figures/{name}"), caption));
        Ok(())
    };
    let Some(fuzzy) = find("fuzzy SMC", "nominal") else { return Ok(out) };
    let prepared = fuzzy.scenario.prepare(&fuzzy.path)?;
    put(
        "fig09-swing-foot.svg",
        swing_foot_figure(prepared.plan()).to_svg(),
        "Fig. 9: planned swing ankle x, z, foot angle and vertical speed over a cycle".into(),
    )?;
    let ft = trace(fuzzy, Label::Both);
    put(
        "fig10-stick-figures.svg",
        stick_figures(prepared.real(), &ft, 0.25),
        "Fig. 10: stick figures of the simulated fuzzy-SMC walk every 0.25 s".into(),
    )?;
    put(
        "fig10-walking.svg",
        walking_animation(prepared.real(), &ft, 25.0),
        "animated walk (fuzzy SMC, nominal) with the CoP and the support polygon (open in a browser)".into(),
    )?;
    let nominal: Vec<RunTrace> =
        cells.iter().filter(|c| c.condition == "nominal").map(|c| trace(c, Label::Controller)).collect();
    // the sgn SMC with the relative bound collapses within milliseconds: its
    // row in the report says so; the figures show the laws that walk
    let fig11: Vec<&RunTrace> = nominal.iter().filter(|r| !r.label.contains("relative bound")).collect();
    let relative = find("SMC sgn, relative bound", "nominal")
        .map(|c| format!("; the sgn SMC with the relative bound: {}", c.report.outcome))
        .unwrap_or_default();
    put(
        "fig11-12-tracking.svg",
        tracking_figure("Joint tracking errors and ZMP, nominal model (Figs. 11, 12)", &fig11).to_svg(),
        format!(
            "Figs. 11/12: tracking errors per phase and ZMP of each controller on the nominal model ({}){relative}",
            contact_model(cells)
        ),
    )?;
    put(
        "torques-nominal.svg",
        torque_figure("Commanded motor torques, nominal model", &fig11).to_svg(),
        "commanded torques of the controllers side by side (chattering shows in the zoom)".into(),
    )?;
    let model: Vec<RunTrace> = cells
        .iter()
        .filter(|c| c.controller == "fuzzy SMC" && c.condition != "20 N push")
        .map(|c| trace(c, Label::Condition))
        .collect();
    let model_refs: Vec<&RunTrace> = model.iter().collect();
    put(
        "fuzzy-model-error.svg",
        tracking_figure("Fuzzy SMC under model error", &model_refs).to_svg(),
        "fuzzy SMC tracking and ZMP: nominal, model 100 % heavier, real robot 100 % heavier".into(),
    )?;
    if let Some(p) = find("fuzzy SMC", "20 N push") {
        put(
            "fig13-push.svg",
            push_figure(&trace(p, Label::Both)).to_svg(),
            "Fig. 13: 20 N push at the hip — force, errors, ZMP, reactions and friction ratio (fuzzy SMC)"
                .into(),
        )?;
        let pushes: Vec<RunTrace> = cells
            .iter()
            .filter(|c| c.condition == "20 N push")
            .map(|c| trace(c, Label::Controller))
            .collect();
        let refs: Vec<&RunTrace> = pushes.iter().collect();
        put(
            "push-tracking.svg",
            tracking_figure("Tracking and ZMP under the 20 N push, all controllers", &refs).to_svg(),
            "every controller under the 20 N push".into(),
        )?;
    }
    if let Some(f) = eta_surface(&fuzzy.scenario.controller) {
        put(
            "fuzzy-eta.svg",
            f.to_svg(),
            "the fuzzy regulator's η̂(s/φ) (Table 1, product–max–centroid)".into(),
        )?;
    }
    Ok(out)
}

//! The figure set of the reproduction: the paper's Figs. 9–13 and the
//! comparisons, written as SVG files.

use crate::StudyError;
use crate::claims::{Condition, ControllerKind};
use crate::figures::{
    RunTrace, condition_color, controller_color, eta_surface, gain_figure, phase_portrait_figure,
    push_figure, stick_figures, swing_foot_figure, torque_figure, torque_spectra_figure, tracking_figure,
    walking_animation,
};
use crate::reproduce::{Cell, contact_model, write_file};
use biped_sim::Outcome;
use biped_sim::Signal;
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

fn kind(c: &Cell) -> ControllerKind {
    ControllerKind::of(&c.scenario.controller)
}

fn trace(c: &Cell, by: Label) -> RunTrace {
    let color = controller_color(kind(c));
    let (label, color) = match by {
        Label::Controller => (c.controller.clone(), color),
        Label::Condition => (c.condition.clone(), condition_color(Condition::of(c)).or(color)),
        Label::Both => (format!("{} ({})", c.controller, c.condition), color),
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

/// The time between the stick figures of Fig. 10 \[s\].
const STICK_EVERY: f64 = 0.25;

/// A condition in words, its numbers from the scenario.
fn condition_words(c: Condition) -> String {
    use crate::reproduce::sig;
    match c {
        Condition::Nominal => "nominal".into(),
        Condition::ModelHeavy(x) => format!("model {} % heavier", sig(100.0 * x)),
        Condition::RealHeavy(x) => format!("real robot {} % heavier", sig(100.0 * x)),
        Condition::Push { force, start } => format!("{} N push at the hip from {} s", sig(force), sig(start)),
        Condition::Other => "other".into(),
    }
}

/// Writes the figures under `dir`; returns `(file name relative to the
/// report, caption)` for each.
pub(crate) fn write_study_figures(
    cells: &[Cell],
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<(String, String)>, StudyError> {
    let find = |k: ControllerKind, cond: fn(Condition) -> bool| {
        cells.iter().find(|c| kind(c) == k && cond(Condition::of(c)))
    };
    let nominal = |c: Condition| c == Condition::Nominal;
    let is_push = |c: Condition| matches!(c, Condition::Push { .. });
    let mut out = Vec::new();
    let mut put = |name: &str, svg: String, caption: String| -> Result<(), StudyError> {
        write_file(&dir.join(name), &svg, written)?;
        out.push((format!("figures/{name}"), caption));
        Ok(())
    };
    let Some(fuzzy) = find(ControllerKind::Fuzzy, nominal) else { return Ok(out) };
    let prepared = fuzzy.scenario.prepare(&fuzzy.path)?;
    put(
        "fig09-swing-foot.svg",
        swing_foot_figure(prepared.plan()).to_svg(),
        "Fig. 9: planned swing ankle x, z, foot angle and vertical speed over a cycle".into(),
    )?;
    let ft = trace(fuzzy, Label::Both);
    put(
        "fig10-stick-figures.svg",
        stick_figures(prepared.real(), &ft, STICK_EVERY),
        format!(
            "Fig. 10: stick figures of the simulated walk of the {} (nominal) every {} s",
            fuzzy.controller,
            crate::reproduce::sig(STICK_EVERY)
        ),
    )?;
    put(
        "fig10-walking.svg",
        walking_animation(prepared.real(), &ft, 25.0),
        format!(
            "animated walk ({}, nominal) with the CoP and the support polygon (open in a browser)",
            fuzzy.controller
        ),
    )?;
    // the sgn SMC with the relative bound collapses within milliseconds: its
    // row in the report says so; the figures show the laws that walk
    let fig11_cells: Vec<&Cell> = cells
        .iter()
        .filter(|c| nominal(Condition::of(c)) && kind(c) != ControllerKind::SignRelative)
        .collect();
    let nominal_runs: Vec<RunTrace> = fig11_cells.iter().map(|c| trace(c, Label::Controller)).collect();
    let fig11: Vec<&RunTrace> = nominal_runs.iter().collect();
    let relative = find(ControllerKind::SignRelative, nominal)
        .map(|c| format!("; {}: {}", c.controller, c.report.outcome))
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
    let spectra: Vec<(&RunTrace, &biped_sim::SimSettings)> =
        fig11.iter().zip(&fig11_cells).map(|(r, c)| (*r, &c.scenario.settings)).collect();
    put(
        "torque-spectra.svg",
        torque_spectra_figure("Welch spectra of the commanded motor torques, nominal model", &spectra)
            .to_svg(),
        "Welch power spectra of each motor's commanded torque, every controller on the nominal model (the \
         shaded band is what the spectral chattering column integrates)"
            .into(),
    )?;
    let sliding = |k: ControllerKind| {
        matches!(
            k,
            ControllerKind::Sign
                | ControllerKind::BoundaryLayer
                | ControllerKind::Fuzzy
                | ControllerKind::FuzzyVanishing
        )
    };
    let smc: Vec<&RunTrace> =
        fig11.iter().zip(&fig11_cells).filter(|(_, c)| sliding(kind(c))).map(|(r, _)| *r).collect();
    if !smc.is_empty() {
        put(
            "phase-portraits.svg",
            phase_portrait_figure("Phase portraits (s, ds/dt) of the sliding variables, nominal model", &smc)
                .to_svg(),
            "phase portraits of the sliding variables per phase: each sliding-mode controller's longest double \
             support and a stretch of its longest single support"
                .into(),
        )?;
        put(
            "switching-gains.svg",
            gain_figure(
                "Switching gain K(t) of the sliding-mode controllers, nominal model",
                &smc,
                Signal::Gain,
            )
            .to_svg(),
            "the switching gain K = F + η each sliding-mode controller applied, per coordinate and phase"
                .into(),
        )?;
    }
    let fuzzy_runs: Vec<&RunTrace> = fig11
        .iter()
        .zip(&fig11_cells)
        .filter(|(_, c)| matches!(kind(c), ControllerKind::Fuzzy | ControllerKind::FuzzyVanishing))
        .map(|(r, _)| *r)
        .collect();
    if !fuzzy_runs.is_empty() {
        put(
            "fuzzy-eta-trace.svg",
            gain_figure("Fuzzy-regulated η(t) = η_max η̂(s/φ), nominal model", &fuzzy_runs, Signal::Eta).to_svg(),
            "the η the fuzzy regulator gave each coordinate over the walk (its floor η_max η̂(0) shows where s \
             sits on the surface)"
                .into(),
        )?;
    }
    let model_cells: Vec<&Cell> = crate::reproduce::sorted_cells(cells)
        .into_iter()
        .filter(|c| {
            kind(c) == ControllerKind::Fuzzy
                && matches!(
                    Condition::of(c),
                    Condition::Nominal | Condition::ModelHeavy(_) | Condition::RealHeavy(_)
                )
        })
        .collect();
    let model: Vec<RunTrace> = model_cells.iter().map(|c| trace(c, Label::Condition)).collect();
    let model_refs: Vec<&RunTrace> = model.iter().collect();
    let conditions: Vec<String> = model_cells.iter().map(|c| condition_words(Condition::of(c))).collect();
    put(
        "fuzzy-model-error.svg",
        tracking_figure(&format!("{} under model error", fuzzy.controller), &model_refs).to_svg(),
        format!("{} tracking and ZMP: {}", fuzzy.controller, conditions.join(", ")),
    )?;
    if let Some(p) = find(ControllerKind::Fuzzy, is_push) {
        let push = condition_words(Condition::of(p));
        put(
            "fig13-push.svg",
            push_figure(&trace(p, Label::Both)).to_svg(),
            format!("Fig. 13: {push} — force, errors, ZMP, reactions and friction ratio ({})", p.controller),
        )?;
        let pushes: Vec<RunTrace> = cells
            .iter()
            .filter(|c| Condition::of(c) == Condition::of(p))
            .map(|c| trace(c, Label::Controller))
            .collect();
        let refs: Vec<&RunTrace> = pushes.iter().collect();
        put(
            "push-tracking.svg",
            tracking_figure(&format!("Tracking and ZMP under the {push}, all controllers"), &refs).to_svg(),
            format!("every controller under the {push}"),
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

/// The figures of the scenarios beyond the paper: each layered run beside
/// the study run of the same controller, pushes and model error without the
/// layer (if there is one), tracking and ZMP (`beyond-<name>.svg`).
pub(crate) fn write_beyond_figures(
    runs: &[Cell],
    cells: &[Cell],
    dir: &Path,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<(String, String)>, StudyError> {
    let mut out = Vec::new();
    for r in runs {
        let s = &r.scenario;
        let mut with = trace(r, Label::Controller);
        with.label = "with the layer".into();
        with.color = with.color.or(Some(biped_plot::PALETTE[1]));
        let plain = cells.iter().find(|c| {
            !crate::maps::layered(&c.scenario)
                && c.scenario.controller == s.controller
                && c.scenario.disturbances == s.disturbances
                && c.scenario.uncertainty == s.uncertainty
        });
        let mut traces = vec![with];
        let caption = match plain {
            Some(c) => {
                let mut t = trace(c, Label::Both).with_color(biped_plot::PALETTE[6]);
                t.label = "without".into();
                traces.push(t);
                format!(
                    "{}: with {} and without (`{}`)",
                    s.description,
                    crate::maps::layer_text(s),
                    c.scenario.name
                )
            }
            None => format!("{}: {}", s.description, crate::maps::layer_text(s)),
        };
        let refs: Vec<&RunTrace> = traces.iter().collect();
        let name = format!("beyond-{}.svg", s.name);
        write_file(&dir.join(&name), &tracking_figure(&s.description, &refs).to_svg(), written)?;
        out.push((format!("figures/{name}"), caption));
        if s.settings.replan.is_some() && !s.disturbances.is_empty() {
            let name = format!("beyond-{}-push.svg", s.name);
            // the legends keep the short label; the title has the description
            let figure = crate::figures::push_figure_titled(&traces[0], &s.description);
            write_file(&dir.join(&name), &figure.to_svg(), written)?;
            out.push((
                format!("figures/{name}"),
                format!(
                    "{}: the push, the layer's estimate and planned force, errors, ZMP, reactions",
                    s.description
                ),
            ));
        }
    }
    Ok(out)
}

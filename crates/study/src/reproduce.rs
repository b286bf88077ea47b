//! The paper's study: every tagged scenario run, the controllers ×
//! conditions comparison table, and the paper's claims checked one by one.

use crate::{RunReport, Scenario, StudyError, Summary};
use biped_sim::{Outcome, Sample};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One run of the comparison.
#[derive(Debug, Clone)]
pub struct Cell {
    /// Scenario file.
    pub path: PathBuf,
    /// The scenario (resolved).
    pub scenario: Scenario,
    /// Controller label.
    pub controller: String,
    /// Condition label.
    pub condition: String,
    /// Outcome and metrics.
    pub report: RunReport,
    /// Every control sample, if kept.
    pub samples: Vec<Sample>,
}

impl Cell {
    /// The headline numbers.
    #[must_use]
    pub fn summary(&self) -> Summary {
        Summary::of(&self.report)
    }
}

/// The tagged scenarios of a folder (`*.ron` with `study` tags), sorted by
/// file name.
pub fn study_scenarios(dir: &Path) -> Result<Vec<(PathBuf, Scenario)>, StudyError> {
    let io = |source| StudyError::Read { path: dir.to_owned(), source };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let s = Scenario::load(&f)?;
        if s.study.is_some() {
            out.push((f, s));
        }
    }
    Ok(out)
}

/// What to override when running the study's scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overrides {
    /// Gait cycles of every scenario.
    pub cycles: Option<usize>,
    /// Contact policy of every scenario (e.g. `record`: the paper's
    /// implicit glued feet).
    pub contact: Option<biped_sim::ContactPolicy>,
    /// Phase switching of every scenario (e.g. `scheduled`: the paper's
    /// switches at the plan's instants).
    pub switching: Option<biped_sim::Switching>,
}

impl Overrides {
    /// The paper's idealisation: switches at the plan's instants, the feet
    /// glued to the floor (contact failures only counted).
    #[must_use]
    pub fn idealised(cycles: Option<usize>) -> Self {
        Overrides {
            cycles,
            contact: Some(biped_sim::ContactPolicy::Record),
            switching: Some(biped_sim::Switching::Scheduled),
        }
    }
}

/// How the runs of `cells` switch phase and treat contact failures, in words
/// (from their settings).
#[must_use]
pub fn contact_model(cells: &[Cell]) -> String {
    let mut kinds: Vec<String> = cells
        .iter()
        .map(|c| {
            let s = &c.scenario.settings;
            let switching = match s.switching {
                biped_sim::Switching::Events => {
                    "phase switches from the robot's own contacts (`switching: events`)"
                }
                biped_sim::Switching::Scheduled => {
                    "phase switches at the plan's instants (`switching: scheduled`)"
                }
            };
            let contact = match s.contact {
                biped_sim::ContactPolicy::End => "contact failures end the run (`contact: end`)",
                biped_sim::ContactPolicy::Record => {
                    "feet glued, contact failures only counted (`contact: record`)"
                }
            };
            format!("{switching}, {contact}, friction μ = {}", s.friction)
        })
        .collect();
    kinds.sort();
    kinds.dedup();
    kinds.join("; ")
}

/// Runs the scenarios (in parallel; each run is independent and
/// deterministic) with `overrides`, keeping the samples if asked. The
/// order of the result is the order of `scenarios`.
pub fn run_cells(
    scenarios: &[(PathBuf, Scenario)],
    overrides: Overrides,
    keep_samples: bool,
) -> Result<Vec<Cell>, StudyError> {
    use rayon::prelude::*;
    scenarios
        .par_iter()
        .map(|(path, s)| {
            let mut s = s.clone();
            if let Some(c) = overrides.cycles {
                s.cycles = c;
            }
            if let Some(c) = overrides.contact {
                s.settings.contact = c;
            }
            if let Some(w) = overrides.switching {
                s.settings.switching = w;
            }
            let mut samples = Vec::new();
            let report = s.prepare(path)?.run(|x| {
                if keep_samples {
                    samples.push(*x);
                }
            })?;
            let tags = s.study.clone().unwrap_or_else(|| crate::StudyTags {
                controller: s.name.clone(),
                condition: String::from("-"),
            });
            Ok(Cell {
                path: path.clone(),
                scenario: s,
                controller: tags.controller,
                condition: tags.condition,
                report,
                samples,
            })
        })
        .collect()
}

/// Labels in order of first appearance, with a preferred order first.
fn ordered(labels: impl Iterator<Item = String>, preferred: &[&str]) -> Vec<String> {
    let mut all: Vec<String> = Vec::new();
    for l in labels {
        if !all.contains(&l) {
            all.push(l);
        }
    }
    all.sort_by_key(|l| preferred.iter().position(|p| p == l).unwrap_or(preferred.len()));
    all
}

const CONTROLLERS: [&str; 5] = ["CTM", "SMC sgn", "SMC boundary layer", "fuzzy SMC", "fuzzy SMC, η̂(0) = 0"];
const CONDITIONS: [&str; 4] = ["nominal", "model +100 %", "real +100 %", "20 N push"];

/// A number with 3 significant digits (stable across machines, readable).
#[must_use]
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "n/a".into()
        } else if x > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s == "-0" || s.starts_with("-0.") && s.trim_start_matches(['-', '0', '.']).is_empty() {
        return s.trim_start_matches('-').to_owned();
    }
    s
}

fn outcome_text(o: &Outcome) -> String {
    match o {
        Outcome::Completed => "walked".into(),
        Outcome::Fell { t, reason } => {
            let why = reason.short();
            format!("fell {t:.3} s ({why})")
        }
    }
}

/// The cells in table order: controllers, then conditions, in the
/// canonical order (unknown labels after, in order of appearance).
#[must_use]
pub fn sorted_cells(cells: &[Cell]) -> Vec<&Cell> {
    let mut out = Vec::new();
    for ctrl in ordered(cells.iter().map(|c| c.controller.clone()), &CONTROLLERS) {
        for cond in ordered(cells.iter().map(|c| c.condition.clone()), &CONDITIONS) {
            out.extend(cells.iter().filter(|c| c.controller == ctrl && c.condition == cond));
        }
    }
    out
}

/// The comparison table (Markdown): one row per controller and condition.
#[must_use]
pub fn comparison_table(cells: &[Cell]) -> String {
    let mut o = String::new();
    o.push_str(
        "| controller | condition | outcome | RMS err [mrad] | max err [mrad] | HF τ RMS [N m] | TV ratio | \
         sgn(s) switches [1/s] | ZMP dev [mm] | ZMP margin [mm] | min F_n [N] | friction | peak τ [N m] | work [J] |\n",
    );
    o.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for c in sorted_cells(cells) {
        let (ctrl, cond) = (&c.controller, &c.condition);
        {
            {
                let s = c.summary();
                let _ = writeln!(
                    o,
                    "| {ctrl} | {cond} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    outcome_text(&c.report.outcome),
                    sig(s.rms_error_mrad),
                    sig(s.max_error_mrad),
                    sig(s.hf_torque_rms_nm),
                    sig(s.max_tv_ratio),
                    sig(s.max_switch_rate_hz),
                    sig(s.zmp_max_dev_mm),
                    sig(s.zmp_min_margin_mm),
                    sig(s.min_normal_n),
                    sig(s.max_friction),
                    sig(s.peak_torque_nm),
                    sig(s.work_j),
                );
            }
        }
    }
    o
}

fn find<'a>(cells: &'a [Cell], controller: &str, condition: &str) -> Option<&'a Cell> {
    cells.iter().find(|c| c.controller == controller && c.condition == condition)
}

/// A claim of the paper and whether this reproduction supports it.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The claim, with its place in the paper.
    pub claim: &'static str,
    /// `holds`, `partly` or `does not hold` (or `not tested`).
    pub verdict: &'static str,
    /// The numbers behind the verdict.
    pub evidence: String,
}

/// The paper's claims checked against the comparison cells (thresholds
/// stated in the evidence).
#[must_use]
pub fn claims(cells: &[Cell]) -> Vec<Claim> {
    let mut out = Vec::new();
    let walked = |c: &Cell| c.report.outcome == Outcome::Completed;
    // walking is physically possible only if the CoP stayed in the support
    // (with glued feet a run can "walk" with the CoP far outside)
    let physical = |c: &Cell| walked(c) && c.report.metrics.zmp.min_margin >= 0.0;
    let verdict = |c: &Cell, ok: bool| {
        if ok && physical(c) {
            "holds"
        } else if ok && walked(c) {
            "holds only with glued feet"
        } else {
            "does not hold"
        }
    };
    let sgn = find(cells, "SMC sgn", "nominal");
    let fuzzy = find(cells, "fuzzy SMC", "nominal");
    let bl = find(cells, "SMC boundary layer", "nominal");
    // 1. ordinary SMC chatters and this endangers the biped (§1, Fig. 11)
    if let Some(s) = sgn {
        let sum = s.summary();
        let (verdict, evidence) = if walked(s) {
            ("holds", format!("sgn SMC walks with HF torque RMS {} N m", sig(sum.hf_torque_rms_nm)))
        } else {
            (
                "holds (more strongly)",
                format!(
                    "with sgn the sampled (1 kHz) controller does not even complete the first double support: {}; \
                     peak torque {} N m (the control-rate sweep shows the chattering where sgn can run: \
                     fixtures/sweeps/control-rate.ron, docs/reproduce.md)",
                    s.report.outcome,
                    sig(sum.peak_torque_nm)
                ),
            )
        };
        out.push(Claim {
            claim: "Ordinary SMC chatters, and the chattering can destabilise the biped (§1, §6, Fig. 11)",
            verdict,
            evidence,
        });
    }
    // 2. the fuzzy-regulated gain eliminates chattering (title, §5, Fig. 12)
    if let Some(f) = fuzzy {
        let fs = f.summary();
        let verdict = if fs.max_switch_rate_hz < 1.0 && fs.hf_torque_rms_nm < 0.05 {
            "holds"
        } else if walked(f) {
            "partly"
        } else {
            "does not hold"
        };
        let mut ev = format!(
            "fuzzy SMC: {}, HF torque RMS {} N m, max TV ratio {}, sign(s) switches up to {} /s \
             (the control rate is 1000 /s: η̂(0) = 0.0714 > 0 leaves a switching gain at s = 0, so the \
             sliding variable still flips every sample; chattering is reduced, not eliminated)",
            outcome_text(&f.report.outcome),
            sig(fs.hf_torque_rms_nm),
            sig(fs.max_tv_ratio),
            sig(fs.max_switch_rate_hz)
        );
        if let Some(b) = bl {
            let bs = b.summary();
            let _ = write!(
                ev,
                "; the boundary-layer SMC (same Λ, η, F): {}, HF torque RMS {} N m, switches {} /s, RMS error {} mrad vs {} mrad",
                outcome_text(&b.report.outcome),
                sig(bs.hf_torque_rms_nm),
                sig(bs.max_switch_rate_hz),
                sig(bs.rms_error_mrad),
                sig(fs.rms_error_mrad)
            );
        }
        out.push(Claim {
            claim: "The fuzzy-regulated switching gain eliminates chattering (title, §5, Fig. 12)",
            verdict,
            evidence: ev,
        });
    }
    // 2b. the same with a regulator that vanishes on the surface (not in the paper)
    if let Some(z) = find(cells, "fuzzy SMC, η̂(0) = 0", "nominal") {
        let zs = z.summary();
        let verdict = if walked(z) && zs.max_switch_rate_hz < 1.0 && zs.hf_torque_rms_nm < 0.05 {
            "holds"
        } else {
            "does not hold"
        };
        let mut ev = format!(
            "with a full Z output triangle (η̂(0) = 0, fixtures/control/fuzzy-zero.ron, otherwise the paper's \
             regulator): {}, HF torque RMS {} N m, max TV ratio {}, sign(s) switches {} /s, RMS error {} mrad",
            outcome_text(&z.report.outcome),
            sig(zs.hf_torque_rms_nm),
            sig(zs.max_tv_ratio),
            sig(zs.max_switch_rate_hz),
            sig(zs.rms_error_mrad)
        );
        if let Some(f) = fuzzy {
            let _ = write!(
                ev,
                " (the paper's sets: HF torque RMS {} N m, RMS error {} mrad)",
                sig(f.summary().hf_torque_rms_nm),
                sig(f.summary().rms_error_mrad)
            );
        }
        out.push(Claim {
            claim: "… and it does if the regulated gain vanishes on the sliding surface (this project's variant)",
            verdict,
            evidence: ev,
        });
    }
    // 3. robust to 100 % parameter error (§6)
    for (cond, reading) in [("model +100 %", "the paper's wording"), ("real +100 %", "the other reading")] {
        if let Some(f) = find(cells, "fuzzy SMC", cond) {
            let s = f.summary();
            out.push(Claim {
                claim: "Tracking stays almost the same with parameters up to 100 % off (§6)",
                verdict: verdict(f, s.max_error_mrad < 20.0),
                evidence: format!(
                    "{cond} ({reading}): {}, RMS error {} mrad, max {} mrad, ZMP margin {} mm (threshold for \
                     'almost the same': walks, max < 20 mrad; physical: margin ≥ 0)",
                    outcome_text(&f.report.outcome),
                    sig(s.rms_error_mrad),
                    sig(s.max_error_mrad),
                    sig(s.zmp_min_margin_mm)
                ),
            });
        }
    }
    // 4. 20 N push (§6, Fig. 13)
    if let Some(f) = find(cells, "fuzzy SMC", "20 N push") {
        let s = f.summary();
        let others: Vec<String> = cells
            .iter()
            .filter(|c| c.condition == "20 N push" && c.controller != "fuzzy SMC")
            .map(|c| format!("{}: {}", c.controller, outcome_text(&c.report.outcome)))
            .collect();
        out.push(Claim {
            claim: "A constant 20 N push at the hip is rejected with vanishing errors (§6, Fig. 13)",
            verdict: verdict(f, true),
            evidence: format!(
                "fuzzy SMC: {}, max error {} mrad, ZMP margin {} mm; {}. Statics: tracking the unchanged plan, the \
                 ground must take the push, moving the CoP by F·h/(m g) ≈ 20·0.9/(14.4·9.81) = 0.127 m, more than \
                 the sole (0.20 m) leaves around the planned ZMP",
                outcome_text(&f.report.outcome),
                sig(s.max_error_mrad),
                sig(s.zmp_min_margin_mm),
                others.join(", ")
            ),
        });
        out.push(Claim {
            claim: "Under the push the reaction forces avoid sliding on ordinary friction (§6, Fig. 13d)",
            verdict: if walked(f) && s.max_friction < 0.5 {
                verdict(f, true)
            } else if s.max_friction < 0.5 {
                "holds until the fall"
            } else {
                "does not hold"
            },
            evidence: format!(
                "largest required |F_t|/F_n {} over {} s (threshold 0.5)",
                sig(s.max_friction),
                sig(s.t_end_s)
            ),
        });
    }
    // 5. ZMP error vanishes quickly (§6, Fig. 12)
    if let Some(f) = fuzzy {
        let s = f.summary();
        out.push(Claim {
            claim: "The ZMP stays in the support polygon and its error vanishes in a short period (§6, Fig. 12)",
            verdict: verdict(f, true),
            evidence: format!(
                "fuzzy SMC nominal: CoP deviation from the planned ZMP up to {} mm (RMS {} mm), smallest margin {} mm",
                sig(s.zmp_max_dev_mm),
                sig(f.report.metrics.zmp.rms_deviation * 1e3),
                sig(s.zmp_min_margin_mm)
            ),
        });
    }
    out
}

/// The claims as a Markdown list.
#[must_use]
pub fn claims_markdown(claims: &[Claim]) -> String {
    let mut o = String::new();
    for c in claims {
        let _ = writeln!(o, "- **{}** — *{}*. {}.", c.claim, c.verdict, c.evidence);
    }
    o
}

/// Writes `text` to `path` (creating its folder) and records it in `written`.
pub(crate) fn write_file(path: &Path, text: &str, written: &mut Vec<PathBuf>) -> Result<(), StudyError> {
    crate::write_atomic(path, text.as_bytes())?;
    written.push(path.to_owned());
    Ok(())
}

/// The comparison as CSV: one row per cell, [`Summary::COLUMNS`] after the labels.
#[must_use]
pub fn comparison_csv(cells: &[Cell]) -> String {
    let mut o = format!("scenario,controller,condition,outcome,{}\n", Summary::COLUMNS.join(","));
    for c in cells {
        let vals: Vec<String> = c.summary().values().iter().map(|v| v.to_string()).collect();
        let _ = writeln!(
            o,
            "{},\"{}\",\"{}\",\"{}\",{}",
            c.scenario.name,
            c.controller,
            c.condition,
            c.report.outcome,
            vals.join(",")
        );
    }
    o
}

/// The whole report (Markdown); `glued` are the same runs with contact
/// failures only counted.
#[must_use]
pub fn report_markdown(cells: &[Cell], glued: &[Cell], figures: &[(String, String)]) -> String {
    let mut o = String::new();
    o.push_str("# Reproduction of Takhmar et al. (2013)\n\n");
    o.push_str(
        "Generated by `cargo xtask reproduce` from the tagged scenarios in `fixtures/scenarios/` \
         (forward gait `fixtures/gait/forward.ron`, robot `fixtures/robot/paper.ron`, controller gains in \
         `fixtures/control/`: Λ = 10, η = 0.5 N m, F = relative(0.1), φ = 0.5 rad/s, CTM K_p = 100, K_v = 20 — \
         the paper's Table 3 is lost, these are this project's defaults, docs/control.md). Every run: 1 kHz \
         sample-and-hold, one RK4 step per period, unilateral contacts checked at every sample (a lift-off or a \
         centre of pressure outside the support ends the run). Metrics are defined in docs/metrics.md.\n\n",
    );
    let cycles: Vec<usize> = cells.iter().map(|c| c.scenario.cycles).collect();
    if let (Some(lo), Some(hi)) = (cycles.iter().min(), cycles.iter().max()) {
        let _ = writeln!(o, "Horizon: {lo}–{hi} gait cycles of 3.5 s.\n");
    }
    o.push_str("## Comparison\n\n");
    let _ = writeln!(o, "Contacts: {}.\n", contact_model(cells));
    o.push_str(&comparison_table(cells));
    o.push_str(
        "\nRMS/max err: joint tracking error over all coordinates of both phases; HF τ RMS: RMS of the commanded \
         torque above 20 Hz (zero-phase Gaussian low-pass), pooled over motors and phases; TV ratio: largest \
         total variation of a torque over that of its low-passed part; sgn(s) switches: largest sign-change rate \
         of a sliding variable (hysteresis 1e-3 rad/s); ZMP dev/margin: centre of pressure of the real robot \
         against the planned ZMP and the support polygon; friction: largest |F_t|/F_n. A run that falls is \
         measured up to the fall.\n\n",
    );
    if !glued.is_empty() {
        o.push_str(
            "### The paper's idealisation: the same runs with scheduled switches and glued feet\n\nThe paper \
             does not say whether its simulations checked the contacts. Here the robot switches phase at the \
             plan's instants (its state projected onto the next phase) and every contact failure (lift-off, \
             centre of pressure outside the support, slip) is only counted: the feet are held to the ground as \
             bilateral joints, as a simulation that assumes the contacts would do. This separates what the \
             controller does from what the contacts allow. A run can still end by runaway (an error above \
             1 rad), a torque blow-up or divergence.\n\n",
        );
        let _ = writeln!(o, "Contacts: {}.\n", contact_model(glued));
        o.push_str(&comparison_table(glued));
        o.push_str("\nExtra columns for these runs (time the contacts would have failed):\n\n");
        o.push_str("| controller | condition | lift-off time [s] | CoP outside [s] |\n|---|---|---:|---:|\n");
        for c in sorted_cells(glued) {
            let m = &c.report.metrics;
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} |",
                c.controller,
                c.condition,
                sig(m.contact.time_lift_off),
                sig(m.zmp.time_outside)
            );
        }
        o.push('\n');
    }
    o.push_str("## The paper's claims\n\n");
    o.push_str(&claims_markdown(&claims(cells)));
    if !glued.is_empty() {
        o.push_str("\nIn the paper's idealisation (the same checks on the runs above):\n\n");
        o.push_str(&claims_markdown(&claims(glued)));
    }
    if !figures.is_empty() {
        o.push_str("\n## Figures\n\n");
        for (file, caption) in figures {
            let _ = writeln!(o, "- [`{file}`]({file}): {caption}");
        }
    }
    o
}

/// Runs the study of `scenarios` (a folder) and writes `report.md`,
/// `comparison.csv` and the figures under `out`; returns the files written.
pub fn write_reproduction(
    scenarios: &Path,
    out: &Path,
    cycles: Option<usize>,
) -> Result<Vec<PathBuf>, StudyError> {
    let list = study_scenarios(scenarios)?;
    let cells = run_cells(&list, Overrides { cycles, ..Overrides::default() }, true)?;
    let glued = run_cells(&list, Overrides::idealised(cycles), false)?;
    let mut written = Vec::new();
    let figures = crate::figure_set::write_study_figures(&cells, &out.join("figures"), &mut written)?;
    write_file(&out.join("comparison.csv"), &comparison_csv(&cells), &mut written)?;
    write_file(&out.join("comparison-glued.csv"), &comparison_csv(&glued), &mut written)?;
    write_file(&out.join("report.md"), &report_markdown(&cells, &glued, &figures), &mut written)?;
    Ok(written)
}

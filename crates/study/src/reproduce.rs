//! The paper's study: every tagged scenario run, the controllers ×
//! conditions comparison table, and the paper's claims checked one by one.

pub use crate::claims::{Claim, claims, claims_markdown};
use crate::claims::{Condition, ControllerKind, Gains};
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
    /// The default or the tuned gains.
    pub gains: Gains,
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

/// The files of `dir` whose names end with `suffix`, sorted by name.
pub(crate) fn files_ending(dir: &Path, suffix: &str) -> Result<Vec<PathBuf>, StudyError> {
    let io = |source| StudyError::Read { path: dir.to_owned(), source };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.file_name().is_some_and(|n| n.to_string_lossy().ends_with(suffix)))
        .collect();
    files.sort();
    Ok(files)
}

/// The tagged scenarios of a folder (`*.ron` with `study` tags), sorted by
/// file name.
pub fn study_scenarios(dir: &Path) -> Result<Vec<(PathBuf, Scenario)>, StudyError> {
    let mut out = Vec::new();
    for f in files_ending(dir, ".ron")? {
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
            format!("{switching}, {contact}, friction μ = {}, {}", s.friction, motors_text(&c.scenario))
        })
        .collect();
    kinds.sort();
    kinds.dedup();
    kinds.join("; ")
}

/// The motors' limits a scenario's runs have, in words: the settings'
/// `torque_limit` or the robot's `motors` (docs/model.md, "Motors").
#[must_use]
pub fn motors_text(s: &Scenario) -> String {
    let from =
        if s.settings.torque_limit.is_some() { "`settings.torque_limit`" } else { "the robot's `motors`" };
    match s.settings.motor_limits(&s.robot).map(|m| (m.ankle, m.knee, m.hip)) {
        Some((a, k, h)) if a == k && k == h => {
            format!(
                "every motor limited to {} N m ({from}; the applied torque clipped, the controllers not told)",
                sig(a)
            )
        }
        Some((a, k, h)) => format!(
            "motors limited to {} N m (ankles), {} N m (knees), {} N m (hips) ({from}; the applied torque clipped, \
             the controllers not told)",
            sig(a),
            sig(k),
            sig(h)
        ),
        None => "motors unlimited".to_string(),
    }
}

/// Runs the scenarios (in parallel; each run is independent and
/// deterministic) with `overrides`, keeping the samples if asked. The
/// order of the result is the order of `scenarios`.
pub fn run_cells(
    scenarios: &[(PathBuf, Scenario)],
    overrides: Overrides,
    keep_samples: bool,
) -> Result<Vec<Cell>, StudyError> {
    let tagged: Vec<(PathBuf, Scenario, Gains)> =
        scenarios.iter().map(|(p, s)| (p.clone(), s.clone(), Gains::Default)).collect();
    run_tagged(&tagged, overrides, keep_samples)
}

/// [`run_cells`] of scenarios tagged with their gain set.
pub fn run_tagged(
    scenarios: &[(PathBuf, Scenario, Gains)],
    overrides: Overrides,
    keep_samples: bool,
) -> Result<Vec<Cell>, StudyError> {
    use rayon::prelude::*;
    scenarios
        .par_iter()
        .map(|(path, s, gains)| {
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
                gains: *gains,
                report,
                samples,
            })
        })
        .collect()
}

/// A tuned controller's provenance (scenarios whose controller is its
/// `base` get the tuned variant).
#[derive(Debug, Clone)]
pub struct TunedGains {
    /// The provenance file.
    pub path: PathBuf,
    /// What it records.
    pub provenance: crate::tune::Provenance,
}

/// The tuned gains of a folder (`*.provenance.ron`, sorted by name).
pub fn tuned_gains(dir: &Path) -> Result<Vec<TunedGains>, StudyError> {
    let mut out = Vec::new();
    for f in files_ending(dir, ".provenance.ron")? {
        let text = biped_config::read_text(&f)?;
        let provenance: crate::tune::Provenance = ron::from_str(&text).map_err(|e| {
            StudyError::Config(biped_config::ConfigError::Syntax {
                path: f.clone(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })
        })?;
        out.push(TunedGains { path: f, provenance });
    }
    Ok(out)
}

/// `s` with the tuned values of `t` applied (`t`'s base must be `s`'s
/// controller for the result to mean "tuned").
pub fn tuned_variant(s: &Scenario, t: &TunedGains) -> Result<Scenario, StudyError> {
    let params = t.provenance.set.iter().map(|(p, v)| (p.clone(), serde_json::Value::from(*v))).collect();
    biped_sweep::apply(s, &biped_sweep::Case::new(0, params))
        .map_err(|e| StudyError::Sweep { path: t.path.clone(), message: e.to_string() })
}

/// The study's scenarios run with the tuned gains: every scenario whose
/// controller is the base of a tuning, with the tuned values applied.
pub fn tuned_scenarios(
    scenarios: &[(PathBuf, Scenario)],
    tuned: &[TunedGains],
) -> Result<Vec<(PathBuf, Scenario, Gains)>, StudyError> {
    let mut out = Vec::new();
    for (path, s) in scenarios {
        for t in tuned.iter().filter(|t| t.provenance.base == s.controller) {
            out.push((path.clone(), tuned_variant(s, t)?, Gains::Tuned));
        }
    }
    Ok(out)
}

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
    // the decade of `x` rounded to 3 digits (9.9996 is 10.0, not 10.00)
    let sci = format!("{x:.2e}");
    let mag: i32 = sci.rsplit('e').next().and_then(|e| e.parse().ok()).unwrap_or(0);
    if !(-3..6).contains(&mag) {
        return sci;
    }
    let decimals = (2 - mag).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s == "-0" || s.starts_with("-0.") && s.trim_start_matches(['-', '0', '.']).is_empty() {
        return s.trim_start_matches('-').to_owned();
    }
    s
}

pub(crate) fn outcome_text(o: &Outcome) -> String {
    match o {
        Outcome::Completed => "walked".into(),
        Outcome::Fell { t, reason } => {
            let why = reason.short();
            format!("fell {t:.3} s ({why})")
        }
    }
}

/// The cells in table order: controllers (by kind, then label), gains,
/// then conditions by what they are (nominal, model heavier, robot heavier,
/// push, other; by size within each), ties in order of appearance.
#[must_use]
pub fn sorted_cells(cells: &[Cell]) -> Vec<&Cell> {
    let rank = |c: Condition| match c {
        Condition::Nominal => (0, 0.0, 0.0),
        Condition::ModelHeavy(x) => (1, x, 0.0),
        Condition::RealHeavy(x) => (2, x, 0.0),
        Condition::Push { force, start } => (3, force, start),
        Condition::Other => (4, 0.0, 0.0),
    };
    let mut out: Vec<&Cell> = cells.iter().collect();
    out.sort_by(|a, b| {
        let key = |c: &Cell| (ControllerKind::of(&c.scenario.controller), c.controller.clone(), c.gains);
        let (ra, rb) = (rank(Condition::of(a)), rank(Condition::of(b)));
        key(a).cmp(&key(b)).then(ra.0.cmp(&rb.0)).then(ra.1.total_cmp(&rb.1)).then(ra.2.total_cmp(&rb.2))
    });
    out
}

/// The spectral column's header: the torque spectra's RMS at or above the
/// runs' spectral cutoff (`f_c` when the runs differ).
fn spectral_header(cells: &[Cell]) -> String {
    let mut cutoffs = cells.iter().map(|c| c.scenario.settings.metrics.spectrum_cutoff_hz);
    match cutoffs.next() {
        Some(f) if cutoffs.all(|g| g == f) => format!("τ ≥ {} Hz RMS", sig(f)),
        _ => "τ ≥ f_c RMS".into(),
    }
}

/// The comparison table (Markdown): one row per controller and condition.
#[must_use]
pub fn comparison_table(cells: &[Cell]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "| controller | gains | condition | outcome | RMS err [mrad] | max err [mrad] | HF τ RMS [N m] | {} [N m] | \
         TV ratio | sgn(s) switches [1/s] | ZMP dev [mm] | ZMP margin [mm] | min F_n [N] | friction | peak τ [N m] | \
         work [J] |",
        spectral_header(cells)
    );
    o.push_str("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for c in sorted_cells(cells) {
        let (ctrl, cond) = (&c.controller, &c.condition);
        {
            {
                let s = c.summary();
                let _ = writeln!(
                    o,
                    "| {ctrl} | {} | {cond} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    c.gains,
                    outcome_text(&c.report.outcome),
                    sig(s.rms_error_mrad),
                    sig(s.max_error_mrad),
                    sig(s.hf_torque_rms_nm),
                    sig(s.spectral_hf_rms_nm),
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

/// Writes `text` to `path` (creating its folder) and records it in `written`.
pub(crate) fn write_file(path: &Path, text: &str, written: &mut Vec<PathBuf>) -> Result<(), StudyError> {
    crate::write_atomic(path, text.as_bytes())?;
    written.push(path.to_owned());
    Ok(())
}

/// The comparison as CSV: one row per cell, [`Summary::COLUMNS`] after the labels.
#[must_use]
pub fn comparison_csv(cells: &[Cell]) -> String {
    let mut o = format!("scenario,controller,gains,condition,outcome,{}\n", Summary::COLUMNS.join(","));
    for c in cells {
        let vals: Vec<String> = c.summary().values().iter().map(|v| v.to_string()).collect();
        let _ = writeln!(
            o,
            "{},\"{}\",{},\"{}\",\"{}\",{}",
            c.scenario.name,
            c.controller,
            c.gains,
            c.condition,
            c.report.outcome,
            vals.join(",")
        );
    }
    o
}

/// A per-joint gain in words: `10`, or `[10, 12, …]`.
fn per_joint(p: &biped_control::PerJoint) -> String {
    match p {
        biped_control::PerJoint::All(x) => sig(*x),
        biped_control::PerJoint::Each(v) => {
            format!("[{}]", v.iter().map(|x| sig(*x)).collect::<Vec<_>>().join(", "))
        }
    }
}

/// A controller's gains in words, from its parameters.
#[must_use]
pub fn gains_text(params: &biped_control::ControllerParams) -> String {
    use biped_control::{ControllerParams, EtaRule, ModelBound, Switching};
    match params {
        ControllerParams::ComputedTorque(c) => {
            format!("K_p = {} 1/s², K_v = {} 1/s", per_joint(&c.kp), per_joint(&c.kv))
        }
        ControllerParams::SlidingMode(m) => {
            let bound = match &m.bound {
                ModelBound::Constant(f) => format!("F = {} N m", per_joint(f)),
                ModelBound::Relative(r) => format!("F = {} × the model terms", sig(*r)),
            };
            let eta = match &m.eta_rule {
                EtaRule::Fuzzy { phi, .. } => format!(
                    "η_max = {} N m regulated by the fuzzy rule over s/φ with φ = {} rad/s (η̂(0) = {})",
                    per_joint(&m.eta),
                    per_joint(phi),
                    crate::claims::eta_at_zero(params).map_or_else(|| "n/a".into(), sig)
                ),
                _ => format!("η = {} N m", per_joint(&m.eta)),
            };
            let switching = match &m.switching {
                Switching::Sign => "sgn(s)".to_owned(),
                Switching::Saturation { phi } => format!("sat(s/φ) with φ = {} rad/s", per_joint(phi)),
            };
            format!("Λ = {} 1/s, {eta}, {bound}, {switching}", per_joint(&m.lambda))
        }
        #[allow(unreachable_patterns)]
        _ => "(not described)".into(),
    }
}

/// One line per controller of the study (label, gain set, gains, setpoint
/// blend), from the runs.
#[must_use]
pub fn controllers_markdown(cells: &[Cell]) -> String {
    let mut lines: Vec<String> = Vec::new();
    for c in sorted_cells(cells) {
        let blend = c.scenario.settings.blend;
        let line = format!(
            "- {} ({} gains): {}; setpoint blend {}",
            c.controller,
            c.gains,
            gains_text(&c.scenario.controller),
            if blend > 0.0 { format!("{} s", sig(blend)) } else { "off".into() }
        );
        if !lines.contains(&line) {
            lines.push(line);
        }
    }
    lines.join("\n") + "\n"
}

/// The runs' common settings in words (each distinct value once).
fn settings_text(cells: &[Cell]) -> String {
    let mut parts: Vec<String> = cells
        .iter()
        .map(|c| {
            let s = &c.scenario.settings;
            let integrator = match s.integrator {
                biped_sim::Integrator::Rk4 { substeps } => format!("{substeps} RK4 step(s) per period"),
                biped_sim::Integrator::Adaptive { rtol, atol, .. } => {
                    format!("adaptive Dormand–Prince (rtol {}, atol {})", sig(rtol), sig(atol))
                }
            };
            format!(
                "{} Hz sample-and-hold, {integrator}, {} gait cycles of {} s",
                sig(1.0 / s.control_dt),
                c.scenario.cycles,
                sig(c.scenario.gait.cycle)
            )
        })
        .collect();
    parts.sort();
    parts.dedup();
    parts.join("; ")
}

/// The metrics' parameters in words, from the runs' settings.
fn metrics_text(cells: &[Cell]) -> String {
    let mut parts: Vec<String> = cells
        .iter()
        .map(|c| {
            let m = &c.scenario.settings.metrics;
            format!(
                "above {} Hz, hysteresis {} rad/s, Welch windows of {} s (Hann, linear trend removed, half \
                 overlapping) integrated from {} Hz",
                sig(m.cutoff_hz),
                sig(m.hysteresis),
                sig(m.spectrum_window),
                sig(m.spectrum_cutoff_hz)
            )
        })
        .collect();
    parts.sort();
    parts.dedup();
    parts.join("; ")
}

/// The cases that walked, grouped by their first parameter: `path = value
/// (walked/of the rest)` (e.g. `uncertainty.all = 0.5 (4/4)`).
fn walked_cases(cases: &[crate::tune::CaseRecord]) -> String {
    let mut groups: Vec<(String, usize, usize)> = Vec::new();
    for c in cases {
        let params: serde_json::Value = serde_json::from_str(&c.params).unwrap_or_default();
        let first = params.get(0).map_or_else(String::new, |p| {
            let path = p.get(0).and_then(|x| x.as_str()).unwrap_or("");
            let v = p.get(1).map_or_else(String::new, |v| v.as_f64().map_or_else(|| v.to_string(), sig));
            format!("`{path}` = {v}")
        });
        let walked = usize::from(c.status == biped_sweep::COMPLETED);
        match groups.iter_mut().find(|g| g.0 == first) {
            Some(g) => {
                g.1 += walked;
                g.2 += 1;
            }
            None => groups.push((first, walked, 1)),
        }
    }
    let parts: Vec<String> = groups
        .iter()
        .filter(|g| g.1 > 0)
        .map(|(k, w, n)| if *n > 1 { format!("{k} ({w} of its {n} cases)") } else { k.clone() })
        .collect();
    if parts.is_empty() { "none".into() } else { parts.join(", ") }
}

/// Where each tuned gain set walks its robustness set, from the provenance.
#[must_use]
pub fn tuning_markdown(tuned: &[TunedGains]) -> String {
    let mut o = String::new();
    for t in tuned {
        let p = &t.provenance;
        let set: Vec<String> = p.set.iter().map(|(k, v)| format!("`{k}` = {}", sig(*v))).collect();
        let _ = writeln!(
            o,
            "- `{}` ({} candidates, {} runs, objective J = {} against {} for the default gains): {}. Walks {} of {} \
             cases (the default gains: {} of {}), max error {} mrad, HF torque RMS {} N m over those.",
            p.spec,
            p.candidates,
            p.runs,
            sig(p.tuned.cost),
            sig(p.default.cost),
            set.join(", "),
            p.tuned.cases - p.tuned.fell,
            p.tuned.cases,
            p.default.cases - p.default.fell,
            p.default.cases,
            sig(p.tuned.max_error_mrad),
            sig(p.tuned.hf_torque_rms_nm)
        );
        let _ = writeln!(o, "  Walked: {}.", walked_cases(&p.cases));
    }
    o
}

/// The scenarios beyond the paper: each with its layer (its label in
/// `layers`, added if new), outcome, largest error, friction, the re-plans
/// it made and its final adapted scale, from its run.
#[must_use]
pub fn beyond_table(runs: &[Cell], layers: &mut crate::maps::Layers) -> String {
    let when = |r: &biped_sim::ReplanRecord| crate::table::replan_when(r, sig);
    let mut o = String::from(
        "| scenario | controller | condition | layer | outcome | max err [mrad] | max friction | re-plans | final â |\n\
         |---|---|---|---|---|---:|---:|---|---:|\n",
    );
    for c in runs {
        let s = &c.scenario;
        let m = &c.report.metrics;
        let mut replans: Vec<String> = if m.replans.len() <= 4 {
            // with a scale estimate the plan's forces are on the model's mass
            let on = if m.layer_scale.is_some() { " on the model's mass" } else { "" };
            m.replans.iter().map(|r| format!("{}: {} N{on}", when(r), sig(r.force))).collect()
        } else {
            let refused = m.replans.iter().filter(|r| !r.accepted).count();
            let (first, last) = (&m.replans[0], &m.replans[m.replans.len() - 1]);
            vec![format!(
                "{} ({refused} refused) from {} to {}, the first for {} N",
                m.replans.len(),
                when(first),
                when(last),
                sig(first.force)
            )]
        };
        // the step changes made, each in full
        replans.extend(m.replans.iter().filter_map(|r| {
            r.step.map(|st| {
                let lift =
                    st.lift.map_or(String::new(), |l| format!("the rear foot's lift-off hurried to {} s and ", sig(l)));
                format!(
                    "a step change at {}: {lift}the heel strike moved from {} s to {} s on the plan's clock, {} mm \
                     further",
                    when(r),
                    sig(st.planned),
                    sig(st.landing),
                    sig(st.shift * 1e3)
                )
            })
        }));
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.name,
            crate::claims::ControllerKind::of(&s.controller),
            s.description,
            layers.name(s, &s.name),
            c.report.outcome,
            sig(m.tracking.max() * 1e3),
            sig(m.contact.max_friction),
            if replans.is_empty() { "none".into() } else { replans.join(", ") },
            match (c.report.model_scale, m.layer_scale) {
                (None, None) => "—".into(),
                (Some(a), None) => sig(a),
                (None, Some(l)) => format!("— (the layer's {})", sig(l)),
                (Some(a), Some(l)) => format!("{} (the layer's {})", sig(a), sig(l)),
            }
        );
    }
    o
}

/// The whole report (Markdown); `glued` are the same runs with contact
/// failures only counted, `tuned` the gains the tuned rows used.
#[must_use]
pub fn report_markdown(
    cells: &[Cell],
    glued: &[Cell],
    tuned: &[TunedGains],
    maps: &(String, Vec<crate::maps::MapRun>),
    beyond: &[Cell],
    figures: &[(String, String)],
) -> String {
    let (maps_text, map_runs) = maps;
    let mut o = String::new();
    o.push_str("# Reproduction of Takhmar et al. (2013)\n\n");
    let _ = writeln!(
        o,
        "Generated by `cargo xtask reproduce` from the tagged scenarios ({} runs). The paper's Table 3 (its gains) \
         is lost: the default gains are this project's (`fixtures/control/`, docs/control.md); the tuned gains come \
         from `cargo xtask tune` (`fixtures/control/tuned/`, docs/tuning.md). Every run: {}. Metrics: \
         docs/metrics.md.\n",
        cells.len(),
        settings_text(cells)
    );
    o.push_str("## Controllers\n\n");
    o.push_str(&controllers_markdown(cells));
    o.push('\n');
    if !tuned.is_empty() {
        o.push_str("### Tuning\n\nEvery controller tuned on the same robustness set, objective and search budget:\n\n");
        o.push_str(&tuning_markdown(tuned));
        o.push('\n');
    }
    o.push_str("## Comparison\n\n");
    let _ = writeln!(o, "Contacts: {}.\n", contact_model(cells));
    o.push_str(&comparison_table(cells));
    o.push_str(
        "\nRMS/max err: joint tracking error over all coordinates of both phases; HF τ RMS: RMS of the commanded \
         torque (zero-phase Gaussian low-pass), pooled over motors and phases; τ ≥ … Hz RMS: the commanded \
         torques' Welch spectra integrated from that frequency up, RMS over the motors; TV ratio: largest \
         total variation of a torque over that of its low-passed part; sgn(s) switches: largest sign-change rate \
         of a sliding variable; ZMP dev/margin: centre of pressure of the real robot \
         against the planned ZMP and the support polygon; friction: largest |F_t|/F_n; peak τ: the largest torque \
         applied by one of the six motors (ankles, knees, hips); work: Σ ∫|τ_i q̇_i| dt over the joint torques. \
         A run that falls is measured up to the fall.",
    );
    let _ = writeln!(o, " Chattering meters: {}.\n", metrics_text(cells));
    if !glued.is_empty() {
        o.push_str(
            "### The paper's idealisation: the same runs with scheduled switches and glued feet\n\nThe paper \
             does not say whether its simulations checked the contacts. Here the robot switches phase at the \
             plan's instants (its state projected onto the next phase) and every contact failure (lift-off, \
             centre of pressure outside the support, slip) is only counted: the feet are held to the ground as \
             bilateral joints, as a simulation that assumes the contacts would do. This separates what the \
             controller does from what the contacts allow. A run can still end by runaway, a torque blow-up \
             or divergence.",
        );
        let mut limits: Vec<String> = glued
            .iter()
            .map(|c| {
                let s = &c.scenario.settings;
                format!(
                    "an error above {} rad, a motor torque above {} N m",
                    sig(s.runaway),
                    sig(s.max_torque)
                )
            })
            .collect();
        limits.sort();
        limits.dedup();
        let _ = writeln!(o, " (Limits: {}.)\n", limits.join("; "));
        let _ = writeln!(o, "Contacts: {}.\n", contact_model(glued));
        o.push_str(&comparison_table(glued));
        o.push_str("\nExtra columns for these runs (time the contacts would have failed):\n\n");
        o.push_str(
            "| controller | gains | condition | lift-off time [s] | CoP outside [s] |\n|---|---|---|---:|---:|\n",
        );
        for c in sorted_cells(glued) {
            let m = &c.report.metrics;
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} |",
                c.controller,
                c.gains,
                c.condition,
                sig(m.contact.time_lift_off),
                sig(m.zmp.time_outside)
            );
        }
        o.push('\n');
    }
    o.push_str("## The paper's claims\n\n");
    let mut judged = claims(cells);
    crate::claims::judge_maps(&mut judged, map_runs);
    o.push_str(&claims_markdown(&judged));
    if !glued.is_empty() {
        o.push_str("\nIn the paper's idealisation (the same checks on the runs above):\n\n");
        o.push_str(&claims_markdown(&claims(glued)));
    }
    if !maps_text.is_empty() {
        o.push_str(
            "\n## Maps\n\nWhere each controller walks over a grid, with its default gains and, for a tuned \
             controller, again with the tuned gains (the map's own axes replacing the tuned values of the \
             parameters they vary); contacts as in the comparison:\n\n",
        );
        o.push_str(maps_text);
    }
    // the layers labelled in the order the section shows them: the
    // scenarios' table, then the maps
    let mut layers = crate::maps::Layers::default();
    let beyond_rows = if beyond.is_empty() { String::new() } else { beyond_table(beyond, &mut layers) };
    let beyond_summary = crate::maps::beyond_summary(map_runs, &mut layers);
    let beyond_maps = crate::maps::beyond_text(map_runs, &mut layers);
    if !beyond_maps.is_empty() || !beyond.is_empty() {
        o.push_str(
            "\n## Beyond the paper\n\nNot the paper's system: the same controllers with a layer that the paper \
             does not have, or a controller it does not have (docs/robust.md), on the same robot, plan, contacts \
             and friction as the comparison; none of this judges the paper's claims.\n\n",
        );
    }
    if !layers.is_empty() {
        o.push_str(
            "The layers, each with its parameters (the tables and the maps below name them by label):\n\n",
        );
        o.push_str(&layers.legend());
        o.push('\n');
    }
    if !beyond.is_empty() {
        o.push_str(&beyond_rows);
        o.push('\n');
    }
    if !beyond_maps.is_empty() {
        o.push_str(
            "The maps in one table (their cases walked; on the cases both ran, those walked by the same \
             controller and gains without the layer and with the next-smaller layer):\n\n",
        );
        o.push_str(&beyond_summary);
        o.push_str("\nMaps (figures: `figures/map-<name>.svg`):\n\n");
        o.push_str(&beyond_maps);
    }
    if !figures.is_empty() {
        o.push_str("\n## Figures\n\n");
        for (file, caption) in figures {
            let _ = writeln!(o, "- [`{file}`]({file}): {caption}");
        }
    }
    o
}

/// The inputs of a reproduction besides the scenarios.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras<'a> {
    /// A folder of tuned gains (`*.provenance.ron`).
    pub tuned: Option<&'a Path>,
    /// A folder of map specs (sweep specs, `*.ron`).
    pub maps: Option<&'a Path>,
    /// A folder of scenarios beyond the paper (`*.ron`, untagged), run and
    /// reported under "Beyond the paper".
    pub beyond: Option<&'a Path>,
}

/// Runs the study of `scenarios` (a folder), with the tuned gains and the
/// maps of `extras` where given, and writes `report.md`, `comparison.csv`,
/// the maps' CSVs and the figures under `out`; returns the files written.
pub fn write_reproduction(
    scenarios: &Path,
    extras: Extras<'_>,
    out: &Path,
    cycles: Option<usize>,
) -> Result<Vec<PathBuf>, StudyError> {
    let list = study_scenarios(scenarios)?;
    let tuned = match extras.tuned {
        Some(dir) => tuned_gains(dir)?,
        None => Vec::new(),
    };
    let mut all: Vec<(PathBuf, Scenario, Gains)> =
        list.iter().map(|(p, s)| (p.clone(), s.clone(), Gains::Default)).collect();
    all.extend(tuned_scenarios(&list, &tuned)?);
    let cells = run_tagged(&all, Overrides { cycles, ..Overrides::default() }, true)?;
    let glued = run_tagged(&all, Overrides::idealised(cycles), false)?;
    let mut written = Vec::new();
    let defaults: Vec<Cell> = cells.iter().filter(|c| c.gains == Gains::Default).cloned().collect();
    let figures = crate::figure_set::write_study_figures(&defaults, &out.join("figures"), &mut written)?;
    write_file(&out.join("comparison.csv"), &comparison_csv(&cells), &mut written)?;
    write_file(&out.join("comparison-glued.csv"), &comparison_csv(&glued), &mut written)?;
    let maps = match extras.maps {
        Some(dir) => crate::maps::write_maps(dir, out, cycles, &tuned, &mut written)?,
        None => (String::new(), Vec::new()),
    };
    let mut figures = figures;
    let beyond = match extras.beyond {
        Some(dir) => {
            let list: Vec<(PathBuf, Scenario, Gains)> = files_ending(dir, ".ron")?
                .into_iter()
                .map(|p| Scenario::load(&p).map(|s| (p, s, Gains::Default)))
                .collect::<Result<_, _>>()?;
            let runs = run_tagged(&list, Overrides { cycles, ..Overrides::default() }, true)?;
            figures.extend(crate::figure_set::write_beyond_figures(
                &runs,
                &defaults,
                &out.join("figures"),
                &mut written,
            )?);
            runs
        }
        None => Vec::new(),
    };
    write_file(
        &out.join("report.md"),
        &report_markdown(&cells, &glued, &tuned, &maps, &beyond, &figures),
        &mut written,
    )?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn sig_gives_three_significant_digits_also_where_rounding_reaches_the_next_decade() {
        let cases = [
            (1.234, "1.23"),
            (12.34, "12.3"),
            (123.4, "123"),
            (448_000.0, "448000"),
            (0.001234, "0.00123"),
            (-2.345, "-2.35"),
            // rounded to 3 digits these are a decade up: 3 digits there too
            (9.9996, "10.0"),
            (0.99996, "1.00"),
            (-9.9996, "-10.0"),
            (99.96, "100"),
            (0.0099996, "0.0100"),
            (0.00099996, "0.00100"),
            (999_999.6, "1.00e6"),
            // outside 1e-3 .. 1e6: scientific
            (0.000_123_4, "1.23e-4"),
            (1.5e7, "1.50e7"),
            (0.0, "0"),
            (-0.0, "0"),
            (f64::NAN, "n/a"),
            (f64::INFINITY, "∞"),
            (f64::NEG_INFINITY, "−∞"),
        ];
        for (x, want) in cases {
            assert_eq!(sig(x), want, "sig({x:e})");
        }
    }
}

//! Maps of the study (`fixtures/maps/*.ron`, sweep specs): where each
//! controller walks over a grid of gains, pushes or model errors, run by
//! `cargo xtask reproduce` and summarised in the report from the runs.

use crate::StudyError;
use crate::claims::Gains;
use crate::reproduce::{TunedGains, sig, tuned_variant};
use crate::sweep::{Sweep, summary_figure};
use biped_sweep::{RunOptions, Table};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// A map run: its sweep and results.
#[derive(Debug)]
pub struct MapRun {
    /// The sweep (spec, base, cases).
    pub sweep: Sweep,
    /// The base's gains: the defaults, or a tuning's values applied.
    pub gains: Gains,
    /// The results, in case order.
    pub table: Table,
    /// The results file.
    pub csv: PathBuf,
}

impl MapRun {
    /// Whether the map's base runs a layer beyond the paper ([`layered`]).
    #[must_use]
    pub fn layered(&self) -> bool {
        layered(&self.sweep.base)
    }

    /// The file stem of the results (the map's name, `-tuned` for a tuned
    /// variant).
    #[must_use]
    pub fn stem(&self) -> String {
        self.csv.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
    }

    /// The map's summary figure ([`summary_figure`]) titled with the
    /// results' name and the gains it ran with, so that a map's default
    /// and tuned figures differ in their titles, not only in their file
    /// names. `None` where [`summary_figure`] has none.
    #[must_use]
    pub fn figure(&self) -> Option<biped_plot::Figure> {
        let mut fig = summary_figure(&self.sweep, &self.table)?;
        fig.title = format!("map {} ({} gains)", self.stem(), self.gains);
        Some(fig)
    }

    /// Each case's parameter values (as written in the results) and
    /// whether it walked.
    fn cases(&self) -> Vec<(Vec<String>, bool)> {
        let status = self.table.column("status");
        self.table
            .rows
            .iter()
            .map(|r| (self.key(r), status.is_some_and(|c| r[c] == biped_sweep::COMPLETED)))
            .collect()
    }

    /// A row's parameter values, as written in the results (empty where a
    /// column is missing).
    fn key(&self, row: &[String]) -> Vec<String> {
        let t = &self.table;
        self.sweep
            .spec
            .param_columns()
            .iter()
            .map(|n| t.column(n).map_or(String::new(), |c| row[c].clone()))
            .collect()
    }

    /// A case by its parameter values: `(force_n = 30, onset_s = 0.7)`.
    fn label(&self, key: &[String]) -> String {
        let kv: Vec<String> =
            self.sweep.spec.param_columns().iter().zip(key).map(|(n, v)| format!("{n} = {v}")).collect();
        format!("({})", kv.join(", "))
    }
}

/// Whether a scenario runs a layer beyond the paper (any of the pieces it names: the
/// push-response re-planning, its capture-point feedback and step
/// adjustment, the support guard, the contact-timed clock,
/// observer feedforward, model-scale adaptation), or a controller the paper
/// does not have (Slotine–Li): a
/// map of it is reported under "Beyond the paper", and never judges the
/// paper's claims.
#[must_use]
pub fn layered(s: &crate::Scenario) -> bool {
    pieces(s).contains(&true)
}

/// What layer a scenario runs, in words, with its parameters.
#[must_use]
pub fn layer_text(s: &crate::Scenario) -> String {
    joined(&layer_parts(s)).unwrap_or_else(|| NO_LAYER.into())
}

/// [`layer_text`] of a scenario without a layer on top of its controller.
const NO_LAYER: &str = "no layer on top";

/// The pieces in one phrase, `a, b and c` (`None` for none).
fn joined(parts: &[String]) -> Option<String> {
    match parts.split_last()? {
        (last, []) => Some(last.clone()),
        (last, rest) => Some(format!("{} and {last}", rest.join(", "))),
    }
}

/// The pieces of [`layer_text`], each in words with its parameters (none
/// for a scenario without a layer on top of its controller).
fn layer_parts(s: &crate::Scenario) -> Vec<String> {
    let mut parts = Vec::new();
    if let Some(r) = &s.settings.replan {
        parts.push(format!(
            "the push-response layer (hip-force estimator K_o = {} 1/s; CoM re-planned when the estimate is more than {} N off the plan's force for {} s; transitions up to {} s; {})",
            sig(r.bandwidth),
            sig(r.threshold),
            sig(r.hold),
            sig(r.transition),
            match r.feedforward {
                biped_sim::Feedforward::Off => "no feedforward",
                biped_sim::Feedforward::Estimate => "the estimate fed forward",
                biped_sim::Feedforward::Planned => "the planned force fed forward",
            }
        ));
        if r.identify == biped_sim::Identify::ForceAndScale {
            parts.push(
                "the estimator's scale identification (the observer's residual explained by a hip force on a robot \
                 â times the model's mass; the plan re-planned for the force over â)"
                    .into(),
            );
        }
    }
    if let Some(c) = s.settings.replan.as_ref().and_then(|r| r.capture) {
        parts.push(format!(
            "capture-point feedback (re-planned from the measured CoM when the capture point is more than {} mm off \
             for {} s, at most every {} s, if the planned CoP keeps {} mm inside the support{})",
            sig(c.threshold * 1e3),
            sig(c.hold),
            sig(c.interval),
            sig(c.min_margin * 1e3),
            if c.hurry > 1.0 {
                format!("; otherwise, ahead in the single support, the plan's clock runs {}× until the next contact", sig(c.hurry))
            } else {
                String::new()
            }
        ));
        if let Some(st) = &c.step {
            let late = if st.late_landings > 0 && st.late > 0.0 {
                format!(" and {} up to {} s after the planned one", st.late_landings, sig(st.late))
            } else {
                String::new()
            };
            let lift = if st.lift > 0.0 {
                format!(
                    "; the swing ankle halfway to the landing at least {} × |shift| above its landing height",
                    sig(st.lift)
                )
            } else {
                String::new()
            };
            let at_once = if st.force_horizon > 0.0 {
                format!(
                    ", or at once when a force re-plan plans the CoP outside the support less than {} s before the \
                     planned landing",
                    sig(st.force_horizon)
                )
            } else {
                String::new()
            };
            let in_dsp = if st.lift_after > 0.0 {
                format!(
                    "; in a double support, where the pendulum cannot capture the measured capture point in place, \
                     the rear foot lifting {} s after the decision",
                    sig(st.lift_after)
                )
            } else {
                String::new()
            };
            parts.push(format!(
                "step adjustment (when a capture re-plan is refused in a single support with the capture-point error, \
                 grown as the pendulum's to the planned landing, over {} mm{at_once}: the least change of {} landing times from {} s on{} × {} landing points within ±{} mm \
                 whose planned CoP keeps {} mm inside the support{}{in_dsp})",
                sig(st.threshold * 1e3),
                st.landings,
                sig(st.earliest),
                late,
                st.shifts,
                sig(st.max_shift * 1e3),
                sig(st.min_margin * 1e3),
                lift
            ));
        }
    }
    if let Some(g) = &s.settings.guard {
        let limited = s.settings.motor_limits(&s.robot).is_some();
        parts.push(format!(
            "the support guard (predicted CoP {} mm inside the support, friction ratio ≤ {}, normal force ≥ {} of the \
             weight{}; {} metric)",
            sig(g.margin * 1e3),
            sig(g.friction),
            sig(g.min_normal),
            if g.motors && limited { ", every motor within its limit" } else { "" },
            match g.metric {
                biped_sim::GuardMetric::Gauss => "Gauss",
                biped_sim::GuardMetric::Torque => "torque",
                biped_sim::GuardMetric::Ankle => "ankle",
                biped_sim::GuardMetric::Task => "task",
            }
        ));
    }
    if s.settings.events.retime {
        parts.push(
            "contact-timed plan clock (an early or late contact moves the plan to the robot's hip)".into(),
        );
    }
    if let Some(a) = &s.adaptation {
        parts.push(format!(
            "adaptation of one model scale (γ = {}, Λ = {} 1/s, â from {} within [{}, {}])",
            sig(a.gain),
            sig(a.lambda),
            sig(a.initial),
            sig(a.min),
            sig(a.max)
        ));
    }
    if let Some(o) = &s.observer {
        parts.push(format!("momentum-observer feedforward (K_o = {} 1/s)", sig(o.bandwidth)));
    }
    parts
}

/// The layers the report's "Beyond the paper" section names: each distinct
/// layer ([`layer_text`], with its parameters) once, labelled `A`, `B`, …
/// in the order of first use, with the scenarios and maps that run it.
/// The tables and the maps' lines then name a layer by its label instead of
/// spelling it out on every line; [`Layers::legend`] spells each out once.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Layers {
    /// Each layer's text and the names of its users, in the order of first use.
    entries: Vec<(String, Vec<String>)>,
}

impl Layers {
    /// The label of `s`'s layer, used by `user` (a scenario's or a map's
    /// name): a new label for a layer not seen before; `None` for a scenario
    /// without a layer on top of its controller (the paper's, or one it does
    /// not have, as Slotine–Li).
    pub fn label(&mut self, s: &crate::Scenario, user: &str) -> Option<String> {
        let text = joined(&layer_parts(s))?;
        let i = match self.entries.iter().position(|(t, _)| *t == text) {
            Some(i) => i,
            None => {
                self.entries.push((text, Vec::new()));
                self.entries.len() - 1
            }
        };
        let users = &mut self.entries[i].1;
        if !users.iter().any(|u| u == user) {
            users.push(user.to_owned());
        }
        Some(layer_label(i))
    }

    /// The label of `s`'s layer in the report's words: `layer A`, or `no
    /// layer on top` for a scenario without one.
    pub fn name(&mut self, s: &crate::Scenario, user: &str) -> String {
        self.label(s, user).map_or_else(|| NO_LAYER.to_owned(), |l| format!("layer {l}"))
    }

    /// The text of the layer labelled `label`, if there is one.
    #[must_use]
    pub fn text(&self, label: &str) -> Option<&str> {
        self.entries.iter().enumerate().find(|(i, _)| layer_label(*i) == label).map(|(_, (t, _))| t.as_str())
    }

    /// How many layers are named.
    #[must_use]
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether no layer is named.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// One line per layer: its label, who runs it, and the layer in full.
    #[must_use]
    pub fn legend(&self) -> String {
        let mut o = String::new();
        for (i, (text, users)) in self.entries.iter().enumerate() {
            let users: Vec<String> = users.iter().map(|u| format!("`{u}`")).collect();
            let _ = writeln!(o, "- **layer {}** (run by {}): {text}.", layer_label(i), users.join(", "));
        }
        o
    }
}

/// `A`, `B`, …, `Z`, `AA`, `AB`, …: the `i`-th label (from 0).
fn layer_label(i: usize) -> String {
    let mut n = i + 1;
    let mut label = Vec::new();
    while n > 0 {
        n -= 1;
        label.push(b'A' + (n % 26) as u8);
        n /= 26;
    }
    label.reverse();
    String::from_utf8(label).unwrap_or_default()
}

/// The report's "Beyond the paper" lines: each layered map, its layer named
/// by its label in `layers` (a layer not in it yet is added), and where a
/// map of the same controller and gains over the same parameters without
/// the layer was run, the two compared case by case.
#[must_use]
pub fn beyond_text(runs: &[MapRun], layers: &mut Layers) -> String {
    let mut o = String::new();
    for run in runs.iter().filter(|r| r.layered()) {
        let base = &run.sweep.base;
        let axes: Vec<String> =
            run.sweep.spec.axes.iter().map(|a| format!("`{}` {}", a.path, a.values)).collect();
        let _ = write!(
            o,
            "- **{}** — {}, {} gains, with {} (base `{}`) over {}: {}.",
            run.stem(),
            crate::claims::ControllerKind::of(&base.controller),
            run.gains,
            layers.name(base, &run.stem()),
            base.name,
            axes.join(" × "),
            map_text(run)
        );
        let robot = fixed_uncertainty(run);
        if let Some(plain) = plain_of(run, &robot, runs) {
            o.push_str(&compare(run, plain, "Without the layer", "without it", "with it"));
        }
        if let Some((fewer, missing)) = fewer_of(run, &robot, runs) {
            let label = format!("Without {}", missing.join(" and "));
            let (without, with) =
                if missing.len() == 1 { ("without it", "with it") } else { ("without them", "with them") };
            o.push_str(&compare(run, fewer, &label, without, with));
        }
        o.push('\n');
    }
    o
}

/// The report's table of the layered maps: per map, its layer's label in
/// `layers` (added if new) and pieces, how many of its cases walked, and on the cases both ran, how many
/// walked in the same controller's map without the layer and in the one
/// with the next-smaller layer (those [`beyond_text`] compares with).
#[must_use]
pub fn beyond_summary(runs: &[MapRun], layers: &mut Layers) -> String {
    let mut o = String::from(
        "| map | controller | gains | layer | walks | without the layer | with fewer pieces |\n\
         |---|---|---|---|---:|---|---|\n",
    );
    let mut any = false;
    for run in runs.iter().filter(|r| r.layered()) {
        any = true;
        let on: Vec<&str> = PIECES
            .iter()
            .zip(pieces(&run.sweep.base))
            .filter(|(_, p)| *p)
            .map(|(n, _)| n.strip_prefix("the ").unwrap_or(n))
            .collect();
        let cases = run.cases();
        let walked = cases.iter().filter(|(_, w)| *w).count();
        let robot = fixed_uncertainty(run);
        let plain = plain_of(run, &robot, runs).map_or("—".to_string(), |p| {
            let c = paired(run, p);
            format!("{} of {} (`{}`)", c.other, c.common, p.stem())
        });
        let fewer = fewer_of(run, &robot, runs).map_or("—".to_string(), |(f, missing)| {
            let c = paired(run, f);
            format!("{} of {} without {} (`{}`)", c.other, c.common, missing.join(" and "), f.stem())
        });
        let label = layers.label(&run.sweep.base, &run.stem()).map_or(String::new(), |l| format!("{l}: "));
        let _ = writeln!(
            o,
            "| `{}` | {} | {} | {label}{} | {walked} of {} | {plain} | {fewer} |",
            run.stem(),
            crate::claims::ControllerKind::of(&run.sweep.base.controller),
            run.gains,
            on.join(", "),
            cases.len(),
        );
    }
    if any { o } else { String::new() }
}

/// Whether `other` is a map of `run`'s controller and gains over the same
/// parameters on the same robot, `robot` being `run`'s
/// [`fixed_uncertainty`], with a case in common (the two compare case by
/// case).
fn comparable(run: &MapRun, robot: &biped_sim::Uncertainty, other: &MapRun) -> bool {
    let paths = |r: &MapRun| r.sweep.spec.axes.iter().map(|a| a.path.clone()).collect::<Vec<_>>();
    other.gains == run.gains
        && other.sweep.base.controller == run.sweep.base.controller
        && paths(other) == paths(run)
        && fixed_uncertainty(other) == *robot
        && paired(run, other).common > 0
}

/// The map of `run`'s controller without any layer, if one was run
/// (`robot` as in [`comparable`]).
fn plain_of<'a>(run: &MapRun, robot: &biped_sim::Uncertainty, runs: &'a [MapRun]) -> Option<&'a MapRun> {
    runs.iter().find(|r| !r.layered() && comparable(run, robot, r))
}

/// The map of the same layer with fewer of its pieces (the one with the
/// most), and the pieces it lacks (`robot` as in [`comparable`]).
fn fewer_of<'a>(
    run: &MapRun,
    robot: &biped_sim::Uncertainty,
    runs: &'a [MapRun],
) -> Option<(&'a MapRun, Vec<&'static str>)> {
    let mine = pieces(&run.sweep.base);
    let fewer = runs
        .iter()
        .filter(|r| {
            let p = pieces(&r.sweep.base);
            r.layered()
                && comparable(run, robot, r)
                && p != mine
                && p.iter().zip(&mine).all(|(a, b)| !a || *b)
        })
        .max_by_key(|r| pieces(&r.sweep.base).iter().filter(|p| **p).count())?;
    let missing = PIECES
        .iter()
        .zip(mine.iter().zip(pieces(&fewer.sweep.base)))
        .filter(|(_, (a, b))| **a && !*b)
        .map(|(n, _)| *n)
        .collect();
    Some((fewer, missing))
}

/// The base's model error with the fields the map's axes set cleared: two
/// maps compare case by case only on the same robot (a pushed map on a
/// heavier robot is not the exact robot's).
fn fixed_uncertainty(run: &MapRun) -> biped_sim::Uncertainty {
    let base = &run.sweep.base;
    // the axes under `uncertainty` set to no error, as a case of the map would set them
    let params: Vec<(String, serde_json::Value)> = run
        .sweep
        .spec
        .axes
        .iter()
        .filter_map(|a| {
            let clear = if a.path == "uncertainty" {
                serde_json::to_value(biped_sim::Uncertainty::default()).ok()?
            } else {
                a.path.strip_prefix("uncertainty.").map(|_| serde_json::json!(0.0))?
            };
            Some((a.path.clone(), clear))
        })
        .collect();
    if params.is_empty() {
        return base.uncertainty;
    }
    let case = biped_sweep::Case { index: 0, id: String::new(), params };
    biped_sweep::apply(base, &case).map_or(base.uncertainty, |s| s.uncertainty)
}

/// The pieces a layer can have, in the order of [`pieces`].
const PIECES: [&str; 9] = [
    "the re-planning",
    "the scale identification",
    "the capture-point feedback",
    "the step adjustment",
    "the support guard",
    "the contact-timed clock",
    "the adaptation",
    "the observer feedforward",
    "Slotine–Li",
];

/// Which of [`PIECES`] a scenario runs.
fn pieces(s: &crate::Scenario) -> [bool; 9] {
    let r = s.settings.replan.as_ref();
    [
        r.is_some(),
        r.is_some_and(|r| r.identify == biped_sim::Identify::ForceAndScale),
        r.is_some_and(|r| r.capture.is_some()),
        r.is_some_and(|r| r.capture.is_some_and(|c| c.step.is_some())),
        s.settings.guard.is_some(),
        s.settings.events.retime,
        s.adaptation.is_some(),
        s.observer.is_some(),
        matches!(s.controller, biped_control::ControllerParams::SlotineLi(_)),
    ]
}

/// `run` against `other` case by case, on the cases both ran: how many
/// walked in each and which walked in one only (`label` opens the
/// sentence; `only_other` and `only_run` name the two sides).
fn compare(run: &MapRun, other: &MapRun, label: &str, only_other: &str, only_run: &str) -> String {
    let mut o = String::new();
    let c = paired(run, other);
    let show = |keys: &[Vec<String>]| keys.iter().map(|k| run.label(k)).collect::<Vec<_>>().join(", ");
    let _ = write!(
        o,
        " {label} (`{}`), on the {} cases both maps ran: {} walked {only_other}, {} {only_run}",
        other.stem(),
        c.common,
        c.other,
        c.run,
    );
    // when nothing walked on the other side, the gained cases are the map's own list
    if c.other > 0 && !c.gained.is_empty() {
        let _ = write!(o, "; walked only {only_run}: {}", show(&c.gained));
    }
    let _ = write!(
        o,
        "; walked only {only_other}: {}.",
        if c.lost.is_empty() { "none".into() } else { show(&c.lost) }
    );
    o
}

/// Two maps on the cases both ran ([`compare`]).
struct Paired {
    /// The cases both ran.
    common: usize,
    /// Of those, how many walked in the map compared.
    run: usize,
    /// ... and in the other.
    other: usize,
    /// Those that walked in the map compared only.
    gained: Vec<Vec<String>>,
    /// Those that walked in the other only.
    lost: Vec<Vec<String>>,
}

fn paired(run: &MapRun, other: &MapRun) -> Paired {
    let without: Vec<(Vec<String>, bool)> = other.cases();
    let mut c = Paired { common: 0, run: 0, other: 0, gained: Vec::new(), lost: Vec::new() };
    for (key, walked) in run.cases() {
        let Some((_, w0)) = without.iter().find(|(k, _)| *k == key) else { continue };
        c.common += 1;
        c.run += usize::from(walked);
        c.other += usize::from(*w0);
        match (walked, *w0) {
            (true, false) => c.gained.push(key),
            (false, true) => c.lost.push(key),
            _ => {}
        }
    }
    c
}

/// The map specs of a folder (`*.ron`), sorted by name.
pub fn map_specs(dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    crate::reproduce::files_ending(dir, ".ron")
}

/// Runs one map (every case, `jobs` threads, over `cycles` if given) into
/// `out/<name>.csv`.
pub fn run_map(spec: &Path, out: &Path, cycles: Option<usize>, jobs: usize) -> Result<MapRun, StudyError> {
    run_map_with(spec, out, cycles, jobs, None)
}

/// [`run_map`], with the tuned values of `tuned` applied to the base if
/// given (into `out/<name>-tuned.csv`).
pub fn run_map_with(
    spec: &Path,
    out: &Path,
    cycles: Option<usize>,
    jobs: usize,
    tuned: Option<&TunedGains>,
) -> Result<MapRun, StudyError> {
    let mut sweep = Sweep::load(spec)?;
    let mut stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let gains = match tuned {
        Some(t) => {
            let base = tuned_variant(&sweep.base, t)?;
            sweep.set_base(base)?;
            stem.push_str("-tuned");
            Gains::Tuned
        }
        None => Gains::Default,
    };
    if let Some(c) = cycles {
        sweep.set_cycles(c)?;
    }
    std::fs::create_dir_all(out).map_err(|source| StudyError::Io { path: out.to_owned(), source })?;
    let csv = out.join(format!("{stem}.csv"));
    let options =
        RunOptions { jobs, param_columns: Some(sweep.spec.param_columns()), ..RunOptions::default() };
    let err =
        |e: biped_sweep::SweepError| StudyError::Sweep { path: spec.to_owned(), message: e.to_string() };
    biped_sweep::run(&sweep.cases, &Sweep::columns(), &csv, &options, |c| sweep.run_case(c), |_| {})
        .map_err(err)?;
    let table = biped_sweep::read_results(&csv).map_err(err)?;
    Ok(MapRun { sweep, gains, table, csv })
}

/// Contiguous runs of `walked` over `values` as `a–b` ranges (`a` alone for
/// one value).
fn ranges(values: &[f64], walked: &[bool]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < values.len() {
        if !walked[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < values.len() && walked[i + 1] {
            i += 1;
        }
        parts.push(if start == i {
            sig(values[start])
        } else {
            format!("{}…{}", sig(values[start]), sig(values[i]))
        });
        i += 1;
    }
    if parts.is_empty() { "none".into() } else { parts.join(", ") }
}

/// The cases `pick` selects, by their parameters (`names`, numeric): for
/// one axis `x = ` its values' [`ranges`] (`none` if none); for two or
/// more, at each combination of the others in ascending order that has
/// any, the values of the last (`a = 1: b = 0.2…2.8; a = 2: b = 0.7`),
/// `None` if no case is selected.
fn grouped(t: &Table, names: &[String], pick: &dyn Fn(&Vec<String>) -> bool) -> Option<String> {
    let num = |r: &Vec<String>, name: &str| t.column(name).and_then(|c| r[c].parse::<f64>().ok());
    let values = |name: &str| {
        let mut v: Vec<f64> = t.rows.iter().filter_map(|r| num(r, name)).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    match names {
        [x] => {
            let xs = values(x);
            let w: Vec<bool> =
                xs.iter().map(|v| t.rows.iter().any(|r| num(r, x) == Some(*v) && pick(r))).collect();
            Some(format!("{x} = {}", ranges(&xs, &w)))
        }
        [outer @ .., last] => {
            // the values of the last picked at each combination of the
            // others, in ascending order
            let zs = values(last);
            let mut keys: Vec<Vec<f64>> =
                t.rows.iter().filter_map(|r| outer.iter().map(|n| num(r, n)).collect()).collect();
            keys.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
            keys.dedup();
            let mut lines = Vec::new();
            for key in &keys {
                let at = |r: &Vec<String>| outer.iter().zip(key).all(|(n, v)| num(r, n) == Some(*v));
                let w: Vec<bool> = zs
                    .iter()
                    .map(|vz| t.rows.iter().any(|r| at(r) && num(r, last) == Some(*vz) && pick(r)))
                    .collect();
                if w.iter().any(|b| *b) {
                    let head: Vec<String> =
                        outer.iter().zip(key).map(|(n, v)| format!("{n} = {}", sig(*v))).collect();
                    lines.push(format!("{}: {last} = {}", head.join(", "), ranges(&zs, &w)));
                }
            }
            (!lines.is_empty()).then(|| lines.join("; "))
        }
        [] => None,
    }
}

/// What a map shows, in words: cases walked, and for two numeric axes,
/// the values of the second axis walked at each value of the first; for
/// one axis, the values walked; the largest error and the largest applied
/// motor torque over the walked cases, and how many of them had a motor
/// clipped at its limit.
#[must_use]
pub fn map_text(run: &MapRun) -> String {
    let t = &run.table;
    let names = run.sweep.spec.param_columns();
    let status = t.column("status");
    let walked_row = |r: &Vec<String>| status.is_some_and(|c| r[c] == biped_sweep::COMPLETED);
    let num = |r: &Vec<String>, name: &str| t.column(name).and_then(|c| r[c].parse::<f64>().ok());
    let walked = t.rows.iter().filter(|r| walked_row(r)).count();
    let mut o = format!("walks {walked} of {} cases", t.rows.len());
    let largest = |name: &str| {
        t.rows
            .iter()
            .filter(|r| walked_row(r))
            .filter_map(|r| num(r, name))
            .fold(None::<f64>, |m, e| Some(m.map_or(e, |m| m.max(e))))
    };
    // walks with a motor held at its limit, and the longest such time
    let clipped: Vec<f64> = t
        .rows
        .iter()
        .filter(|r| walked_row(r))
        .filter_map(|r| num(r, "at_limit_s"))
        .filter(|c| *c > 0.0)
        .collect();
    let clip_text = match clipped.iter().copied().reduce(f64::max) {
        Some(longest) => {
            format!(", {} of them with a motor at its limit for up to {} s", clipped.len(), sig(longest))
        }
        None if t.column("at_limit_s").is_some() && walked > 0 => {
            ", none with a motor at its limit".to_string()
        }
        None => String::new(),
    };
    match (largest("max_error_mrad"), largest("peak_torque_nm")) {
        (Some(e), Some(tau)) => {
            let _ = write!(
                o,
                " (largest error of those {} mrad, largest applied motor torque {} N m{clip_text})",
                sig(e),
                sig(tau)
            );
        }
        (Some(e), None) => {
            let _ = write!(o, " (largest error of those {} mrad)", sig(e));
        }
        _ => {}
    }
    match grouped(t, &names, &walked_row) {
        Some(g) if names.len() == 1 => {
            let _ = write!(o, "; walked at {g}");
        }
        Some(g) => {
            let _ = write!(o, "; walked at {g} (nowhere else)");
        }
        None => {}
    }
    if let Some(envelope) = envelope_text(run) {
        let _ = write!(o, "; {envelope}");
    }
    let falls = falls(run);
    if !falls.is_empty() {
        let list: Vec<String> = falls.iter().map(|(kind, n)| format!("{n} {kind}")).collect();
        let _ = write!(o, "; the falls: {}", list.join(", "));
    }
    if let Some(steps) = steps_text(run) {
        let _ = write!(o, "; {steps}");
    }
    if let Some(zmp) = step_zmp_text(run) {
        let _ = write!(o, "; {zmp}");
    }
    if let Some(outside) = outside_text(run) {
        let _ = write!(o, "; {outside}");
    }
    if let Some(bound) = capture_text(run) {
        let _ = write!(o, "; {bound}");
    }
    o
}

/// Which of a pushed map's cases the plan's pendulum could capture at all
/// (the results' [`crate::CaptureSummary`] columns: in place, or with the
/// best step of the map's grid if it has one): the falls beyond it no
/// response of the pendulum's kind walks, and a walk beyond it did more
/// than the pendulum can. `None` for a map without the bound's values.
fn capture_text(run: &MapRun) -> Option<String> {
    let t = &run.table;
    let stepping = run.sweep.base.settings.replan.as_ref().and_then(|r| r.capture.as_ref()?.step.as_ref());
    let column = t.column(if stepping.is_some() { "step_capture_mm" } else { "capture_mm" })?;
    let status = t.column("status")?;
    let margin = |r: &Vec<String>| r[column].parse::<f64>().unwrap_or(f64::NAN);
    let rows: Vec<&Vec<String>> = t.rows.iter().filter(|r| margin(r).is_finite()).collect();
    if rows.is_empty() {
        return None;
    }
    let names = run.sweep.spec.param_columns();
    let out = |r: &Vec<String>| margin(r) < 0.0;
    let fell = |r: &Vec<String>| r[status].starts_with("fell");
    let walked = |r: &Vec<String>| r[status] == biped_sweep::COMPLETED;
    let count = |keep: &dyn Fn(&Vec<String>) -> bool| rows.iter().filter(|r| keep(r)).count();
    let (falls, lost, done) = (count(&fell), count(&|r| fell(r) && out(r)), count(&|r| walked(r) && out(r)));
    let how = match stepping {
        Some(st) if st.lift_after > 0.0 => format!(
            "and one step of the grid decided at the onset (in a double support at the lift-off, or lifting {} s \
             after the onset)",
            sig(st.lift_after)
        ),
        Some(_) => {
            "and one step of the grid decided at the onset (at the lift-off in a double support)".into()
        }
        None => "and the plan's footholds and timing".into(),
    };
    let mut o = format!(
        "the plan's pendulum, its centre of pressure anywhere in the support from the onset on {how}, "
    );
    let lost_at = grouped(t, &names, &|r| fell(r) && out(r)).filter(|_| lost > 0);
    match (falls, lost_at) {
        (0, _) => o.push_str("has no fall to capture"),
        (_, None) => {
            let _ = write!(o, "captures all {falls} falls");
        }
        (_, Some(g)) if lost == falls => {
            let _ = write!(o, "cannot capture any of the {falls} falls ({g})");
        }
        (_, Some(g)) => {
            let _ = write!(
                o,
                "cannot capture {lost} of the {falls} falls ({g}) and captures the other {}",
                falls - lost
            );
        }
    }
    match grouped(t, &names, &|r| walked(r) && out(r)) {
        Some(g) if done > 0 => {
            let are = if done == 1 { "walk is" } else { "walks are" };
            let _ = write!(o, "; {done} {are} beyond it ({g})");
        }
        _ => o.push_str("; no walk is beyond it"),
    }
    // the same pendulum with any one step within the legs' reach
    if let Some(reach) = t.column("reach_capture_mm").filter(|_| falls > 0) {
        let limit = |r: &Vec<String>| r[reach].parse::<f64>().unwrap_or(f64::NAN);
        let earliest = crate::summary::limit_earliest(&run.sweep.base);
        let beyond = |r: &Vec<String>| fell(r) && limit(r) < 0.0;
        let n = rows.iter().filter(|r| beyond(r)).count();
        let _ = write!(
            o,
            "; with any one step within the legs' reach instead (the swing foot lifting at the onset and \
             landing from {} s after it on), ",
            sig(earliest)
        );
        match grouped(t, &names, &beyond).filter(|_| n > 0) {
            Some(g) => {
                let _ = write!(o, "it cannot capture {n} of the {falls} falls ({g})");
            }
            None => {
                let _ = write!(o, "it captures all {falls} falls");
            }
        }
    }
    // the same pendulum in place on both feet flat in the double supports
    if let Some(flat) = t.column("flat_capture_mm").filter(|_| falls > 0) {
        let bound = |r: &Vec<String>| r[flat].parse::<f64>().unwrap_or(f64::NAN);
        let captured = |r: &Vec<String>| fell(r) && bound(r) >= 0.0;
        let n = rows.iter().filter(|r| captured(r)).count();
        let _ = write!(
            o,
            "; in place, with both feet flat in every double support instead (from the rear heel to the front \
             toe: a contact mode the plan does not have), "
        );
        match grouped(t, &names, &captured).filter(|_| n > 0) {
            Some(g) => {
                let _ = write!(o, "it captures {n} of the {falls} falls ({g})");
            }
            None => {
                let _ = write!(o, "it captures none of the {falls} falls");
            }
        }
    }
    Some(o)
}

/// Which walks of a map with re-planning were re-planned with the planned
/// CoP outside the support (the `replan_min_margin_mm` column: a force
/// re-plan is accepted whatever its margin, and the support guard then
/// holds the real CoP in the support against the plan). `None` for a map
/// without re-planning or without walks.
fn outside_text(run: &MapRun) -> Option<String> {
    run.sweep.base.settings.replan.as_ref()?;
    let t = &run.table;
    let (status, margin) = (t.column("status")?, t.column("replan_min_margin_mm")?);
    let walks: Vec<&Vec<String>> = t.rows.iter().filter(|r| r[status] == biped_sweep::COMPLETED).collect();
    if walks.is_empty() {
        return None;
    }
    let outside: Vec<f64> =
        walks.iter().filter_map(|r| r[margin].parse::<f64>().ok()).filter(|m| *m < 0.0).collect();
    Some(match outside.iter().copied().reduce(f64::min) {
        None => "every walk's re-plans kept the planned CoP inside the support".to_string(),
        Some(least) => format!(
            "{} of the {} walks {} re-planned with the planned CoP outside the support (by up to {} mm)",
            outside.len(),
            walks.len(),
            if outside.len() == 1 { "was" } else { "were" },
            sig(-least)
        ),
    })
}

/// Why a step-adjustment map's falls were not saved by a step, from the
/// results' [`crate::StepSummary`] columns: how many fell without a step
/// search, after refused searches only (and how close their best
/// candidate came to the search's margin, how many had candidates out of
/// reach), and after a step taken. `None` for a map without step
/// adjustment or without falls.
fn steps_text(run: &MapRun) -> Option<String> {
    let step = run.sweep.base.settings.replan.as_ref()?.capture.as_ref()?.step.as_ref()?;
    let t = &run.table;
    let (searches, taken, best, reach) = (
        t.column("step_searches")?,
        t.column("steps_taken")?,
        t.column("step_best_margin_mm")?,
        t.column("step_out_of_reach")?,
    );
    let status = t.column("status")?;
    let num = |r: &Vec<String>, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
    let fell: Vec<&Vec<String>> = t.rows.iter().filter(|r| r[status].starts_with("fell")).collect();
    if fell.is_empty() {
        return None;
    }
    let unsearched = fell.iter().filter(|r| !(num(r, searches) > 0.0)).count();
    let after_step = fell.iter().filter(|r| num(r, taken) > 0.0).count();
    let refused: Vec<&&Vec<String>> =
        fell.iter().filter(|r| num(r, searches) > 0.0 && !(num(r, taken) > 0.0)).collect();
    let mut o = format!(
        "of the {} falls, {unsearched} without a step search, {} after refused step searches only",
        fell.len(),
        refused.len()
    );
    let margins: Vec<f64> = refused.iter().map(|r| num(r, best)).filter(|m| m.is_finite()).collect();
    if let Some((lo, hi)) = extent(&margins) {
        let range = span(lo, hi);
        let _ = write!(
            o,
            " (their best candidate's planned CoP {range} mm inside the support, short of the {} mm asked",
            sig(step.min_margin * 1e3)
        );
        // the closest miss, named by its parameters (the first on ties)
        let closest = refused.iter().filter(|r| num(r, best) == hi).map(|r| run.label(&run.key(r))).next();
        if let Some(name) = closest.filter(|_| refused.len() > 1) {
            let _ = write!(o, "; the closest {name}");
        }
        let far = refused.iter().filter(|r| num(r, reach) > 0.0).count();
        let _ = write!(o, "; {far} of them with candidates out of the legs' reach)");
    }
    let _ = write!(o, ", {after_step} after a step taken");
    Some(o)
}

/// What the steps a step-adjustment map took asked of the whole body (the
/// `step_zmp_margin_mm` and `step_min_normal` columns): the planned
/// full-model centre of pressure's margin and the least planned vertical
/// ground force (a fraction of the weight), over the cases with a step
/// taken, walks and falls apart. The search judged those steps by the
/// pendulum's centre of pressure (`min_margin` inside), which does not see
/// the swing leg's inertia. A margin of metres comes with a vertical force
/// near zero: the text gives both, so that it reads as a plan lifting the
/// robot off, not a CoP metres away. With the `step_capture_zmp_mm`
/// column it also says, over every step the searches accepted (not only
/// those taken), the best full-model margin per case and in how many cases
/// some step that captures was one the whole body could follow. `None`
/// for a map without step adjustment or without a step taken.
fn step_zmp_text(run: &MapRun) -> Option<String> {
    let step = run.sweep.base.settings.replan.as_ref()?.capture.as_ref()?.step.as_ref()?;
    let t = &run.table;
    let (status, zmp) = (t.column("status")?, t.column("step_zmp_margin_mm")?);
    let normal = t.column("step_min_normal");
    let value = |r: &Vec<String>, c: usize| r[c].parse::<f64>().unwrap_or(f64::NAN);
    // (a step whose plan needs the ground to pull has the margin −∞)
    let stepped: Vec<&Vec<String>> = t.rows.iter().filter(|r| !value(r, zmp).is_nan()).collect();
    if stepped.is_empty() {
        return None;
    }
    let (walks, falls): (Vec<&Vec<String>>, Vec<&Vec<String>>) =
        stepped.iter().partition(|r| r[status] == biped_sweep::COMPLETED);
    let ranges = |c: usize, unit: &str| {
        let mut parts = Vec::new();
        for (rows, what) in [(&walks, "walk"), (&falls, "fall")] {
            let values: Vec<f64> = rows.iter().map(|r| value(r, c)).filter(|v| !v.is_nan()).collect();
            let Some((lo, hi)) = extent(&values) else { continue };
            let what = if rows.len() == 1 { what.to_string() } else { format!("{what}s") };
            parts.push(format!("{} {what} {}{unit}", rows.len(), span(lo, hi)));
        }
        parts.join("; ")
    };
    let mut o = format!(
        "the steps taken planned a full-model centre of pressure (the reference's multibody ZMP and the \
         push's shift) whose least margin in the support was, in the cases with a step, {} (negative: \
         outside)",
        ranges(zmp, " mm")
    );
    if let Some(n) = normal {
        let pulling = stepped.iter().filter(|r| value(r, n) <= 0.0).count();
        let _ = write!(
            o,
            ", and a least vertical ground force of {} of the weight (where it nears zero the margin is a \
             moment over a vanishing force, metres outside: a plan lifting the robot off the floor; {pulling} \
             of the {} asked the ground to pull)",
            ranges(n, ""),
            stepped.len()
        );
    }
    let _ = write!(
        o,
        ", where the search asked the pendulum's centre of pressure for {} mm inside",
        sig(step.min_margin * 1e3)
    );
    if let Some(c) = t.column("step_capture_zmp_mm") {
        let inside = stepped.iter().filter(|r| value(r, c) >= 0.0).count();
        let _ = write!(
            o,
            "; of every step the searches accepted (the whole grid's, not only those taken), the best \
             full-model margin was, per case, {} ({inside} of the {} cases had one inside the support: a step \
             that captures and that the whole body could follow)",
            ranges(c, " mm"),
            stepped.len()
        );
    }
    Some(o)
}

/// Where a push map's claim holds, for a map over a horizontal push force
/// (an axis `disturbances[i].force[0]`) and one other parameter (the
/// onset): for each direction of the push, the largest force up to which
/// every force of that direction walked at every value of the other
/// parameter, the next force of the map and where it did not walk, and the
/// largest force walked anywhere and where. `None` for a map without such
/// a force axis or with more or fewer than two axes.
fn envelope_text(run: &MapRun) -> Option<String> {
    let axes = &run.sweep.spec.axes;
    let names = run.sweep.spec.param_columns();
    let is_force = |p: &str| p.starts_with("disturbances[") && p.ends_with("].force[0]");
    let fi = axes.iter().position(|a| is_force(&a.path)).filter(|_| axes.len() == 2)?;
    let other = [names[1 - fi].clone()];
    let t = &run.table;
    let (fc, status) = (t.column(&names[fi])?, t.column("status")?);
    let force = |r: &Vec<String>| r[fc].parse::<f64>().ok();
    let walked = |r: &Vec<String>| r[status] == biped_sweep::COMPLETED;
    let mut parts = Vec::new();
    for (dir, sign) in [("forward", 1.0), ("backward", -1.0)] {
        let mut mags: Vec<f64> =
            t.rows.iter().filter_map(force).filter(|f| f * sign > 0.0).map(|f| f * sign).collect();
        mags.sort_by(f64::total_cmp);
        mags.dedup();
        let at = |m: f64| move |r: &Vec<String>| force(r) == Some(sign * m);
        let everywhere = |m: f64| t.rows.iter().filter(|r| at(m)(r)).all(walked);
        let k = mags.iter().take_while(|m| everywhere(**m)).count();
        let Some(&largest) = mags.last() else { continue };
        let mut o = match k {
            0 => format!("{dir} pushes: none walked at every {} of the map", other[0]),
            _ if k == mags.len() => {
                parts.push(format!(
                    "{dir} pushes: every one (up to {} N) walked at every {} of the map",
                    sig(largest),
                    other[0]
                ));
                continue;
            }
            _ => format!(
                "{dir} pushes: every one up to {} N walked at every {} of the map",
                sig(mags[k - 1]),
                other[0]
            ),
        };
        let next = mags[k];
        if let Some(g) = grouped(t, &other, &|r| at(next)(r) && !walked(r)) {
            let _ = write!(o, ", {} N not at {g}", sig(next));
        }
        match mags.iter().rev().copied().find(|&m| t.rows.iter().any(|r| at(m)(r) && walked(r))) {
            Some(top) if top > next => {
                if let Some(g) = grouped(t, &other, &|r| at(top)(r) && walked(r)) {
                    let _ = write!(o, "; the largest walked, {} N, at {g}", sig(top));
                }
            }
            Some(_) => {}
            None => o = format!("{dir} pushes: none walked"),
        }
        parts.push(o);
    }
    (!parts.is_empty()).then(|| parts.join("; "))
}

/// The least and the largest of `values` (`None` if there are none).
fn extent(values: &[f64]) -> Option<(f64, f64)> {
    Some((values.iter().copied().reduce(f64::min)?, values.iter().copied().reduce(f64::max)?))
}

/// A range of values in the report's words: `lo`, or `from lo to hi`.
fn span(lo: f64, hi: f64) -> String {
    if lo == hi { sig(lo) } else { format!("from {} to {}", sig(lo), sig(hi)) }
}

/// The map's falls by kind (the fall reason of each case's status, without
/// its numbers), most frequent first, ties by name.
#[must_use]
pub fn falls(run: &MapRun) -> Vec<(String, usize)> {
    let t = &run.table;
    let Some(status) = t.column("status") else { return Vec::new() };
    let mut kinds: Vec<(String, usize)> = Vec::new();
    for r in &t.rows {
        let Some(kind) = fall_kind(&r[status]) else { continue };
        match kinds.iter_mut().find(|(k, _)| *k == kind) {
            Some((_, n)) => *n += 1,
            None => kinds.push((kind, 1)),
        }
    }
    kinds.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    kinds
}

/// The kind of fall a case's status names (`fell at 0.801 s: missed
/// contact: no toe touchdown 0.101 s after …` → `missed contact: no toe
/// touchdown`): the reason up to its first parenthesis, `=` or number.
/// `None` for a case that walked.
fn fall_kind(status: &str) -> Option<String> {
    let reason = status.strip_prefix("fell at ")?.split_once(": ")?.1;
    let mut words = Vec::new();
    for w in reason.split_whitespace() {
        if w.starts_with('(') || w == "=" || w.trim_end_matches(',').parse::<f64>().is_ok() {
            break;
        }
        words.push(w);
    }
    Some(words.join(" ").trim_end_matches([':', ',']).to_string())
}

/// Runs every map of `dir` (and, for a map whose base controller is the
/// base of a tuning in `tuned`, the map again with the tuned gains), writes
/// each one's CSV under `out/maps/` and its summary figure under
/// `out/figures/`, and returns the report's "Maps" section and the runs.
pub fn write_maps(
    dir: &Path,
    out: &Path,
    cycles: Option<usize>,
    tuned: &[TunedGains],
    written: &mut Vec<PathBuf>,
) -> Result<(String, Vec<MapRun>), StudyError> {
    let mut runs = Vec::new();
    let jobs = rayon::current_num_threads().clamp(1, biped_sweep::MAX_JOBS);
    let mut o = String::new();
    for spec in map_specs(dir)? {
        let plain = run_map(&spec, &out.join("maps"), cycles, jobs)?;
        let mut variants = vec![];
        for t in tuned.iter().filter(|t| t.provenance.base == plain.sweep.base.controller) {
            variants.push((run_map_with(&spec, &out.join("maps"), cycles, jobs, Some(t))?, Some(t)));
        }
        for (run, t) in std::iter::once((plain, None)).chain(variants) {
            written.push(run.csv.clone());
            if run.layered() {
                // reported under "Beyond the paper" (beyond_text)
                if let Some(fig) = run.figure() {
                    let svg = out.join("figures").join(format!("map-{}.svg", run.stem()));
                    crate::reproduce::write_file(&svg, &fig.to_svg(), written)?;
                }
                runs.push(run);
                continue;
            }
            let stem = run.stem();
            let mut figure = String::new();
            if let Some(fig) = run.figure() {
                let svg = out.join("figures").join(format!("map-{stem}.svg"));
                crate::reproduce::write_file(&svg, &fig.to_svg(), written)?;
                figure = format!(" ([figure](figures/map-{stem}.svg))");
            }
            let base = &run.sweep.base;
            let axes: Vec<String> =
                run.sweep.spec.axes.iter().map(|a| format!("`{}` {}", a.path, a.values)).collect();
            let controller = base.study.as_ref().map_or(base.name.as_str(), |t| t.controller.as_str());
            let gains = match t {
                Some(t) => format!("tuned gains of `{}`", t.provenance.spec),
                None => "default gains".into(),
            };
            let _ = writeln!(
                o,
                "- **{stem}** — {controller}, {gains} (base `{}`) over {}: {}{figure}.",
                base.name,
                axes.join(" × "),
                map_text(&run)
            );
            runs.push(run);
        }
    }
    Ok((o, runs))
}

#[cfg(test)]
mod tests {
    use super::{fall_kind, layer_label, ranges};

    #[test]
    fn layer_labels_run_from_a_to_z_then_on_in_two_letters() {
        let labels: Vec<String> = [0, 1, 25, 26, 27, 51, 52, 701, 702].into_iter().map(layer_label).collect();
        assert_eq!(labels, ["A", "B", "Z", "AA", "AB", "AZ", "BA", "ZZ", "AAA"]);
    }

    #[test]
    fn walked_values_become_ranges() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(ranges(&v, &[true, true, false, true, false]), "1.00…2.00, 4.00");
        assert_eq!(ranges(&v, &[false; 5]), "none");
        assert_eq!(ranges(&v, &[true; 5]), "1.00…5.00");
    }

    #[test]
    fn fall_kinds_drop_the_numbers() {
        let kind = |s: &str| fall_kind(s).unwrap();
        assert_eq!(
            kind("fell at 0.801 s: missed contact: no toe touchdown 0.101 s after the plan's instant"),
            "missed contact: no toe touchdown"
        );
        assert_eq!(kind("fell at 2.174 s: runaway of theta1 (error 1.001 rad)"), "runaway of theta1");
        assert_eq!(
            kind("fell at 0.704 s: tipping (centre of pressure -0.0527 m outside [-0.05, 0.15] m)"),
            "tipping"
        );
        assert_eq!(
            kind("fell at 0.21 s: torque blow-up: tau2 = -5.218e2 N m commanded"),
            "torque blow-up: tau2"
        );
        assert_eq!(
            kind("fell at 3.5 s: the swing toe touched the floor (scuff)"),
            "the swing toe touched the floor"
        );
        assert_eq!(fall_kind("completed"), None);
    }
}

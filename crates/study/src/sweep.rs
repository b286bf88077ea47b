//! Parameter sweeps over scenarios (`cargo xtask sweep`): a
//! [`biped_sweep::SweepSpec`] whose `base` is a scenario file, every case
//! a modified scenario run to its [`Summary`].

use crate::{CaptureSummary, Prepared, Scenario, StepSummary, StudyError, Summary};
use biped_plot::{Axes, Figure, Heatmap, Series, Style};
use biped_sweep::{Case, CaseResult, SweepSpec, Table};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A sweep ready to run: its spec, base scenario and cases.
#[derive(Debug)]
pub struct Sweep {
    /// The spec file.
    pub path: PathBuf,
    /// The spec.
    pub spec: SweepSpec,
    /// The base scenario (resolved).
    pub base: Scenario,
    /// The base scenario's file.
    pub base_path: PathBuf,
    /// Every case.
    pub cases: Vec<Case>,
    /// Prepared plans, shared by the cases with the same plan (a few at
    /// most: sweeps over gait parameters prepare each case).
    plans: Mutex<Vec<Prepared>>,
}

/// How many distinct plans a sweep keeps prepared.
const PLAN_CACHE: usize = 8;

/// The colour of the cases that walked in the sweep line plots.
const WALKED: biped_plot::Rgb = biped_plot::PALETTE[0];

/// The colour of the cases that fell in the sweep line plots.
const FELL: biped_plot::Rgb = biped_plot::Rgb(0xd6, 0x27, 0x28);

fn sweep_error(path: &Path, e: biped_sweep::SweepError) -> StudyError {
    StudyError::Sweep { path: path.to_owned(), message: e.to_string() }
}

impl Sweep {
    /// Reads a sweep spec and its base scenario (relative to the spec).
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let text = biped_config::read_text(path)?;
        let spec = SweepSpec::from_ron(&text).map_err(|e| match e {
            // located like every other RON file: `spec.ron:3:7: …`
            biped_sweep::SweepError::Parse { line, column, message } => {
                StudyError::Config(biped_config::ConfigError::Syntax {
                    path: path.to_owned(),
                    line,
                    column,
                    message,
                })
            }
            e => sweep_error(path, e),
        })?;
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&spec.base);
        Self::from_spec(path, spec, &base_path)
    }

    /// A sweep of `spec` (read from `path`) over the scenario at `base_path`.
    pub(crate) fn from_spec(path: &Path, spec: SweepSpec, base_path: &Path) -> Result<Self, StudyError> {
        let base = Scenario::load(base_path)?;
        let cases = spec.cases().map_err(|e| sweep_error(path, e))?;
        // every case must at least produce a scenario (catches typos in paths up front)
        if let Some(first) = cases.first() {
            biped_sweep::apply(&base, first).map_err(|e| sweep_error(path, e))?;
        }
        let prepared = base.prepare(base_path)?;
        Ok(Sweep {
            path: path.to_owned(),
            spec,
            base,
            base_path: base_path.to_owned(),
            cases,
            plans: Mutex::new(vec![prepared]),
        })
    }

    /// Runs every case on `base` instead of the spec's base scenario (e.g.
    /// with tuned gains applied); `base` keeps the base file's folder for
    /// its relative paths.
    pub fn set_base(&mut self, base: Scenario) -> Result<(), StudyError> {
        if let Some(first) = self.cases.first() {
            biped_sweep::apply(&base, first).map_err(|e| sweep_error(&self.path, e))?;
        }
        let prepared = base.prepare(&self.base_path)?;
        self.base = base;
        self.plans = Mutex::new(vec![prepared]);
        Ok(())
    }

    /// The base plan's duration \[s\].
    pub(crate) fn horizon(&self) -> Result<f64, StudyError> {
        let plans = self.plans.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        match plans.first() {
            Some(p) => Ok(p.plan().duration()),
            None => Ok(self.base.prepare(&self.base_path)?.plan().duration()),
        }
    }

    /// Runs every case over `cycles` gait cycles instead of the base's
    /// (a shorter horizon for tests and benchmarks).
    pub fn set_cycles(&mut self, cycles: usize) -> Result<(), StudyError> {
        self.base.cycles = cycles;
        let prepared = self.base.prepare(&self.base_path)?;
        self.plans = Mutex::new(vec![prepared]);
        Ok(())
    }

    /// The case prepared, sharing a cached plan when it has one.
    fn prepare(&self, scenario: &Scenario) -> Result<Prepared, StudyError> {
        let cached = {
            let plans = self.plans.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
            plans.iter().find(|p| p.same_plan(scenario)).map(|p| p.variant(scenario))
        };
        if let Some(v) = cached {
            return v;
        }
        let fresh = scenario.prepare(&self.base_path)?;
        let mut plans = self.plans.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if plans.len() < PLAN_CACHE {
            plans.push(fresh.clone());
        }
        Ok(fresh)
    }

    /// The metric columns of the results: [`Summary`]'s, then
    /// [`StepSummary`]'s, then [`CaptureSummary`]'s.
    #[must_use]
    pub fn columns() -> Vec<String> {
        Summary::COLUMNS
            .iter()
            .chain(&StepSummary::COLUMNS)
            .chain(&CaptureSummary::COLUMNS)
            .map(|c| (*c).to_owned())
            .collect()
    }

    /// Runs one case: its status (`completed`, `fell: …` or `error: …`)
    /// and summary values.
    #[must_use]
    pub fn run_case(&self, case: &Case) -> CaseResult {
        let n = Self::columns().len();
        let scenario: Scenario = match biped_sweep::apply(&self.base, case) {
            Ok(s) => s,
            Err(e) => return CaseResult::failed(format!("error: {e}"), n),
        };
        let prepared = match self.prepare(&scenario) {
            Ok(p) => p,
            Err(e) => return CaseResult::failed(format!("error: {e}"), n),
        };
        let report = match prepared.run(|_| {}) {
            Ok(r) => r,
            Err(e) => return CaseResult::failed(format!("error: {e}"), n),
        };
        let mut values = Summary::of(&report).values();
        values.extend(StepSummary::of(&report).values());
        values.extend(CaptureSummary::of(&prepared).values());
        match report.outcome {
            biped_sim::Outcome::Completed => CaseResult::completed(values),
            o => CaseResult { status: format!("{o}"), values },
        }
    }
}

/// File extensions of plots and figures: a results file never has one
/// (`--out results.svg` would have its summary plot written over it).
pub const PLOT_EXTENSIONS: [&str; 6] = ["svg", "png", "pdf", "jpg", "jpeg", "html"];

/// Refuses a results path with a plot extension ([`PLOT_EXTENSIONS`]).
pub fn check_results_path(path: &Path) -> Result<(), StudyError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if PLOT_EXTENSIONS.contains(&ext.as_str()) {
        return Err(StudyError::Sweep {
            path: path.to_owned(),
            message: format!(
                "a results file cannot have the plot extension `.{ext}` (its summary plot would overwrite it): \
                 give a `.csv` path"
            ),
        });
    }
    Ok(())
}

/// The first line of a summary plot of the results file named `csv`: how a
/// later run knows the plot is its own to replace.
fn plot_mark(csv: &Path) -> String {
    let name = csv.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    format!("<!-- biped sweep summary plot of {} -->\n", name.replace("--", "- -"))
}

/// Writes the summary figure of `table` (the results in `csv`) next to it
/// as `<csv stem>.svg`, atomically; `None` if the sweep has no summary
/// figure. A file already at that path is replaced only if it is a summary
/// plot of the same results file: anything else is an error, never
/// overwritten.
pub fn write_summary_plot(sweep: &Sweep, table: &Table, csv: &Path) -> Result<Option<PathBuf>, StudyError> {
    check_results_path(csv)?;
    let Some(fig) = summary_figure(sweep, table) else { return Ok(None) };
    let svg = csv.with_extension("svg");
    let mark = plot_mark(csv);
    if svg.exists() {
        let mut head = vec![0; mark.len()];
        let ours = std::fs::File::open(&svg)
            .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut head))
            .is_ok_and(|()| head == mark.as_bytes());
        if !ours {
            return Err(StudyError::Sweep {
                path: svg,
                message: format!(
                    "exists and is not the summary plot of {}: not overwritten (move it away, or write the \
                     results elsewhere with --out)",
                    csv.display()
                ),
            });
        }
    }
    crate::write_atomic(&svg, format!("{mark}{}", fig.to_svg()).as_bytes())?;
    Ok(Some(svg))
}

/// A summary figure of a sweep's results: for one axis, the headline
/// metrics against the parameter (lines); for two axes, heatmaps of the
/// RMS error, the high-frequency torque and the completion over the
/// parameter grid (and of the capture bound of a pushed map, and the time
/// at a motor's limit where a run had one there). `None` for more axes or
/// non-numeric parameters.
#[must_use]
pub fn summary_figure(sweep: &Sweep, table: &Table) -> Option<Figure> {
    let names = sweep.spec.param_columns();
    let num = |row: &Vec<String>, col: usize| row.get(col).and_then(|v| v.parse::<f64>().ok());
    let col = |name: &str| table.column(name);
    let title = format!("sweep {}", sweep.path.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default());
    match names.as_slice() {
        [x] => {
            let xc = col(x)?;
            let mut fig = Figure::new(title).columns(2);
            for (metric, label) in [
                ("rms_error_mrad", "RMS tracking error [mrad]"),
                ("hf_torque_rms_nm", "HF torque RMS [N m]"),
                ("zmp_min_margin_mm", "ZMP margin [mm]"),
                ("t_end_s", "time walked [s]"),
            ] {
                let mc = col(metric)?;
                let status = col("status");
                let fell = |r: &Vec<String>| status.is_some_and(|c| r[c] != biped_sweep::COMPLETED);
                // cases that walked joined by a line (broken at the others);
                // the cases that fell as markers of their own
                let (mut walked, mut fallen) = (Vec::new(), Vec::new());
                for r in &table.rows {
                    let Some(vx) = num(r, xc) else { continue };
                    let v = num(r, mc).unwrap_or(f64::NAN);
                    if fell(r) {
                        walked.push((vx, f64::NAN));
                        fallen.push((vx, v));
                    } else {
                        walked.push((vx, v));
                    }
                }
                // the walked cases also as markers: a lone one draws no line
                let dots: Vec<(f64, f64)> = walked.iter().copied().filter(|p| p.1.is_finite()).collect();
                let mut axes = Axes::new(label, x.as_str(), label)
                    .series(Series::new("walked", walked).style(Style::Line).color(WALKED))
                    .series(Series::new("", dots).style(Style::Markers).color(WALKED));
                if !fallen.is_empty() {
                    axes = axes.series(Series::new("fell", fallen).style(Style::Markers).color(FELL));
                }
                fig = fig.panel(axes);
            }
            Some(fig)
        }
        [x, y] => {
            let (xc, yc) = (col(x)?, col(y)?);
            let mut xs: Vec<f64> = table.rows.iter().filter_map(|r| num(r, xc)).collect();
            let mut ys: Vec<f64> = table.rows.iter().filter_map(|r| num(r, yc)).collect();
            for v in [&mut xs, &mut ys] {
                v.sort_by(f64::total_cmp);
                v.dedup();
            }
            // log-spaced values on a log axis: cells centred on log10 of the value
            let (lx, ly) = (geometric(&xs), geometric(&ys));
            let axis = |v: &[f64], log: bool| -> Vec<f64> {
                v.iter().map(|x| if log { x.log10() } else { *x }).collect()
            };
            let label = |name: &str, log: bool| if log { format!("log10 {name}") } else { name.to_owned() };
            let status = col("status");
            let mut fig = Figure::new(title).columns(3);
            let mut metrics = vec![
                ("rms_error_mrad", "RMS tracking error [mrad]"),
                ("hf_torque_rms_nm", "HF torque RMS [N m]"),
                ("t_end_s", "time walked [s]"),
            ];
            // a pushed map: the capture bound of its pushes (with its
            // grid's best step if it has step adjustment; docs/robust.md)
            let finite = |name: &str| {
                col(name).is_some_and(|c| table.rows.iter().any(|r| num(r, c).is_some_and(f64::is_finite)))
            };
            if finite("step_capture_mm") {
                metrics.push(("step_capture_mm", "capture bound, grid step [mm]"));
            } else if finite("capture_mm") {
                metrics.push(("capture_mm", "capture bound in place [mm]"));
            }
            // and in place on flat feet in the double supports (a contact
            // mode the plan does not have: what it would buy)
            if finite("flat_capture_mm") {
                metrics.push(("flat_capture_mm", "capture bound on flat feet [mm]"));
            }
            // a map whose runs held a motor at its limit: for how long
            if col("at_limit_s")
                .is_some_and(|c| table.rows.iter().any(|r| num(r, c).is_some_and(|v| v > 0.0)))
            {
                metrics.push(("at_limit_s", "time at a motor's limit [s]"));
            }
            for (metric, label_text) in metrics {
                let mc = col(metric)?;
                let mut z = vec![vec![f64::NAN; xs.len()]; ys.len()];
                let mut fell = Vec::new();
                for r in &table.rows {
                    let (Some(vx), Some(vy)) = (num(r, xc), num(r, yc)) else { continue };
                    let ix = xs.iter().position(|v| *v == vx)?;
                    let iy = ys.iter().position(|v| *v == vy)?;
                    z[iy][ix] = num(r, mc).unwrap_or(f64::NAN);
                    if status.is_some_and(|c| r[c] != biped_sweep::COMPLETED) {
                        fell.push((ix, iy));
                    }
                }
                let title =
                    if fell.is_empty() { label_text.to_owned() } else { format!("{label_text} (× fell)") };
                fig = fig.panel(
                    Heatmap::new(title, label(x, lx), label(y, ly), label_text)
                        .data(axis(&xs, lx), axis(&ys, ly), z)
                        .marks(fell),
                );
            }
            Some(fig)
        }
        _ => None,
    }
}

/// Whether sorted distinct values are log-spaced: at least 3, all positive,
/// spanning at least a factor 10, with equal ratios (to 1e-6).
fn geometric(v: &[f64]) -> bool {
    if v.len() < 3 || v[0] <= 0.0 || v[v.len() - 1] / v[0] < 10.0 {
        return false;
    }
    let r = v[1] / v[0];
    v.windows(2).all(|w| ((w[1] / w[0]) / r - 1.0).abs() < 1e-6)
}

#[cfg(test)]
mod tests {
    use super::geometric;

    #[test]
    fn log_spaced_values_are_recognised() {
        assert!(geometric(&[0.1, 1.0, 10.0]));
        assert!(geometric(&[3.162_277_660_168_379_5, 10.0, 31.622_776_601_683_793, 100.0]));
        assert!(!geometric(&[1.0, 2.0, 3.0, 40.0]));
        assert!(!geometric(&[0.0, 1.0, 10.0]));
        assert!(!geometric(&[1.0, 2.0, 4.0])); // a factor 4 only
    }
}

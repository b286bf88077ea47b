//! Gain tuning (`cargo xtask tune`): a particle-swarm search over a
//! controller's gains, every candidate judged on the same robustness set of
//! scenarios and the same declared objective, evaluated through
//! [`biped_sweep`] (parallel, streamed, resumable, bit-identical for any
//! number of jobs). Spec format, objective and resume: `docs/tuning.md`.
//!
//! The search is argmin's particle swarm (SPSO 2011 weights) in the unit
//! cube of the parameters' (linear or log) scales, seeded by the spec
//! (xoshiro256++), with one particle at the base gains. Candidate values
//! are rounded to [`DIGITS`] significant digits before they are run, so the
//! tuned fixture holds short numbers and re-running it gives the recorded
//! results exactly.

use crate::sweep::Sweep;
use crate::{Scenario, StudyError, Summary};
use argmin::core::{CostFunction, Error as ArgminError, Executor, PopulationState};
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use biped_sweep::{Axis, Case, Combine, RunOptions, SweepSpec, Table};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Significant digits of every candidate value.
pub const DIGITS: usize = 3;

/// The most particles and iterations of a search (fixed).
pub const MAX_PARTICLES: usize = 256;
/// The most iterations of a search (fixed).
pub const MAX_ITERATIONS: usize = 1000;

/// A tuning spec (`fixtures/tuning/<name>.ron`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSpec {
    /// The base scenario (relative to the spec): robot, gait, horizon,
    /// settings and the controller whose gains are tuned.
    pub base: String,
    /// The robustness set: axes applied to the base (their product, as in a
    /// sweep), e.g. model error × push. Every candidate runs every case.
    pub cases: Vec<Axis>,
    /// The tuned parameters.
    pub parameters: Vec<Parameter>,
    /// How candidates are ranked.
    #[serde(default)]
    pub objective: Objective,
    /// The search.
    pub search: Search,
    /// The tuned controller file written (relative to the spec); its
    /// provenance goes beside it as `<stem>.provenance.ron`.
    pub output: String,
}

/// One tuned parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Dotted path into the scenario (e.g. `controller.sliding_mode.lambda`,
    /// `settings.blend`), as in a sweep axis.
    pub path: String,
    /// Short name (column header).
    pub name: String,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Search scale (default linear).
    #[serde(default)]
    pub scale: Scale,
}

/// How a parameter's range is searched.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Evenly.
    #[default]
    Linear,
    /// Evenly in the logarithm (`min > 0`).
    Log,
}

/// The declared objective (smaller is better):
///
/// `J = P Σ_fell (2 − t_fell/T) + max_walked e_max + w max_walked HF`
///
/// with `T` the plan's duration, `e_max` the largest tracking error of a
/// case \[mrad\] and `HF` its high-frequency torque RMS [N·m], both over the
/// cases that walked. A fall costs between `P` and `2P` (less the later it
/// happens), so with `P` larger than any walking error a candidate that
/// walks more cases always ranks first; then tracking and chattering trade
/// at `w` mrad per N·m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Objective {
    /// `P` \[mrad\]: the cost of a fall (default 1000: 1 rad).
    pub fall_penalty: f64,
    /// `w` [mrad per N·m] (default 10).
    pub chattering_weight: f64,
}

impl Default for Objective {
    fn default() -> Self {
        Objective { fall_penalty: 1000.0, chattering_weight: 10.0 }
    }
}

/// The particle swarm's size and length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Search {
    /// Particles (candidates per iteration), 2 to [`MAX_PARTICLES`].
    pub particles: usize,
    /// Iterations after the initial swarm, 0 to [`MAX_ITERATIONS`].
    pub iterations: usize,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
}

/// A candidate's score on the robustness set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// The objective `J`.
    pub cost: f64,
    /// Cases that did not walk (fell or could not run).
    pub fell: usize,
    /// Cases run.
    pub cases: usize,
    /// Largest tracking error over the cases that walked \[mrad\] (0 if none).
    pub max_error_mrad: f64,
    /// Largest HF torque RMS over the cases that walked [N·m] (0 if none).
    pub hf_torque_rms_nm: f64,
}

/// One case of the robustness set as the tuned gains run it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseRecord {
    /// The case's robustness parameters (canonical JSON, as in a sweep).
    pub params: String,
    /// `completed` or why not.
    pub status: String,
    /// Largest tracking error \[mrad\].
    pub max_error_mrad: f64,
    /// HF torque RMS [N·m].
    pub hf_torque_rms_nm: f64,
}

/// Where a tuned controller came from (`<stem>.provenance.ron`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The spec, as given to `cargo xtask tune`.
    pub spec: String,
    /// `biped_sweep::fnv1a_hex` of the spec file's bytes (a changed spec makes the tuned
    /// gains stale).
    pub spec_hash: String,
    /// The base scenario's controller, untuned (scenarios with this
    /// controller get the tuned variant in the study).
    pub base: biped_control::ControllerParams,
    /// The spec's objective.
    pub objective: Objective,
    /// The search.
    pub search: Search,
    /// The tuned values, `(path, value)`, applied to a scenario of the
    /// base's controller to run it with the tuned gains.
    pub set: Vec<(String, f64)>,
    /// The tuned gains' score.
    pub tuned: Score,
    /// The base gains' score on the same set.
    pub default: Score,
    /// Candidates evaluated (distinct gain sets).
    pub candidates: usize,
    /// Simulations run (candidates × cases).
    pub runs: usize,
    /// Every case of the set with the tuned gains.
    pub cases: Vec<CaseRecord>,
}

impl biped_core::Validate for TuneSpec {
    fn validate(&self) -> Result<(), biped_core::ParamError> {
        use biped_core::ParamError;
        let s = &self.search;
        if !(2..=MAX_PARTICLES).contains(&s.particles) {
            return Err(ParamError::new("search.particles", s.particles, format!("2 to {MAX_PARTICLES}")));
        }
        if s.iterations > MAX_ITERATIONS {
            return Err(ParamError::new("search.iterations", s.iterations, format!("0 to {MAX_ITERATIONS}")));
        }
        let o = &self.objective;
        if !(o.fall_penalty.is_finite() && o.fall_penalty > 0.0) {
            return Err(ParamError::new(
                "objective.fall_penalty",
                o.fall_penalty,
                "a positive number [mrad]",
            ));
        }
        if !(o.chattering_weight.is_finite() && o.chattering_weight >= 0.0) {
            return Err(ParamError::new(
                "objective.chattering_weight",
                o.chattering_weight,
                "a finite number ≥ 0",
            ));
        }
        if self.parameters.is_empty() {
            return Err(ParamError::new("parameters", "[]", "at least one tuned parameter"));
        }
        for (i, p) in self.parameters.iter().enumerate() {
            let field = |f: &str| format!("parameters[{i}].{f}");
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(ParamError::new(
                    field("max"),
                    p.max,
                    format!("finite and larger than min = {}", p.min),
                ));
            }
            if p.scale == Scale::Log && !(p.min > 0.0) {
                return Err(ParamError::new(field("min"), p.min, "positive on a log scale"));
            }
            if self.parameters[..i].iter().any(|q| q.path == p.path || q.name == p.name) {
                return Err(ParamError::new(
                    field("path"),
                    &p.path,
                    "each parameter once, with its own name",
                ));
            }
        }
        Ok(())
    }
}

/// `x` rounded to `digits` significant decimal digits (the nearest double to
/// the decimal).
#[must_use]
pub fn round_sig(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.*e}", digits.saturating_sub(1)).parse().unwrap_or(x)
}

impl Parameter {
    /// The value at `u` in `[0, 1]` (rounded to [`DIGITS`], within the range).
    #[must_use]
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let v = match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        };
        round_sig(v, DIGITS).clamp(self.min, self.max)
    }

    /// The position in `[0, 1]` of `v` (clamped).
    #[must_use]
    pub fn position(&self, v: f64) -> f64 {
        let u = match self.scale {
            Scale::Linear => (v - self.min) / (self.max - self.min),
            Scale::Log => (v / self.min).ln() / (self.max / self.min).ln(),
        };
        u.clamp(0.0, 1.0)
    }
}

/// What the search reports after each batch of candidates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchReport {
    /// Batch number (0: the base gains, 1: the initial swarm, then one per
    /// iteration).
    pub batch: usize,
    /// Batches in all.
    pub batches: usize,
    /// Simulations of this batch already in its file (resume).
    pub skipped: usize,
    /// The best score so far.
    pub best: Score,
}

/// How to run a tuning.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TuneOptions {
    /// Worker threads.
    pub jobs: usize,
    /// Keep the evaluations already in `out` and run only the missing ones.
    pub resume: bool,
    /// Folder of the streamed evaluations (`batch-NNNN.csv`) and the
    /// history (`history.csv`).
    pub out: PathBuf,
}

/// The result of a tuning.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// The tuned values, one per parameter.
    pub values: Vec<f64>,
    /// The provenance written beside the tuned controller.
    pub provenance: Provenance,
    /// The tuned controller file and its provenance file.
    pub written: Vec<PathBuf>,
}

/// A tuning spec ready to run.
#[derive(Debug)]
pub struct Tuning {
    /// The spec file.
    pub path: PathBuf,
    /// The spec.
    pub spec: TuneSpec,
    spec_hash: String,
    /// The base scenario and the robustness set's cases (the base gains).
    sweep: Sweep,
    /// The base plan's duration \[s\].
    horizon: f64,
}

fn invalid(path: &Path, field: &str, value: impl std::fmt::Display, allowed: &str) -> StudyError {
    StudyError::Sweep {
        path: path.to_owned(),
        message: format!("field `{field}`: {value} is not allowed: {allowed}"),
    }
}

impl Tuning {
    /// Reads a spec and its base scenario, and checks every parameter path
    /// and range against the base.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let text = biped_config::read_text(path)?;
        let spec: TuneSpec = biped_config::parse(&text, path)?;
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&spec.base);
        let robust =
            SweepSpec { base: spec.base.clone(), combine: Combine::Product, axes: spec.cases.clone() };
        let sweep = Sweep::from_spec(path, robust, &base_path)?;
        let horizon = sweep.horizon()?;
        let tuning = Tuning {
            path: path.to_owned(),
            spec_hash: biped_sweep::fnv1a_hex(text.as_bytes()),
            spec,
            sweep,
            horizon,
        };
        // every parameter path must take a number in the base (catches typos before any run)
        let mid: Vec<f64> = tuning.spec.parameters.iter().map(|p| p.value(0.5)).collect();
        for case in tuning.cases_of(&mid, 0) {
            biped_sweep::apply(tuning.base(), &case).map_err(|e| StudyError::Sweep {
                path: path.to_owned(),
                message: format!("a parameter does not fit the base scenario: {e}"),
            })?;
        }
        Ok(tuning)
    }

    /// The base scenario (resolved).
    #[must_use]
    pub fn base(&self) -> &Scenario {
        &self.sweep.base
    }

    /// The robustness set's size.
    #[must_use]
    pub fn case_count(&self) -> usize {
        self.sweep.cases.len()
    }

    /// The cases of candidate `values`, indexed from `first`.
    fn cases_of(&self, values: &[f64], first: usize) -> Vec<Case> {
        let gains: Vec<(String, Value)> =
            self.spec.parameters.iter().zip(values).map(|(p, &v)| (p.path.clone(), Value::from(v))).collect();
        self.sweep
            .cases
            .iter()
            .map(|c| {
                Case::new(first + c.index, c.params.iter().cloned().chain(gains.iter().cloned()).collect())
            })
            .collect()
    }

    /// The parameter columns of the evaluation files: the robustness axes,
    /// then (except for the base gains) the tuned parameters.
    fn param_columns(&self, gains: bool) -> Vec<String> {
        let tuned = self.spec.parameters.iter().filter(|_| gains).map(|p| p.name.clone());
        self.spec
            .cases
            .iter()
            .map(|a| a.name.clone().unwrap_or_else(|| a.path.clone()))
            .chain(tuned)
            .collect()
    }

    /// The base gains' values at the parameters' paths, where they are
    /// numbers within range (else `None`: the base is scored unmodified).
    fn base_values(&self) -> Option<Vec<f64>> {
        let doc = serde_json::to_value(self.base()).ok()?;
        self.spec
            .parameters
            .iter()
            .map(|p| biped_sweep::value_at(&doc, &p.path)?.as_f64().filter(|x| (p.min..=p.max).contains(x)))
            .collect()
    }

    /// Scores rows of one candidate (in robustness order).
    fn score(&self, rows: &[(String, Vec<f64>)]) -> Score {
        let col = |name: &str| Summary::column(name).unwrap_or(0);
        let (t_end, err, hf) = (col("t_end_s"), col("max_error_mrad"), col("hf_torque_rms_nm"));
        let o = &self.spec.objective;
        let (mut fell, mut penalty, mut e, mut h) = (0, 0.0, 0.0_f64, 0.0_f64);
        for (status, v) in rows {
            if status == biped_sweep::COMPLETED {
                e = e.max(v[err]);
                h = h.max(v[hf]);
            } else {
                fell += 1;
                let t = if v[t_end].is_finite() { v[t_end] } else { 0.0 };
                penalty += o.fall_penalty * (2.0 - (t / self.horizon).clamp(0.0, 1.0));
            }
        }
        Score {
            cost: penalty + e + o.chattering_weight * h,
            fell,
            cases: rows.len(),
            max_error_mrad: e,
            hf_torque_rms_nm: h,
        }
    }

    /// Runs `cases` into `file` (resuming if asked) and returns each case's
    /// status and values by id, and how many were already there.
    fn evaluate(
        &self,
        cases: &[Case],
        file: &Path,
        options: &TuneOptions,
    ) -> Result<(Rows, usize), StudyError> {
        let run_options = RunOptions {
            jobs: options.jobs,
            resume: options.resume,
            shard: None,
            param_columns: Some(
                self.param_columns(cases.first().is_some_and(|c| c.params.len() > self.spec.cases.len())),
            ),
        };
        let sweep_err =
            |e: biped_sweep::SweepError| StudyError::Sweep { path: file.to_owned(), message: e.to_string() };
        let summary = biped_sweep::run(
            cases,
            &Sweep::columns(),
            file,
            &run_options,
            |c| self.sweep.run_case(c),
            |_| {},
        )
        .map_err(sweep_err)?;
        let table = biped_sweep::read_results(file).map_err(sweep_err)?;
        Ok((rows_by_id(&table), summary.skipped))
    }

    /// Runs the search; writes the evaluations and history under
    /// `options.out`, the tuned controller to the spec's `output` and its
    /// provenance beside it. `report` is called after every batch.
    pub fn run(
        &self,
        options: &TuneOptions,
        report: impl Fn(&BatchReport) + Sync,
    ) -> Result<TuneResult, StudyError> {
        let dir = &options.out;
        std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.clone(), source })?;
        let s = self.spec.search;
        let batches = s.iterations + 2;
        // batch 0: the base gains, unmodified
        let base_cases = &self.sweep.cases;
        let (rows, skipped) = self.evaluate(base_cases, &dir.join("batch-0000.csv"), options)?;
        let default = self.score(&ordered_rows(base_cases, &rows));
        report(&BatchReport { batch: 0, batches, skipped, best: default });

        let dims = self.spec.parameters.len();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(s.seed);
        let mut uniform = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let mut positions: Vec<Vec<f64>> = Vec::with_capacity(s.particles);
        if let Some(b) = self.base_values() {
            positions.push(self.spec.parameters.iter().zip(&b).map(|(p, &v)| p.position(v)).collect());
        }
        while positions.len() < s.particles {
            positions.push((0..dims).map(|_| uniform()).collect());
        }
        let velocities: Vec<Vec<f64>> =
            (0..s.particles).map(|_| (0..dims).map(|_| 2.0 * uniform() - 1.0).collect()).collect();
        let problem = Problem {
            tuning: self,
            options,
            batch: AtomicUsize::new(1),
            batches,
            history: Mutex::new(Vec::new()),
            error: Mutex::new(None),
            report: &report,
        };
        let initial = problem.bulk(&positions).map_err(|_| problem.take_error())?;
        let particles: Vec<Particle<Vec<f64>, f64>> = positions
            .into_iter()
            .zip(velocities)
            .zip(initial)
            .map(|((p, v), c)| Particle::new(p, c, v))
            .collect();
        let solver = ParticleSwarm::new((vec![0.0; dims], vec![1.0; dims]), s.particles)
            .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(s.seed.wrapping_add(1)));
        let result = Executor::new(&problem, solver)
            .configure(|st: PopulationState<Particle<Vec<f64>, f64>, f64>| {
                st.population(particles).max_iters(s.iterations as u64)
            })
            .run();
        if result.is_err() {
            return Err(problem.take_error());
        }
        let history = problem.history.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
        let best = best(&history)
            .ok_or_else(|| invalid(&self.path, "search", "no candidate", "at least one evaluation"))?
            .clone();
        let mut written = Vec::new();
        crate::write_atomic(&dir.join("history.csv"), history_csv(self, &history).as_bytes())?;
        written.push(dir.join("history.csv"));
        crate::write_atomic(
            &dir.join("convergence.svg"),
            convergence_figure(self, &history, &default).to_svg().as_bytes(),
        )?;
        written.push(dir.join("convergence.svg"));

        let cases = self.cases_of(&best.values, 0);
        let best_rows = ordered_rows(&cases, &best.rows);
        let records = self
            .sweep
            .cases
            .iter()
            .zip(&best_rows)
            .map(|(c, (status, v))| CaseRecord {
                params: biped_sweep::canonical_params(&c.params),
                status: status.clone(),
                max_error_mrad: v[Summary::column("max_error_mrad").unwrap_or(0)],
                hf_torque_rms_nm: v[Summary::column("hf_torque_rms_nm").unwrap_or(0)],
            })
            .collect();
        let mut distinct: Vec<&Vec<f64>> = history.iter().map(|e| &e.values).collect();
        distinct.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        distinct.dedup();
        let provenance = Provenance {
            spec: self.path.display().to_string(),
            spec_hash: self.spec_hash.clone(),
            base: self.base().controller.clone(),
            objective: self.spec.objective,
            search: s,
            set: self.spec.parameters.iter().zip(&best.values).map(|(p, &v)| (p.path.clone(), v)).collect(),
            tuned: best.score,
            default,
            candidates: distinct.len(),
            runs: distinct.len() * self.case_count(),
            cases: records,
        };
        let tuned = biped_sweep::apply(self.base(), &cases[0])
            .map_err(|e| StudyError::Sweep { path: self.path.clone(), message: e.to_string() })?;
        let output = self.path.parent().unwrap_or(Path::new(".")).join(&self.spec.output);
        let (controller, prov) = write_tuned(&output, &tuned, &provenance, self)?;
        written.push(controller);
        written.push(prov);
        Ok(TuneResult { values: best.values, provenance, written })
    }
}

/// The provenance file of a tuned controller file.
#[must_use]
pub fn provenance_path(controller: &Path) -> PathBuf {
    let stem = controller.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    controller.with_file_name(format!("{stem}.provenance.ron"))
}

fn write_tuned(
    output: &Path,
    tuned: &Scenario,
    provenance: &Provenance,
    tuning: &Tuning,
) -> Result<(PathBuf, PathBuf), StudyError> {
    let pretty = ron::ser::PrettyConfig::new().depth_limit(8);
    let ron_err = |e: ron::Error| StudyError::Sweep { path: output.to_owned(), message: e.to_string() };
    let controller = ron::ser::to_string_pretty(&tuned.controller, pretty.clone()).map_err(ron_err)?;
    let values: Vec<String> = provenance.set.iter().map(|(p, v)| format!("{p} = {v}")).collect();
    let header = format!(
        "// Tuned by `cargo xtask tune --spec {}` (generated; do not edit: re-run the tuning).\n\
         // Base scenario {}; {} cases, {} candidates, {} runs. Tuned: {}.\n\
         // Objective J = {} ({} of {} cases fell, max error {} mrad, HF torque RMS {} N m); \
         the base gains: J = {} ({} fell). Provenance: {}.\n",
        provenance.spec,
        tuning.spec.base,
        tuning.case_count(),
        provenance.candidates,
        provenance.runs,
        values.join(", "),
        crate::reproduce::sig(provenance.tuned.cost),
        provenance.tuned.fell,
        provenance.tuned.cases,
        crate::reproduce::sig(provenance.tuned.max_error_mrad),
        crate::reproduce::sig(provenance.tuned.hf_torque_rms_nm),
        crate::reproduce::sig(provenance.default.cost),
        provenance.default.fell,
        provenance_path(output).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
    );
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.to_owned(), source })?;
    }
    crate::write_atomic(output, format!("{header}{controller}\n").as_bytes())?;
    let prov_path = provenance_path(output);
    let prov = ron::ser::to_string_pretty(provenance, pretty).map_err(ron_err)?;
    crate::write_atomic(
        &prov_path,
        format!("// Provenance of {} (generated by `cargo xtask tune`).\n{prov}\n", output.display())
            .as_bytes(),
    )?;
    Ok((output.to_owned(), prov_path))
}

/// Results by case id: status and values.
type Rows = HashMap<String, (String, Vec<f64>)>;

/// Each row of a results table by case id: status and values.
fn rows_by_id(table: &Table) -> Rows {
    let status = table.column("status").unwrap_or(0);
    table
        .rows
        .iter()
        .map(|r| {
            let values = r[status + 1..].iter().map(|x| x.parse().unwrap_or(f64::NAN)).collect();
            (r[1].clone(), (r[status].clone(), values))
        })
        .collect()
}

/// The rows of `cases`, in order (a missing row counts as an error run).
fn ordered_rows(cases: &[Case], rows: &Rows) -> Vec<(String, Vec<f64>)> {
    cases
        .iter()
        .map(|c| {
            rows.get(&c.id).cloned().unwrap_or_else(|| {
                ("error: missing row".into(), vec![f64::NAN; crate::sweep::Sweep::columns().len()])
            })
        })
        .collect()
}

/// The best candidate: the smallest cost, the first one evaluated on ties.
fn best(history: &[Evaluated]) -> Option<&Evaluated> {
    history.iter().fold(None, |b: Option<&Evaluated>, e| match b {
        Some(b) if b.score.cost <= e.score.cost => Some(b),
        _ => Some(e),
    })
}

#[derive(Debug, Clone)]
struct Evaluated {
    batch: usize,
    values: Vec<f64>,
    score: Score,
    rows: Rows,
}

fn history_csv(t: &Tuning, history: &[Evaluated]) -> String {
    let mut o = String::from("batch,candidate,");
    for p in &t.spec.parameters {
        o.push_str(&p.name);
        o.push(',');
    }
    o.push_str("cost,fell,max_error_mrad,hf_torque_rms_nm\n");
    let mut k = 0;
    let mut last = usize::MAX;
    for e in history {
        if e.batch != last {
            (k, last) = (0, e.batch);
        }
        let vals: Vec<String> = e.values.iter().map(f64::to_string).collect();
        o.push_str(&format!(
            "{},{k},{},{},{},{},{}\n",
            e.batch,
            vals.join(","),
            e.score.cost,
            e.score.fell,
            e.score.max_error_mrad,
            e.score.hf_torque_rms_nm
        ));
        k += 1;
    }
    o
}

/// The search's progress: per batch, every candidate's cases walked and the
/// best so far; the best candidate's max tracking error and HF torque.
fn convergence_figure(t: &Tuning, history: &[Evaluated], default: &Score) -> biped_plot::Figure {
    use biped_plot::{Axes, Figure, Series, Style};
    let walked = |s: &Score| (s.cases - s.fell) as f64;
    let all: Vec<(f64, f64)> = history.iter().map(|e| (e.batch as f64, walked(&e.score))).collect();
    let mut best: Vec<(usize, Score)> = Vec::new();
    for e in history {
        match best.last() {
            Some(&(_, b)) if b.cost <= e.score.cost => {
                if best.last().is_some_and(|&(k, _)| k != e.batch) {
                    best.push((e.batch, b));
                }
            }
            _ => {
                if best.last().is_some_and(|&(k, _)| k == e.batch) {
                    best.pop();
                }
                best.push((e.batch, e.score));
            }
        }
    }
    let line = |f: &dyn Fn(&Score) -> f64| best.iter().map(|(k, s)| (*k as f64, f(s))).collect::<Vec<_>>();
    let cases = t.case_count() as f64;
    let base = |y: f64| vec![(1.0, y), (best.last().map_or(1.0, |b| b.0 as f64), y)];
    Figure::new(format!("Tuning {}: {} cases per candidate", t.path.display(), t.case_count()))
        .panel_size(560.0, 300.0)
        .panel(
            Axes::new("cases walked", "batch", "cases walked")
                .y_range(0.0, cases)
                .series(Series::new("each candidate", all).style(Style::Markers))
                .series(Series::new("best so far", line(&|s| walked(s))).style(Style::Step))
                .series(Series::new("default gains", base(walked(default))).style(Style::Dashed)),
        )
        .panel(
            Axes::new("best candidate's errors", "batch", "max error [mrad]").series(
                Series::new("max error (walked cases)", line(&|s| s.max_error_mrad)).style(Style::Step),
            ),
        )
        .panel(Axes::new("best candidate's chattering", "batch", "HF τ RMS [N m]").series(
            Series::new("HF torque RMS (walked cases)", line(&|s| s.hf_torque_rms_nm)).style(Style::Step),
        ))
}

/// The objective as argmin sees it: one batch of candidates per call.
struct Problem<'a, R> {
    tuning: &'a Tuning,
    options: &'a TuneOptions,
    batch: AtomicUsize,
    batches: usize,
    history: Mutex<Vec<Evaluated>>,
    error: Mutex<Option<StudyError>>,
    report: &'a R,
}

impl<R: Fn(&BatchReport) + Sync> Problem<'_, R> {
    fn take_error(&self) -> StudyError {
        self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take().unwrap_or_else(|| {
            invalid(&self.tuning.path, "search", "the optimiser failed", "a run of the particle swarm")
        })
    }

    /// Evaluates the candidates at `positions` (unit cube) as one batch.
    fn bulk(&self, positions: &[Vec<f64>]) -> Result<Vec<f64>, ArgminError> {
        let t = self.tuning;
        let batch = self.batch.fetch_add(1, Ordering::SeqCst);
        let candidates: Vec<Vec<f64>> = positions
            .iter()
            .map(|u| t.spec.parameters.iter().zip(u).map(|(p, &x)| p.value(x)).collect())
            .collect();
        // distinct candidates only (particles clamped to the same corner run once)
        let mut cases = Vec::new();
        let mut seen: Vec<&Vec<f64>> = Vec::new();
        for c in &candidates {
            if !seen.contains(&c) {
                seen.push(c);
                cases.extend(t.cases_of(c, cases.len()));
            }
        }
        let file = self.options.out.join(format!("batch-{batch:04}.csv"));
        let (rows, skipped) = match t.evaluate(&cases, &file, self.options) {
            Ok(x) => x,
            Err(e) => {
                *self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(e);
                return Err(ArgminError::msg("evaluation failed"));
            }
        };
        let mut history = self.history.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let mut costs = Vec::with_capacity(candidates.len());
        for c in &candidates {
            let own = t.cases_of(c, 0);
            let score = t.score(&ordered_rows(&own, &rows));
            costs.push(score.cost);
            if !history.iter().any(|e| e.batch == batch && &e.values == c) {
                let mine =
                    own.iter().filter_map(|k| rows.get(&k.id).map(|r| (k.id.clone(), r.clone()))).collect();
                history.push(Evaluated { batch, values: c.clone(), score, rows: mine });
            }
        }
        let best = best(&history).map(|e| e.score).unwrap_or(Score {
            cost: f64::NAN,
            fell: 0,
            cases: 0,
            max_error_mrad: 0.0,
            hf_torque_rms_nm: 0.0,
        });
        drop(history);
        (self.report)(&BatchReport { batch, batches: self.batches, skipped, best });
        Ok(costs)
    }
}

impl<R: Fn(&BatchReport) + Sync> CostFunction for &Problem<'_, R> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, param: &Self::Param) -> Result<Self::Output, ArgminError> {
        Ok(self.bulk(std::slice::from_ref(param))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<Self::Output>, ArgminError>
    where
        P: std::borrow::Borrow<Self::Param> + argmin::core::SyncAlias,
    {
        let positions: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        self.bulk(&positions)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_to_three_digits_within_the_range() {
        let p = Parameter { path: "x".into(), name: "x".into(), min: 2.0, max: 60.0, scale: Scale::Log };
        assert_eq!(p.value(0.0), 2.0);
        assert_eq!(p.value(1.0), 60.0);
        let v = p.value(0.37);
        assert_eq!(v, round_sig(v, 3));
        // position and value are inverse up to the rounding
        for u in [0.0, 0.1, 0.5, 0.93, 1.0] {
            let v = p.value(u);
            assert!((p.value(p.position(v)) - v).abs() <= 1e-12 * v, "{u}");
        }
        let q = Parameter { scale: Scale::Linear, ..p };
        assert_eq!(q.value(0.5), 31.0);
    }

    #[test]
    fn round_sig_gives_the_nearest_short_decimal() {
        assert_eq!(round_sig(23.456_789, 3), 23.5);
        assert_eq!(round_sig(0.001_234_9, 3), 0.001_23);
        assert_eq!(round_sig(-4.444, 2), -4.4);
        assert_eq!(round_sig(0.0, 3), 0.0);
    }
}

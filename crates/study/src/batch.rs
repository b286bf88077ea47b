//! The batch commands shared by the `biped` binary (`biped sweep`, `biped
//! sweep merge`, `biped reproduce`, `biped tune`) and `cargo xtask`: both
//! call these functions, so they write the same files byte for byte.
//!
//! The binaries parse the arguments, choose the default paths and print;
//! this module does the work and formats the one-line messages they print
//! (it never prints itself). docs/sweeps.md, docs/tuning.md.

use crate::StudyError;
use crate::sweep::{Sweep, check_results_path, write_summary_plot};
use crate::tune::{BatchReport, TuneOptions, TuneResult, Tuning};
use biped_sweep::{Progress, RunOptions, Shard};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

// ---------------------------------------------------------------- shards

/// A `--shard` value: `i/N`, or `auto` / `auto/N` (the index, and the count
/// unless given, from the scheduler's environment: [`ShardChoice::resolve`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardChoice {
    /// `i/N`.
    Given(Shard),
    /// `auto` (`None`) or `auto/N`.
    Auto(Option<usize>),
}

/// Why `--shard` could not be parsed or resolved.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--shard {input}: {reason}")]
pub struct ShardError {
    /// The flag's value.
    pub input: String,
    /// What is wrong and what is allowed.
    pub reason: String,
}

/// Slurm's job-array variables, read by `--shard auto`.
pub const SLURM_ID: &str = "SLURM_ARRAY_TASK_ID";
/// The number of tasks of a Slurm job array.
pub const SLURM_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
/// The lowest task id of a Slurm job array (`--array=1-10` starts at 1).
pub const SLURM_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// The step of a Slurm job array (`--array=0-9:2`); must be 1.
pub const SLURM_STEP: &str = "SLURM_ARRAY_TASK_STEP";
/// A Kubernetes Indexed Job's completion index (the count is not in the
/// environment: `--shard auto/N`).
pub const K8S_INDEX: &str = "JOB_COMPLETION_INDEX";

impl FromStr for ShardChoice {
    type Err = ShardError;

    /// `i/N`, `auto` or `auto/N`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let error = |reason: String| ShardError { input: s.into(), reason };
        if s == "auto" {
            return Ok(ShardChoice::Auto(None));
        }
        if let Some(n) = s.strip_prefix("auto/") {
            let digits = !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit());
            return match n.parse::<usize>() {
                Ok(count) if digits && count >= 1 => Ok(ShardChoice::Auto(Some(count))),
                _ => Err(error(format!("the count N of `auto/N` must be an integer ≥ 1, not `{n}`"))),
            };
        }
        s.parse::<Shard>().map(ShardChoice::Given).map_err(|e| match e {
            biped_sweep::SweepError::Shard { reason, .. } => {
                error(format!("{reason}; or `auto`, `auto/N` (from the scheduler's environment)"))
            }
            e => error(e.to_string()),
        })
    }
}

impl fmt::Display for ShardChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShardChoice::Given(s) => write!(f, "{s}"),
            ShardChoice::Auto(None) => f.write_str("auto"),
            ShardChoice::Auto(Some(n)) => write!(f, "auto/{n}"),
        }
    }
}

/// A non-negative integer environment value, or an error naming the
/// variable, its value and what is allowed.
fn env_number(name: &str, value: &str, input: &str) -> Result<usize, ShardError> {
    // digits only: no sign, no spaces, no empty value
    if !value.is_empty()
        && value.bytes().all(|b| b.is_ascii_digit())
        && let Ok(n) = value.parse::<usize>()
    {
        return Ok(n);
    }
    Err(ShardError {
        input: input.into(),
        reason: format!("{name}={value:?} is not allowed: must be a non-negative integer"),
    })
}

impl ShardChoice {
    /// The shard to run: `i/N` as given, or for `auto` from the
    /// environment `env` (a variable's value by name; the binaries pass
    /// `std::env::var`, tests a map):
    ///
    /// - Slurm job array: [`SLURM_ID`] minus [`SLURM_MIN`] (0 if unset) of
    ///   [`SLURM_COUNT`] tasks; a [`SLURM_STEP`] other than 1 is refused. With
    ///   `auto/N`, `N` must equal the task count.
    /// - Kubernetes Indexed Job: [`K8S_INDEX`] of `N`, which must be given
    ///   (`auto/N`, N = the Job's `completions`).
    ///
    /// Slurm's variables win when both are set. Missing or malformed values
    /// are errors naming the variable, its value and what is allowed.
    pub fn resolve(&self, env: impl Fn(&str) -> Option<String>) -> Result<Shard, ShardError> {
        let count = match *self {
            ShardChoice::Given(s) => return Ok(s),
            ShardChoice::Auto(n) => n,
        };
        let input = self.to_string();
        let error = |reason: String| ShardError { input: input.clone(), reason };
        let checked = |index: usize, count: usize, how: &str| {
            Shard::new(index, count).map_err(|_| {
                error(format!("{how}: shard {index} of {count} does not exist (shards are 0..{count}-1)"))
            })
        };
        if let Some(id) = env(SLURM_ID) {
            let id = env_number(SLURM_ID, &id, &input)?;
            let Some(n) = env(SLURM_COUNT) else {
                return Err(error(format!(
                    "{SLURM_ID} is set but {SLURM_COUNT} is not (a Slurm job array sets both): give --shard i/N"
                )));
            };
            let n = env_number(SLURM_COUNT, &n, &input)?;
            if let Some(step) = env(SLURM_STEP) {
                let step = env_number(SLURM_STEP, &step, &input)?;
                if step != 1 {
                    return Err(error(format!(
                        "{SLURM_STEP}={step}: the job array must be a contiguous range (e.g. --array=0-9), \
                         not one with a step"
                    )));
                }
            }
            let min = match env(SLURM_MIN) {
                Some(m) => env_number(SLURM_MIN, &m, &input)?,
                None => 0,
            };
            if id < min {
                return Err(error(format!("{SLURM_ID}={id} is below {SLURM_MIN}={min}")));
            }
            if let Some(given) = count
                && given != n
            {
                return Err(error(format!(
                    "{SLURM_COUNT}={n} but the count given is {given}: give --shard auto (or auto/{n})"
                )));
            }
            let how = format!("{SLURM_ID}={id}, {SLURM_MIN}={min}, {SLURM_COUNT}={n}");
            return checked(id - min, n, &how);
        }
        if let Some(index) = env(K8S_INDEX) {
            let index = env_number(K8S_INDEX, &index, &input)?;
            let Some(n) = count else {
                return Err(error(format!(
                    "{K8S_INDEX}={index} gives the index but not the count: give --shard auto/N \
                     (N = the Job's completions)"
                )));
            };
            return checked(index, n, &format!("{K8S_INDEX}={index}"));
        }
        Err(error(format!(
            "neither {SLURM_ID} (a Slurm job array) nor {K8S_INDEX} (a Kubernetes Indexed Job) is set: \
             give --shard i/N"
        )))
    }
}

// ---------------------------------------------------------------- progress

/// The periodic progress lines of a sweep when stderr is not a terminal
/// (a cluster job's log): one line per 5 % of the cases, and the last.
#[derive(Debug, Clone, Copy)]
pub struct ProgressLines {
    started: Instant,
}

impl ProgressLines {
    /// Starts the clock.
    #[must_use]
    pub fn start() -> Self {
        ProgressLines { started: Instant::now() }
    }

    /// The line to print after `p`, if one is due.
    #[must_use]
    pub fn line(&self, p: &Progress) -> Option<String> {
        let step = p.total.div_ceil(20).max(1);
        let at = p.done + p.skipped;
        (at.is_multiple_of(step) || at == p.total).then(|| {
            format!(
                "{at}/{} cases ({} did not complete, {} skipped) [{:.0} s]",
                p.total,
                p.failed,
                p.skipped,
                self.started.elapsed().as_secs_f64()
            )
        })
    }
}

// ---------------------------------------------------------------- sweeps

/// A sweep to run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SweepJob {
    /// The sweep spec.
    pub spec: PathBuf,
    /// The results CSV.
    pub out: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Skip the cases already in `out`.
    pub resume: bool,
    /// Run only this shard (no summary plot then).
    pub shard: Option<Shard>,
}

/// What a sweep or a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepDone {
    /// Rows written, failed, skipped.
    pub summary: biped_sweep::Summary,
    /// The summary plot written, if any.
    pub plot: Option<PathBuf>,
    /// Wall time \[s\].
    pub secs: f64,
}

/// Runs a sweep (streamed to `job.out`, resumable, shardable) and, unless
/// sharded, writes its summary plot beside the results. `progress` is
/// called after every row.
pub fn run_sweep(job: &SweepJob, progress: impl Fn(&Progress) + Sync) -> Result<SweepDone, StudyError> {
    let started = Instant::now();
    check_results_path(&job.out)?;
    let sweep = Sweep::load(&job.spec)?;
    if let Some(dir) = job.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| StudyError::Io { path: dir.to_owned(), source })?;
    }
    let options = RunOptions {
        jobs: job.jobs,
        resume: job.resume,
        shard: job.shard,
        param_columns: Some(sweep.spec.param_columns()),
    };
    let summary = biped_sweep::run(
        &sweep.cases,
        &Sweep::columns(),
        &job.out,
        &options,
        |c| sweep.run_case(c),
        progress,
    )
    .map_err(|e| StudyError::Sweep { path: job.spec.clone(), message: e.to_string() })?;
    let secs = started.elapsed().as_secs_f64();
    let plot = if job.shard.is_none() { plot(&sweep, &job.out)? } else { None };
    Ok(SweepDone { summary, plot, secs })
}

impl SweepDone {
    /// The closing line of a sweep: counts, time, rate and output.
    #[must_use]
    pub fn message(&self, job: &SweepJob) -> String {
        let s = &self.summary;
        format!(
            "{}: {} cases run ({} did not complete), {} skipped, in {:.2} s ({:.1} cases/s) -> {}",
            job.spec.display(),
            s.done,
            s.failed,
            s.skipped,
            self.secs,
            s.done as f64 / self.secs.max(1e-9),
            job.out.display()
        )
    }
}

fn plot(sweep: &Sweep, csv: &Path) -> Result<Option<PathBuf>, StudyError> {
    let table = biped_sweep::read_results(csv)
        .map_err(|e| StudyError::Sweep { path: csv.to_owned(), message: e.to_string() })?;
    write_summary_plot(sweep, &table, csv)
}

/// Whether two paths name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Joins shard CSVs of `spec` into a new file `out` (never one that
/// exists, nor an input), checking that every case is there once; writes
/// the summary plot beside it.
pub fn merge_sweep(spec: &Path, out: &Path, inputs: &[PathBuf]) -> Result<SweepDone, StudyError> {
    let started = Instant::now();
    let refuse = |message: String| StudyError::Sweep { path: out.to_owned(), message };
    if inputs.is_empty() {
        return Err(refuse("merge: no input CSVs given".into()));
    }
    check_results_path(out)?;
    if let Some(i) = inputs.iter().find(|i| same_file(i, out)) {
        return Err(refuse(format!("--out is also the input {}: merge into a new file", i.display())));
    }
    if out.exists() {
        return Err(refuse(
            "exists: a merge writes a new results file and overwrites none (remove it or choose another --out)"
                .into(),
        ));
    }
    let sweep = Sweep::load(spec)?;
    // written to a temporary beside `out`, renamed only once complete
    let file = crate::AtomicFile::create(out)?;
    let summary =
        biped_sweep::merge(inputs, file.temp_path(), &sweep.cases).map_err(|e| refuse(e.to_string()))?;
    file.commit()?;
    let secs = started.elapsed().as_secs_f64();
    Ok(SweepDone { summary, plot: plot(&sweep, out)?, secs })
}

// ---------------------------------------------------------------- reproduce

/// Runs the paper's study (`crate::reproduce::write_reproduction`) into
/// `out` atomically: written into a hidden staging folder inside `out`,
/// each file renamed into place only once the whole study (and, with
/// `png`, its PNGs) is written, so a failed or killed run leaves the
/// previous outputs as they were (the staging folder is removed on
/// failure). Returns the files written.
pub fn reproduce(
    out: &Path,
    scenarios: &Path,
    extras: crate::reproduce::Extras<'_>,
    cycles: Option<usize>,
    png: bool,
) -> Result<Vec<PathBuf>, StudyError> {
    // (the study reports a folder it cannot list as unwritable: say it here)
    if !scenarios.is_dir() {
        return Err(StudyError::Read {
            path: scenarios.to_owned(),
            source: std::io::Error::other("not a folder of scenario files"),
        });
    }
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| StudyError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let staging =
        tempfile::Builder::new().prefix(".reproduce.").suffix(".partial").tempdir_in(out).map_err(io(out))?;
    let mut staged = crate::reproduce::write_reproduction(scenarios, extras, staging.path(), cycles)?;
    if png {
        staged.extend(pngs(&staged)?);
    }
    let mut written: Vec<PathBuf> = Vec::with_capacity(staged.len());
    for f in &staged {
        let rel = f.strip_prefix(staging.path()).map_err(|_| StudyError::Io {
            path: f.clone(),
            source: std::io::Error::other("outside the staging folder"),
        })?;
        let dest = out.join(rel);
        if let Some(dir) = dest.parent() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
        std::fs::rename(f, &dest).map_err(io(&dest))?;
        written.push(dest);
    }
    Ok(written)
}

/// PNGs of the SVGs among `files` (feature `png`).
fn pngs(files: &[PathBuf]) -> Result<Vec<PathBuf>, StudyError> {
    #[cfg(feature = "png")]
    {
        crate::png::write_pngs(files)
    }
    #[cfg(not(feature = "png"))]
    {
        let path = files.first().cloned().unwrap_or_default();
        Err(StudyError::Render { path, what: "PNG output needs biped-study's feature `png`".into() })
    }
}

// ---------------------------------------------------------------- tune

/// The opening line of a tuning.
#[must_use]
pub fn tune_header(tuning: &Tuning, options: &TuneOptions) -> String {
    format!(
        "{}: {} parameters, {} cases per candidate, {} particles × {} iterations, {} jobs -> {}",
        tuning.path.display(),
        tuning.spec.parameters.len(),
        tuning.case_count(),
        tuning.spec.search.particles,
        tuning.spec.search.iterations,
        options.jobs,
        options.out.display()
    )
}

/// The line of a batch of a tuning (`secs` since the start).
#[must_use]
pub fn batch_line(b: &BatchReport, secs: f64) -> String {
    let what = if b.batch == 0 { "base gains" } else { "candidates" };
    format!(
        "batch {}/{} ({what}{}): best J = {:.6} ({} of {} cases fell, max error {:.3} mrad, HF τ RMS {:.4} N m) [{secs:.0} s]",
        b.batch,
        b.batches - 1,
        if b.skipped > 0 { format!(", {} runs resumed", b.skipped) } else { String::new() },
        b.best.cost,
        b.best.fell,
        b.best.cases,
        b.best.max_error_mrad,
        b.best.hf_torque_rms_nm,
    )
}

/// The closing line of a tuning (`secs` since the start).
#[must_use]
pub fn tuned_line(result: &TuneResult, secs: f64) -> String {
    let p = &result.provenance;
    let set: Vec<String> = p.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    format!(
        "tuned: {} (J = {} against {} for the base gains; {} candidates, {} runs, {secs:.0} s)",
        set.join(", "),
        p.tuned.cost,
        p.default.cost,
        p.candidates,
        p.runs,
    )
}

/// Runs a tuning ([`Tuning::run`]) and writes a PNG beside each of its
/// SVG figures (feature `png`; without it, the SVGs only). Returns the
/// result and every file written.
pub fn tune(
    tuning: &Tuning,
    options: &TuneOptions,
    report: impl Fn(&BatchReport) + Sync,
) -> Result<(TuneResult, Vec<PathBuf>), StudyError> {
    let result = tuning.run(options, report)?;
    let svgs: Vec<PathBuf> =
        result.written.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")).cloned().collect();
    let mut written = result.written.clone();
    if cfg!(feature = "png") {
        written.extend(pngs(&svgs)?);
    }
    Ok((result, written))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn resolve(flag: &str, vars: &[(&str, &str)]) -> Result<Shard, String> {
        let env: HashMap<String, String> = vars.iter().map(|(k, v)| ((*k).into(), (*v).into())).collect();
        let choice: ShardChoice = flag.parse().map_err(|e: ShardError| e.to_string())?;
        choice.resolve(|k| env.get(k).cloned()).map_err(|e| e.to_string())
    }

    fn shard(i: usize, n: usize) -> Result<Shard, String> {
        Ok(Shard::new(i, n).unwrap())
    }

    #[test]
    fn given_shards_ignore_the_environment() {
        assert_eq!(resolve("2/5", &[(SLURM_ID, "x")]), shard(2, 5));
        let e = resolve("5/5", &[]).unwrap_err();
        assert!(e.starts_with("--shard 5/5:") && e.contains("less than N") && e.contains("auto"), "{e}");
        let e = resolve("auto/0", &[]).unwrap_err();
        assert!(e.contains("integer ≥ 1") && e.contains("`0`"), "{e}");
        assert!(resolve("auto/x", &[]).unwrap_err().contains("`x`"));
        assert!(resolve("auto/", &[]).is_err());
        assert_eq!("auto/4".parse::<ShardChoice>().unwrap().to_string(), "auto/4");
    }

    #[test]
    fn slurm_arrays_give_index_and_count() {
        let env = [(SLURM_ID, "3"), (SLURM_COUNT, "10")];
        assert_eq!(resolve("auto", &env), shard(3, 10));
        assert_eq!(resolve("auto/10", &env), shard(3, 10));
        let e = resolve("auto/8", &env).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_COUNT=10") && e.contains("8"), "{e}");
        // --array=1-10
        let env = [(SLURM_ID, "10"), (SLURM_COUNT, "10"), (SLURM_MIN, "1"), (SLURM_STEP, "1")];
        assert_eq!(resolve("auto", &env), shard(9, 10));
        // --array=0-9:2
        let e = resolve("auto", &[(SLURM_ID, "2"), (SLURM_COUNT, "5"), (SLURM_STEP, "2")]).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_STEP=2") && e.contains("contiguous"), "{e}");
        // ids past the count (a list such as --array=0,5,7)
        let e = resolve("auto", &[(SLURM_ID, "7"), (SLURM_COUNT, "3")]).unwrap_err();
        assert!(e.contains("shard 7 of 3 does not exist"), "{e}");
        let e = resolve("auto", &[(SLURM_ID, "0"), (SLURM_COUNT, "3"), (SLURM_MIN, "1")]).unwrap_err();
        assert!(e.contains("below"), "{e}");
        // Slurm wins over Kubernetes
        assert_eq!(resolve("auto", &[(SLURM_ID, "1"), (SLURM_COUNT, "2"), (K8S_INDEX, "0")]), shard(1, 2));
    }

    #[test]
    fn bad_slurm_values_name_the_variable_and_the_value() {
        for (vars, needle) in [
            (&[(SLURM_ID, "")][..], "SLURM_ARRAY_TASK_ID=\"\""),
            (&[(SLURM_ID, "-1"), (SLURM_COUNT, "4")], "SLURM_ARRAY_TASK_ID=\"-1\""),
            (&[(SLURM_ID, " 1"), (SLURM_COUNT, "4")], "SLURM_ARRAY_TASK_ID=\" 1\""),
            (&[(SLURM_ID, "1"), (SLURM_COUNT, "four")], "SLURM_ARRAY_TASK_COUNT=\"four\""),
            (&[(SLURM_ID, "1"), (SLURM_COUNT, "0")], "shard 1 of 0"),
            (&[(SLURM_ID, "99999999999999999999999"), (SLURM_COUNT, "4")], "non-negative integer"),
            (&[(SLURM_ID, "1")], "SLURM_ARRAY_TASK_COUNT is not"),
            (&[(SLURM_ID, "1"), (SLURM_COUNT, "4"), (SLURM_MIN, "a")], "SLURM_ARRAY_TASK_MIN=\"a\""),
        ] {
            let e = resolve("auto", vars).unwrap_err();
            assert!(e.starts_with("--shard auto: ") && e.contains(needle), "{needle}: {e}");
        }
    }

    #[test]
    fn kubernetes_needs_the_count() {
        assert_eq!(resolve("auto/3", &[(K8S_INDEX, "2")]), shard(2, 3));
        let e = resolve("auto", &[(K8S_INDEX, "2")]).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX=2") && e.contains("auto/N"), "{e}");
        let e = resolve("auto/3", &[(K8S_INDEX, "3")]).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX=3") && e.contains("does not exist"), "{e}");
        let e = resolve("auto/3", &[(K8S_INDEX, "x")]).unwrap_err();
        assert!(e.contains("JOB_COMPLETION_INDEX=\"x\"") && e.contains("non-negative integer"), "{e}");
        let e = resolve("auto/3", &[]).unwrap_err();
        assert!(e.contains("neither") && e.contains("--shard i/N"), "{e}");
    }

    #[test]
    fn progress_lines_come_every_five_percent_and_at_the_end() {
        let lines = ProgressLines::start();
        let at = |done, total| lines.line(&Progress { done, failed: 0, skipped: 0, total });
        assert_eq!((1..=100).filter(|d| at(*d, 100).is_some()).count(), 20);
        assert_eq!((1..=7).filter(|d| at(*d, 7).is_some()).count(), 7);
        assert!(at(3, 41).is_some() && at(2, 41).is_none() && at(41, 41).is_some());
        assert!(at(3, 7).unwrap().starts_with("3/7 cases (0 did not complete, 0 skipped) ["));
    }
}

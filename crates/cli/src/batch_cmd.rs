//! `biped sweep`, `biped sweep merge`, `biped reproduce`, `biped tune`: the
//! batch commands. The work is `biped_study::batch`'s, the same code as
//! `cargo xtask sweep|reproduce|tune`, so the files written are the same
//! byte for byte; this module chooses the defaults (docs/cli.md) and prints.

use crate::plan_cmd::cycles_flag;
use anyhow::{Context, Result, bail};
use biped_study::batch::{ProgressLines, ShardChoice, SweepJob, batch_line, tune_header, tuned_line};
use biped_study::tune::{TuneOptions, Tuning};
use biped_sweep::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One line to stderr; a closed stderr is ignored (the files are the result).
fn note(line: impl std::fmt::Display) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// `<spec stem><suffix>` in the current folder.
fn beside_cwd(spec: &Path, suffix: &str) -> PathBuf {
    let stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into());
    PathBuf::from(format!("{stem}{suffix}"))
}

/// `biped sweep`: default output `<spec name>.csv` in the current folder.
pub(crate) fn sweep(
    spec: &Path,
    out: Option<PathBuf>,
    jobs: usize,
    resume: bool,
    shard: Option<ShardChoice>,
) -> Result<()> {
    let shard = shard.map(|s| s.resolve(|k| std::env::var(k).ok())).transpose()?;
    let out = out.unwrap_or_else(|| beside_cwd(spec, ".csv"));
    let job = SweepJob { spec: spec.to_owned(), out, jobs, resume, shard };
    // a terminal gets a bar; a log file (a cluster job) one line per 5 % of the cases
    let tty = std::io::stderr().is_terminal();
    let bar = if tty { ProgressBar::new(0) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {msg}  [{elapsed_precise}, ETA {eta}]")
            .context("progress template")?,
    );
    let lines = ProgressLines::start();
    let done = biped_study::batch::run_sweep(&job, |p: &Progress| {
        bar.set_length(p.total as u64);
        bar.set_position((p.done + p.skipped) as u64);
        bar.set_message(format!("{} failed, {} skipped", p.failed, p.skipped));
        if !tty && let Some(line) = lines.line(p) {
            note(line);
        }
    })?;
    bar.finish();
    note(done.message(&job));
    if let Some(svg) = done.plot {
        note(format_args!("summary plot -> {}", svg.display()));
    }
    Ok(())
}

/// `biped sweep merge`.
pub(crate) fn merge(spec: &Path, out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let done = biped_study::batch::merge_sweep(spec, out, inputs)?;
    note(format_args!(
        "{} rows ({} did not complete) -> {}",
        done.summary.done,
        done.summary.failed,
        out.display()
    ));
    if let Some(svg) = done.plot {
        note(format_args!("summary plot -> {}", svg.display()));
    }
    Ok(())
}

/// The arguments of `biped reproduce`.
pub(crate) struct ReproduceArgs {
    pub(crate) out: PathBuf,
    pub(crate) scenarios: Option<PathBuf>,
    pub(crate) tuned: Option<PathBuf>,
    pub(crate) maps: Option<PathBuf>,
    pub(crate) beyond: Option<PathBuf>,
    pub(crate) cycles: Option<i64>,
    pub(crate) png: bool,
}

/// A study input folder: the flag's value (`none`: left out), or the
/// repository's folder, which must then exist (the installed binary has
/// no copy of the study's files).
fn study_folder(given: Option<PathBuf>, default: &str, flag: &str) -> Result<Option<PathBuf>> {
    match given {
        Some(p) if p.as_os_str() == "none" && flag != "--scenarios" => Ok(None),
        Some(p) => Ok(Some(p)),
        None if Path::new(default).is_dir() => Ok(Some(PathBuf::from(default))),
        None => {
            let none = if flag == "--scenarios" { "" } else { " (or `none`)" };
            bail!(
                "{default}: no such folder: without {flag} `biped reproduce` reads the repository's {default}, \
                 so run it at the root of a checkout of biped, or give {flag} DIR{none}"
            )
        }
    }
}

/// `biped reproduce`.
pub(crate) fn reproduce(args: ReproduceArgs) -> Result<()> {
    let started = Instant::now();
    let cycles = args.cycles.map(|c| cycles_flag("--cycles", c)).transpose()?;
    let scenarios = study_folder(args.scenarios, "fixtures/scenarios", "--scenarios")?.unwrap_or_default();
    let tuned = study_folder(args.tuned, "fixtures/control/tuned", "--tuned")?;
    let maps = study_folder(args.maps, "fixtures/maps", "--maps")?;
    let beyond = study_folder(args.beyond, "fixtures/beyond", "--beyond")?;
    let extras = biped_study::reproduce::Extras {
        tuned: tuned.as_deref(),
        maps: maps.as_deref(),
        beyond: beyond.as_deref(),
    };
    let written = biped_study::batch::reproduce(&args.out, &scenarios, extras, cycles, args.png)?;
    for f in &written {
        note(format_args!("wrote {}", f.display()));
    }
    note(format_args!(
        "reproduction done in {:.1} s; open {}",
        started.elapsed().as_secs_f64(),
        args.out.join("report.md").display()
    ));
    Ok(())
}

/// `biped tune`: default output folder `<spec name>-tuning` in the current folder.
pub(crate) fn tune(spec: &Path, out: Option<PathBuf>, jobs: usize, resume: bool) -> Result<()> {
    let tuning = Tuning::load(spec)?;
    let options = TuneOptions { jobs, resume, out: out.unwrap_or_else(|| beside_cwd(spec, "-tuning")) };
    let started = Instant::now();
    note(tune_header(&tuning, &options));
    // one line per batch: readable in a terminal and in a log file alike
    let (result, written) = biped_study::batch::tune(&tuning, &options, |b| {
        note(batch_line(b, started.elapsed().as_secs_f64()));
    })
    .with_context(|| format!("tune {}", spec.display()))?;
    note(tuned_line(&result, started.elapsed().as_secs_f64()));
    for f in &written {
        note(format_args!("-> {}", f.display()));
    }
    Ok(())
}

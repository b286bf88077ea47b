//! `cargo xtask sweep`: run a sweep spec (parallel, streamed, resumable,
//! shardable) and plot its summary; `cargo xtask sweep merge` joins shards.
//! The work is `biped_study::batch`'s, shared with `biped sweep`.

use anyhow::{Context, Result};
use biped_study::batch::{ProgressLines, ShardChoice, SweepJob};
use biped_sweep::Progress;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Default output of a spec: `target/sweeps/<name>.csv`.
fn default_out(spec: &Path) -> PathBuf {
    let stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "sweep".into());
    PathBuf::from("target/sweeps").join(format!("{stem}.csv"))
}

pub(crate) fn run(
    spec: &Path,
    out: Option<PathBuf>,
    jobs: usize,
    resume: bool,
    shard: Option<ShardChoice>,
) -> Result<()> {
    let shard = shard.map(|s| s.resolve(|k| std::env::var(k).ok())).transpose()?;
    let job = SweepJob {
        out: out.unwrap_or_else(|| default_out(spec)),
        spec: spec.to_owned(),
        jobs,
        resume,
        shard,
    };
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
            eprintln!("{line}");
        }
    })?;
    bar.finish();
    eprintln!("{}", done.message(&job));
    if let Some(svg) = done.plot {
        eprintln!("summary plot -> {}", svg.display());
    }
    Ok(())
}

pub(crate) fn merge(spec: &Path, out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let done = biped_study::batch::merge_sweep(spec, out, inputs)?;
    eprintln!("{} rows ({} did not complete) -> {}", done.summary.done, done.summary.failed, out.display());
    if let Some(svg) = done.plot {
        eprintln!("summary plot -> {}", svg.display());
    }
    Ok(())
}

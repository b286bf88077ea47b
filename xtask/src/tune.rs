//! `cargo xtask tune`: tune a controller's gains on a robustness set
//! (docs/tuning.md), streaming every evaluation, resumable. The work is
//! `biped_study::batch::tune`'s, shared with `biped tune`.

use anyhow::{Context, Result};
use biped_study::batch::{batch_line, tune_header, tuned_line};
use biped_study::tune::{TuneOptions, Tuning};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default output folder of a spec: `target/tuning/<name>/`.
fn default_out(spec: &Path) -> PathBuf {
    let stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "tuning".into());
    PathBuf::from("target/tuning").join(stem)
}

pub(crate) fn run(spec: &Path, out: Option<PathBuf>, jobs: usize, resume: bool) -> Result<()> {
    let tuning = Tuning::load(spec)?;
    let options = TuneOptions { jobs, resume, out: out.unwrap_or_else(|| default_out(spec)) };
    let started = Instant::now();
    eprintln!("{}", tune_header(&tuning, &options));
    // one line per batch: readable in a terminal and in a log file alike
    let (result, written) = biped_study::batch::tune(&tuning, &options, |b| {
        eprintln!("{}", batch_line(b, started.elapsed().as_secs_f64()));
    })
    .with_context(|| format!("tune {}", spec.display()))?;
    eprintln!("{}", tuned_line(&result, started.elapsed().as_secs_f64()));
    for f in &written {
        eprintln!("-> {}", f.display());
    }
    Ok(())
}

//! `cargo xtask tune`: tune a controller's gains on a robustness set
//! (docs/tuning.md), streaming every evaluation, resumable.

use anyhow::{Context, Result};
use biped_study::tune::{BatchReport, TuneOptions, Tuning};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default output folder of a spec: `target/tuning/<name>/`.
fn default_out(spec: &Path) -> PathBuf {
    let stem = spec.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "tuning".into());
    PathBuf::from("target/tuning").join(stem)
}

pub(crate) fn run(spec: &Path, out: Option<PathBuf>, jobs: usize, resume: bool) -> Result<()> {
    let tuning = Tuning::load(spec)?;
    let out = out.unwrap_or_else(|| default_out(spec));
    let started = Instant::now();
    eprintln!(
        "{}: {} parameters, {} cases per candidate, {} particles × {} iterations, {jobs} jobs -> {}",
        spec.display(),
        tuning.spec.parameters.len(),
        tuning.case_count(),
        tuning.spec.search.particles,
        tuning.spec.search.iterations,
        out.display()
    );
    // one line per batch: readable in a terminal and in a log file alike
    let report = |b: &BatchReport| {
        let what = if b.batch == 0 { "base gains" } else { "candidates" };
        eprintln!(
            "batch {}/{} ({what}{}): best J = {:.6} ({} of {} cases fell, max error {:.3} mrad, HF τ RMS {:.4} N m) [{:.0} s]",
            b.batch,
            b.batches - 1,
            if b.skipped > 0 { format!(", {} runs resumed", b.skipped) } else { String::new() },
            b.best.cost,
            b.best.fell,
            b.best.cases,
            b.best.max_error_mrad,
            b.best.hf_torque_rms_nm,
            started.elapsed().as_secs_f64()
        );
    };
    let options = TuneOptions { jobs, resume, out };
    let result = tuning.run(&options, report).with_context(|| format!("tune {}", spec.display()))?;
    let p = &result.provenance;
    let set: Vec<String> = p.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    eprintln!(
        "tuned: {} (J = {} against {} for the base gains; {} candidates, {} runs, {:.0} s)",
        set.join(", "),
        p.tuned.cost,
        p.default.cost,
        p.candidates,
        p.runs,
        started.elapsed().as_secs_f64()
    );
    let svgs: Vec<PathBuf> =
        result.written.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")).cloned().collect();
    let pngs = biped_study::png::write_pngs(&svgs)?;
    for f in result.written.iter().chain(&pngs) {
        eprintln!("-> {}", f.display());
    }
    Ok(())
}

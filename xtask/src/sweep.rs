//! `cargo xtask sweep`: run a sweep spec (parallel, streamed, resumable,
//! shardable) and plot its summary; `cargo xtask sweep merge` joins shards.

use anyhow::{Context, Result, bail};
use biped_study::AtomicFile;
use biped_study::sweep::{Sweep, check_results_path, write_summary_plot};
use biped_sweep::{Progress, RunOptions, Shard};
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
    shard: Option<Shard>,
) -> Result<()> {
    let out = out.unwrap_or_else(|| default_out(spec));
    check_results_path(&out)?;
    let sweep = Sweep::load(spec)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    let started = std::time::Instant::now();
    let total = sweep.cases.iter().filter(|c| shard.is_none_or(|s| s.contains(c.index))).count();
    // a terminal gets a bar; a log file (a cluster job) one line per 5 % of the cases
    let tty = std::io::stderr().is_terminal();
    let bar = if tty { ProgressBar::new(total as u64) } else { ProgressBar::hidden() };
    let step = total.div_ceil(20).max(1);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {msg}  [{elapsed_precise}, ETA {eta}]")
            .context("progress template")?,
    );
    let options = RunOptions { jobs, resume, shard, param_columns: Some(sweep.spec.param_columns()) };
    let summary = biped_sweep::run(
        &sweep.cases,
        &Sweep::columns(),
        &out,
        &options,
        |case| sweep.run_case(case),
        |p: &Progress| {
            bar.set_position((p.done + p.skipped) as u64);
            bar.set_message(format!("{} failed, {} skipped", p.failed, p.skipped));
            let at = p.done + p.skipped;
            if !tty && (at.is_multiple_of(step) || at == p.total) {
                eprintln!(
                    "{at}/{} cases ({} did not complete, {} skipped) [{:.0} s]",
                    p.total,
                    p.failed,
                    p.skipped,
                    started.elapsed().as_secs_f64()
                );
            }
        },
    )
    .with_context(|| format!("sweep {}", spec.display()))?;
    bar.finish();
    let secs = started.elapsed().as_secs_f64();
    eprintln!(
        "{}: {} cases run ({} did not complete), {} skipped, in {secs:.2} s ({:.1} cases/s) -> {}",
        spec.display(),
        summary.done,
        summary.failed,
        summary.skipped,
        summary.done as f64 / secs.max(1e-9),
        out.display()
    );
    if shard.is_none() {
        plot(&sweep, &out)?;
    }
    Ok(())
}

fn plot(sweep: &Sweep, csv: &Path) -> Result<()> {
    let table = biped_sweep::read_results(csv)?;
    if let Some(svg) = write_summary_plot(sweep, &table, csv)? {
        eprintln!("summary plot -> {}", svg.display());
    }
    Ok(())
}

/// Whether two paths name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

pub(crate) fn merge(spec: &Path, out: &Path, inputs: &[PathBuf]) -> Result<()> {
    if inputs.is_empty() {
        bail!("merge: no input CSVs given");
    }
    check_results_path(out)?;
    if let Some(i) = inputs.iter().find(|i| same_file(i, out)) {
        bail!("{}: --out is also the input {}: merge into a new file", out.display(), i.display());
    }
    if out.exists() {
        bail!(
            "{}: exists: a merge writes a new results file and overwrites none (remove it or choose another --out)",
            out.display()
        );
    }
    let sweep = Sweep::load(spec)?;
    // written to a temporary beside `out`, renamed only once complete
    let file = AtomicFile::create(out)?;
    let s = biped_sweep::merge(inputs, file.temp_path(), &sweep.cases)
        .with_context(|| format!("merge into {}", out.display()))?;
    file.commit()?;
    eprintln!("{} rows ({} did not complete) -> {}", s.done, s.failed, out.display());
    plot(&sweep, out)
}
